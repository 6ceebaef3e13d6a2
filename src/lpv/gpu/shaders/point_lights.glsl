// Injection of unshadowed lamps (the slides' "massive lighting"): each lamp adds the SH of
// its radiant intensity [W/sr] to the cell that contains it, into the same fixed-point sums
// as the RSM's VPLs (inject.glsl), so one resolve turns both into the volume.
// Isotropic point light: a constant I(w) = I projects onto band 0 alone,
// <I, Y00> = I * 4 pi * Y00 = 2 sqrt(pi) I (ISOTROPIC_BAND0, set from lpv.sh by
// point_lights.py); band 1 integrates to 0, and evaluated back, 2 sqrt(pi) I Y00 = I in
// every direction. In flux, Phi = 4 pi I gives Phi Y00 in band 0: what a diffuse VPL of the
// same flux injects ((Phi / pi) * pi * Y00), so a cell holds intensity [W/sr] whichever
// source its light came from. It has no surface: no offset.
// Emissive triangle (axis = its normal): I(w) = I max(0, axis.w) is a VPL's lobe,
// I * lobe(axis), moved half a cell along its axis as VPLs are.
layout(local_size_x = 64) in;
#include "sh.glsl"
#include "volume.glsl"
#include "lamp.glsl"
uniform float fixed_scale;  // fixed-point units per W/sr
layout(std430, binding = BINDING_SUMS) buffer Sums { int sums[]; };

void main() {
    int l = int(gl_GlobalInvocationID.x);
    if (l >= lamp_count) return;
    vec3 axis = lamps[l].axis.xyz;
    bool isotropic = axis == vec3(0.0);
    vec3 p = lamps[l].position_range.xyz + 0.5 * grid_cell * axis;
    ivec3 c = ivec3(floor((p - grid_origin) / grid_cell));
    if (!in_grid(c)) return;
    vec4 sh = isotropic ? vec4(ISOTROPIC_BAND0, 0.0, 0.0, 0.0) : sh_cosine_lobe(axis);
    vec3 intensity = lamps[l].intensity.rgb;
    int i = cell_index(c), n3 = cell_count();
    for (int ch = 0; ch < 3; ch++)
        for (int k = 0; k < (isotropic ? 1 : 4); k++)
            atomicAdd(sums[(4 * ch + k) * n3 + i], int(round(intensity[ch] * sh[k] * fixed_scale)));
}
