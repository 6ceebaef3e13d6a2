// Summary: every cell gathers the light reaching its centre from the VPL record tree
// (reference/gather.py; docs/gathered_volume.md).
// Definitions: record = 3 vec4 (centroid, mean texel area A), (normal, radius), (flux, 0).
// Algorithm: walk the tree from its top records, depth first; a record that looks large
// from the cell (side h), r / max(d, h) > OPEN_FROM, opens into its children (fully from
// OPEN_TO). SPARSE: only the cells gather_cells.glsl listed (the others hold no light);
// VISIBILITY: each top (MIDDLE_SAMPLES: middle) record's light and its descendants'
// through the geometry volumes (ONE_VOLUME: this cascade is the coarsest, so its samples
// fetch one texture, not both to pick one); ACCUMULATE: also added to `total` (bounces > 1).
// A record read is a beam of irradiance E = Phi max(0, n.w) / (pi (max(d^2, K h^2) + A/pi))
// along w, stored as the intensity h^2 E Y(w) [W/sr] that shade.glsl reads; SH_BANDS 2 or 3.
#if SPARSE
layout(local_size_x = GATHER_GROUP) in;
#else
layout(local_size_x = 4, local_size_y = 4, local_size_z = 4) in;
#endif
#include "gather_common.glsl"
#include "volume.glsl"
#if LEVELS > 5
#error "main() nests at most 5 levels of records"
#endif
// every level of the tree, top first (GatheredVolumePass.build)
layout(std430, binding = BINDING_RECORDS) readonly buffer Records { vec4 records[]; };
layout(std430, binding = BINDING_VOLUME) writeonly buffer Volume { vec4 volume[]; };
#if SPARSE
// gather_cells.glsl: (groups, 1, 1, count, the marked cells' indices)
layout(std430, binding = BINDING_CELLS) readonly buffer Cells { uint cells[]; };
#endif
#if ACCUMULATE
layout(std430, binding = BINDING_TOTAL) buffer Total { vec4 total[]; };
#endif
uniform int top_count;
uniform int level_first[LEVELS];  // each level's first record (GatheredVolumePass.level_firsts)
#if VISIBILITY
#include "geometry_volume.glsl"
// this cascade's geometry volume
layout(binding = BINDING_OCCLUDERS) uniform sampler3D occluders;
// the coarsest cascade's, beyond this one
layout(binding = BINDING_COARSE_OCCLUDERS) uniform sampler3D coarse_occluders;
uniform vec3 coarse_origin;
uniform float coarse_cell;
#if VIS_PLANES
// the planes of each that hold occluders (gather_planes.glsl)
layout(std430, binding = BINDING_PLANES) readonly buffer Planes { uint own_planes[]; };
layout(std430, binding = BINDING_COARSE_PLANES) readonly buffer CoarsePlanes { uint coarse_planes[]; };
#endif
#endif

vec3 x;          // the cell's centre
float h;         // its side
vec4 sh_r, sh_g, sh_b;
#if SH_BANDS == 3
vec4 b2_r, b2_g, b2_b;  // coefficients 4-7
vec3 b2_last;           // coefficient 8 of R, G, B
#endif

#if VISIBILITY
// How much of the record's own plane (centre p, radius r) a read at q, in a lattice of
// cells `cell`, leaves out: all within r + one cell, none from a cell further (reference/
// gather.py _near_record()).
float near_record(vec3 q, vec3 p, float r, float cell) {
    return clamp(2.0 - (distance(q, p) - r) / cell, 0.0, 1.0);
}

