// Unshadowed point lights (lpv/gpu/lamp_buffer.py): position [m] and culling range [m];
// radiant intensity [W/sr], the same in every direction (lpv/lamps.py).
struct Lamp {
    vec4 position_range;
    vec4 intensity;  // rgb; w unused
};
layout(std430, binding = 3) readonly buffer Lamps { Lamp lamps[]; };
uniform int lamp_count;
