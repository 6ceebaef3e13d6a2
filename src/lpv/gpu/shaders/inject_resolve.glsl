// Fixed-point sums -> the float light volume, written both as the first propagation source
// and as the start of the accumulation; the sums are zeroed for the next frame.
layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;
#include "volume.glsl"
uniform float fixed_scale;
layout(std430, binding = BINDING_SUMS) buffer Sums { int sums[]; };
layout(std430, binding = BINDING_INJECTED) writeonly buffer Injected { vec4 injected[]; };
layout(std430, binding = BINDING_ACCUMULATED) writeonly buffer Accumulated { vec4 accumulated[]; };

void main() {
    ivec3 c = ivec3(gl_GlobalInvocationID);
    if (!in_grid(c)) return;
    int i = cell_index(c), n3 = cell_count();
    for (int ch = 0; ch < 3; ch++) {
        vec4 v;
        for (int k = 0; k < 4; k++) {
            int at = (4 * ch + k) * n3 + i;
            v[k] = float(sums[at]) / fixed_scale;
            sums[at] = 0;
        }
        injected[ch * n3 + i] = v;
        accumulated[ch * n3 + i] = v;
    }
}