// The share of light that the geometry volumes let through from a record at p (radius r,
// normal rn) to the cell centre x (reference/gather.py transmittance_samples()): at most
// VIS_SAMPLES samples a cell apart, from VIS_MARGIN cells off x to VIS_REACH r + VIS_MARGIN
// cells short of p (a whole radius short, the largest record of `leak` held the wall it
// lit through); each blocks by crossing() along w, once per geometry cell its step spans,
// (1 - B)^(step / cell). Samples within r + one of their cells of p leave out the share of
// the occluders in the record's own plane (rn^2 of each axis share: its own surface), less
// of it over the next cell, so that nothing jumps as records move. A sample inside this
// cascade reads its geometry volume, one beyond it the coarsest's.
float transmittance_samples(vec3 p, float r, vec3 rn, int most) {
    vec3 v = p - x;
    float d = length(v);
    float start = VIS_MARGIN * h, stop = d - VIS_REACH * r - VIS_MARGIN * h;
    if (stop <= start) return 1.0;
    vec3 w = v / d;
    int samples = clamp(int(ceil((stop - start) / h)), 1, most);
    float dt = (stop - start) / float(samples), t = 1.0;
    for (int k = 0; k < samples; k++) {
        vec3 q = x + (start + (float(k) + 0.5) * dt) * w;
        vec3 own = (q - grid_origin) / h;
        bool inside = all(greaterThanEqual(own, vec3(0.0))) && all(lessThanEqual(own, vec3(grid_n)));
        float cell = inside ? h : coarse_cell;
        vec3 g = inside ? own : (q - coarse_origin) / coarse_cell;
        vec3 uvw = (g + 0.5) / float(grid_n + 1);
#if ONE_VOLUME
        vec3 axes = geometry_axes(texture(occluders, uvw));  // the same either way
#else
        vec3 axes = geometry_axes(inside ? texture(occluders, uvw) : texture(coarse_occluders, uvw));
#endif
        axes *= 1.0 - near_record(q, p, r, cell) * rn * rn;
        t *= pow(max(1.0 - crossing(axes, w), 0.0), dt / cell);
    }
    return t;
}
#endif
#if VISIBILITY && VIS_PLANES
// What the planes of geometry cells of one lattice that hold occluders along axis k
// (gather_planes.glsl) let through along the segment from ga to gb, in its cells (this
// cascade's, or with `coarse` the coarsest's): 1 - the largest a_k of the planes crossed,
// each share read where it is crossed; within r + one of their cells of the record (p,
// radius r, normal rn), crossings in front of it leave out its own plane's share (rn_k^2
// of a_k), less of it over the next cell.
// The share along k of a lattice's occluders at g (in its cells, g[k] a whole plane), read
// bilinearly in the plane from 4 texels (texture() would filter 8, and in 8-bit weights).
float in_plane(bool coarse, vec3 g, int k) {
    int u = (k + 1) % 3, v = (k + 2) % 3, m = grid_n + 1;
    vec2 f = vec2(g[u], g[v]), base = floor(f), t = f - base;
    ivec3 c0;
    c0[k] = int(g[k]);
    float s[4];
    for (int i = 0; i < 4; i++) {
        ivec3 c = c0;
        c[u] = clamp(int(base.x) + (i & 1), 0, m - 1), c[v] = clamp(int(base.y) + (i >> 1), 0, m - 1);
        s[i] = (coarse ? texelFetch(coarse_occluders, c, 0) : texelFetch(occluders, c, 0))[k];
    }
    return mix(mix(s[0], s[1], t.x), mix(s[2], s[3], t.x), t.y);
}

float across(int k, vec3 ga, vec3 gb, bool coarse, vec3 p, float r, vec3 rn) {
    int first = max(int(floor(min(ga[k], gb[k]))) + 1, 0);
    int last = min(int(ceil(max(ga[k], gb[k]))) - 1, grid_n);
    if (first > last) return 1.0;
    int words = (grid_n + 32) / 32;
    float cell = coarse ? coarse_cell : h, t = 1.0;
    vec3 o = coarse ? coarse_origin : grid_origin, along = (gb - ga) / (gb[k] - ga[k]);
    for (int word = first >> 5; word <= last >> 5; word++) {
        uint bits = coarse ? coarse_planes[k * words + word] : own_planes[k * words + word];
        bits &= (~0u << uint(max(first - 32 * word, 0))) & (~0u >> uint(31 - min(last - 32 * word, 31)));
        for (; bits != 0u; bits &= bits - 1u) {
            float plane = float(32 * word + findLSB(bits));
            vec3 g = ga + (plane - ga[k]) * along;
            g[k] = plane;  // exactly on it
            vec3 q = o + g * cell;
            float share = GV_RANGE * in_plane(coarse, g, k);
            if ((q[k] - p[k]) * rn[k] >= 0.0)
                share *= 1.0 - near_record(q, p, r, cell) * rn[k] * rn[k];
            t = min(t, max(1.0 - share, 0.0));
        }
    }
    return t;
}

