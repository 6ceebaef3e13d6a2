// Summary: one level of the gathered volume's VPL records (reference/gather.py).
// LEAVES joins LEAF x LEAF texels of a map (flux, normal + area, position + valid);
// a level above joins FAN x FAN records of the level below, which are contiguous.
// A record is 3 vec4: (centroid, mean texel area), (unit mean normal, radius), (flux, 0).
// Centroid, normal and area are flux-weighted; the radius bounds the members' spheres.
// Every level lies in `records`, the level made from `first`, the one read from `below`.
layout(local_size_x = 64) in;
#include "gather_common.glsl"
layout(std430, binding = BINDING_RECORDS) buffer Records { vec4 records[]; };
uniform int first;           // the first record this run writes
#if LEAVES
layout(binding = BINDING_MAP_FLUX) uniform sampler2D map_flux;
layout(binding = BINDING_MAP_NORMAL) uniform sampler2D map_normal;
layout(binding = BINDING_MAP_POSITION) uniform sampler2D map_position;
uniform int map_width;       // texels
uniform int map_height;
uniform int leaf_columns;    // level-0 records per row of this map
uniform int top_columns;     // top records per row of this map
uniform int count;           // its leaves
const int MEMBERS = LEAF * LEAF;
#else
uniform int below;           // the first record of the level below
uniform int count;           // records of this level, every map's
const int MEMBERS = FAN * FAN;
#endif

// Member k of this record: false where it holds nothing.
bool member(int i, int k, out vec3 p, out vec3 n, out vec3 flux, out float area, out float r) {
#if LEAVES
    ivec2 leaf = ivec2(i % leaf_columns, i / leaf_columns);
    ivec2 t = leaf * LEAF + ivec2(k % LEAF, k / LEAF);
    if (t.x >= map_width || t.y >= map_height) return false;
    vec4 position = texelFetch(map_position, t, 0);
    vec4 normal = texelFetch(map_normal, t, 0);
    if (position.w == 0.0) return false;
    p = position.xyz, n = normal.xyz, area = normal.w;
    flux = texelFetch(map_flux, t, 0).rgb;
    r = sqrt(area / PI);
#else
    int j = 3 * (below + i * MEMBERS + k);
    p = records[j].xyz, area = records[j].w;
    n = records[j + 1].xyz, r = records[j + 1].w;
    flux = records[j + 2].rgb;
#endif
    return area > 0.0;
}

void main() {
    int i = int(gl_GlobalInvocationID.x);
    if (i >= count) return;
    vec3 p, n, flux, mean_p = vec3(0.0), normal = vec3(0.0), total = vec3(0.0);
    float area, r, weight = 0.0, area_sum = 0.0;
    for (int k = 0; k < MEMBERS; k++) {
        if (!member(i, k, p, n, flux, area, r)) continue;
        float w = flux.r + flux.g + flux.b;
        mean_p += w * p, normal += w * n, total += flux;
        weight += w, area_sum += w * area;
    }
    bool valid = weight > 0.0 && length(normal) > 0.0;
    mean_p /= max(weight, 1e-30);
    float mean_area = area_sum / max(weight, 1e-30);
    float radius = 0.0;
    for (int k = 0; k < MEMBERS; k++)
        if (member(i, k, p, n, flux, area, r) && flux.r + flux.g + flux.b > 0.0)
            radius = max(radius, distance(p, mean_p) + r);
#if LEAVES
    ivec2 leaf = ivec2(i % leaf_columns, i / leaf_columns);
    int at = 3 * (first + leaf_index(leaf, top_columns));
#else
    int at = 3 * (first + i);
#endif
    records[at] = valid ? vec4(mean_p, mean_area) : vec4(0.0);
    records[at + 1] = valid ? vec4(normalize(normal), radius) : vec4(0.0);
    records[at + 2] = valid ? vec4(total, 0.0) : vec4(0.0);
}
