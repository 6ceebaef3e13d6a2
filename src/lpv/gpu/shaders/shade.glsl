// Summary: final shading: the indirect light read from the cascaded light volumes (and, with
//   GLOSSY, the glossy march), written to the indirect targets.
// Definitions: a cell of side h holding intensity I(w) [W/sr] is the radiance field I / h^2;
//   E = max(0, <I, lobe(-n)>) / h^2 [W/m^2] and L_indirect = albedo / pi * E; with
//   SH_BANDS 3 (the gathered volume) <,> runs over 9 coefficients, else 4.
// Algorithm: a point takes the finest cascade that holds it, fading into the next coarser
//   one near its border; with FARS each coarser cascade adds, in the finer ones' share, its
//   light beyond far_from(near_steps) steps (lpv/cascades.py), not damped. DAMPING scales E
//   by min(E1 / E0, 1)^(1 / 0.2), E1 read 0.2 h further out along n (light from behind fades
//   outwards). G_MATERIAL: the diffuse part through the coat, and the specular lobe times
//   its split-sum albedo (brdf.glsl); out_glossy is that specular part.
// Derivation and measurements: docs/shading.md.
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
const float DAMPING_STEP = 0.2;  // cells

// far: the light beyond the cascade's first far_from(near_steps) steps only.
vec3 irradiance(vec3 p, vec3 n, int c, bool far) {
    vec3 uvw = cascade_uvw(p, c);  // trilinear lookup
    vec4 r, g, b;
#if FARS
    if (far) {
        r = texture(far_r, uvw), g = texture(far_g, uvw), b = texture(far_b, uvw);
    } else
#endif
    {
        r = texture(lpv_r, uvw), g = texture(lpv_g, uvw), b = texture(lpv_b, uvw);
    }
    vec4 lobe = sh_cosine_lobe(-n);
    float h = cascade_cell[c];
    vec3 e = vec3(dot(r, lobe), dot(g, lobe), dot(b, lobe));
#if SH_BANDS == 3
    if (!far) {
        vec4 lobe2 = SH_COSINE_BAND2 * sh_band2(-n);
        e += vec3(dot(texture(band2_r, uvw), lobe2), dot(texture(band2_g, uvw), lobe2),
                  dot(texture(band2_b, uvw), lobe2))
             + SH_COSINE_BAND2 * sh_band2_last(-n) * texture(band2_last, uvw).rgb;
    }
#endif
    return max(vec3(0.0), e) / (h * h);
}

vec3 damped_irradiance(vec3 p, vec3 n, int c) {
    p += lookup_offset * cascade_cell[c] * n;
    vec3 e = irradiance(p, n, c, false);
#if DAMPING
    vec3 ahead = irradiance(p + DAMPING_STEP * cascade_cell[c] * n, n, c, false);
    vec3 ratio = min(ahead / max(e, vec3(1e-30)), vec3(1.0));
    e *= pow(ratio, vec3(1.0 / DAMPING_STEP));
#endif
    return e;
}

vec3 cascaded_irradiance(vec3 p, vec3 n) {
    vec3 e = vec3(0.0);
    float rest = 1.0;  // the share not yet taken by finer cascades
    for (int c = 0; c < cascade_count; c++) {
#if FARS
        if (rest < 1.0)
            e += (1.0 - rest) * irradiance(p, n, c, true);  // not damped: see above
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
