// Summary: geometry volume injection: every surfel (an RSM texel or a G-buffer pixel) adds
//   its coverage to the 8 geometry cells around it, with trilinear weights (splatted, a
//   sliding camera surfel's share moves smoothly: no flicker on a snapped grid).
// Definitions: coverage c = A / h^2 (capped at 1); axis shares c n_k^2 (geometry_volume.glsl);
//   geometry cell i spans grid_origin + (i - 1/2 .. i + 1/2) h, i = 0 .. n (on the corners).
// Algorithm: each source (0: RSMs, 1: camera) has its own integer sums of c, c n_k^2 and
//   c * albedo; the resolve keeps the source with the larger coverage, so a surface seen by
//   both counts once. Details: docs/geometry_volume.md#injection-splatted-surfels.
// In a cascade finer than the coarsest, surfels larger than a cell's face are left to the
// coarser cascades: one such surfel per cell would be capped at full coverage and leave
// the cells between it and the next surfel open.
layout(local_size_x = 8, local_size_y = 8) in;
#include "volume.glsl"
// xyz, w = 1 where there is a surface
layout(binding = BINDING_SURFEL_POSITION) uniform sampler2D surfel_position;
layout(binding = BINDING_SURFEL_NORMAL) uniform sampler2D surfel_normal;    // xyz, w = area [m^2]
layout(binding = BINDING_SURFEL_ALBEDO) uniform sampler2D surfel_albedo;
uniform int source;
uniform int stride;  // take every stride-th texel per axis; it stands for stride^2 texels
uniform float fixed_scale;
uniform float max_area;  // [m^2] the largest (thinned) surfel this grid takes
#include "geometry_sums.glsl"

void main() {
    ivec2 t = ivec2(gl_GlobalInvocationID.xy) * stride;
    if (any(greaterThanEqual(t, textureSize(surfel_position, 0)))) return;
    vec4 pos = texelFetch(surfel_position, t, 0);
    vec4 n_area = texelFetch(surfel_normal, t, 0);
    float area = n_area.w * float(stride * stride);
    if (pos.w == 0.0 || n_area.w <= 0.0 || area > max_area) return;
    int m = grid_n + 1;
    // Geometry cell i is centred on grid_origin + i h: f is the position in cells, the
    // surfel lies between cells base .. base + 1 per axis.
    vec3 f = (pos.xyz - grid_origin) / grid_cell;
    ivec3 base = ivec3(floor(f));
    vec3 w1 = f - vec3(base), w0 = 1.0 - w1;
    if (any(lessThan(base, ivec3(-1))) || any(greaterThanEqual(base, ivec3(m)))) return;
    float coverage = min(area / (grid_cell * grid_cell), 1.0);
    vec3 albedo = texelFetch(surfel_albedo, t, 0).rgb;
    vec3 n2 = n_area.xyz * n_area.xyz / dot(n_area.xyz, n_area.xyz);
    float values[GV_VALUES] = float[GV_VALUES](coverage * n2.x, coverage * n2.y, coverage * n2.z,
                                               coverage * albedo.r, coverage * albedo.g,
                                               coverage * albedo.b);
    int m3 = m * m * m;
    for (int corner = 0; corner < 8; corner++) {
        ivec3 o = ivec3(corner & 1, (corner >> 1) & 1, corner >> 2);
        ivec3 c = base + o;
        if (any(lessThan(c, ivec3(0))) || any(greaterThanEqual(c, ivec3(m)))) continue;
        vec3 w = mix(w0, w1, vec3(o));
        float weight = w.x * w.y * w.z;
        int i = (c.z * m + c.y) * m + c.x;
        // ALBEDO (compiled in) 0: only the coverage; the albedo sums serve reflections alone.
        for (int k = 0; k < (ALBEDO != 0 ? GV_VALUES : GV_AXES); k++) {
            int v = int(round(weight * values[k] * fixed_scale));
            if (v != 0)  // black surfels add no albedo
                atomicAdd(gv_sums[(GV_VALUES * source + k) * m3 + i], v);
        }
    }
}
