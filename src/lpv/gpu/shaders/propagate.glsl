// Summary: one propagation iteration, gathered per destination cell from its 6 neighbours.
// Definitions: z_k = the light of every path of 1 to k steps; s = z_1 (first_step); w_f and
//   dOmega_f = a face's direction and solid angle; acc = injected light + finished bounces.
// Algorithm: each neighbour c - m sends through the 5 faces of c other than the shared one
//   dOmega_f max(0, I(w_f)) Y(w_f), a beam along w_f; z_(k+1) = s + P(z_k), written to dst
//   times carried_share (the next step's 30 faces carry exactly the cell's flux); the last
//   iteration (last_step) adds z to acc. Compiled variants: OCCLUSION (flux times
//   1 - blocking at the shared face), REFLECTION (blocked light -> refl, the next bounce's),
//   FIRST (sources read as injected lobes), INFLOW (cells outside the grid hold the parent
//   cascade's near light), FAR (far_acc = z_K - z_f), EARLY (acc + z for the glossy march),
//   PAPER_KERNEL (the I3D paper's cosine lobe about the face normal).
// Derivation and measurements: docs/propagation.md.
layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;
#include "sh.glsl"
#include "volume.glsl"
#include "geometry_volume.glsl"
// The two ping-pong volumes stay bound (First, Spare); the variant with SOURCE 1 reads the
// spare and writes the first, so alternate steps need no rebinding.
#if SOURCE
layout(std430, binding = BINDING_SPARE) readonly buffer Spare { vec4 src[]; };
layout(std430, binding = BINDING_FIRST) writeonly buffer First { vec4 dst[]; };
#else
layout(std430, binding = BINDING_FIRST) readonly buffer First { vec4 src[]; };
layout(std430, binding = BINDING_SPARE) writeonly buffer Spare { vec4 dst[]; };
#endif
layout(std430, binding = BINDING_ACCUMULATED) buffer Accumulated { vec4 acc[]; };
#if REFLECTION
// the next bounce's light
layout(std430, binding = BINDING_REFLECTED) buffer Reflected { vec4 refl[]; };
#endif
#if FAR
layout(std430, binding = BINDING_FAR) buffer Far { vec4 far_acc[]; };
#endif
#if FIRST
// s = z_1
layout(std430, binding = BINDING_FIRST_STEP) writeonly buffer FirstStep { vec4 first_step[]; };
#else
layout(std430, binding = BINDING_FIRST_STEP) readonly buffer FirstStep { vec4 first_step[]; };
#endif
#if EARLY
layout(std430, binding = BINDING_EARLY) writeonly buffer Early { vec4 early[]; };
#endif
uniform int last_step;  // 1: acc += z (the bounce's last iteration)
uniform int far_mode;   // FAR: 1 far_acc -= z (iteration far_from), 2 far_acc += z (the last)
// Compiled in variants: OCCLUSION 1 attenuates by the geometry volume (else free space);
// REFLECTION 1 reflects what it blocks (bounces > 1).
// (n+1)^3 cells on this grid's corners (geometry_volume.glsl)
layout(binding = BINDING_GEOMETRY) uniform sampler3D geometry;
// (sum of coverage * albedo, sum of coverage)
layout(binding = BINDING_GEOMETRY_ALBEDO) uniform sampler3D geometry_albedo;
#if INFLOW
#include "cascades.glsl"
// every cascade's accumulated light, stacked along z
layout(binding = BINDING_LPV_R) uniform sampler3D lpv_r;
layout(binding = BINDING_LPV_G) uniform sampler3D lpv_g;
layout(binding = BINDING_LPV_B) uniform sampler3D lpv_b;
// and its light beyond its first far_from(near_steps) steps
layout(binding = BINDING_FAR_R) uniform sampler3D far_r;
layout(binding = BINDING_FAR_G) uniform sampler3D far_g;
layout(binding = BINDING_FAR_B) uniform sampler3D far_b;
uniform int parent;       // the cascade the inflow comes from
#endif

// A point in light-volume cell units -> geometry texture coordinates (texel k on corner k).
vec3 geometry_uvw(vec3 p) { return (p + 0.5) / float(grid_n + 1); }

