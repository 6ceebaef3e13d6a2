// The cascades' placement (lpv/cascades.py), finest first, and where a cascade's light is
// in the volume textures: cascade c is layer c of the z axis (lpv/gpu/volume.py). All
// cascades have grid_n cells per side (volume.glsl).
uniform int cascade_count;
uniform vec3 cascade_origin[MAX_CASCADES];
uniform float cascade_cell[MAX_CASCADES];

// A world point in cascade c's own [0, 1]^3 (0 and 1 at its faces).
vec3 cascade_local(vec3 p, int c) {
    return (p - cascade_origin[c]) / (cascade_cell[c] * float(grid_n));
}

// Texture coordinates of p in cascade c; z clamped to the layer's outer cell centres, so
// that the filter never mixes in a neighbouring cascade (x and y clamp to the edge).
vec3 cascade_uvw(vec3 p, int c) {
    vec3 local = cascade_local(p, c);
    float half_cell = 0.5 / float(grid_n);
    local.z = clamp(local.z, half_cell, 1.0 - half_cell);
    return vec3(local.xy, (local.z + float(c)) / float(cascade_count));
}

// A point takes the finest cascade that contains it, fading into the next coarser one
// over BLEND cells after its outermost cell (shade.glsl).
const float BLEND = 3.0;  // cells

// 1 deep inside cascade c, falling to 0 at its outermost cell.
float cascade_weight(vec3 p, int c) {
    vec3 local = cascade_local(p, c);
    vec3 to_face = min(local, 1.0 - local) * float(grid_n);  // cells to the nearer face, per axis
    float cells = min(to_face.x, min(to_face.y, to_face.z));
    return clamp((cells - 1.0) / BLEND, 0.0, 1.0);
}
