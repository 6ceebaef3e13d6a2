// Summary: geometry volume injection: every surfel (an RSM texel or a G-buffer pixel) adds
//   its coverage to the 8 geometry cells around it, with trilinear weights (splatted, a
//   sliding camera surfel's share moves smoothly: no flicker on a snapped grid).
// Definitions: coverage c = A / h^2 (capped at 1); axis shares c n_k^2 (geometry_volume.glsl);
//   geometry cell i spans grid_origin + (i - 1/2 .. i + 1/2) h, i = 0 .. n (on the corners).
// Algorithm: each source (0: RSMs, 1: camera) has its own integer sums of c, c n_k^2 and
//   c * albedo; the resolve keeps the source with the larger coverage, so a surface seen by
//   both counts once. Details: docs/geometry_volume.md#injection-splatted-surfels.
// In a cascade finer than the coarsest, surfels larger than a cell's face are left to the
// coarser cascades: one such surfel per cell would be capped at full coverage and leave
// the cells between it and the next surfel open.
layout(local_size_x = 8, local_size_y = 8) in;
#include "volume.glsl"
// xyz, w = 1 where there is a surface
layout(binding = BINDING_SURFEL_POSITION) uniform sampler2D surfel_position;
layout(binding = BINDING_SURFEL_NORMAL) uniform sampler2D surfel_normal;    // xyz, w = area [m^2]
layout(binding = BINDING_SURFEL_ALBEDO) uniform sampler2D surfel_albedo;
uniform int source;
uniform int stride;  // take every stride-th texel per axis; it stands for stride^2 texels
uniform float fixed_scale;
uniform float max_area;  // [m^2] the largest (thinned) surfel this grid takes
#include "geometry_sums.glsl"
#include "geometry_splat.glsl"

void main() {
    ivec2 t = ivec2(gl_GlobalInvocationID.xy) * stride;
    if (any(greaterThanEqual(t, textureSize(surfel_position, 0)))) return;
    vec4 pos = texelFetch(surfel_position, t, 0);
    vec4 n_area = texelFetch(surfel_normal, t, 0);
    float area = n_area.w * float(stride * stride);
    if (pos.w == 0.0 || n_area.w <= 0.0 || area > max_area) return;
    vec3 albedo = texelFetch(surfel_albedo, t, 0).rgb;
    splat_surfel(source, pos.xyz, n_area.xyz, area, albedo);
}