vec4 out_r, out_g, out_b;
vec4 refl_r, refl_g, refl_b;  // what this step reflects (REFLECTION)
vec4 src_cr, src_cg, src_cb;  // the R, G, B SH of the cell light is taken from

// Band 0 value a and band 1 value b.w at w of one colour's SH.
float band0(vec4 c) { return c.x * sh_basis(vec3(0.0, 0.0, 1.0)).x; }
vec3 band1(vec4 c) {
    return vec3(dot(c.yzw, sh_basis(vec3(1.0, 0.0, 0.0)).yzw),
                dot(c.yzw, sh_basis(vec3(0.0, 1.0, 0.0)).yzw),
                dot(c.yzw, sh_basis(vec3(0.0, 0.0, 1.0)).yzw));
}
#if FIRST
bool src_lobes;               // the source is in the grid: read as lobes
vec3 src_iso, src_peak;       // per colour
vec3 src_nr, src_ng, src_nb;  // each colour's lobe direction

// sum over the 30 faces of dOmega_f max(0, n.w_f) / pi for unit n, in closed form
// (docs/propagation.md#the-first-step-reads-lobes; propagate.py face_quadrature).
float face_quadrature(vec3 n) {
    vec3 x = SIDE_MAIN * abs(n), y = SIDE_SIDE * abs(n);
    float sides = max(x.x, y.y) + max(x.x, y.z) + max(x.y, y.x) + max(x.y, y.z)
                + max(x.z, y.x) + max(x.z, y.y);
    return (FRONT_SOLID_ANGLE * (abs(n.x) + abs(n.y) + abs(n.z)) + 2.0 * SIDE_SOLID_ANGLE * sides) / PI;
}

// One colour's SH as isotropic light plus a lobe: band 0 is a, band 1 is b.w at w.
void as_lobe(vec4 c, out float iso, out float peak, out vec3 n) {
    float a = max(band0(c), 0.0);
    vec3 b = band1(c);
    float len = length(b);
    n = len > 0.0 ? b / len : vec3(0.0);
    len = min(len, 2.0 * a);
    iso = a - 0.5 * len;
    peak = len > 0.0 ? 2.0 * len / face_quadrature(n) : 0.0;
}
#endif

// How much the clamp adds to one opposite pair of faces, whose values are a +- x:
// max(0, a + x) + max(0, a - x) = 2a + max(0, |x| - a).
float clamp_excess(float x, float a) { return max(0.0, abs(x) - a); }

// F / Q for one colour: its flux F = 4 pi a over Q = sum of dOmega_f max(0, a + b.w_f) over
// the 30 faces, as F + each opposite pair's clamp excess (docs/propagation.md#carried-share).
float carried_share(vec4 c) {
    float a = band0(c);
    if (a <= 0.0) return 0.0;
    vec3 b = band1(c), x = SIDE_MAIN * b, y = SIDE_SIDE * b;
    float front = clamp_excess(b.x, a) + clamp_excess(b.y, a) + clamp_excess(b.z, a);
    float side = clamp_excess(x.x + y.y, a) + clamp_excess(x.x - y.y, a)
               + clamp_excess(x.x + y.z, a) + clamp_excess(x.x - y.z, a)
               + clamp_excess(x.y + y.x, a) + clamp_excess(x.y - y.x, a)
               + clamp_excess(x.y + y.z, a) + clamp_excess(x.y - y.z, a)
               + clamp_excess(x.z + y.x, a) + clamp_excess(x.z - y.x, a)
               + clamp_excess(x.z + y.y, a) + clamp_excess(x.z - y.y, a);
    float flux = 4.0 * PI * a;
    return flux / (flux + FRONT_SOLID_ANGLE * front + SIDE_SOLID_ANGLE * side);
}

void load_source(ivec3 cell) {
    int i = cell_index(cell), n3 = cell_count();
    src_cr = src[i];
    src_cg = src[n3 + i];
    src_cb = src[2 * n3 + i];
#if FIRST
    src_lobes = true;
    as_lobe(src_cr, src_iso.r, src_peak.r, src_nr);
    as_lobe(src_cg, src_iso.g, src_peak.g, src_ng);
    as_lobe(src_cb, src_iso.b, src_peak.b, src_nb);
#endif
}

