// Summary: edge antialiasing by subpixel reconstruction (reference/edge_resolve.py;
// docs/antialiasing.md): the frame is shaded once per pixel and its geometry drawn again
// at 2 x 2 samples per pixel. A pixel whose samples all lie on its own surface keeps its
// values; any other averages its 4 samples, each the bilinear interpolation at it of the
// other 3 pixels around it whose surface it lies on, or its own pixel's value where none is.
// Definitions: a sample lies on pixel q's surface if its normal is within NORMAL_COS of
// q's and it is within PLANE_TOLERANCE of q's patch side (sqrt of the G-buffer's
// normal.w) of q's tangent plane; background lies on background.
// AOVS (1-4) radiance textures aov0.. are resolved into the outputs out0.. (a full-screen
// pass: llvmpipe writes colour attachments 6x faster than image stores).
#ifdef VERTEX_SHADER
#include "fullscreen.glsl"
#endif

#ifdef FRAGMENT_SHADER
layout(binding = BINDING_G_POSITION) uniform sampler2D g_position;  // a sample per pixel
layout(binding = BINDING_G_NORMAL) uniform sampler2D g_normal;
layout(binding = BINDING_S_POSITION) uniform sampler2D s_position;  // 2 x 2 per pixel
layout(binding = BINDING_S_NORMAL) uniform sampler2D s_normal;
layout(binding = BINDING_AOV0) uniform sampler2D aov0;
layout(location = 0) out vec4 out0;
#if AOVS > 1
layout(binding = BINDING_AOV1) uniform sampler2D aov1;
layout(location = 1) out vec4 out1;
#endif
#if AOVS > 2
layout(binding = BINDING_AOV2) uniform sampler2D aov2;
layout(location = 2) out vec4 out2;
#endif
#if AOVS > 3
layout(binding = BINDING_AOV3) uniform sampler2D aov3;
layout(location = 3) out vec4 out3;
#endif

bool on_surface(vec4 ps, vec4 ns, vec4 pq, vec4 nq) {
    bool same = dot(ns.xyz, nq.xyz) >= NORMAL_COS
                && abs(dot(ps.xyz - pq.xyz, nq.xyz)) <= PLANE_TOLERANCE * sqrt(nq.w);
    return ps.w != 0.0 && pq.w != 0.0 ? same : ps.w == pq.w;
}

// The AOVs, one statement per texture: EACH(F) expands to F(aov0, out0, a0) ...
#if AOVS == 1
#define EACH(F) F(aov0, out0, a0)
#elif AOVS == 2
#define EACH(F) F(aov0, out0, a0) F(aov1, out1, a1)
#elif AOVS == 3
#define EACH(F) F(aov0, out0, a0) F(aov1, out1, a1) F(aov2, out2, a2)
#else
#define EACH(F) F(aov0, out0, a0) F(aov1, out1, a1) F(aov2, out2, a2) F(aov3, out3, a3)
#endif
#define DECLARE(aov, out, a) vec4 a = vec4(0.0), a##_s;
#define CLEAR(aov, out, a) a##_s = vec4(0.0);
#define ADD(aov, out, a) a##_s += share * texelFetch(aov, q, 0);
#define OWN(aov, out, a) a += 0.25 * texelFetch(aov, px, 0);
#define SPREAD(aov, out, a) a += (0.25 / total) * a##_s;
#define STORE(aov, out, a) out = a;
#define COPY(aov, out, a) out = texelFetch(aov, px, 0);

void main() {
    ivec2 px = ivec2(gl_FragCoord.xy), size = textureSize(g_position, 0);
    vec4 pc = texelFetch(g_position, px, 0), nc = texelFetch(g_normal, px, 0);
    // Whether sample o (of 2 x 2) lies on the pixel's own surface.
#define OWN_SAMPLE(o) on_surface(texelFetch(s_position, 2 * px + o, 0), \
                                 texelFetch(s_normal, 2 * px + o, 0), pc, nc)
    bvec4 on = bvec4(OWN_SAMPLE(ivec2(0, 0)), OWN_SAMPLE(ivec2(1, 0)), OWN_SAMPLE(ivec2(0, 1)),
                     OWN_SAMPLE(ivec2(1, 1)));
    if (all(on)) {  // no edge: the pixel's own values
        EACH(COPY)
        return;
    }
    EACH(DECLARE)
    for (int s = 0; s < 4; s++) {
        if (on[s]) {
            EACH(OWN)
            continue;
        }
        ivec2 sub = ivec2(s & 1, s >> 1), side = 2 * sub - 1;
        vec4 ps = texelFetch(s_position, 2 * px + sub, 0);
        vec4 ns = texelFetch(s_normal, 2 * px + sub, 0);
        float total = 0.0;
        EACH(CLEAR)
        // The 3 other pixels around the sample, with their bilinear weights at it.
        for (int k = 0; k < 3; k++) {
            ivec2 q = px + side * ivec2(k != 1, k != 0);
            if (any(lessThan(q, ivec2(0))) || any(greaterThanEqual(q, size))) continue;
            if (!on_surface(ps, ns, texelFetch(g_position, q, 0), texelFetch(g_normal, q, 0)))
                continue;
            float share = k == 2 ? DIAGONAL_WEIGHT : SIDE_WEIGHT;
            total += share;
            EACH(ADD)
        }
        if (total == 0.0) {  // no neighbour on its surface: the pixel's own
            EACH(OWN)
        } else {
            EACH(SPREAD)
        }
    }
    EACH(STORE)
}
#endif
