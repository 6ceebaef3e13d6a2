// Summary: final shading: the indirect light read from the cascaded light volumes (with
//   GLOSSY also the glossy march), written to the indirect targets.
// Definitions: a cell of side h holding I(w) [W/sr] gives E = max(0, <I, lobe(-n)>) / h^2
//   [W/m^2] (9 coefficients with SH_BANDS 3, else 4) and L_indirect = albedo / pi * E.
// Switches: FARS (the coarser cascades' far light), DAMPING (by the lookup's slope),
//   VISIBLE_LOOKUP (its cells weighed by their transmittance), G_MATERIAL (coat, specular).
// Algorithm, derivation and measurements: docs/shading.md; the lookup's:
//   docs/gathered_volume.md.
#ifdef VERTEX_SHADER
#include "fullscreen.glsl"
#endif

#ifdef FRAGMENT_SHADER
#include "sh.glsl"
#include "volume.glsl"
#include "cascades.glsl"
#include "brdf.glsl"
#include "indirect_output.glsl"
layout(binding = BINDING_LPV_R) uniform sampler3D lpv_r;  // every cascade, stacked along z
layout(binding = BINDING_LPV_G) uniform sampler3D lpv_g;
layout(binding = BINDING_LPV_B) uniform sampler3D lpv_b;
#if SH_BANDS == 3
// band 2 (gpu/volume.py): R, G, B coefficients 4-7, then coefficient 8 of R, G, B
layout(binding = BINDING_BAND2_R) uniform sampler3D band2_r;
layout(binding = BINDING_BAND2_G) uniform sampler3D band2_g;
layout(binding = BINDING_BAND2_B) uniform sampler3D band2_b;
layout(binding = BINDING_BAND2_LAST) uniform sampler3D band2_last;
#endif
#if FARS
// every cascade's light beyond its first far_from(near_steps) steps
layout(binding = BINDING_FAR_R) uniform sampler3D far_r;
layout(binding = BINDING_FAR_G) uniform sampler3D far_g;
layout(binding = BINDING_FAR_B) uniform sampler3D far_b;
#endif
uniform float indirect_scale;  // 1, or 0 for direct light alone (--gi none)
uniform float lookup_offset;   // cells along the normal where the lookup reads (gi method's)
uniform vec3 eye;              // the camera's position
layout(location = 2) out vec4 out_glossy;
// DAMPING (a compile-time switch) 1: damp light from behind, 0: off.

// A cascade's SH coefficients at a point: R, G, B coefficients 0-3, with 3 bands also
// band 2 (R, G, B coefficients 4-7, and coefficient 8 of R, G, B in `last`).
struct Coeffs {
    vec4 r, g, b;
    vec4 b2_r, b2_g, b2_b, last;
};

Coeffs trilinear(vec3 uvw) {
    Coeffs k;
    k.r = texture(lpv_r, uvw), k.g = texture(lpv_g, uvw), k.b = texture(lpv_b, uvw);
#if SH_BANDS == 3
    k.b2_r = texture(band2_r, uvw), k.b2_g = texture(band2_g, uvw);
    k.b2_b = texture(band2_b, uvw), k.last = texture(band2_last, uvw);
#endif
    return k;
}

// <k, Y> per colour for basis values y (coefficients 0-3), y2 (4-7) and y8 (8); band 2
// only where `band2` and the volume has 3 bands.
vec3 sh_dot(Coeffs k, vec4 y, vec4 y2, float y8, bool band2) {
    vec3 e = vec3(dot(k.r, y), dot(k.g, y), dot(k.b, y));
#if SH_BANDS == 3
    if (band2) e += vec3(dot(k.b2_r, y2), dot(k.b2_g, y2), dot(k.b2_b, y2)) + y8 * k.last.rgb;
#endif
    return e;
}

// <k, lobe(-n)> / h^2 for cascade c's coefficients k (band 2 where `band2`): irradiance
// [W/m^2] before its clamp at 0, or its derivative for a derivative of k.
vec3 received(Coeffs k, vec3 n, int c, bool band2) {
    vec3 e = sh_dot(k, sh_cosine_lobe(-n), SH_COSINE_BAND2 * sh_band2(-n),
                    SH_COSINE_BAND2 * sh_band2_last(-n), band2);
    float h = cascade_cell[c];
    return e / (h * h);
}

#ifndef VISIBLE_LOOKUP
#define VISIBLE_LOOKUP 0
#endif
#if VISIBLE_LOOKUP
#include "geometry_volume.glsl"
// cascade c's geometry volume is occluders[c] (units BINDING_OCCLUDERS + c)
layout(binding = BINDING_OCCLUDERS) uniform sampler3D occluders[MAX_CASCADES];

