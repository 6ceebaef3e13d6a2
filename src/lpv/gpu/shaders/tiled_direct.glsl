// Summary: direct light of the unshadowed point lights (lamps), tiled: a work group shades
//   a 16 x 16 pixel tile.
// Definitions: l = the unit vector to the lamp; I(w) = I, or I max(0, axis.w) for an
//   emissive triangle; soft = 0 for a point light (lamp.glsl); range: lpv/lamp_set.py.
// Algorithm: bound the tile's surface points by a world-space box; take the lamps 256 at a
//   time, each invocation testing one lamp's sphere against the box and appending the lamps
//   that reach it to a shared list; every pixel then sums
//     L += albedo / pi * I(-l) * max(0, n.l) / (d^2 + soft)   for every lamp with d <= range,
//   the numpy reference's test, so the tiling changes the cost and not the result.
// Ranges and cost: docs/lamps.md#tiled-direct-light.
layout(local_size_x = 16, local_size_y = 16) in;
#include "sh.glsl"
#include "gbuffer_read.glsl"
#include "lamp.glsl"
layout(rgba32f, binding = BINDING_RADIANCE) uniform image2D radiance;  // the direct light, added to
#if BOUNCE
// The flux [W] each pixel's surface patch reflects of the lamps' light, albedo * E * A (A:
// the patch's area, the G-buffer normal's w): the lamps' first bounce, as VPLs.
layout(rgba32f, binding = BINDING_BOUNCE_FLUX) writeonly uniform image2D bounce_flux;
#endif
const int BATCH = 256;  // = the work group's size

shared uint box_lo[3];
shared uint box_hi[3];
shared int found;
// The lamps that reach the tile, copied here: the pixels' loop reads shared memory only.
shared vec4 listed_position[BATCH];   // xyz; w: range^2
shared vec4 listed_intensity[BATCH];
shared vec4 listed_axis[BATCH];

// Floats as uints whose order is the floats' order (for atomicMin/Max): flip all bits of a
// negative float, only the sign bit of a positive one.
uint ordered(float x) {
    uint u = floatBitsToUint(x);
    return (u & 0x80000000u) != 0u ? ~u : u | 0x80000000u;
}
float unordered(uint u) {
    return uintBitsToFloat((u & 0x80000000u) != 0u ? u & 0x7fffffffu : ~u);
}

void main() {
    ivec2 px = ivec2(gl_GlobalInvocationID.xy);
    int me = int(gl_LocalInvocationIndex);
    if (me < 3) {
        box_lo[me] = 0xffffffffu;
        box_hi[me] = 0u;
    }
    memoryBarrierShared();
    barrier();
    bool inside = all(lessThan(px, imageSize(radiance)));
    Surface s;
    s.valid = false;
    if (inside) s = read_gbuffer(px);
    if (s.valid)
        for (int k = 0; k < 3; k++) {
            atomicMin(box_lo[k], ordered(s.position[k]));
            atomicMax(box_hi[k], ordered(s.position[k]));
        }
    memoryBarrierShared();
    barrier();
    // An empty tile keeps lo > hi: no lamp passes the test below.
    vec3 lo = vec3(unordered(box_lo[0]), unordered(box_lo[1]), unordered(box_lo[2]));
    vec3 hi = vec3(unordered(box_hi[0]), unordered(box_hi[1]), unordered(box_hi[2]));
    bool empty = box_lo[0] > box_hi[0];
    vec3 sum = vec3(0.0);
    for (int first = 0; first < lamp_count; first += BATCH) {
        if (me == 0) found = 0;
        memoryBarrierShared();
        barrier();
        int l = first + me;
        if (!empty && l < lamp_count) {
            vec4 pr = lamps[l].position_range;
            vec3 near = clamp(pr.xyz, lo, hi);  // the box's point nearest the lamp
            vec3 v = near - pr.xyz;
            if (dot(v, v) <= pr.w * pr.w) {
                int k = atomicAdd(found, 1);
                listed_position[k] = vec4(pr.xyz, pr.w * pr.w);
                listed_intensity[k] = lamps[l].intensity;
                listed_axis[k] = lamps[l].axis;
            }
        }
        memoryBarrierShared();
        barrier();
        if (s.valid)
            for (int k = 0; k < found; k++) {
                vec4 p = listed_position[k];
                vec3 v = p.xyz - s.position;
                float d2 = dot(v, v);
                vec3 l = v * inversesqrt(max(d2, 1e-24));
                float cos_i = dot(s.normal, l);
                if (cos_i > 0.0 && d2 <= p.w) {
                    vec4 axis = listed_axis[k];
                    float towards = axis.xyz == vec3(0.0) ? 1.0 : max(0.0, -dot(axis.xyz, l));
                    sum += listed_intensity[k].rgb * (towards * cos_i / max(d2 + axis.w, 1e-12));
                }
            }
        memoryBarrierShared();
        barrier();  // the list is rewritten by the next batch
    }
    if (s.valid && any(greaterThan(sum, vec3(0.0))))
        imageStore(radiance, px, imageLoad(radiance, px) + vec4(s.albedo / PI * sum, 0.0));
#if BOUNCE
    if (inside)
        imageStore(bounce_flux, px, vec4(s.valid ? s.albedo * sum * texelFetch(g_normal, px, 0).w
                                                 : vec3(0.0), 1.0));
#endif
}
