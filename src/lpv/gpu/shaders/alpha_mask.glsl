// Alpha test of masked materials (Material.opacity): a fragment whose filtered opacity is
// under the cutoff is a hole and writes nothing, not even depth, so the surface behind it
// shows, is lit and reflects. Only the ALPHA_MASK variants of the surface programs test:
// opaque materials are drawn by the variant without the fetch and without a discard (which
// would cost them early depth testing).
#ifdef ALPHA_MASK
layout(binding = BINDING_OPACITY_MAP) uniform sampler2D opacity_map;
uniform float alpha_cutoff;

void alpha_test(vec2 uv) {
    if (texture(opacity_map, uv).r < alpha_cutoff) discard;
}
#else
void alpha_test(vec2 uv) {}
#endif
