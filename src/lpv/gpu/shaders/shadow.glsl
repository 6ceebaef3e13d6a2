// Depth from the light, for shadow-mapped direct light. The ALPHA_MASK variant, for masked
// materials, needs the UVs to leave holes in the map where the opacity is under the cutoff.
#ifdef VERTEX_SHADER
#ifdef ALPHA_MASK
#include "surface_vertex.glsl"
#else
uniform mat4 view_proj;
uniform mat4 model;  // object -> world, as surface_vertex.glsl
in vec3 in_position;
void main() { gl_Position = view_proj * (model * vec4(in_position, 1.0)); }
#endif
#endif

#ifdef FRAGMENT_SHADER
#include "alpha_mask.glsl"
#ifdef ALPHA_MASK
in vec2 v_uv;
void main() { alpha_test(v_uv); }
#else
void main() {}
#endif
#endif