#if LOOKUP_PLANES
// The share of light that cascade c's geometry volume lets through from the cell centre
// q to p, its occluders taken to lie in the planes through its cells' centres (the light
// cells' corners): per axis k, the plane the segment crosses (at most one) blocks the
// share of its coverage that faces along k, read where the segment crosses it.
float lookup_transmittance(vec3 p, vec3 q, int c, vec3 keep) {
    float h = cascade_cell[c];
    vec3 gp = (p - cascade_origin[c]) / h, gq = (q - cascade_origin[c]) / h;
    float t = 1.0;
    for (int k = 0; k < 3; k++) {
        float m = floor(max(gp[k], gq[k]));  // q is at a cell centre: m is crossed or not
        if (m < min(gp[k], gq[k])) continue;
        vec3 s = mix(gq, gp, (m - gq[k]) / (gp[k] - gq[k]));
        vec3 uvw = (s + 0.5) / float(grid_n + 1);
        t *= max(1.0 - keep[k] * geometry_axes(texture(occluders[c], uvw))[k], 0.0);
    }
    return t;
}
#else
// Else the share of light that cascade c's geometry volume lets through from the cell
// centre q to p: LOOKUP_SAMPLES samples along the segment, each (1 - crossing())^(step / h), as
// the gather's transmittance() (reference/lookup.py transmittance()).
float lookup_transmittance(vec3 p, vec3 q, int c, vec3 keep) {
    float h = cascade_cell[c];
    vec3 v = p - q;
    float d = length(v);
    if (d < 1e-4 * h) return 1.0;
    vec3 w = v / d;
    float t = 1.0;
    for (int k = 0; k < LOOKUP_SAMPLES; k++) {
        vec3 s = q + ((float(k) + 0.5) / float(LOOKUP_SAMPLES)) * v;
        vec3 uvw = ((s - cascade_origin[c]) / h + 0.5) / float(grid_n + 1);
        vec3 axes = keep * geometry_axes(texture(occluders[c], uvw));
        t *= pow(max(1.0 - crossing(axes, w), 0.0), d / (float(LOOKUP_SAMPLES) * h));
    }
    return t;
}
#endif

// The 8 cell centres around p, each with its trilinear weight times its transmittance
// to p, renormalised; LOOKUP_FLOOR of the trilinear weight is always kept, so that a
// neighbourhood blocked all round falls back to the trilinear lookup. keep: the share of
// each axis share counted (LOOKUP_OWN false: not the surface's own plane, n^2).
Coeffs visible(vec3 p, vec3 n, int c) {
    vec3 keep = LOOKUP_OWN ? vec3(1.0) : 1.0 - n * n;
    float m = float(grid_n);
    vec3 t = clamp(cascade_local(p, c) * m - 0.5, vec3(0.0), vec3(m - 1.0));
    ivec3 i0 = min(ivec3(floor(t)), ivec3(grid_n - 2));
    vec3 f = t - vec3(i0);
    Coeffs k;
    k.r = k.g = k.b = k.b2_r = k.b2_g = k.b2_b = k.last = vec4(0.0);
    float total = 0.0;
    for (int corner = 0; corner < 8; corner++) {
        ivec3 o = ivec3(corner & 1, (corner >> 1) & 1, corner >> 2);
        vec3 tri = mix(1.0 - f, f, vec3(o));
        ivec3 cell = i0 + o;
        vec3 centre = cascade_origin[c] + (vec3(cell) + 0.5) * cascade_cell[c];
        float seen = lookup_transmittance(p, centre, c, keep) + LOOKUP_FLOOR;
        float w = tri.x * tri.y * tri.z * seen;
        ivec3 texel = ivec3(cell.xy, cell.z + c * grid_n);
        total += w;
        k.r += w * texelFetch(lpv_r, texel, 0), k.g += w * texelFetch(lpv_g, texel, 0);
        k.b += w * texelFetch(lpv_b, texel, 0);
#if SH_BANDS == 3
        k.b2_r += w * texelFetch(band2_r, texel, 0);
        k.b2_g += w * texelFetch(band2_g, texel, 0);
        k.b2_b += w * texelFetch(band2_b, texel, 0);
        k.last += w * texelFetch(band2_last, texel, 0);
#endif
    }
    float s = 1.0 / total;
    k.r *= s, k.g *= s, k.b *= s, k.b2_r *= s, k.b2_g *= s, k.b2_b *= s, k.last *= s;
    return k;
}
#endif

// far: the light beyond the cascade's first far_from(near_steps) steps only; seeing: the
// lookup weighs the cells by their visibility (VISIBLE_LOOKUP), else trilinear.
vec3 irradiance(vec3 p, vec3 n, int c, bool far, bool seeing) {
    vec3 uvw = cascade_uvw(p, c);
    Coeffs k;
#if FARS
    if (far) {
        k.r = texture(far_r, uvw), k.g = texture(far_g, uvw), k.b = texture(far_b, uvw);
    } else
#endif
#if VISIBLE_LOOKUP
    if (seeing) {
        k = visible(p, n, c);
    } else
#endif
    {
        k = trilinear(uvw);
    }
    return max(vec3(0.0), received(k, n, c, !far));  // far light has 2 bands
}

