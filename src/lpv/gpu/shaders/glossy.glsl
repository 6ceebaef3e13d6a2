// Summary: glossy reflections from the light volume (the slides' "Glossy Reflections"): the
//   radiance arriving at a surface point from its mirror direction r.
// Definitions: L_in(r) = max(0, I(-r)) / h^2 [W/(m^2 sr)] (as shade.glsl reads a cell).
// Algorithm: march along r, averaging GLOSSY_CELLS trilinear lookups a cell apart (smooth in
//   p and r); the lookup k cells out reads mix(final, early, k / GLOSSY_CELLS), light that
//   would still need k steps to arrive. Cascades blend as in the diffuse lookup, with FARS
//   adding the coarser ones' far light; the step is a cell of the finest cascade at p.
// Needs shade.glsl's samplers lpv_r/g/b (and far_r/g/b with FARS) and cascade_weight().
// Why march, why go back in time, what it measured: docs/shading.md#glossy.
// the accumulation GLOSSY_CELLS steps before the last, per cascade
layout(binding = BINDING_EARLY_R) uniform sampler3D early_r;
layout(binding = BINDING_EARLY_G) uniform sampler3D early_g;
layout(binding = BINDING_EARLY_B) uniform sampler3D early_b;
// GLOSSY_CELLS (a define, lpv/gpu/passes/shade.py): 4, the slides' figure for moderately
// glossy surfaces.

// Radiance [W/(m^2 sr), RGB] arriving at q from direction w_in, in cascade c, `back` of
// the way from the final accumulation to the earlier one.
vec3 volume_radiance(vec3 q, vec3 w_in, float back, int c) {
    vec3 uvw = cascade_uvw(q, c);
    vec4 y = sh_basis(-w_in);
    Coeffs now = trilinear(uvw);
    vec3 before = vec3(dot(texture(early_r, uvw), y), dot(texture(early_g, uvw), y),
                       dot(texture(early_b, uvw), y));
    // Band 2 (3 bands: the gathered volume, whose earlier light is its final light, so it
    // needs no mix); 0 with 2 bands.
    vec3 band2 = sh_dot(now, vec4(0.0), sh_band2(-w_in), sh_band2_last(-w_in), true);
    float h = cascade_cell[c];
    return max(vec3(0.0), mix(sh_dot(now, y, y, 0.0, false), before, back) + band2) / (h * h);
}

#if FARS
// Radiance arriving at q from w_in in cascade c's light beyond its first
// far_from(near_steps) steps.
vec3 far_radiance(vec3 q, vec3 w_in, int c) {
    vec3 uvw = cascade_uvw(q, c);
    vec4 y = sh_basis(-w_in);
    vec3 far = vec3(dot(texture(far_r, uvw), y), dot(texture(far_g, uvw), y),
                    dot(texture(far_b, uvw), y));
    float h = cascade_cell[c];
    return max(vec3(0.0), far) / (h * h);
}
#endif

vec3 cascaded_radiance(vec3 q, vec3 w_in, float back) {
    vec3 l = vec3(0.0);
    float rest = 1.0;
    for (int c = 0; c < cascade_count; c++) {
#if FARS
        if (rest < 1.0)
            l += (1.0 - rest) * far_radiance(q, w_in, c);
#endif
        float w = c == cascade_count - 1 ? 1.0 : cascade_weight(q, c);
        if (w > 0.0 && rest > 0.0) {
            l += rest * w * volume_radiance(q, w_in, back, c);
            rest *= 1.0 - w;
        }
    }
    return l;
}

// The cell size [m] of the finest cascade that takes p.
float march_cell(vec3 p) {
    for (int c = 0; c < cascade_count - 1; c++)
        if (cascade_weight(p, c) > 0.0) return cascade_cell[c];
    return cascade_cell[cascade_count - 1];
}

// Radiance [W/(m^2 sr), RGB] arriving at p from the unit direction r.
vec3 glossy_radiance(vec3 p, vec3 r) {
    float h = march_cell(p);
    vec3 sum = vec3(0.0);
    for (int k = 1; k <= GLOSSY_CELLS; k++)
        sum += cascaded_radiance(p + float(k) * h * r, r, float(k) / float(GLOSSY_CELLS));
    return sum / float(GLOSSY_CELLS);
}
