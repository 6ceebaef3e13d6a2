// A mesh's triangles placed in the world by its transform (Mesh.transform), then through a
// view-projection. Set per draw by SceneBuffers.draw: a moving object is the same vertex
// buffer with another matrix, so moving it uploads nothing.
uniform mat4 view_proj;
uniform mat4 model;          // object -> world
uniform mat3 normal_matrix;  // transforms.normal_matrix of model's linear part (not unit)
in vec3 in_position;
in vec3 in_normal;
in vec2 in_uv;
in vec4 in_tangent;  // xyz along +u, w the bitangent's sign; zero: no normal map
out vec3 v_position;
out vec3 v_normal;
out vec2 v_uv;
out vec4 v_tangent;

void main() {
    vec4 world = model * vec4(in_position, 1.0);
    v_position = world.xyz;
    v_normal = normal_matrix * in_normal;  // the fragment stages normalise it
    v_uv = in_uv;
    v_tangent = vec4(mat3(model) * in_tangent.xyz, in_tangent.w);
    gl_Position = view_proj * world;
}
