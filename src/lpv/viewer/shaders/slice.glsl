// One slice of a volume of the last frame, cell by cell (no filtering), fitted into `rect`.
// Light volume: the band-0 coefficient of each cell's intensity is its mean over directions
// times 1/Y00; as a radiance (intensity over the cell's cross-section h^2, as shade.glsl
// reads the volume) it is tone-mapped like the picture. Geometry volume: coverage, grey
// (the occluder texture's alpha, in units of geometry_range; gpu/shaders/geometry_volume.glsl).
#ifdef VERTEX_SHADER
#include "fullscreen.glsl"
#endif

#ifdef FRAGMENT_SHADER
#include "sh.glsl"
#include "tonemap_curve.glsl"
// light: R, G, B SH textures (bands 0-1); geometry: the occluders in vol_r
layout(binding = BINDING_VOL_R) uniform sampler3D vol_r;
layout(binding = BINDING_VOL_G) uniform sampler3D vol_g;
layout(binding = BINDING_VOL_B) uniform sampler3D vol_b;
uniform int kind;          // 0 light volume, 1 geometry coverage
uniform int axis;          // the slice is perpendicular to x, y or z
uniform int slice;         // cell index along the axis
uniform int layer;         // light volume: the cascade's layer along z (lpv/gpu/volume.py)
uniform float cell;        // cell side h [m]
uniform float exposure;
uniform float geometry_range;
uniform vec4 rect;
out vec4 out_color;

void main() {
    vec2 uv = (gl_FragCoord.xy - rect.xy) / rect.zw;
    if (any(lessThan(uv, vec2(0.0))) || any(greaterThanEqual(uv, vec2(1.0)))) {
        out_color = vec4(0.12, 0.12, 0.12, 1.0);
        return;
    }
    int n = textureSize(vol_r, 0).x;
    ivec2 ij = ivec2(uv * float(n));
    // Image right/up: x/y for a z slice, z/y for an x slice, x/z for a y slice.
    ivec3 c = axis == 0 ? ivec3(slice, ij.y, ij.x) : axis == 1 ? ivec3(ij.x, slice, ij.y)
                                                           : ivec3(ij.x, ij.y, slice);
    vec3 v;
    if (kind == 0) {
        c.z += layer * n;
        vec3 band0 = vec3(texelFetch(vol_r, c, 0).x, texelFetch(vol_g, c, 0).x, texelFetch(vol_b, c, 0).x);
        v = srgb_encode(aces(max(band0 * sh_basis(vec3(0.0)).x / (cell * cell) * exposure, vec3(0.0))));
    } else {
        v = vec3(clamp(texelFetch(vol_r, c, 0).a * geometry_range * exposure, 0.0, 1.0));
    }
    out_color = vec4(v, 1.0);
}
#endif
