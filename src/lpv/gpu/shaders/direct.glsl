// Summary: direct light of one light with a percentage-closer filtered shadow map, added
//   (blending) into the direct-radiance target.
// Definitions: L = albedo / pi * E_perp * max(0, n.l) * visibility, or with G_MATERIAL for
//   non-Lambertian pixels L = f(v, l) cos_l * E_perp * visibility (brdf.glsl, the BRDF the
//   Mitsuba export gives the path tracer).
// Algorithm: POINT_FACES: a point light's six cube faces in one atlas, each point looked up
//   in the face whose pyramid holds it (cube_face). CASCADES: a sun's cascades in one atlas
//   (lpv/shadow_cascades.py), each point in the finest that holds it. FOOTPRINT (suns and
//   spots): the test filtered over the pixel's footprint on its tangent plane, as the
//   reference's pixel integrates it; else (and for point lights) a tent of 2 x 2 taps.
// Derivation and measurements: docs/direct_light.md.
#ifdef VERTEX_SHADER
#include "fullscreen.glsl"
#endif

#ifdef FRAGMENT_SHADER
#include "sh.glsl"
#include "lights.glsl"
#include "brdf.glsl"
#include "gbuffer_read.glsl"
uniform vec3 eye;  // the camera's position, for the glossy materials' view direction
uniform int shadow_size;  // one map's (a face's, a cascade's) side [texels]
#if POINT_FACES || CASCADES
// The maps of the light's views in one atlas of atlas_tiles tiles, view f in tile
// (f mod across, f div across) (gpu/passes/shadow.py).
layout(binding = BINDING_SHADOW_ATLAS) uniform sampler2DShadow shadow_atlas;
uniform vec2 atlas_tiles;
// Within its tile, uv stays a texel from the border, so that the 2 x 2 taps half a texel
// either side, each filtered over 2 x 2 texels, read this view alone.
float shadow_test(int face, vec3 uvz) {
    float inset = 1.0 / float(shadow_size);
    int across = int(atlas_tiles.x);
    vec2 tile = vec2(face % across, face / across);
    vec2 uv = (tile + clamp(uvz.xy, vec2(inset), vec2(1.0 - inset))) / atlas_tiles;
    return texture(shadow_atlas, vec3(uv, uvz.z));
}
#else
layout(binding = BINDING_SHADOW_MAP) uniform sampler2DShadow shadow_map;
float shadow_test(int face, vec3 uvz) { return texture(shadow_map, uvz); }
#endif
#if POINT_FACES
uniform mat4 face_view_proj[6];
#elif CASCADES
// A sun's cascades, nearest first (gpu/lights.py cascade_views): their views and texel
// sides [m].
uniform mat4 cascade_view_proj[MAX_SHADOW_CASCADES];
uniform float cascade_texel[MAX_SHADOW_CASCADES];
uniform int cascade_count;
#else
uniform mat4 light_view_proj;
#endif
out vec4 out_direct;

// World-space size of one shadow-map texel at p (a spot's or a cube face's on its axis,
// where its texels are largest: towards a face's edges they subtend less).
float shadow_texel(vec3 p) {
    if (light_kind == LIGHT_DIRECTIONAL) return 2.0 * light_half_extent / float(shadow_size);
    return 2.0 * light_tan_half * distance(p, light_pos) / float(shadow_size);
}

// The point whose depth the map is asked about, against shadow acne (`texel` [m]): p moved
// half a texel along its normal and (1 + tan i) / 2 texels towards the light, tan i up to 2.
// Along the light the lookup stays on p's texel, so the shadow's edge stays in place; a
// normal offset would move it. Why these amounts:
// docs/direct_light.md#the-lookup-point-shadow-acne.
// The angle [rad] between the pixel's normal-mapped normal and its geometric one (the
// G-buffer albedo's alpha; 0 without a normal map): the slope the offset must cover may be
// the geometric normal's, up to that much steeper than the mapped one's.
float normal_tilt = 0.0;

vec3 lookup_point(vec3 p, vec3 n, vec3 to_light, float texel) {
    float c = max(dot(n, to_light), 1e-3);
    if (normal_tilt > 0.0)
        c = max(cos(min(acos(min(c, 1.0)) + normal_tilt, 1.5707963)), 1e-3);
    float tan_i = min(sqrt(max(1.0 - c * c, 0.0)) / c, 2.0);
    return p + texel * (to_light * 0.5 * (1.0 + tan_i) + n * 0.5);
}

// Map coordinates (uv, window depth) of world point x in view `face`.
vec3 light_uvz(int face, vec3 x) {
#if POINT_FACES
    vec4 clip = face_view_proj[face] * vec4(x, 1.0);
#elif CASCADES
    vec4 clip = cascade_view_proj[face] * vec4(x, 1.0);
#else
    vec4 clip = light_view_proj * vec4(x, 1.0);
#endif
    return clip.xyz / clip.w * 0.5 + 0.5;
}

