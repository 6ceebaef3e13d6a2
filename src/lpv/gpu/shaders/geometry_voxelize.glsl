// Summary: the scene's triangles into a cascade's geometry sums (GeometryPass.voxelize):
// each triangle is drawn once, orthographically along its dominant axis, over the geometry
// cells' lattice at VOXEL_SAMPLES x VOXEL_SAMPLES pixels per cell face; each fragment is a
// surfel of the area its pixel covers on the triangle, splatted as the RSM's and the
// camera's surfels are (geometry_splat.glsl), with the material's albedo and alpha test;
// with `sides`, each axis share by the side its face looks to (docs/geometry_volume.md).
// Definitions: `axis` is the pass's (0-2); a triangle whose geometric normal g (from the
// derivatives of its position) has its largest component on another axis is drawn by that
// axis's pass; area = pixel^2 / |g_axis| for a unit g.
#ifdef VERTEX_SHADER
#include "surface_vertex.glsl"
#endif

#ifdef FRAGMENT_SHADER
#include "material.glsl"
#include "alpha_mask.glsl"
#include "volume.glsl"
uniform float fixed_scale;
uniform int axis;
uniform float pixel;  // the side of the viewport's pixel [m]
uniform int sides;    // 1: the faces towards -k into source 1 (else all into 0)
#include "geometry_sums.glsl"
#include "geometry_splat.glsl"
in vec3 v_position;
in vec3 v_normal;
in vec2 v_uv;
in vec4 v_tangent;

void main() {
    vec3 g = cross(dFdx(v_position), dFdy(v_position));  // before any discard
    alpha_test(v_uv);
    float len = length(g);
    if (len == 0.0) discard;
    vec3 a = abs(g / len);
    int dominant = a.x >= a.y && a.x >= a.z ? 0 : (a.y >= a.z ? 1 : 2);
    if (dominant != axis) discard;
    // The axis shares of the faces towards +k into source 0, towards -k into source 1
    // (geometry_resolve.glsl with SIDES takes the larger per axis); the albedo into 0.
    vec3 n = g / len * (dot(g, v_normal) < 0.0 ? -1.0 : 1.0);
    float c = min(pixel * pixel / a[axis] / (grid_cell * grid_cell), 1.0);
    vec3 shares = c * n * n, albedo = c * surface_albedo(v_uv);
    vec3 ahead = sides != 0 ? mix(vec3(0.0), shares, greaterThanEqual(n, vec3(0.0))) : shares;
    vec3 behind = shares - ahead;
    splat_values(0, v_position, float[GV_VALUES](ahead.x, ahead.y, ahead.z, albedo.r, albedo.g, albedo.b));
    if (sides != 0)
        splat_values(1, v_position, float[GV_VALUES](behind.x, behind.y, behind.z, 0.0, 0.0, 0.0));
}
#endif
