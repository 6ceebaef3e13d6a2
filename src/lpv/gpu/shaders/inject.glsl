// Summary: injection: every RSM texel (VPL) adds Phi/pi * lobe(n) [W/sr] to the cell it
//   falls in, after moving half a cell along its normal.
// Definitions: SH coefficient k of channel c of cell i is sums[(4 c + k) n^3 + i], integer
//   fixed-point (exact and order-independent, so the result does not flicker).
// Algorithm: integer atomics; in a cascade finer than the coarsest, a VPL whose patch is
//   larger than a cell's face is left to the coarser cascades (this grid would see it as a
//   spot in a surface with gaps).
layout(local_size_x = 8, local_size_y = 8) in;
#include "sh.glsl"
#include "volume.glsl"
layout(binding = BINDING_RSM_FLUX) uniform sampler2D rsm_flux;
layout(binding = BINDING_RSM_NORMAL) uniform sampler2D rsm_normal;
layout(binding = BINDING_RSM_POSITION) uniform sampler2D rsm_position;
uniform float fixed_scale;  // fixed-point units per W/sr
uniform float max_area;     // [m^2] the largest VPL patch this grid takes
layout(std430, binding = BINDING_SUMS) buffer Sums { int sums[]; };

void main() {
    ivec2 t = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(t, textureSize(rsm_flux, 0)))) return;
    vec4 pos = texelFetch(rsm_position, t, 0);
    vec3 flux = texelFetch(rsm_flux, t, 0).rgb;
    if (pos.w == 0.0 || all(equal(flux, vec3(0.0)))) return;
    vec4 n_area = texelFetch(rsm_normal, t, 0);
    if (n_area.w > max_area) return;
    vec3 n = normalize(n_area.xyz);
    ivec3 c = ivec3(floor((pos.xyz + 0.5 * grid_cell * n - grid_origin) / grid_cell));
    if (!in_grid(c)) return;
    vec4 lobe = sh_cosine_lobe(n) / PI;
    int i = cell_index(c), n3 = cell_count();
    for (int ch = 0; ch < 3; ch++)
        for (int k = 0; k < 4; k++)
            atomicAdd(sums[(4 * ch + k) * n3 + i], int(round(flux[ch] * lobe[k] * fixed_scale)));
}
