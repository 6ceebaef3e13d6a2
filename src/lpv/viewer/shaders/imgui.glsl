// Dear ImGui's triangles: 2D positions in window pixels (y down), texture coordinates and
// an 8-bit RGBA colour per vertex, blended over the picture.
#ifdef VERTEX_SHADER
uniform vec2 display_size;
in vec2 in_position;
in vec2 in_uv;
in vec4 in_color;
out vec2 v_uv;
out vec4 v_color;

void main() {
    v_uv = in_uv;
    v_color = in_color;
    gl_Position = vec4(in_position / display_size * vec2(2.0, -2.0) + vec2(-1.0, 1.0), 0.0, 1.0);
}
#endif

#ifdef FRAGMENT_SHADER
layout(binding = BINDING_ATLAS) uniform sampler2D atlas;
in vec2 v_uv;
in vec4 v_color;
out vec4 out_color;

void main() { out_color = v_color * texture(atlas, v_uv); }
#endif