// With VIS_PLANES: the share of light that the geometry volumes let through from a record at
// p (radius r, normal rn) to x (reference/gather.py transmittance_planes()), the occluders taken
// to lie on the planes of geometry cells: per axis, across() the segment from VIS_MARGIN
// cells off x to VIS_END cells short of p + VIS_LIFT r rn, on this cascade's planes up to
// VIS_SPLIT cells past where it leaves the cascade, on the coarsest's beyond; the axes multiply.
float transmittance_planes(vec3 p, float r, vec3 rn) {
    vec3 v = p + VIS_LIFT * r * rn - x;
    float d = length(v);
    float start = VIS_MARGIN * h, stop = d - VIS_END * h;
    if (stop <= start) return 1.0;
    vec3 w = v / d, gx = (x - grid_origin) / h;
    vec3 exits = (mix(vec3(0.0), vec3(grid_n), greaterThan(w, vec3(0.0))) - gx) / w;
    exits = mix(exits, vec3(1e30), equal(w, vec3(0.0)));  // where it leaves the cascade
    float leave = h * (min(min(exits.x, exits.y), exits.z) + VIS_SPLIT), mid = min(stop, leave);
    vec3 t = vec3(1.0);
    if (mid > start) {
        vec3 ga = gx + (start / h) * w, gb = gx + (mid / h) * w;
        t = vec3(across(0, ga, gb, false, p, r, rn), across(1, ga, gb, false, p, r, rn),
                 across(2, ga, gb, false, p, r, rn));
    }
    if (stop > leave) {
        vec3 ca = (x + max(leave, start) * w - coarse_origin) / coarse_cell;
        vec3 cb = (x + stop * w - coarse_origin) / coarse_cell;
        t = min(t, vec3(across(0, ca, cb, true, p, r, rn), across(1, ca, cb, true, p, r, rn),
                        across(2, ca, cb, true, p, r, rn)));
    }
    return t.x * t.y * t.z;
}
#endif

#if SH_BANDS == 3
#define ADD_BAND2(scale, w, flux)                                                      \
    {                                                                                  \
        vec4 y2 = (scale) * sh_band2(w);                                               \
        b2_r += flux.r * y2, b2_g += flux.g * y2, b2_b += flux.b * y2;                 \
        b2_last += (scale) * sh_band2_last(w) * flux;                                  \
    }
#else
#define ADD_BAND2(scale, w, flux)
#endif
#if VISIBILITY && VIS_PLANES
#define SEEN(p, r, n) transmittance_planes(p, r, n)
#elif VISIBILITY
#define SEEN(p, r, n) transmittance_samples(p, r, n, VIS_SAMPLES)
#else
#define SEEN(p, r, n) 1.0
#endif

// Adds record j's beam, times `share`, the part of it that stays closed (all of a leaf)
// and `seen`, the share of its light that reaches the cell: a top record's own
// transmittance(), and with MIDDLE_SAMPLES a middle record's (depth 1) by that many
// samples, which their descendants take (returned in `seen`). Returns how far the record
// opens into its children.
float read_record(int j, int depth, bool leaf, float share, inout float seen) {
    vec4 pa = records[3 * j];
    if (pa.w == 0.0) return 0.0;
    vec4 nr = records[3 * j + 1];
    vec3 v = x - pa.xyz;
    float d2 = dot(v, v), d = sqrt(d2);
    float opening = leaf ? 0.0 : clamp((nr.w / max(d, h) - OPEN_FROM) / (OPEN_TO - OPEN_FROM),
                                       0.0, 1.0);
    if (opening == 0.0 && dot(nr.xyz, v) <= 0.0) return 0.0;  // closed, facing away: no light
#if VISIBILITY && MIDDLE_SAMPLES > 0
    // A top record open all the way keeps no light, and its middle records see for
    // themselves: its own visibility is not needed.
    if (depth == 0 && opening < 1.0) seen = SEEN(pa.xyz, nr.w, nr.xyz);
    if (depth == 1) seen = transmittance_samples(pa.xyz, nr.w, nr.xyz, MIDDLE_SAMPLES);
#else
    if (depth == 0) seen = SEEN(pa.xyz, nr.w, nr.xyz);
#endif
    float keep = share * (1.0 - opening) * seen;
    if (keep > 0.0) {
        vec3 w = v / max(d, 1e-15);
        float e = keep * max(0.0, dot(nr.xyz, w)) / (PI * (max(d2, K_CELL * h * h) + pa.w / PI));
        vec4 y = (h * h * e) * sh_basis(w);
        vec3 flux = records[3 * j + 2].rgb;
        sh_r += flux.r * y, sh_g += flux.g * y, sh_b += flux.b * y;
        ADD_BAND2(h * h * e, w, flux)
    }
    return opening;
}

