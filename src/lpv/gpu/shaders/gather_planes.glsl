// Summary: which planes of geometry cells hold occluders, per axis (reference/gather.py
// occupied_planes()), so that gather_volume.glsl's transmittance() reads those alone.
// Definitions: m = grid_n + 1 geometry cells per side; plane j of axis k: the cells whose
// k index is j; `planes` holds per axis ceil(m / 32) words, bit j % 32 of word j / 32 set
// where a cell of plane j has a share along k (the buffer is cleared before the run).
// Algorithm: one invocation per (plane, axis) reads its m^2 cells.
layout(local_size_x = 64) in;
layout(binding = BINDING_OCCLUDERS) uniform sampler3D occluders;
layout(std430, binding = BINDING_PLANES) buffer Planes { uint planes[]; };
uniform int grid_n;

void main() {
    int m = grid_n + 1, words = (m + 31) / 32, i = int(gl_GlobalInvocationID.x);
    if (i >= 3 * m) return;
    int k = i / m, j = i % m;
    bool held = false;
    for (int v = 0; v < m && !held; v++)
        for (int u = 0; u < m && !held; u++) {
            ivec3 c = k == 0 ? ivec3(j, u, v) : (k == 1 ? ivec3(u, j, v) : ivec3(u, v, j));
            held = texelFetch(occluders, c, 0)[k] > 0.0;
        }
    if (held) atomicOr(planes[k * words + j / 32], 1u << uint(j % 32));
}
