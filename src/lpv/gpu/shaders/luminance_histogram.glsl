// Luminance histogram of the linear colour for automatic exposure (lpv/exposure.py): each
// pixel with a surface (luminance > 0) adds one to the bin of log2 of its luminance; bins
// span [LOG_MIN, LOG_MAX) in BINS equal steps, values outside go to the end bins.
layout(local_size_x = 16, local_size_y = 16, local_size_z = 1) in;
layout(binding = BINDING_COLOR_MAP) uniform sampler2D color_map;
layout(std430, binding = BINDING_HISTOGRAM) buffer Histogram { uint counts[BINS]; };

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(p, textureSize(color_map, 0)))) return;
    vec3 c = max(texelFetch(color_map, p, 0).rgb, vec3(0.0));
    float y = dot(c, vec3(0.2126, 0.7152, 0.0722));  // Rec. 709 luminance
    if (!(y > 0.0) || isinf(y)) return;
    float t = (log2(y) - LOG_MIN) / (LOG_MAX - LOG_MIN);
    atomicAdd(counts[clamp(int(t * float(BINS)), 0, BINS - 1)], 1u);
}
