// Diffuse albedo: the material's factor times its base-colour texture (linear RGB).
uniform vec3 albedo;
uniform sampler2D albedo_map;

vec3 surface_albedo(vec2 uv) { return albedo * texture(albedo_map, uv).rgb; }

// glTF's metallic-roughness factors (Material.roughness, .metallic; brdf.glsl).
uniform float roughness;
uniform float metallic;
