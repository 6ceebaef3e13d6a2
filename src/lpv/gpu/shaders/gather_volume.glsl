// Summary: every cell gathers the light reaching its centre from the VPL record tree
// (reference/gather.py; docs/gathered_volume.md).
// Definitions: record = 3 vec4 (centroid, area), (normal, radius), (flux, 0); h = cell side.
// Algorithm: walk the level-2 records; a record that looks large from the cell,
// r / max(d, h) > OPEN_FROM, opens into its children (fully from OPEN_TO, blended between).
// With SPARSE, only the cells gather_marks.glsl marked (the others hold no light).
// Each record read is a beam of irradiance E = Phi max(0, n.w) / (pi (max(d^2, K h^2) + A/pi))
// along w, stored as the intensity h^2 E Y(w) [W/sr] that shade.glsl reads.
layout(local_size_x = 4, local_size_y = 4, local_size_z = 4) in;
#include "gather_common.glsl"
#include "volume.glsl"
layout(std430, binding = 0) readonly buffer Top { vec4 top[]; };
layout(std430, binding = 1) readonly buffer Middle { vec4 middle[]; };
layout(std430, binding = 2) readonly buffer Leaves { vec4 leaves[]; };
layout(std430, binding = 3) writeonly buffer Volume { vec4 volume[]; };
#if SPARSE
layout(std430, binding = 4) readonly buffer Marks { uint marks[]; };  // gather_marks.glsl
uniform int layer;  // this cascade's
#endif
uniform int top_count;

vec3 x;          // the cell's centre
float h;         // its side
vec4 sh_r, sh_g, sh_b;

// read_*(j, share, leaf): adds record j's beam, times `share` and the part of it that
// stays closed (all of a leaf); returns how far the record opens into its children.
#define RECORD_READER(name, records)                                                   \
    float name(int j, float share, bool leaf) {                                        \
        vec4 pa = records[3 * j];                                                      \
        if (pa.w == 0.0) return 0.0;                                                   \
        vec4 nr = records[3 * j + 1];                                                  \
        vec3 v = x - pa.xyz;                                                           \
        float d2 = dot(v, v), d = sqrt(d2);                                            \
        float opening = leaf ? 0.0 : clamp((nr.w / max(d, h) - OPEN_FROM)              \
                                           / (OPEN_TO - OPEN_FROM), 0.0, 1.0);         \
        float keep = share * (1.0 - opening);                                          \
        if (keep > 0.0) {                                                              \
            vec3 w = v / max(d, 1e-15);                                                \
            float e = keep * max(0.0, dot(nr.xyz, w))                                  \
                      / (PI * (max(d2, K_CELL * h * h) + pa.w / PI));                  \
            vec4 y = (h * h * e) * sh_basis(w);                                        \
            vec3 flux = records[3 * j + 2].rgb;                                        \
            sh_r += flux.r * y, sh_g += flux.g * y, sh_b += flux.b * y;                \
        }                                                                              \
        return opening;                                                                \
    }
RECORD_READER(read_top, top)
RECORD_READER(read_middle, middle)
RECORD_READER(read_leaf, leaves)

void main() {
    ivec3 c = ivec3(gl_GlobalInvocationID);
    if (!in_grid(c)) return;
    h = grid_cell;
    x = grid_origin + (vec3(c) + 0.5) * h;
    sh_r = sh_g = sh_b = vec4(0.0);
    int i_cell = cell_index(c), n3 = cell_count();
#if SPARSE
    bool needed = marks[layer * n3 + i_cell] != 0u;
#else
    bool needed = true;
#endif
    for (int i = 0; needed && i < top_count; i++) {
        float s2 = read_top(i, 1.0, false);
        if (s2 == 0.0) continue;
        for (int k = 0; k < FAN2 * FAN2; k++) {
            int j = i * FAN2 * FAN2 + k;
            float s1 = read_middle(j, s2, false);
            if (s1 == 0.0) continue;
            for (int l = 0; l < FAN1 * FAN1; l++)
                read_leaf(j * FAN1 * FAN1 + l, s2 * s1, true);
        }
    }
    volume[i_cell] = sh_r;
    volume[n3 + i_cell] = sh_g;
    volume[2 * n3 + i_cell] = sh_b;
}
