// Summary: marks the cells the shade pass will read, so that the gathered volume gathers
// only those (gather_volume.glsl SPARSE).
// Algorithm: each G-buffer pixel walks the cascades as shade.glsl does (finest first, each
// taking its share until none is left) and marks, in every cascade with a share, the 2^3
// cells its trilinear lookup reads at the lookup point and at the damping point 0.2 cells
// further out along the normal.
layout(local_size_x = 8, local_size_y = 8) in;
#include "volume.glsl"
#include "cascades.glsl"
uniform sampler2D g_position;
uniform sampler2D g_normal;
uniform float lookup_offset;  // cells along the normal
layout(std430, binding = 0) writeonly buffer Marks { uint marks[]; };

void mark_around(vec3 p, int c) {
    vec3 t = cascade_local(p, c) * float(grid_n) - 0.5;
    ivec3 base = ivec3(floor(t));
    for (int k = 0; k < 8; k++) {
        ivec3 cell = clamp(base + ivec3(k & 1, (k >> 1) & 1, k >> 2), ivec3(0), ivec3(grid_n - 1));
        marks[c * cell_count() + cell_index(cell)] = 1u;
    }
}

void main() {
    ivec2 px = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(px, textureSize(g_position, 0)))) return;
    vec4 position = texelFetch(g_position, px, 0);
    if (position.w == 0.0) return;
    vec3 n = texelFetch(g_normal, px, 0).xyz;
    float rest = 1.0;
    for (int c = 0; c < cascade_count && rest > 0.0; c++) {
        float w = c == cascade_count - 1 ? 1.0 : cascade_weight(position.xyz, c);
        if (w <= 0.0) continue;
        vec3 p = position.xyz + lookup_offset * cascade_cell[c] * n;
        mark_around(p, c);
        mark_around(p + 0.2 * cascade_cell[c] * n, c);
        rest *= 1.0 - w;
    }
}
