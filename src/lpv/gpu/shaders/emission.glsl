// Emissive surfaces seen by the camera: their emitted radiance [W/(m^2 sr)] is added to the
// direct-radiance target, drawn over the G-buffer's depth (LEQUAL, no depth writes), so
// only the visible surface of each pixel adds its emission. A surface emits from its front
// side only (glTF's emission, Mitsuba's `area` emitter): the side its normal points to.
#ifdef VERTEX_SHADER
#include "surface_vertex.glsl"
#endif

#ifdef FRAGMENT_SHADER
#include "alpha_mask.glsl"
uniform vec3 eye;
uniform vec3 emission;
in vec3 v_position;
in vec3 v_normal;
in vec2 v_uv;
out vec4 out_direct;

void main() {
    alpha_test(v_uv);
    if (dot(v_normal, eye - v_position) <= 0.0) discard;
    out_direct = vec4(emission, 0.0);
}
#endif
