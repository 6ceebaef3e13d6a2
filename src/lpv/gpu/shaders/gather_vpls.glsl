// A stratified subset of an RSM's VPLs for the brute-force gather: each block of texels
// becomes one VPL with the block's total flux [W] and area [m^2] at its flux-weighted mean
// position and normal. VPL j is vpls[3 j] = position (w = 1 if valid), vpls[3 j + 1] =
// normal, vpls[3 j + 2] = (flux, area).
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = BINDING_RSM_FLUX) uniform sampler2D rsm_flux;
layout(binding = BINDING_RSM_NORMAL) uniform sampler2D rsm_normal;
layout(binding = BINDING_RSM_POSITION) uniform sampler2D rsm_position;
uniform int block;   // texels per block side
uniform int side;    // VPLs per side of the subset
uniform int first;   // index of this light's first VPL
layout(std430, binding = BINDING_VPLS) writeonly buffer Vpls { vec4 vpls[]; };

void main() {
    ivec2 b = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(b, ivec2(side)))) return;
    vec3 flux = vec3(0.0), position = vec3(0.0), normal = vec3(0.0);
    float weight = 0.0, area = 0.0;
    for (int y = 0; y < block; y++)
        for (int x = 0; x < block; x++) {
            ivec2 t = b * block + ivec2(x, y);
            vec4 p = texelFetch(rsm_position, t, 0);
            if (p.w == 0.0) continue;
            vec3 f = texelFetch(rsm_flux, t, 0).rgb;
            vec4 n_area = texelFetch(rsm_normal, t, 0);
            float w = f.r + f.g + f.b;
            flux += f;
            area += n_area.w;
            position += w * p.xyz;
            normal += w * n_area.xyz;
            weight += w;
        }
    int j = first + b.y * side + b.x;
    bool valid = weight > 0.0 && length(normal) > 0.0;
    vpls[3 * j] = valid ? vec4(position / weight, 1.0) : vec4(0.0);
    vpls[3 * j + 1] = valid ? vec4(normalize(normal), 0.0) : vec4(0.0);
    vpls[3 * j + 2] = valid ? vec4(flux, area) : vec4(0.0);
}
