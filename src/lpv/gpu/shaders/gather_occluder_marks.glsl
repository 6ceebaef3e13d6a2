// Summary: marks, in one cascade, the light cells that gather_emitters.glsl reads: the 4^3
// around every geometry cell (a corner of the light volume's cells) that holds surfaces,
// clamped to the volume (reference/gather.py occluder_marks()).
layout(local_size_x = 4, local_size_y = 4, local_size_z = 4) in;
#include "volume.glsl"
// (sum of coverage * albedo, coverage)
layout(binding = BINDING_GEOMETRY_ALBEDO) uniform sampler3D geometry_albedo;
uniform int layer;  // the cascade's
// gather_marks.glsl
layout(std430, binding = BINDING_MARKS) writeonly buffer Marks { uint marks[]; };

void main() {
    ivec3 g = ivec3(gl_GlobalInvocationID);
    if (any(greaterThan(g, ivec3(grid_n)))) return;
    if (texelFetch(geometry_albedo, g, 0).w <= 0.0) return;
    for (int k = 0; k < 64; k++) {
        ivec3 cell = clamp(g - 2 + ivec3(k & 3, (k >> 2) & 3, k >> 4), ivec3(0), ivec3(grid_n - 1));
        marks[layer * cell_count() + cell_index(cell)] = 1u;
    }
}