void main() {
#if SPARSE
    uint listed = gl_GlobalInvocationID.x;
    if (listed >= cells[3]) return;
    int i = int(cells[4 + listed]);
    ivec3 c = ivec3(i % grid_n, (i / grid_n) % grid_n, i / (grid_n * grid_n));
#else
    ivec3 c = ivec3(gl_GlobalInvocationID);
    if (!in_grid(c)) return;
#endif
    h = grid_cell;
    x = grid_origin + (vec3(c) + 0.5) * h;
    sh_r = sh_g = sh_b = vec4(0.0);
#if SH_BANDS == 3
    b2_r = b2_g = b2_b = vec4(0.0);
    b2_last = vec3(0.0);
#endif
    int i_cell = cell_index(c), n3 = cell_count();
    // Level k's records start at level_first[k] (top first); record i's children at i F^2.
    // A loop per level: a depth-first walk with a stack per invocation ran 4x slower on
    // llvmpipe.
    const int F2 = FAN * FAN;
    for (int i0 = 0; i0 < top_count; i0++) {
        float seen0 = 1.0, s0 = read_record(i0, 0, LEVELS == 1, 1.0, seen0);
#if LEVELS > 1
        if (s0 == 0.0) continue;
        for (int i1 = i0 * F2; i1 < (i0 + 1) * F2; i1++) {
            float seen = seen0, s1 = read_record(level_first[1] + i1, 1, LEVELS == 2, s0, seen);
#if LEVELS > 2
            if (s1 == 0.0) continue;
            for (int i2 = i1 * F2; i2 < (i1 + 1) * F2; i2++) {
                float s2 = read_record(level_first[2] + i2, 2, LEVELS == 3, s0 * s1, seen);
#if LEVELS > 3
                if (s2 == 0.0) continue;
                for (int i3 = i2 * F2; i3 < (i2 + 1) * F2; i3++) {
                    float s3 = read_record(level_first[3] + i3, 3, LEVELS == 4, s0 * s1 * s2, seen);
#if LEVELS > 4
                    if (s3 == 0.0) continue;
                    for (int i4 = i3 * F2; i4 < (i3 + 1) * F2; i4++)
                        read_record(level_first[4] + i4, 4, true, s0 * s1 * s2 * s3, seen);
#endif
                }
#endif
            }
#endif
        }
#endif
    }
    volume[i_cell] = sh_r;
    volume[n3 + i_cell] = sh_g;
    volume[2 * n3 + i_cell] = sh_b;
#if SH_BANDS == 3
    volume[3 * n3 + i_cell] = b2_r;
    volume[4 * n3 + i_cell] = b2_g;
    volume[5 * n3 + i_cell] = b2_b;
    volume[6 * n3 + i_cell] = vec4(b2_last, 0.0);
#endif
#if ACCUMULATE
    total[i_cell] += sh_r;
    total[n3 + i_cell] += sh_g;
    total[2 * n3 + i_cell] += sh_b;
#if SH_BANDS == 3
    total[3 * n3 + i_cell] += b2_r;
    total[4 * n3 + i_cell] += b2_g;
    total[5 * n3 + i_cell] += b2_b;
    total[6 * n3 + i_cell] += vec4(b2_last, 0.0);
#endif
#endif
}
