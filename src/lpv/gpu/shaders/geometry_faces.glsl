// Summary: the blocking potential of every face between two light-volume cells, once a
//   frame, so that propagation reads a buffer instead of filtering the geometry texture in
//   each step (those samples were a third of the occluded step's cost on llvmpipe).
// Definitions: face (c, k) = the face of cell c towards c - e_k, at c + 1/2 - e_k / 2 in cell
//   units: the mean of 4 geometry cells. Its 3 values: the front direction e_k, then the side
//   directions SIDE_MAIN e_k +- SIDE_SIDE e_j in propagate.glsl's order, f.yzx then f.zxy.
// Algorithm: blocking() of the 4 cells' mean in each direction, each at least the coverage's
//   share along e_k (a wall across the face stops all light; reference/geometry.py
//   face_blocking). Derivation and measurements: docs/geometry_volume.md#the-faces-buffer.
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
