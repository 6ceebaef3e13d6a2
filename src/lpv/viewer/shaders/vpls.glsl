// The VPLs of one RSM as points over the dimmed picture: texel i of the RSM drawn at its
// world position, coloured by its flux. Points behind the surface that the camera sees at
// their pixel are hidden (a depth test against the G-buffer's positions).
#ifdef VERTEX_SHADER
layout(binding = BINDING_RSM_POSITION) uniform sampler2D rsm_position;
layout(binding = BINDING_RSM_FLUX) uniform sampler2D rsm_flux;
uniform mat4 view_proj;
uniform float flux_scale;  // makes a typical texel's flux about 1
out vec3 v_color;
out vec3 v_position;
flat out int v_valid;
#include "tonemap_curve.glsl"

void main() {
    int side = textureSize(rsm_position, 0).x;
    ivec2 t = ivec2(gl_VertexID % side, gl_VertexID / side);
    vec4 p = texelFetch(rsm_position, t, 0);
    v_valid = p.w != 0.0 ? 1 : 0;
    v_position = p.xyz;
    v_color = srgb_encode(aces(max(texelFetch(rsm_flux, t, 0).rgb * flux_scale, vec3(0.0))));
    gl_Position = v_valid == 1 ? view_proj * vec4(p.xyz, 1.0) : vec4(2.0, 2.0, 2.0, 1.0);
    gl_PointSize = 2.0;
}
#endif

#ifdef FRAGMENT_SHADER
layout(binding = BINDING_G_POSITION) uniform sampler2D g_position;
uniform vec3 eye;
in vec3 v_color;
in vec3 v_position;
flat in int v_valid;
out vec4 out_color;

void main() {
    vec4 seen = texelFetch(g_position, ivec2(gl_FragCoord.xy), 0);
    float d = distance(v_position, eye);
    if (v_valid == 0 || (seen.w != 0.0 && distance(seen.xyz, eye) < 0.97 * d)) discard;
    out_color = vec4(v_color, 1.0);
}
#endif
