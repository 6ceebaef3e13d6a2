// Summary: lists the marked cells of one cascade (gather_marks.glsl) so that the gather
// runs one invocation per marked cell (gather_volume.glsl SPARSE): a SIMD batch of a
// workgroup over the grid held unmarked lanes wherever a surface cut through it.
// Definitions: `cells` is (groups, 1, 1, count, cell indices...): its first three values
// are the gather's indirect dispatch, a group per GATHER_GROUP listed cells.
layout(local_size_x = 4, local_size_y = 4, local_size_z = 4) in;
#include "volume.glsl"
layout(std430, binding = BINDING_MARKS) readonly buffer Marks { uint marks[]; };
layout(std430, binding = BINDING_CELLS) buffer Cells { uint cells[]; };
uniform int layer;  // the cascade's

void main() {
    ivec3 c = ivec3(gl_GlobalInvocationID);
    if (!in_grid(c) || marks[layer * cell_count() + cell_index(c)] == 0u) return;
    uint k = atomicAdd(cells[3], 1u);
    cells[4 + k] = uint(cell_index(c));
    if (k % uint(GATHER_GROUP) == 0u) atomicAdd(cells[0], 1u);
}
