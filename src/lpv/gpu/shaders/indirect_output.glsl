// The outputs of a pass that makes indirect light (shade.glsl, gather.glsl): indirect
// radiance, and the frame's colour = direct + indirect.
#include "gbuffer_read.glsl"
layout(binding = BINDING_DIRECT_MAP) uniform sampler2D direct_map;
layout(location = 0) out vec4 out_color;
layout(location = 1) out vec4 out_indirect;

void write_indirect(ivec2 px, vec3 indirect) {
    out_indirect = vec4(indirect, 1.0);
    out_color = vec4(texelFetch(direct_map, px, 0).rgb + indirect, 1.0);
}

// The pixel's surface; where there is none, the pixel gets direct light alone (no surface:
// none) and the caller has nothing left to do.
bool read_surface(ivec2 px, out Surface s) {
    s = read_gbuffer(px);
    if (!s.valid) write_indirect(px, vec3(0.0));
    return s.valid;
}
