// Diffuse albedo: the material's factor times its base-colour texture (linear RGB).
uniform vec3 albedo;
layout(binding = BINDING_ALBEDO_MAP) uniform sampler2D albedo_map;

vec3 surface_albedo(vec2 uv) { return albedo * texture(albedo_map, uv).rgb; }

// glTF's metallic-roughness factors (Material.roughness, .metallic; brdf.glsl) times its
// metallicRoughness map (Material.metal_rough: roughness, metallic in r, g; white if none).
uniform float roughness;
uniform float metallic;
layout(binding = BINDING_METAL_ROUGH_MAP) uniform sampler2D metal_rough_map;

vec2 surface_metal_rough(vec2 uv) { return vec2(roughness, metallic) * texture(metal_rough_map, uv).rg; }

// Tangent-space normal map (Material.normal_map, unit vectors), through the vertex tangent
// frame (B = w cross(N, T), T made orthogonal to N); the normal as it is without a map or
// where the mesh has no tangents.
layout(binding = BINDING_NORMAL_MAP) uniform sampler2D normal_map;
uniform bool has_normal_map;

vec3 mapped_normal(vec3 n, vec4 tangent, vec2 uv) {
    vec3 t = tangent.xyz - n * dot(n, tangent.xyz);
    if (!has_normal_map || dot(t, t) < 1e-12) return n;
    t = normalize(t);
    vec3 b = (tangent.w < 0.0 ? -1.0 : 1.0) * cross(n, t);
    vec3 m = texture(normal_map, uv).xyz;
    return normalize(m.x * t + m.y * b + m.z * n);
}
