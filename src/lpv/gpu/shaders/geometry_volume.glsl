// Summary: the geometry volume's texture read as a blocking potential (propagation, gather).
// Definitions: per geometry cell (on the light volume's corners) rgb = sum over surfels of
//   c n_k^2 (the coverage's share along axis k; c = A / h^2), a = sum of c; stored over
//   GV_RANGE (lpv/gpu/passes/geometry.py), as the texture is 8-bit.
// Algorithm: a two-sided surfel blocks light along w by c |n.w|. Bands 0 and 2 of |x| give
//   3/16 c + 15/16 sum_k w_k^2 (c n_k^2), which holds the direction; blocking() keeps at
//   least the 2-band constant c / 2, so grazing light is blocked too.
// Derivation and measurements: docs/geometry_volume.md#blocking.
vec3 geometry_axes(vec4 texel) { return GV_RANGE * texel.rgb; }

float blocking(vec3 axes, vec3 w) {
    float c = axes.x + axes.y + axes.z;
    return clamp(max(0.5 * c, 3.0 / 16.0 * c + 15.0 / 16.0 * dot(w * w, axes)), 0.0, 1.0);
}

// The share of light along w that meets the surfels face on, bands 0 and 2 alone: what
// reflects (bounces > 1; docs/geometry_volume.md#reflection). Never above blocking(), so
// what is reflected stays within albedo x what is blocked.
float crossing(vec3 axes, vec3 w) {
    float c = axes.x + axes.y + axes.z;
    return clamp(3.0 / 16.0 * c + 15.0 / 16.0 * dot(w * w, axes), 0.0, 1.0);
}
