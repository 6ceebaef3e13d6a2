// Emissive surfaces seen by the camera: their emitted radiance [W/(m^2 sr)] is added to the
// direct-radiance target where the fragment is the surface the G-buffer holds at its pixel
// (within 1e-4 of the distance to the eye): a comparison of positions rather than of
// depths, which two different programs need not rasterise to the same bits. A surface
// emits from its front side only (glTF's emission, Mitsuba's `area` emitter): the side its
// normal points to.
#ifdef VERTEX_SHADER
#include "surface_vertex.glsl"
#endif

#ifdef FRAGMENT_SHADER
#include "alpha_mask.glsl"
layout(binding = BINDING_G_POSITION) uniform sampler2D g_position;
uniform vec3 eye;
uniform vec3 emission;
in vec3 v_position;
in vec3 v_normal;
in vec2 v_uv;
out vec4 out_direct;

void main() {
    alpha_test(v_uv);
    if (dot(v_normal, eye - v_position) <= 0.0) discard;
    vec4 seen = texelFetch(g_position, ivec2(gl_FragCoord.xy), 0);
    if (seen.w == 0.0 || distance(seen.xyz, v_position) > 1e-4 * distance(eye, v_position))
        discard;
    out_direct = vec4(emission, 0.0);
}
#endif
