// Summary: geometry sums -> the geometry volume (rgba8, geometry_volume.glsl) and the albedo
//   volume (rgba32f); zeroes the sums.
// Algorithm: per cell, the source (RSMs or camera) that saw more coverage, so that a surface
//   seen by both counts once. The albedo volume holds (sum of coverage * albedo, sum of
//   coverage), unnormalised, so that interpolating it and then dividing gives the
//   coverage-weighted mean albedo at any point (docs/geometry_volume.md). With `sides`
//   (triangles) the sources are the faces towards +k and -k: per axis the larger share.
layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;
#include "volume.glsl"
uniform float fixed_scale;
uniform int sides;  // 1: the sums of the two sources are faces towards +k and -k (voxelize)
#include "geometry_sums.glsl"
// Image units fixed here: moderngl does not set image uniforms reliably.
layout(rgba8, binding = BINDING_COVERAGE_VOLUME) writeonly uniform image3D coverage_volume;
layout(rgba32f, binding = BINDING_ALBEDO_VOLUME) writeonly uniform image3D albedo_volume;

void main() {
    int m = grid_n + 1;
    ivec3 c = ivec3(gl_GlobalInvocationID);
    if (any(greaterThanEqual(c, ivec3(m)))) return;
    int i = (c.z * m + c.y) * m + c.x, m3 = m * m * m;
    float v[2 * GV_VALUES];
    for (int k = 0; k < 2 * GV_VALUES; k++) {
        v[k] = float(gv_sums[k * m3 + i]) / fixed_scale;
        gv_sums[k * m3 + i] = 0;
    }
    float coverage0 = v[0] + v[1] + v[2], coverage1 = v[GV_VALUES] + v[GV_VALUES + 1] + v[GV_VALUES + 2];
    int s = coverage0 >= coverage1 ? 0 : GV_VALUES;  // the source with the larger coverage
    vec3 axes = vec3(v[s], v[s + 1], v[s + 2]);
    float coverage = axes.x + axes.y + axes.z;
    vec3 albedo = vec3(v[s + 3], v[s + 4], v[s + 5]);
    if (sides != 0) {  // the two sources are the faces towards +k and -k
        axes = max(vec3(v[0], v[1], v[2]), vec3(v[GV_VALUES], v[GV_VALUES + 1], v[GV_VALUES + 2]));
        coverage = coverage0 + coverage1;
        albedo = vec3(v[3], v[4], v[5]);
    }
    imageStore(coverage_volume, c, vec4(axes, axes.x + axes.y + axes.z) / GV_RANGE);
    imageStore(albedo_volume, c, vec4(albedo, coverage));
}
