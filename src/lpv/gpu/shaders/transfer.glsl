// Light handed from a nested cascade to its parent: every parent cell that lies wholly
// inside the nested grid takes the nested grid's propagated light there, which has seen
// finer occluders, instead of its own coarser estimate (the slides' "transfer propagated
// lighting from nested grid to the parent grid"). Where the shading blends from the nested
// grid into the parent, both then show the same light.
// Units: a cell's SH is radiant intensity [W/sr], and the shading reads a cell of side h as
// the radiance I / h^2. The parent cell (side H = 2 h) shows the mean radiance of the 8
// nested cells it contains when I_parent / H^2 = mean(I_nested) / h^2, so
//   I_parent = (H / h)^2 mean(I_nested) = 4 mean(I_nested).
// Snapped cascades nest exactly (lpv/cascades.py); unsnapped ones take the 8 nearest cells.
layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;
#include "volume.glsl"
#include "cascades.glsl"
// Every cascade's accumulated light, stacked along z (lpv/gpu/volume.py).
layout(binding = 0, rgba32f) uniform image3D lpv_r;
layout(binding = 1, rgba32f) uniform image3D lpv_g;
layout(binding = 2, rgba32f) uniform image3D lpv_b;
uniform int child;  // the nested cascade; its parent is child + 1, placed as this grid

void main() {
    ivec3 c = ivec3(gl_GlobalInvocationID);
    if (!in_grid(c)) return;
    int parent = child + 1;
    vec3 lo = grid_origin + vec3(c) * grid_cell;
    ivec3 first = ivec3(round((lo - cascade_origin[child]) / cascade_cell[child]));
    if (any(lessThan(first, ivec3(0))) || any(greaterThan(first + 2, ivec3(grid_n)))) return;
    vec4 r = vec4(0.0), g = vec4(0.0), b = vec4(0.0);
    for (int k = 0; k < 8; k++) {
        ivec3 at = first + ivec3(k & 1, (k >> 1) & 1, k >> 2) + ivec3(0, 0, child * grid_n);
        r += imageLoad(lpv_r, at);
        g += imageLoad(lpv_g, at);
        b += imageLoad(lpv_b, at);
    }
    float ratio = grid_cell / cascade_cell[child];
    float scale = ratio * ratio / 8.0;  // (H / h)^2 times the mean of the 8
    ivec3 to = c + ivec3(0, 0, parent * grid_n);
    imageStore(lpv_r, to, scale * r);
    imageStore(lpv_g, to, scale * g);
    imageStore(lpv_b, to, scale * b);
}
