// Summary: marks the cells the shade pass will read, so that the gathered volume gathers
// only those (gather_volume.glsl SPARSE).
// Algorithm: each G-buffer pixel walks the cascades as shade.glsl does (finest first, each
// taking its share until none is left) and marks, in every cascade with a share, the 2^3
// cells its trilinear lookup reads at the lookup point, and those around it AHEAD cells
// further out along the normal (the damped lookup's: shade.glsl trilinear_slope(); they
// differ only on the planes through cell centres). With GLOSSY_CELLS (glossy materials in view), also those that the glossy
// march reads along the mirror direction (glossy.glsl), for every pixel.
layout(local_size_x = 8, local_size_y = 8) in;
#include "volume.glsl"
#include "cascades.glsl"
layout(binding = BINDING_G_POSITION) uniform sampler2D g_position;
layout(binding = BINDING_G_NORMAL) uniform sampler2D g_normal;
uniform float lookup_offset;  // cells along the normal
uniform vec3 eye;             // the camera's position (GLOSSY_CELLS)
layout(std430, binding = BINDING_MARKS) writeonly buffer Marks { uint marks[]; };

void mark_around(vec3 p, int c) {
    vec3 t = cascade_local(p, c) * float(grid_n) - 0.5;
    ivec3 base = ivec3(floor(t));
    for (int k = 0; k < 8; k++) {
        ivec3 cell = clamp(base + ivec3(k & 1, (k >> 1) & 1, k >> 2), ivec3(0), ivec3(grid_n - 1));
        marks[c * cell_count() + cell_index(cell)] = 1u;
    }
}

// Cells around p in the cascades that take a share of it, as shade.glsl walks them.
void mark_cascades(vec3 p, vec3 n, float offset) {
    float rest = 1.0;
    for (int c = 0; c < cascade_count && rest > 0.0; c++) {
        float w = c == cascade_count - 1 ? 1.0 : cascade_weight(p, c);
        if (w <= 0.0) continue;
        vec3 q = p + offset * cascade_cell[c] * n;
        mark_around(q, c);
        mark_around(q + AHEAD * cascade_cell[c] * n, c);
        rest *= 1.0 - w;
    }
}

void main() {
    ivec2 px = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(px, textureSize(g_position, 0)))) return;
    vec4 position = texelFetch(g_position, px, 0);
    if (position.w == 0.0) return;
    vec3 n = texelFetch(g_normal, px, 0).xyz;
    mark_cascades(position.xyz, n, lookup_offset);
#ifdef GLOSSY_CELLS
    vec3 r = reflect(normalize(position.xyz - eye), n);
    float h = cascade_cell[cascade_count - 1];  // glossy.glsl march_cell()
    for (int c = cascade_count - 2; c >= 0; c--)
        if (cascade_weight(position.xyz, c) > 0.0) h = cascade_cell[c];
    for (int k = 1; k <= GLOSSY_CELLS; k++)
        mark_cascades(position.xyz + float(k) * h * r, r, 0.0);
#endif
}
