// Camera G-buffer: world position (w = 1 where there is a surface), normal (w: the area
// [m^2] of the surface patch the pixel covers, for the geometry volume), albedo, and the
// material's roughness and metallic (brdf.glsl).
#ifdef VERTEX_SHADER
#include "surface_vertex.glsl"
#endif

#ifdef FRAGMENT_SHADER
#include "material.glsl"
#include "alpha_mask.glsl"
uniform vec3 eye;
uniform float tan_half_fov;  // vertical
uniform vec2 image_size;
in vec3 v_position;
in vec3 v_normal;
in vec2 v_uv;
layout(location = 0) out vec4 out_position;
layout(location = 1) out vec4 out_normal;
layout(location = 2) out vec4 out_albedo;
layout(location = 3) out vec4 out_material;

void main() {
    alpha_test(v_uv);
    vec3 n = normalize(v_normal);
    // Surfaces are two-sided: shade the side that faces the camera.
    if (dot(n, eye - v_position) < 0.0) n = -n;
    out_position = vec4(v_position, 1.0);
    // The pixel's solid angle (image plane at distance 1, pixel side 2 tan / H, seen at
    // angle theta: side^2 cos^3 theta) times distance^2, over the cosine of incidence.
    vec2 t = (gl_FragCoord.xy / image_size * 2.0 - 1.0) * vec2(image_size.x / image_size.y, 1.0) * tan_half_fov;
    float side = 2.0 * tan_half_fov / image_size.y;
    vec3 to_eye = eye - v_position;
    float area = side * side * pow(1.0 + dot(t, t), -1.5) * dot(to_eye, to_eye)
                 / max(dot(n, normalize(to_eye)), 0.1);
    out_normal = vec4(n, area);
    out_albedo = vec4(surface_albedo(v_uv), 1.0);
    out_material = vec4(roughness, metallic, 0.0, 1.0);
}
#endif
