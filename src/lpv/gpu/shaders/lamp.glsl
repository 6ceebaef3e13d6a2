// Unshadowed lamps (lpv/gpu/lamp_buffer.py, lpv/lamp_set.py): position [m] and culling range
// [m]; radiant intensity [W/sr]; axis: zero for an isotropic point light (I in every
// direction), else the unit normal of an emissive triangle, whose intensity in direction w
// is I max(0, axis.w) (Lambertian); axis.w: soft [m^2], added to d^2 in the falloff (the
// disc of a triangle's area, lpv/lamp_set.py; 0 for a point light).
struct Lamp {
    vec4 position_range;
    vec4 intensity;  // rgb; w unused
    vec4 axis;       // xyz; w soft
};
layout(std430, binding = BINDING_LAMPS) readonly buffer Lamps { Lamp lamps[]; };
uniform int lamp_count;
