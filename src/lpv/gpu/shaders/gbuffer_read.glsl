// Reading the camera G-buffer in full-screen passes (one texel per pixel).
layout(binding = BINDING_G_POSITION) uniform sampler2D g_position;
layout(binding = BINDING_G_NORMAL) uniform sampler2D g_normal;
layout(binding = BINDING_G_ALBEDO) uniform sampler2D g_albedo;

struct Surface {
    vec3 position;
    vec3 normal;   // unit, facing the camera
    vec3 albedo;
    bool valid;    // false where no surface was drawn
};

Surface read_gbuffer(ivec2 px) {
    vec4 p = texelFetch(g_position, px, 0);
    return Surface(p.xyz, texelFetch(g_normal, px, 0).xyz, texelFetch(g_albedo, px, 0).rgb,
                   p.w != 0.0);
}

#ifdef G_MATERIAL
// The pixel's roughness and metallic (brdf.glsl's Material), in passes that shade with
// the microfacet BRDF. RG8: 1 and 0, the Lambertian material's, are stored exactly (and a
// roughness above 0.998 with metallic below 0.002 reads as Lambertian).
layout(binding = BINDING_G_MATERIAL) uniform sampler2D g_material;

Material read_material(ivec2 px) {
    vec2 rm = texelFetch(g_material, px, 0).rg;
    return Material(rm.x, rm.y);
}
#endif