#if DAMPING
// Cascade c's trilinear lookup at p, `k`, and its derivative along n per cell, `slope`,
// both from the 8 cells around p + AHEAD n (the slope just ahead of p: on the planes through
// cell centres it jumps; reference/lookup.py corners()).
void trilinear_slope(vec3 p, vec3 n, int c, out Coeffs k, out Coeffs slope) {
    vec3 t = cascade_local(p, c) * float(grid_n) - 0.5;
    ivec3 base = ivec3(floor(t + AHEAD * n));
    vec3 f = t - vec3(base);
    k.r = k.g = k.b = k.b2_r = k.b2_g = k.b2_b = k.last = vec4(0.0);
    slope = k;
    for (int corner = 0; corner < 8; corner++) {
        vec3 o = vec3(corner & 1, (corner >> 1) & 1, corner >> 2);
        vec3 a = mix(1.0 - f, f, o), da = 2.0 * o - 1.0;  // each axis' factor, its derivative
        float w = a.x * a.y * a.z;
        float v = dot(n, da * vec3(a.y * a.z, a.x * a.z, a.x * a.y));
        ivec3 cell = clamp(base + ivec3(o), ivec3(0), ivec3(grid_n - 1));
        ivec3 texel = ivec3(cell.xy, cell.z + c * grid_n);
        vec4 r = texelFetch(lpv_r, texel, 0), g = texelFetch(lpv_g, texel, 0);
        vec4 b = texelFetch(lpv_b, texel, 0);
        k.r += w * r, k.g += w * g, k.b += w * b;
        slope.r += v * r, slope.g += v * g, slope.b += v * b;
#if SH_BANDS == 3
        vec4 r2 = texelFetch(band2_r, texel, 0), g2 = texelFetch(band2_g, texel, 0);
        vec4 b2 = texelFetch(band2_b, texel, 0), last = texelFetch(band2_last, texel, 0);
        k.b2_r += w * r2, k.b2_g += w * g2, k.b2_b += w * b2, k.last += w * last;
        slope.b2_r += v * r2, slope.b2_g += v * g2, slope.b2_b += v * b2, slope.last += v * last;
#endif
    }
}
#endif

// With DAMPING, by the trilinear lookup's relative slope; the visibility-aware lookup's
// E is damped by the same factor.
vec3 damped_irradiance(vec3 p, vec3 n, int c) {
    p += lookup_offset * cascade_cell[c] * n;
#if DAMPING
    Coeffs k, slope;
    trilinear_slope(p, n, c, k, slope);
    vec3 e = max(vec3(0.0), received(k, n, c, true));
    vec3 damping = exp(min(vec3(0.0), received(slope, n, c, true) / max(e, vec3(1e-30))));
#if VISIBLE_LOOKUP
    e = irradiance(p, n, c, false, true);
#endif
    return e * damping;
#else
    return irradiance(p, n, c, false, true);
#endif
}

vec3 cascaded_irradiance(vec3 p, vec3 n) {
    vec3 e = vec3(0.0);
    float rest = 1.0;  // the share not yet taken by finer cascades
    for (int c = 0; c < cascade_count; c++) {
#if FARS
        if (rest < 1.0)
            e += (1.0 - rest) * irradiance(p, n, c, true, false);  // not damped: see above
#endif
        float w = c == cascade_count - 1 ? 1.0 : cascade_weight(p, c);
        if (w > 0.0 && rest > 0.0) {
            e += rest * w * damped_irradiance(p, n, c);
            rest *= 1.0 - w;
        }
    }
    return e;
}
#ifdef G_MATERIAL
#if GLOSSY
#include "glossy.glsl"
#endif
#endif

void main() {
    ivec2 px = ivec2(gl_FragCoord.xy);
    out_glossy = vec4(0.0, 0.0, 0.0, 1.0);
    Surface s;
    if (!read_surface(px, s)) return;
    vec3 e = cascaded_irradiance(s.position, s.normal);
#ifdef G_MATERIAL
    Material m = read_material(px);
    vec3 v = normalize(eye - s.position);  // the normal faces the camera
    float cos_v = max(dot(s.normal, v), 0.0);
    vec3 glossy = vec3(0.0);
#if GLOSSY
    if (!is_lambertian(m))
        glossy = specular_albedo(s.albedo, m, cos_v) * glossy_radiance(s.position, reflect(-v, s.normal));
#endif
    out_glossy = vec4(indirect_scale * glossy, 1.0);
    write_indirect(px, indirect_scale * (indirect_diffuse_factor(s.albedo, m, cos_v) * e + glossy));
#else
    write_indirect(px, indirect_scale * s.albedo / PI * e);
#endif
}
#endif
