// Linear HDR radiance -> display sRGB: exposure, Narkowicz's ACES filmic fit, sRGB encoding.
#ifdef VERTEX_SHADER
#include "fullscreen.glsl"
#endif

#ifdef FRAGMENT_SHADER
layout(binding = BINDING_COLOR_MAP) uniform sampler2D color_map;
uniform float exposure;
out vec4 out_color;

#include "tonemap_curve.glsl"

void main() {
    vec3 c = texelFetch(color_map, ivec2(gl_FragCoord.xy), 0).rgb * exposure;
    out_color = vec4(srgb_encode(aces(max(c, vec3(0.0)))), 1.0);
}
#endif
