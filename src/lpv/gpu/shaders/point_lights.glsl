// Injection of unshadowed point lights (the slides' "massive lighting"): each lamp adds the
// SH of its isotropic radiant intensity [W/sr] to the cell that contains it, into the same
// fixed-point sums as the RSM's VPLs (inject.glsl), so one resolve turns both into the
// volume. A lamp has no surface and no normal: no half-cell offset.
// A constant I(w) = I projects onto band 0 alone: <I, Y00> = I * 4 pi * Y00 = 2 sqrt(pi) I
// (ISOTROPIC_BAND0, set from lpv.sh by point_lights.py); band 1 integrates to 0. Evaluated
// back, 2 sqrt(pi) I * Y00 = I in every direction. In flux, Phi = 4 pi I gives Phi * Y00:
// the band 0 a diffuse VPL of the same flux injects ((Phi/pi) * pi * Y00), so a cell holds
// intensity [W/sr] whichever source its light came from.
layout(local_size_x = 64) in;
#include "volume.glsl"
#include "lamp.glsl"
uniform float fixed_scale;  // fixed-point units per W/sr
layout(std430, binding = 0) buffer Sums { int sums[]; };

void main() {
    int l = int(gl_GlobalInvocationID.x);
    if (l >= lamp_count) return;
    ivec3 c = ivec3(floor((lamps[l].position_range.xyz - grid_origin) / grid_cell));
    if (!in_grid(c)) return;
    vec3 band0 = ISOTROPIC_BAND0 * lamps[l].intensity.rgb;
    int i = cell_index(c), n3 = cell_count();
    for (int ch = 0; ch < 3; ch++)
        atomicAdd(sums[4 * ch * n3 + i], int(round(band0[ch] * fixed_scale)));
}
