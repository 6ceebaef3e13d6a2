// The BRDF of lpv/brdf.py (the reference and its derivation): GGX with alpha = roughness^2,
// Smith's separable masking, Schlick's Fresnel; dielectrics are a diffuse base under a
// coat of F0 0.04 (Mitsuba's roughplastic), conductors reflect with F0 = base colour, and
// metallic blends the two. Roughness 1 with metallic 0 is the plain Lambertian albedo/pi.
// brdf_table (lpv.brdf.split_sum_table): x = cos_v, y = roughness, texel centres at
// i / (N - 1); rgba = A, B (split-sum scale and bias), R_int, E_mean.
layout(binding = BINDING_BRDF_TABLE) uniform sampler2D brdf_table;
const float F0_DIELECTRIC = 0.04;
const float IOR = 1.5;
const float ALPHA_MIN = 2e-3;
const float BRDF_TABLE_SIZE = 32.0;

struct Material {
    float roughness;
    float metallic;
};

bool is_lambertian(Material m) { return m.roughness >= 1.0 && m.metallic <= 0.0; }

vec4 brdf_table_at(float mu, float roughness) {
    vec2 xy = clamp(vec2(mu, roughness), 0.0, 1.0) * (BRDF_TABLE_SIZE - 1.0) + 0.5;
    return texture(brdf_table, xy / BRDF_TABLE_SIZE);
}

float ggx_alpha(float roughness) { return max(roughness * roughness, ALPHA_MIN); }

float ggx_d(float cos_h, float a) {
    float a2 = a * a;
    float d = cos_h * cos_h * (a2 - 1.0) + 1.0;
    return a2 / (PI * d * d);
}

float smith_g1(float cos_w, float a) {
    float c2 = clamp(cos_w * cos_w, 1e-12, 1.0);
    return 2.0 / (1.0 + sqrt(1.0 + a * a * (1.0 - c2) / c2));
}

vec3 schlick(vec3 f0, float cos_d) { return f0 + (1.0 - f0) * pow(1.0 - cos_d, 5.0); }

// The light the dielectric's coat lets through at cos mu, of what arrives (1 - its albedo).
float coat_transmission(vec4 table) { return 1.0 - (F0_DIELECTRIC * table.x + table.y); }

// The diffuse base's light refracted out through the coat, with all that the coat sends
// back into it: 1 / (eta^2 (1 - R_int)).
float coat_scale(vec4 table) { return 1.0 / (IOR * IOR * (1.0 - table.z)); }

// f(v, l) cos_l of a glossy (not Lambertian) material; n, v, l unit, cos_v, cos_l > 0.
vec3 glossy_brdf_cos(vec3 albedo, Material m, vec3 n, vec3 v, vec3 l) {
    float cos_v = max(dot(n, v), 1e-6), cos_l = max(dot(n, l), 1e-6);
    vec3 h = normalize(v + l);
    float a = ggx_alpha(m.roughness);
    float spec = ggx_d(dot(n, h), a) * smith_g1(cos_v, a) * smith_g1(cos_l, a) / (4.0 * cos_v);
    float vh = dot(v, h);
    vec4 tv = brdf_table_at(cos_v, m.roughness), tl = brdf_table_at(cos_l, m.roughness);
    vec3 plastic = schlick(vec3(F0_DIELECTRIC), vh) * spec
                 + albedo / PI * (coat_transmission(tv) * coat_transmission(tl) * coat_scale(tv) * cos_l);
    vec3 metal = schlick(albedo, vh) * spec;
    return mix(plastic, metal, m.metallic);
}

// Indirect light (split sum): how much of the irradiance E the diffuse part reflects as
// radiance (per W/m^2: the albedo/pi of the base, dimmed by the coat both ways: light from
// all sides loses E_mean to it), and the specular lobe's directional albedo F0 A + B, by
// which it reflects the radiance arriving from the mirror direction.
vec3 indirect_diffuse_factor(vec3 albedo, Material m, float cos_v) {
    if (is_lambertian(m)) return albedo / PI;
    vec4 tv = brdf_table_at(cos_v, m.roughness);
    return (1.0 - m.metallic) * albedo / PI * coat_transmission(tv) * (1.0 - tv.w) * coat_scale(tv);
}

vec3 specular_albedo(vec3 albedo, Material m, float cos_v) {
    if (is_lambertian(m)) return vec3(0.0);
    vec4 tv = brdf_table_at(cos_v, m.roughness);
    return mix(vec3(F0_DIELECTRIC), albedo, m.metallic) * tv.x + tv.y;
}
