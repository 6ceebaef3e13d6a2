// Surfels splatted into the geometry sums (geometry_sums.glsl), trilinearly
// (docs/geometry_volume.md#injection-splatted-surfels). Needs volume.glsl's grid, the
// fixed_scale uniform and ALBEDO (0: the coverage alone; the albedo sums serve reflections).

// The values (in coverage units) of a surfel at `position` added to source `source`'s
// sums of the 8 geometry cells around it, with trilinear weights.
void splat_values(int source, vec3 position, float values[GV_VALUES]) {
    int m = grid_n + 1;
    // Geometry cell i is centred on grid_origin + i h: f is the position in cells, the
    // surfel lies between cells base .. base + 1 per axis.
    vec3 f = (position - grid_origin) / grid_cell;
    ivec3 base = ivec3(floor(f));
    vec3 w1 = f - vec3(base), w0 = 1.0 - w1;
    if (any(lessThan(base, ivec3(-1))) || any(greaterThanEqual(base, ivec3(m)))) return;
    int m3 = m * m * m;
    for (int corner = 0; corner < 8; corner++) {
        ivec3 o = ivec3(corner & 1, (corner >> 1) & 1, corner >> 2);
        ivec3 c = base + o;
        if (any(lessThan(c, ivec3(0))) || any(greaterThanEqual(c, ivec3(m)))) continue;
        vec3 w = mix(w0, w1, vec3(o));
        float weight = w.x * w.y * w.z;
        int i = (c.z * m + c.y) * m + c.x;
        for (int k = 0; k < (ALBEDO != 0 ? GV_VALUES : GV_AXES); k++) {
            int v = int(round(weight * values[k] * fixed_scale));
            if (v != 0)  // black surfels add no albedo
                atomicAdd(gv_sums[(GV_VALUES * source + k) * m3 + i], v);
        }
    }
}

// A surfel of `area` [m^2] and `normal`: its coverage c = A / h^2 (at most 1), split into
// the axis shares c n_k^2, and c albedo.
void splat_surfel(int source, vec3 position, vec3 normal, float area, vec3 albedo) {
    float coverage = min(area / (grid_cell * grid_cell), 1.0);
    vec3 n2 = normal * normal / dot(normal, normal);
    splat_values(source, position,
                 float[GV_VALUES](coverage * n2.x, coverage * n2.y, coverage * n2.z,
                                  coverage * albedo.r, coverage * albedo.g, coverage * albedo.b));
}
