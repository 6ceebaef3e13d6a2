// A 2D texture of the last frame drawn into the window: the picture itself or a debug view.
// `rect` is where the texture lies in the window (pixels: x, y, width, height); outside it
// the window is dark grey. The G-buffer views fill the window one texel per pixel; square
// RSM views are fitted inside it.
#ifdef VERTEX_SHADER
#include "fullscreen.glsl"
#endif

#ifdef FRAGMENT_SHADER
#include "tonemap_curve.glsl"
layout(binding = BINDING_SOURCE) uniform sampler2D source;
uniform vec4 rect;
uniform int mode;          // as MODES in display.py
uniform float exposure;    // linear factor before the tone curve (HDR modes)
uniform vec3 light_pos;    // distance mode: distances are measured from here
uniform float max_distance;
uniform float brightness;  // 1, less for the picture under the VPL points
out vec4 out_color;

const int SRGB = 0, HDR = 1, LINEAR = 2, NORMAL = 3, DISTANCE = 4;

void main() {
    vec2 uv = (gl_FragCoord.xy - rect.xy) / rect.zw;
    if (any(lessThan(uv, vec2(0.0))) || any(greaterThan(uv, vec2(1.0)))) {
        out_color = vec4(0.12, 0.12, 0.12, 1.0);
        return;
    }
    vec4 t = texture(source, uv);
    vec3 c;
    if (mode == SRGB) c = t.rgb;
    else if (mode == HDR) c = srgb_encode(aces(max(t.rgb * exposure, vec3(0.0))));
    else if (mode == LINEAR) c = srgb_encode(clamp(t.rgb, 0.0, 1.0));
    else if (mode == NORMAL) c = t.w == 0.0 && dot(t.xyz, t.xyz) == 0.0 ? vec3(0.0) : t.xyz * 0.5 + 0.5;
    else c = t.w == 0.0 ? vec3(0.0) : vec3(1.0 - clamp(length(t.xyz - light_pos) / max_distance, 0.0, 1.0));
    out_color = vec4(c * brightness, 1.0);
}
#endif
