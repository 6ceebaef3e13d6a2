// Direct light of one light with a percentage-closer filtered shadow map, added (blending)
// into the direct-radiance target: L = albedo/pi * E_perp * max(0, n.l) * visibility, or
// with G_MATERIAL (a scene with glossy materials), L = f(v, l) cos_l * E_perp * visibility
// for the pixels whose material is not Lambertian (brdf.glsl): the same BRDF that the
// Mitsuba export gives the path tracer.
#ifdef VERTEX_SHADER
#include "fullscreen.glsl"
#endif

#ifdef FRAGMENT_SHADER
#include "sh.glsl"
#include "lights.glsl"
#include "brdf.glsl"
#include "gbuffer_read.glsl"
uniform sampler2DShadow shadow_map;
uniform mat4 light_view_proj;
uniform int shadow_size;
uniform vec3 eye;  // the camera's position, for the glossy materials' view direction
out vec4 out_direct;

// World-space size of one shadow-map texel at p.
float shadow_texel(vec3 p) {
    if (light_kind == LIGHT_DIRECTIONAL) return 2.0 * light_half_extent / float(shadow_size);
    return 2.0 * light_tan_half * distance(p, light_pos) / float(shadow_size);
}

float visibility(vec3 p, vec3 n, vec3 to_light) {
    // Normal offset (1.5 texels, more at grazing angles) against shadow acne.
    float texel = shadow_texel(p);
    float slope = 1.0 - max(dot(n, to_light), 0.0);
    vec4 clip = light_view_proj * vec4(p + n * texel * (1.0 + 1.5 * slope), 1.0);
    vec3 uvz = clip.xyz / clip.w * 0.5 + 0.5;
    if (any(lessThan(uvz, vec3(0.0))) || any(greaterThan(uvz, vec3(1.0)))) return 1.0;
    // 4 hardware-filtered comparisons half a texel apart: a tent over 3 x 3 texels.
    float sum = 0.0;
    for (int y = 0; y < 2; y++)
        for (int x = 0; x < 2; x++) {
            vec2 offset = (vec2(x, y) - 0.5) / float(shadow_size);
            sum += texture(shadow_map, vec3(uvz.xy + offset, uvz.z - 1e-4));
        }
    return sum / 4.0;
}

void main() {
    Surface s = read_gbuffer(ivec2(gl_FragCoord.xy));
    if (!s.valid) discard;
    vec3 to_light;
    vec3 e_perp = light_incident(s.position, to_light);
    float cos_i = dot(s.normal, to_light);
    if (cos_i <= 0.0 || all(equal(e_perp, vec3(0.0)))) discard;
#ifdef G_MATERIAL
    Material m = read_material(ivec2(gl_FragCoord.xy));
    if (!is_lambertian(m)) {
        vec3 v = normalize(eye - s.position);  // the G-buffer's normal faces the camera
        out_direct = vec4(glossy_brdf_cos(s.albedo, m, s.normal, v, to_light) * e_perp
                          * visibility(s.position, s.normal, to_light), 1.0);
        return;
    }
#endif
    out_direct = vec4(s.albedo / PI * e_perp * cos_i * visibility(s.position, s.normal, to_light), 1.0);
}
#endif