#if FOOTPRINT
// The camera, for each pixel's footprint: its axes scaled by the image's half extents at
// distance 1 (right: tan(fov/2) aspect, up: tan(fov/2)), the G-buffer's size [pixels].
uniform vec3 cam_forward;
uniform vec3 cam_right;
uniform vec3 cam_up;
uniform vec2 viewport;
// Where the ray through window position `frag` meets the plane through p with normal n,
// relative to p.
vec3 on_plane(vec2 frag, vec3 p, vec3 n) {
    vec2 ndc = frag / viewport * 2.0 - 1.0;
    vec3 d = cam_forward + ndc.x * cam_right + ndc.y * cam_up;
    float dn = dot(d, n);
    return d * (dot(p - eye, n) / (abs(dn) > 1e-6 ? dn : 1e-6)) + eye - p;
}

// The G-buffer's pixel at px + by, seen from p (normal n; d the footprint's axis towards
// it, the whole pixel): `open` where it lies on p's tangent plane, so that the surface
// reaches across the half pixel between them; `stop`, how far p's plane reaches towards it
// before it meets the neighbour's tangent plane, as a fraction of d (where the floor runs
// into a wall within the pixel the footprint stops at the wall; 0.5, the half pixel, where
// it meets none within it).
void neighbour(ivec2 px, ivec2 by, vec3 p, vec3 n, vec3 d, out bool open, out float stop) {
    ivec2 q = px + by;
    open = false, stop = 0.5;
    if (any(lessThan(q, ivec2(0))) || any(greaterThanEqual(q, ivec2(viewport)))) return;
    vec4 pn = texelFetch(g_position, q, 0);
    if (pn.w == 0.0) return;
    vec3 nn = texelFetch(g_normal, q, 0).xyz, e = pn.xyz - p;
    open = dot(nn, n) > 0.995 && abs(dot(e, n)) <= 0.01 * length(e);
    float dn = dot(d, nn), t = abs(dn) < 1e-12 ? 0.0 : dot(e, nn) / dn;
    if (t > 0.0) stop = min(t, 0.5);
}

// The pixel's footprint in view `face` around the lookup point q: its axes (uv and depth)
// and, in `span`, how far its taps reach along each, as fractions of the axis: (-x, +x, -y,
// +y). Towards a neighbour on p's plane (`open`) the whole half pixel; elsewhere (where it
// may run past a corner or an edge) at most FOOTPRINT_TEXELS / 2 texels, and no further
// than where p's plane meets the neighbour's (`stop`).
void footprint_axes(int face, vec3 q, vec3 dx, vec3 dy, bvec4 open, vec4 stop, out vec3 a,
                    out vec3 b, out vec4 span) {
    a = light_uvz(face, q + 0.5 * dx) - light_uvz(face, q - 0.5 * dx);
    b = light_uvz(face, q + 0.5 * dy) - light_uvz(face, q - 0.5 * dy);
    float most = 0.5 * FOOTPRINT_TEXELS / float(shadow_size);
    vec2 cap = min(vec2(0.5), most / max(vec2(length(a.xy), length(b.xy)), vec2(1e-12)));
    span = mix(min(cap.xxyy, stop), vec4(0.5), vec4(open));
}
#endif

bool in_map(vec2 uv, float margin) {
    return all(greaterThanEqual(uv, vec2(margin))) && all(lessThanEqual(uv, vec2(1.0 - margin)));
}

// 4 hardware-filtered comparisons half a texel apart: a tent over 3 x 3 texels.
float tent(int face, vec3 uvz) {
    float sum = 0.0;
    for (int y = 0; y < 2; y++)
        for (int x = 0; x < 2; x++) {
            vec2 offset = (vec2(x, y) - 0.5) / float(shadow_size);
            sum += shadow_test(face, vec3(uvz.xy + offset, uvz.z - 1e-4));
        }
    return sum / 4.0;
}

