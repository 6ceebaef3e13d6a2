// Summary: the next bounce's emitters of the gathered volume (reference/gather.py
// emitters(); docs/gathered_volume.md, "Second and later bounces"): every geometry cell
// that holds surfaces reflects what it receives of the bounce before, as a VPL-like patch.
// Algorithm: per texel of the emitter map, its geometry cell (a corner of the light
// volume's cells, from the layout table) with coverage c, axis shares and mean albedo rho;
// the normal |n_k| = sqrt(share_k / c), turned to the side along each axis that the light
// comes from; the irradiance E half a cell out along n, with DAMPING damped as the shade
// pass damps it (by its slope along n); the flux rho E A with A = c h^2. Writes the map
// that gather_records.glsl reads.
// With CAMERA, a cell that the camera's own geometry volume holds takes its surfaces from
// there: the other keeps per cell the source that covers more, and a black shell that the
// light sees beside a wall that the camera sees then took the wall's place.
layout(local_size_x = 8, local_size_y = 8) in;
#include "sh.glsl"
#include "volume.glsl"
#include "geometry_volume.glsl"
// the bounce before
layout(std430, binding = BINDING_LIGHT) readonly buffer Light { vec4 light[]; };
// texel -> cell, -1
layout(std430, binding = BINDING_CELLS) readonly buffer Cells { int cells[]; };
// axis shares, coverage (geometry_volume.glsl)
layout(binding = BINDING_OCCLUDERS) uniform sampler3D occluders;
// (sum of coverage * albedo, coverage)
layout(binding = BINDING_GEOMETRY_ALBEDO) uniform sampler3D geometry_albedo;
#if CAMERA
// the geometry volume of the camera's surfels alone
layout(binding = BINDING_CAMERA_OCCLUDERS) uniform sampler3D camera_occluders;
layout(binding = BINDING_CAMERA_ALBEDO) uniform sampler3D camera_albedo;
#endif
uniform int map_width;
uniform int map_height;
layout(rgba32f, binding = BINDING_MAP_FLUX) writeonly uniform image2D map_flux;
// w: area [m^2]
layout(rgba32f, binding = BINDING_MAP_NORMAL) writeonly uniform image2D map_normal;
// w: 1 where valid
layout(rgba32f, binding = BINDING_MAP_POSITION) writeonly uniform image2D map_position;

// The light's SH at p, channel by channel, and its derivative along n per cell (the
// slopes): trilinear between the cell centres around p + AHEAD n (shade.glsl's
// trilinear_slope()), clamped at the border as the lookup textures are.
void light_at(vec3 p, vec3 n, out vec4 r, out vec4 g, out vec4 b, out vec3[4] slopes) {
    vec3 t = (p - grid_origin) / grid_cell - 0.5;
    ivec3 base = ivec3(floor(t + AHEAD * n));
    vec3 f = t - vec3(base);
    int n3 = cell_count();
    r = g = b = vec4(0.0);
    vec4 dr = vec4(0.0), dg = vec4(0.0), db = vec4(0.0);
    for (int k = 0; k < 8; k++) {
        vec3 o = vec3(k & 1, (k >> 1) & 1, k >> 2);
        vec3 a = mix(1.0 - f, f, o), da = 2.0 * o - 1.0;  // each axis' factor, its derivative
        float w = a.x * a.y * a.z, v = dot(n, da * vec3(a.y * a.z, a.x * a.z, a.x * a.y));
        int i = cell_index(clamp(base + ivec3(o), ivec3(0), ivec3(grid_n - 1)));
        vec4 lr = light[i], lg = light[n3 + i], lb = light[2 * n3 + i];
        r += w * lr, g += w * lg, b += w * lb;
        dr += v * lr, dg += v * lg, db += v * lb;
    }
    for (int c = 0; c < 4; c++) slopes[c] = vec3(dr[c], dg[c], db[c]);
}

void main() {
    ivec2 t = ivec2(gl_GlobalInvocationID.xy);
    if (t.x >= map_width || t.y >= map_height) return;
    int index = cells[t.y * map_width + t.x], m = grid_n + 1;
    vec4 a = vec4(0.0);
    vec3 axes = vec3(0.0);
    ivec3 g = ivec3(index % m, (index / m) % m, index / (m * m));
    if (index >= 0) {
        a = texelFetch(geometry_albedo, g, 0);
        axes = geometry_axes(texelFetch(occluders, g, 0));
#if CAMERA
        vec4 seen = texelFetch(camera_albedo, g, 0);
        if (seen.w > 0.0) {
            a = seen;
            axes = geometry_axes(texelFetch(camera_occluders, g, 0));
        }
#endif
    }
    float coverage = axes.x + axes.y + axes.z;
    if (a.w <= 0.0 || coverage <= 0.0) {
        imageStore(map_flux, t, vec4(0.0));
        imageStore(map_normal, t, vec4(0.0));
        imageStore(map_position, t, vec4(0.0));
        return;
    }
    float h = grid_cell;
    vec3 p = grid_origin + vec3(g) * h;
    vec4 r, gr, b;
    vec3 slopes[4];
    light_at(p, vec3(0.0), r, gr, b, slopes);
    vec4 all_light = r + gr + b;
    vec3 n = sqrt(axes / coverage);
    for (int k = 0; k < 3; k++) {
        vec3 e = vec3(0.0);
        e[k] = 1.0;
        if (dot(all_light, sh_cosine_lobe(-e)) - dot(all_light, sh_cosine_lobe(e)) < 0.0)
            n[k] = -n[k];
    }
    light_at(p + 0.5 * h * n, n, r, gr, b, slopes);
    vec4 lobe = sh_cosine_lobe(-n);
    vec3 irradiance = max(vec3(0.0), vec3(dot(r, lobe), dot(gr, lobe), dot(b, lobe))) / (h * h);
#if DAMPING
    // As the shade pass damps: light that grows towards the surface is its own.
    vec3 slope = lobe.x * slopes[0] + lobe.y * slopes[1] + lobe.z * slopes[2] + lobe.w * slopes[3];
    slope /= h * h;
    irradiance *= exp(min(vec3(0.0), slope / max(irradiance, vec3(1e-30))));
#endif
    float area = a.w * h * h;
    imageStore(map_flux, t, vec4(a.rgb / a.w * irradiance * area, 0.0));
    imageStore(map_normal, t, vec4(n, area));
    imageStore(map_position, t, vec4(p, 1.0));
}
