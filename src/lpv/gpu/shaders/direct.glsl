// Direct light of one light with a percentage-closer filtered shadow map, added (blending)
// into the direct-radiance target: L = albedo/pi * E_perp * max(0, n.l) * visibility, or
// with G_MATERIAL (a scene with glossy materials), L = f(v, l) cos_l * E_perp * visibility
// for the pixels whose material is not Lambertian (brdf.glsl): the same BRDF that the
// Mitsuba export gives the path tracer.
// POINT_FACES (compiled in) 1: a shadowed point light in one pass, its shadow map the
// atlas of its cube's six faces; each point looks up the face whose pyramid holds it
// (cube_face), so every point is lit by the light once.
#ifdef VERTEX_SHADER
#include "fullscreen.glsl"
#endif

#ifdef FRAGMENT_SHADER
#include "sh.glsl"
#include "lights.glsl"
#include "brdf.glsl"
#include "gbuffer_read.glsl"
uniform vec3 eye;  // the camera's position, for the glossy materials' view direction
#if POINT_FACES
// The six faces' maps in one atlas, face f in tile (f mod 3, f div 3) (gpu/passes/shadow.py).
uniform sampler2DShadow shadow_atlas;
uniform mat4 face_view_proj[6];
uniform int shadow_size;  // one face's side [texels]
// Within its tile, uv stays a texel from the border, so that the 2 x 2 taps half a texel
// either side, each filtered over 2 x 2 texels, read this face alone.
float shadow_test(int face, vec3 uvz) {
    float inset = 1.0 / float(shadow_size);
    vec2 tile = vec2(face % 3, face / 3);
    vec2 uv = (tile + clamp(uvz.xy, vec2(inset), vec2(1.0 - inset))) / vec2(3.0, 2.0);
    return texture(shadow_atlas, vec3(uv, uvz.z));
}
#else
uniform sampler2DShadow shadow_map;
uniform mat4 light_view_proj;
uniform int shadow_size;
float shadow_test(int face, vec3 uvz) { return texture(shadow_map, uvz); }
#endif
out vec4 out_direct;

// World-space size of one shadow-map texel at p (a spot's or a cube face's on its axis,
// where its texels are largest: towards a face's edges they subtend less).
float shadow_texel(vec3 p) {
    if (light_kind == LIGHT_DIRECTIONAL) return 2.0 * light_half_extent / float(shadow_size);
    return 2.0 * light_tan_half * distance(p, light_pos) / float(shadow_size);
}

// The angle [rad] between the pixel's normal-mapped normal and its geometric one (the
// G-buffer albedo's alpha; 0 without a normal map): the slope the bias must cover may be
// the geometric normal's, up to that much steeper than the mapped one's.
float normal_tilt = 0.0;

float visibility(vec3 p, vec3 n, vec3 to_light) {
    // Bias against shadow acne: a normal offset of 1 texel, up to 2.5 at grazing angles,
    // and 1e-4 of the window depth range in the comparison. The same for every kind of
    // light: a point light's faces are spots of tan_half 1 (measured: no acne on the walls
    // of a box around one, tests/test_point_shadow.py).
    float texel = shadow_texel(p);
    float slope = 1.0 - max(dot(n, to_light), 0.0);
    if (normal_tilt > 0.0)
        slope = 1.0 - cos(min(acos(clamp(dot(n, to_light), 0.0, 1.0)) + normal_tilt, 1.5707963));
    vec3 q = p + n * texel * (1.0 + 1.5 * slope);
#if POINT_FACES
    // The face of the point itself: pushed along its normal it may leave that face's
    // frustum by the offset (a texel or two) near the face's edge, where the texels by the
    // edge (clamped lookup, shadow_test) stand for it.
    int face = cube_face(p - light_pos);
    vec4 clip = face_view_proj[face] * vec4(q, 1.0);
    vec3 uvz = clip.xyz / clip.w * 0.5 + 0.5;
    uvz.xy = clamp(uvz.xy, vec2(0.0), vec2(1.0));
#else
    int face = 0;
    vec4 clip = light_view_proj * vec4(q, 1.0);
    vec3 uvz = clip.xyz / clip.w * 0.5 + 0.5;
#endif
    // Outside a spot's or the sun's map nothing casts a shadow.
    if (any(lessThan(uvz, vec3(0.0))) || any(greaterThan(uvz, vec3(1.0)))) return 1.0;
    // 4 hardware-filtered comparisons half a texel apart: a tent over 3 x 3 texels.
    float sum = 0.0;
    for (int y = 0; y < 2; y++)
        for (int x = 0; x < 2; x++) {
            vec2 offset = (vec2(x, y) - 0.5) / float(shadow_size);
            sum += shadow_test(face, vec3(uvz.xy + offset, uvz.z - 1e-4));
        }
    return sum / 4.0;
}

void main() {
    Surface s = read_gbuffer(ivec2(gl_FragCoord.xy));
    if (!s.valid) discard;
    normal_tilt = texelFetch(g_albedo, ivec2(gl_FragCoord.xy), 0).a;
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
