// Summary: injection of unshadowed lamps (the slides' "massive lighting", --inject-lamps):
//   each lamp adds the SH of its radiant intensity [W/sr] to the cell that contains it, into
//   the same fixed-point sums as the RSM's VPLs (inject.glsl): one resolve turns both into
//   the volume.
// Definitions: ISOTROPIC_BAND0 = 2 sqrt(pi) (lpv.sh, via point_lights.py): a constant I
//   projects onto band 0 alone as 2 sqrt(pi) I, which reads back as I in every direction.
// Algorithm: a point light adds ISOTROPIC_BAND0 I to band 0 (no surface: no offset); an
//   emissive triangle, I max(0, axis.w), adds I * lobe(axis) half a cell along its axis, as
//   VPLs are. Why: docs/lamps.md#lamps-in-the-volume.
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
