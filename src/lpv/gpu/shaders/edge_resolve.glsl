// Summary: edge antialiasing by subpixel reconstruction (reference/edge_resolve.py;
// docs/antialiasing.md): the frame is shaded once per pixel and its geometry drawn again
// at 2 x 2 samples per pixel. A pixel whose samples all lie on its own surface keeps its
// values; any other averages its 4 samples, each the bilinear interpolation at it of the
// other 3 pixels around it whose surface it lies on, or its own pixel's value where none is.
// Definitions: a sample lies on pixel q's surface if its normal is within NORMAL_COS of
// q's and it is within PLANE_TOLERANCE of q's patch side (sqrt of the G-buffer's
// normal.w) of q's tangent plane; background lies on background.
// AOVS (1-4) radiance textures aov[i] are resolved into the outputs resolved[i] (a
// full-screen pass: llvmpipe writes colour attachments 6x faster than image stores).
#ifdef VERTEX_SHADER
#include "fullscreen.glsl"
#endif

#ifdef FRAGMENT_SHADER
layout(binding = BINDING_G_POSITION) uniform sampler2D g_position;  // a sample per pixel
layout(binding = BINDING_G_NORMAL) uniform sampler2D g_normal;
layout(binding = BINDING_S_POSITION) uniform sampler2D s_position;  // 2 x 2 per pixel
layout(binding = BINDING_S_NORMAL) uniform sampler2D s_normal;
layout(binding = BINDING_AOV) uniform sampler2D aov[AOVS];  // units BINDING_AOV + i
layout(location = 0) out vec4 resolved[AOVS];

bool on_surface(vec4 ps, vec4 ns, vec4 pq, vec4 nq) {
    bool same = dot(ns.xyz, nq.xyz) >= NORMAL_COS
                && abs(dot(ps.xyz - pq.xyz, nq.xyz)) <= PLANE_TOLERANCE * sqrt(nq.w);
    return ps.w != 0.0 && pq.w != 0.0 ? same : ps.w == pq.w;
}

void main() {
    ivec2 px = ivec2(gl_FragCoord.xy), size = textureSize(g_position, 0);
    vec4 pc = texelFetch(g_position, px, 0), nc = texelFetch(g_normal, px, 0);
    // Whether sample o (of 2 x 2) lies on the pixel's own surface.
#define OWN_SAMPLE(o) on_surface(texelFetch(s_position, 2 * px + o, 0), \
                                 texelFetch(s_normal, 2 * px + o, 0), pc, nc)
    bvec4 on = bvec4(OWN_SAMPLE(ivec2(0, 0)), OWN_SAMPLE(ivec2(1, 0)), OWN_SAMPLE(ivec2(0, 1)),
                     OWN_SAMPLE(ivec2(1, 1)));
    vec4 own[AOVS];
    for (int i = 0; i < AOVS; i++) own[i] = texelFetch(aov[i], px, 0);
    if (all(on)) {  // no edge: the pixel's own values
        for (int i = 0; i < AOVS; i++) resolved[i] = own[i];
        return;
    }
    vec4 sum[AOVS], part[AOVS];
    for (int i = 0; i < AOVS; i++) sum[i] = vec4(0.0);
    for (int s = 0; s < 4; s++) {
        if (on[s]) {
            for (int i = 0; i < AOVS; i++) sum[i] += 0.25 * own[i];
            continue;
        }
        ivec2 sub = ivec2(s & 1, s >> 1), side = 2 * sub - 1;
        vec4 ps = texelFetch(s_position, 2 * px + sub, 0);
        vec4 ns = texelFetch(s_normal, 2 * px + sub, 0);
        float total = 0.0;
        for (int i = 0; i < AOVS; i++) part[i] = vec4(0.0);
        // The 3 other pixels around the sample, with their bilinear weights at it.
        for (int k = 0; k < 3; k++) {
            ivec2 q = px + side * ivec2(k != 1, k != 0);
            if (any(lessThan(q, ivec2(0))) || any(greaterThanEqual(q, size))) continue;
            if (!on_surface(ps, ns, texelFetch(g_position, q, 0), texelFetch(g_normal, q, 0)))
                continue;
            float share = k == 2 ? DIAGONAL_WEIGHT : SIDE_WEIGHT;
            total += share;
            for (int i = 0; i < AOVS; i++) part[i] += share * texelFetch(aov[i], q, 0);
        }
        // No neighbour on its surface: the pixel's own.
        for (int i = 0; i < AOVS; i++) sum[i] += total == 0.0 ? 0.25 * own[i] : (0.25 / total) * part[i];
    }
    for (int i = 0; i < AOVS; i++) resolved[i] = sum[i];
}
#endif
