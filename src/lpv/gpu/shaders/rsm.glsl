// Reflective shadow map: every texel is a virtual point light (VPL) with the flux [W]
// its surface patch reflects, the patch's normal (facing the light; w: the patch's area
// [m^2], for the geometry volume and the gather) and its position.
#ifdef VERTEX_SHADER
#include "surface_vertex.glsl"
#endif

#ifdef FRAGMENT_SHADER
#include "lights.glsl"
#include "material.glsl"
#include "alpha_mask.glsl"
uniform int rsm_size;
in vec3 v_position;
in vec3 v_normal;
in vec2 v_uv;
layout(location = 0) out vec4 out_flux;
layout(location = 1) out vec4 out_normal;
layout(location = 2) out vec4 out_position;
layout(location = 3) out vec4 out_albedo;  // for the geometry volume's reflections

// Area [m^2] of this texel's footprint measured perpendicular to the light's rays: the
// flux the patch receives is then E_perp * area, whatever the patch's orientation.
float texel_area(vec3 p) {
    if (light_kind == LIGHT_DIRECTIONAL) {
        float side = 2.0 * light_half_extent / float(rsm_size);
        return side * side;
    }
    // Spot, or a point light's cube face (a spot of tan_half 1 without falloff): the
    // texel's solid angle (image plane at distance 1, texel side 2 tan/N, seen at angle
    // theta: dw = side^2 cos^3 theta) times the squared distance. The patch then receives
    // E_perp * area = I / d^2 * dw d^2 = I dw [W], whatever its distance; a point light's
    // six faces together take in 4 pi I (lpv/reference/cube_faces.py sums the dw).
    vec2 t = (gl_FragCoord.xy / float(rsm_size) * 2.0 - 1.0) * light_tan_half;
    float side = 2.0 * light_tan_half / float(rsm_size);
    float solid_angle = side * side * pow(1.0 + dot(t, t), -1.5);
    vec3 v = light_pos - p;
    return solid_angle * dot(v, v);
}

void main() {
    alpha_test(v_uv);
    vec3 to_light;
    vec3 e_perp = light_incident(v_position, to_light);
    vec3 n = normalize(v_normal);
    if (dot(n, to_light) < 0.0) n = -n;  // two-sided: the lit side
    float area = texel_area(v_position);
    // The patch on the surface is larger than its cross-section by 1/cos (capped at grazing).
    float surface_area = area / max(dot(n, to_light), 0.1);
    // VPLs are diffuse: a conductor (metallic 1) reflects nothing diffusely, so only the
    // dielectric share of the base colour is injected, as if Lambertian. A dielectric's
    // coat passes most of it (lpv/brdf.py: t_i (1 - E_mean) / (eta^2 (1 - R_int)) is 0.85
    // to 0.94 for light within 60 degrees of the normal and roughness up to 0.3, 0.4 to 0.6
    // at grazing light); the light that coats and metals reflect specularly is not
    // injected at all (a mirror's bounce of a light is missing from the volume).
    vec3 a = surface_albedo(v_uv) * (1.0 - metallic);
    out_flux = vec4(a * e_perp * area, 0.0);
    out_albedo = vec4(a, 1.0);
    out_normal = vec4(n, surface_area);
    out_position = vec4(v_position, 1.0);
}
#endif