float visibility(vec3 p, vec3 n, vec3 to_light) {
#if FOOTPRINT
    // The pixel's footprint on p's tangent plane [m]: the world vectors across it.
    vec2 fc = gl_FragCoord.xy;
    vec3 dx = on_plane(fc + vec2(0.5, 0.0), p, n) - on_plane(fc - vec2(0.5, 0.0), p, n);
    vec3 dy = on_plane(fc + vec2(0.0, 0.5), p, n) - on_plane(fc - vec2(0.0, 0.5), p, n);
    ivec2 px = ivec2(fc);
    bvec4 open;
    vec4 stop;
    neighbour(px, ivec2(-1, 0), p, n, -dx, open.x, stop.x);
    neighbour(px, ivec2(1, 0), p, n, dx, open.y, stop.y);
    neighbour(px, ivec2(0, -1), p, n, -dy, open.z, stop.z);
    neighbour(px, ivec2(0, 1), p, n, dy, open.w, stop.w);
    vec3 a, b;
    vec4 span;
#endif
#if POINT_FACES
    // The face of the point itself: pushed along its normal it may leave that face's
    // frustum by the offset (a texel or two) near the face's edge, where the texels by the
    // edge (clamped lookup, shadow_test) stand for it.
    vec3 q = lookup_point(p, n, to_light, shadow_texel(p));
    int face = cube_face(p - light_pos);
    vec3 uvz = light_uvz(face, q);
    uvz.xy = clamp(uvz.xy, vec2(0.0), vec2(1.0));
#elif CASCADES
    // The finest cascade whose map holds the point with the taps' reach to spare (each
    // holds its slice of the view with margin, lpv/shadow_cascades.py), and with FOOTPRINT
    // the pixel's footprint too if one does; no blend between cascades: both sides of a
    // seam are the same shadow, only their penumbrae differ.
    int face = -1, inner = -1;
    vec3 uvz, q, inner_uvz, inner_q;
    float reach = 2.0 / float(shadow_size);
    for (int c = 0; c < cascade_count && face < 0; c++) {
        vec3 qc = lookup_point(p, n, to_light, cascade_texel[c]);
        vec3 uc = light_uvz(c, qc);
        if (!in_map(uc.xy, reach)) continue;
        if (inner < 0) { inner = c; inner_uvz = uc; inner_q = qc; }
#if FOOTPRINT
        footprint_axes(c, qc, dx, dy, open, stop, a, b, span);
        vec2 extent = abs(a.xy) * max(span.x, span.y) + abs(b.xy) * max(span.z, span.w);
        if (!in_map(uc.xy, reach + max(extent.x, extent.y))) continue;
#endif
        face = c, uvz = uc, q = qc;
    }
    if (face < 0) face = inner, uvz = inner_uvz, q = inner_q;
    if (face < 0) return 1.0;  // in no cascade: beyond what the camera sees of the scene
#else
    int face = 0;
    vec3 q = lookup_point(p, n, to_light, shadow_texel(p));
    vec3 uvz = light_uvz(face, q);
#endif
    // Outside a spot's or the sun's map nothing casts a shadow.
    if (any(lessThan(uvz, vec3(0.0))) || any(greaterThan(uvz, vec3(1.0)))) return 1.0;
#if FOOTPRINT
    // A normal-mapped pixel's tangent plane is not its surface's: its taps would compare
    // depths off the surface.
    if (normal_tilt > 0.0) return tent(face, uvz);
    // The pixel's footprint on p's tangent plane, in the map: a parallelogram of axes a, b
    // (uv and depth: each tap compares the receiver plane's own depth there) over `span`;
    // up to FOOTPRINT_TAPS hardware-filtered taps along each axis, half of them on either
    // side of p, so that each half of the pixel weighs a half however far its taps reach (a
    // half cut short stands for the whole half), a box filter as the reference's pixel
    // integrates. A tap off the map is lit, as p would be.
    footprint_axes(face, q, dx, dy, open, stop, a, b, span);
    vec2 texels = vec2(length(a.xy), length(b.xy)) * (span.xz + span.yw) * float(shadow_size);
    ivec2 m = ivec2(clamp(ceil(texels), vec2(1.0), vec2(FOOTPRINT_TAPS)));
    float sum = 0.0;
    for (int j = 0; j < m.y; j++)
        for (int i = 0; i < m.x; i++) {
            vec2 u = (vec2(i, j) + 0.5) / vec2(m) * 2.0 - 1.0;  // in (-1, 1), even halves
            vec2 w = u * mix(span.xz, span.yw, step(0.0, u));
            vec3 t = uvz + a * w.x + b * w.y;
            sum += in_map(t.xy, 0.0) ? shadow_test(face, vec3(t.xy, t.z - 1e-4)) : 1.0;
        }
    return sum / float(m.x * m.y);
#else
    return tent(face, uvz);
#endif
}

void main() {
    Surface s = read_gbuffer(ivec2(gl_FragCoord.xy));
    if (!s.valid) discard;
    normal_tilt = texelFetch(g_albedo, ivec2(gl_FragCoord.xy), 0).a;
    vec3 to_light;
    vec3 e_perp = light_incident(s.position, to_light);
    float cos_i = dot(s.normal, to_light);
    if (cos_i <= 0.0 || all(equal(e_perp, vec3(0.0)))) discard;
#ifdef G_MATERIAL
    Material m = read_material(ivec2(gl_FragCoord.xy));
    if (!is_lambertian(m)) {
        vec3 v = normalize(eye - s.position);  // the G-buffer's normal faces the camera
        out_direct = vec4(glossy_brdf_cos(s.albedo, m, s.normal, v, to_light) * e_perp
                          * visibility(s.position, s.normal, to_light), 1.0);
        return;
    }
#endif
    out_direct = vec4(s.albedo / PI * e_perp * cos_i * visibility(s.position, s.normal, to_light), 1.0);
}
#endif
