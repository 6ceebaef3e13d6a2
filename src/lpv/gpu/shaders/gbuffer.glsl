// Camera G-buffer: world position (w = 1 where there is a surface), normal (w: the area
// [m^2] of the surface patch the pixel covers, for the geometry volume), albedo (alpha: the
// normal map's tilt), and the material's roughness and metallic (brdf.glsl), both through
// the material's maps where it has them (material.glsl).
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
in vec4 v_tangent;
layout(location = 0) out vec4 out_position;
layout(location = 1) out vec4 out_normal;
#ifndef GEOMETRY_ONLY  // edge_resolve.py's samples need position and normal alone
layout(location = 2) out vec4 out_albedo;
layout(location = 3) out vec4 out_material;
#endif

void main() {
    alpha_test(v_uv);
    vec3 n = normalize(v_normal);
    // Surfaces are two-sided: shade the side that faces the camera (the geometric side
    // decides, the normal map then tilts the normal within it).
    float side = dot(n, eye - v_position) < 0.0 ? -1.0 : 1.0;
    vec3 geometric = side * n;
    n = side * mapped_normal(n, v_tangent, v_uv);
    out_position = vec4(v_position, 1.0);
    // The pixel's solid angle (image plane at distance 1, pixel side 2 tan / H, seen at
    // angle theta: side^2 cos^3 theta) times distance^2, over the cosine of incidence.
    vec2 t = (gl_FragCoord.xy / image_size * 2.0 - 1.0) * vec2(image_size.x / image_size.y, 1.0) * tan_half_fov;
    float pixel = 2.0 * tan_half_fov / image_size.y;
    vec3 to_eye = eye - v_position;
    float area = pixel * pixel * pow(1.0 + dot(t, t), -1.5) * dot(to_eye, to_eye)
                 / max(dot(n, normalize(to_eye)), 0.1);
    out_normal = vec4(n, area);
#ifndef GEOMETRY_ONLY
    // Alpha: how far the normal map tilts the normal [rad], for the shadow bias (direct.glsl).
    out_albedo = vec4(surface_albedo(v_uv), 
                      has_normal_map ? acos(clamp(dot(n, geometric), -1.0, 1.0)) : 0.0);
    out_material = vec4(surface_metal_rough(v_uv), 0.0, 1.0);
#endif
}
#endif
