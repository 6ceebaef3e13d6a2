// The blocking potential of every face between two light-volume cells, once a frame, for
// propagation to read from a buffer instead of filtering the geometry texture in each of its
// steps (6 trilinear 3D samples per cell and step were a third of the occluded step's cost
// on llvmpipe; the geometry volume does not change between steps).
// Face (c, k) is the face of cell c towards c - e_k, at c + 1/2 - e_k / 2 in cell units: on
// geometry cell c along k and halfway between geometry cells along the other two axes, so
// the geometry there is the mean of 4 geometry cells (what trilinear filtering gives).
// Light crosses it in 5 directions (propagate.glsl): the front one, e_k, and the side ones
// SIDE_MAIN e_k +- SIDE_SIDE e_j, whose blocking is the same for +- (it holds w^2): 3 values,
// for the side axes in the order propagate.glsl takes them, f.yzx then f.zxy. Each is at
// least the coverage's share along e_k (reference/geometry.py face_blocking): occluders
// facing the face lie across it and stop all light that crosses it, where blocking()'s
// weight |n.w| let a wall across the face pass 1/16 of a side face's light (leak, 128^2:
// the dark room 182x the path tracer's light -> 131x; the front face's blocking is already
// at least that share).
layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;
#include "sh.glsl"
#include "volume.glsl"
#include "geometry_volume.glsl"
layout(binding = BINDING_OCCLUDERS) uniform sampler3D occluders;
// [k (n+1)^3 + c]
layout(std430, binding = BINDING_FACES) writeonly buffer Faces { vec4 faces[]; };

vec3 axes_of(ivec3 g) { return geometry_axes(texelFetch(occluders, g, 0)); }

void main() {
    ivec3 c = ivec3(gl_GlobalInvocationID);
    int m = grid_n + 1;
    if (any(greaterThanEqual(c, ivec3(m)))) return;
    int index = (c.z * m + c.y) * m + c.x;
    for (int k = 0; k < 3; k++) {
        ivec3 ek = ivec3(k == 0, k == 1, k == 2);
        ivec3 a = ivec3(k == 1, k == 2, k == 0);  // f.yzx's axis for f = e_k: e_(k+2 mod 3)
        ivec3 b = ivec3(k == 2, k == 0, k == 1);  // f.zxy's axis: e_(k+1 mod 3)
        // Faces beyond the grid's side along a or b are never crossed.
        if (dot(c, a) >= grid_n || dot(c, b) >= grid_n) continue;
        vec3 t = 0.25 * (axes_of(c) + axes_of(c + a) + axes_of(c + b) + axes_of(c + a + b));
        vec3 f = vec3(ek);
        float across = min(t[k], 1.0);
        faces[k * m * m * m + index] = vec4(blocking(t, f),
                                            max(blocking(t, SIDE_MAIN * f + SIDE_SIDE * vec3(a)), across),
                                            max(blocking(t, SIDE_MAIN * f + SIDE_SIDE * vec3(b)), across), 0.0);
    }
}
