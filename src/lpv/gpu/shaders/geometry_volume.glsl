// What the geometry volume's texture holds and how propagation reads it as a blocking
// potential. Per cell (on the light volume's corners): rgb = the coverage's share along each
// axis, sum over surfels of c n_k^2 (c = the surfel's coverage A / h^2), a = the coverage,
// sum of c; all over GV_RANGE (defined by lpv/gpu/passes/geometry.py), as the texture is
// 8-bit: blocking saturates long before a cell holds that much (a wall across a cell is 1).
//
// A two-sided surfel blocks light travelling along w by c |n.w|. Its 2-band SH is a
// constant, c / 2 in every direction (|x| is even: band 1 vanishes): a wall across a cell
// then blocks at most half of the light crossing it, and the light leaks through thin walls
// (`leak`: the dark room's share of indirect light fell only 3.8x with occlusion). The next
// even band holds the direction: to bands 0 and 2 (Legendre P0, P2),
// |x| ~ 1/2 + 5/8 P2(x) = 3/16 + 15/16 x^2, and summed over a cell's surfels
// sum c (n.w)^2 = w^T (sum c n n^T) w ~ sum_k w_k^2 (sum c n_k^2): exact for light along an
// axis (the front faces) or for axis-aligned surfels; the off-diagonal terms are not kept.
// A wall so blocks 1.125 c (clamped to 1) of the light crossing it straight.
//
// Used alone, that lets grazing light pass (3/16 c), and the light travelling along a
// surface is what lights the surface itself through the volume's band 0 (a lit plane in
// free space: 0.162 of its direct light); the 2-band value is kept as a floor, so grazing
// light is blocked as the paper's geometry volume blocks it. Measured at 128^2 (NRMSE
// against the path tracer, cornell / sunroom / leak / glossy at 96^2; leak ratio; plane):
//   2-band c / 2:        0.718 / 0.378 / 0.834 / 0.370;  3.8x;  0.129
//   bands 0 + 2 alone:   0.725 / 0.410 / 0.846 / 0.384; 10.9x;  0.162
//   the larger of both:  0.716 / 0.325 / 0.816 / 0.359; 13.9x;  0.110
// (The paper's one-sided lobe max(0, -n.w) keeps a direction in 2 bands but blocks nothing
// from a surface's unseen side; it measured worse on cornell and sunroom, NRMSE 0.768 vs
// 0.737 and 0.479 vs 0.382, against the constant, before surfels were splatted.)
vec3 geometry_axes(vec4 texel) { return GV_RANGE * texel.rgb; }

float blocking(vec3 axes, vec3 w) {
    float c = axes.x + axes.y + axes.z;
    return clamp(max(0.5 * c, 3.0 / 16.0 * c + 15.0 / 16.0 * dot(w * w, axes)), 0.0, 1.0);
}

// The share of light along w that meets the surfels face on, bands 0 and 2 alone: what
// reflects (bounces > 1). Grazing light is still blocked by blocking()'s 2-band floor, but
// it does not hit the surfaces, and reflecting it made surfaces light themselves: cornell
// against the 2-bounce path tracer, NRMSE 1 bounce 0.769, 2 bounces 0.842 reflecting
// blocking(), 0.755 reflecting this; sunroom 0.302, 0.452, 0.374 (128^2). It never exceeds
// blocking(), so what is reflected stays within albedo x what is blocked.
float crossing(vec3 axes, vec3 w) {
    float c = axes.x + axes.y + axes.z;
    return clamp(3.0 / 16.0 * c + 15.0 / 16.0 * dot(w * w, axes), 0.0, 1.0);
}
