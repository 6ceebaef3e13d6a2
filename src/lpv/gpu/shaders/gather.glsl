// Summary: brute-force RSM indirect light (Dachsbacher & Stamminger 2005), a yardstick for
//   the LPV: every pixel gathers from every VPL of the subset, without visibility.
// Definitions: a diffuse VPL of flux Phi radiates I = Phi/pi cos(theta_j) [W/sr] and stands
//   for a patch of area A; outputs as shade.glsl (color = direct + indirect, and indirect).
// Algorithm: E = sum over VPLs of I cos(theta_x) / (d^2 + A/pi): d^2 + A/pi is exact on the
//   axis of a Lambertian disc of that area, and stays finite.
#ifdef VERTEX_SHADER
#include "fullscreen.glsl"
#endif

#ifdef FRAGMENT_SHADER
#include "sh.glsl"
#include "indirect_output.glsl"
uniform int vpl_count;
layout(std430, binding = BINDING_VPLS) readonly buffer Vpls { vec4 vpls[]; };

void main() {
    ivec2 px = ivec2(gl_FragCoord.xy);
    Surface s;
    if (!read_surface(px, s)) return;
    vec3 e = vec3(0.0);
    for (int j = 0; j < vpl_count; j++) {
        vec4 p = vpls[3 * j];
        if (p.w == 0.0) continue;
        vec3 v = s.position - p.xyz;       // from the VPL to the pixel's surface
        float d2 = dot(v, v);
        vec3 w = v * inversesqrt(max(d2, 1e-20));
        float cos_j = max(0.0, dot(vpls[3 * j + 1].xyz, w));
        float cos_x = max(0.0, -dot(s.normal, w));
        vec4 flux_area = vpls[3 * j + 2];
        e += flux_area.rgb * (cos_j * cos_x / (PI * (d2 + flux_area.w / PI)));
    }
    write_indirect(px, s.albedo / PI * e);
}
#endif