// max(0, I(w)) of the source, per colour.
vec3 source_intensity(vec3 w) {
#if FIRST
    if (src_lobes)
        return src_iso + src_peak * max(vec3(0.0), vec3(dot(src_nr, w), dot(src_ng, w), dot(src_nb, w)));
#endif
    vec4 y = sh_basis(w);
    return max(vec3(0.0), vec3(dot(src_cr, y), dot(src_cg, y), dot(src_cb, y)));
}
#if INFLOW
void load_inflow(ivec3 cell) {
    vec3 uvw = cascade_uvw(grid_origin + (vec3(cell) + 0.5) * grid_cell, parent);
    float scale = (grid_cell / cascade_cell[parent]) * (grid_cell / cascade_cell[parent]);
    src_cr = scale * (texture(lpv_r, uvw) - texture(far_r, uvw));
    src_cg = scale * (texture(lpv_g, uvw) - texture(far_g, uvw));
    src_cb = scale * (texture(lpv_b, uvw) - texture(far_b, uvw));
    src_cr *= carried_share(src_cr);
    src_cg *= carried_share(src_cg);
    src_cb *= carried_share(src_cb);
#if FIRST
    src_lobes = false;  // the parent's accumulated light, not injected lobes
#endif
}
#endif
#if OCCLUSION
// Every face's blocking potential in its 3 directions (geometry_faces.glsl), once a frame.
layout(std430, binding = BINDING_FACES) readonly buffer Faces { vec4 faces[]; };
#endif

vec3 axes_at(vec3 face) { return geometry_axes(texture(geometry, geometry_uvw(face))); }

// PAPER_KERNEL: re-emitted as a cosine lobe of unit flux about the face's normal, the I3D
// paper's kernel; else a unit-flux beam along w (lpv.sh.beam).
void through_face(vec3 w, vec3 normal, float solid_angle, float transmitted) {
    vec3 flux = (transmitted * solid_angle) * source_intensity(w);  // [W]
#if PAPER_KERNEL
    vec4 beam = sh_cosine_lobe(normal) / PI;
#else
    vec4 beam = sh_basis(w);
#endif
    out_r += flux.r * beam;
    out_g += flux.g * beam;
    out_b += flux.b * beam;
}

// Light arriving from the neighbour c - m. Called with constant m, so that after inlining
// every direction, basis value and lobe below is a compile-time constant (and the zeros of
// the axis-aligned lobes drop out). The 4 side axes of m are +-m.yzx and +-m.zxy.
void from_neighbour(ivec3 c, ivec3 m) {
    ivec3 s = c - m;
    if (in_grid(s))
        load_source(s);
    else
#if INFLOW
        load_inflow(s);
#else
        return;
#endif
    vec3 f = vec3(m);
#if OCCLUSION
    // The shared face, at c + 1/2 - m/2: face (c, k) for m = +e_k, (c + e_k, k) for -e_k.
    ivec3 face = c + max(-m, ivec3(0));
    int k = m.x != 0 ? 0 : (m.y != 0 ? 1 : 2), g = grid_n + 1;
    vec3 transmitted = 1.0 - faces[k * g * g * g + (face.z * g + face.y) * g + face.x].xyz;
#else
    vec3 transmitted = vec3(1.0);
#endif
    through_face(f, f, FRONT_SOLID_ANGLE, transmitted.x);
    through_face(SIDE_MAIN * f + SIDE_SIDE * f.yzx, f.yzx, SIDE_SOLID_ANGLE, transmitted.y);
    through_face(SIDE_MAIN * f - SIDE_SIDE * f.yzx, -f.yzx, SIDE_SOLID_ANGLE, transmitted.y);
    through_face(SIDE_MAIN * f + SIDE_SIDE * f.zxy, f.zxy, SIDE_SOLID_ANGLE, transmitted.z);
    through_face(SIDE_MAIN * f - SIDE_SIDE * f.zxy, -f.zxy, SIDE_SOLID_ANGLE, transmitted.z);
}

// Flux [W] this cell sends through the 5 far faces of its neighbour c + m that the
// geometry at their shared face blocks, times the occluders' albedo; re-emitted here.
void reflect_towards(ivec3 c, ivec3 m) {
    vec3 f = vec3(m);
    vec3 face = vec3(c) + 0.5 + 0.5 * f;
    vec4 a = texture(geometry_albedo, geometry_uvw(face));
    if (a.w <= 0.0) return;
    vec3 axes = axes_at(face);
    vec3 sides[4] = vec3[4](f.yzx, -f.yzx, f.zxy, -f.zxy);
    vec3 sent = vec3(0.0);
    for (int k = 0; k < 5; k++) {
        vec3 w = k == 0 ? f : SIDE_MAIN * f + SIDE_SIDE * sides[k - 1];
        float solid_angle = k == 0 ? FRONT_SOLID_ANGLE : SIDE_SOLID_ANGLE;
        sent += solid_angle * crossing(axes, w) * source_intensity(w);
    }
    vec3 reflected = a.rgb / a.w * sent;
    vec4 lobe = sh_cosine_lobe(-f) / PI;
    refl_r += reflected.r * lobe;
    refl_g += reflected.g * lobe;
    refl_b += reflected.b * lobe;
}

// F(c, m) for the six neighbour offsets m, each a constant (see from_neighbour).
#define EACH_NEIGHBOUR(F, c) \
    F(c, ivec3(1, 0, 0)); F(c, ivec3(-1, 0, 0)); F(c, ivec3(0, 1, 0)); \
    F(c, ivec3(0, -1, 0)); F(c, ivec3(0, 0, 1)); F(c, ivec3(0, 0, -1))

// Only cells from keep_first to keep_last (inclusive, as floats) get light: those within a
// cell of the scene's bounds (Grid.cells_around). Light that has left them stays out, and
// the cells beyond cost one comparison a step.
uniform vec3 keep_first, keep_last;

void main() {
    ivec3 c = ivec3(gl_GlobalInvocationID);
    if (!in_grid(c)) return;
    int i = cell_index(c), n3 = cell_count();
    if (any(lessThan(vec3(c), keep_first)) || any(greaterThan(vec3(c), keep_last))) {
        dst[i] = vec4(0.0);
        dst[n3 + i] = vec4(0.0);
        dst[2 * n3 + i] = vec4(0.0);
#if FIRST
        first_step[i] = vec4(0.0);
        first_step[n3 + i] = vec4(0.0);
        first_step[2 * n3 + i] = vec4(0.0);
#endif
#if EARLY
        early[i] = acc[i];
        early[n3 + i] = acc[n3 + i];
        early[2 * n3 + i] = acc[2 * n3 + i];
#endif
        return;
    }
    out_r = vec4(0.0); out_g = vec4(0.0); out_b = vec4(0.0);
    EACH_NEIGHBOUR(from_neighbour, c);
#if FIRST
    first_step[i] = out_r;  // s
    first_step[n3 + i] = out_g;
    first_step[2 * n3 + i] = out_b;
#else
    out_r += first_step[i];  // z_(k+1) = s + P(z_k)
    out_g += first_step[n3 + i];
    out_b += first_step[2 * n3 + i];
#endif
#if REFLECTION
    refl_r = vec4(0.0); refl_g = vec4(0.0); refl_b = vec4(0.0);
    load_source(c);  // what this cell itself sends out
    EACH_NEIGHBOUR(reflect_towards, c);
    refl[i] += refl_r;
    refl[n3 + i] += refl_g;
    refl[2 * n3 + i] += refl_b;
    acc[i] += refl_r;
    acc[n3 + i] += refl_g;
    acc[2 * n3 + i] += refl_b;
#endif
    dst[i] = out_r * carried_share(out_r);  // as the next step sends it on
    dst[n3 + i] = out_g * carried_share(out_g);
    dst[2 * n3 + i] = out_b * carried_share(out_b);
#if EARLY
    early[i] = acc[i] + out_r;
    early[n3 + i] = acc[n3 + i] + out_g;
    early[2 * n3 + i] = acc[2 * n3 + i] + out_b;
#endif
    if (last_step == 1) {
        acc[i] += out_r;
        acc[n3 + i] += out_g;
        acc[2 * n3 + i] += out_b;
    }
#if FAR
    if (far_mode != 0) {
        float sign = far_mode == 1 ? -1.0 : 1.0;
        far_acc[i] += sign * out_r;
        far_acc[n3 + i] += sign * out_g;
        far_acc[2 * n3 + i] += sign * out_b;
    }
#endif
}
