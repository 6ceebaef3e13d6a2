// One light view, as lpv/gpu/lights.py describes it. Units: light_power is the irradiance
// [W/m^2] of a directional light, or the radiant intensity [W/sr] of a spot (on its axis)
// or of a point light (in every direction); a point light has six views, its cube's faces.
const int LIGHT_DIRECTIONAL = 0;
const int LIGHT_SPOT = 1;
const int LIGHT_POINT = 2;
uniform int light_kind;
uniform vec3 light_dir;        // direction the light travels (spot: its axis)
uniform vec3 light_pos;
uniform vec3 light_power;
uniform float light_cutoff;    // spot: radians from the axis where the falloff reaches 0
uniform float light_beam;      // spot: radians up to which the falloff is 1
uniform float light_tan_half;  // spot: tan(cutoff), half the RSM/shadow frustum
uniform float light_half_extent;  // directional: half the side of the orthographic frustum

// The cube face whose 90-degree pyramid holds direction v: the axis of v's largest
// component (ties go to x, then y), +x, -x, +y, -y, +z, -z = 0 .. 5, as CUBE_AXES in
// lights.py. Every direction has exactly one face, so a point is lit by one of them.
int cube_face(vec3 v) {
    vec3 a = abs(v);
    if (a.x >= a.y && a.x >= a.z) return v.x >= 0.0 ? 0 : 1;
    if (a.y >= a.z) return v.y >= 0.0 ? 2 : 3;
    return v.z >= 0.0 ? 4 : 5;
}

// Mitsuba 3's spot falloff: 1 inside the beam, linear in the angle down to 0 at the cutoff.
float spot_falloff(float cos_theta) {
    if (cos_theta <= cos(light_cutoff)) return 0.0;
    if (cos_theta >= cos(light_beam)) return 1.0;
    return (light_cutoff - acos(cos_theta)) / (light_cutoff - light_beam);
}

// Irradiance at p on a surface facing the light [W/m^2], and the unit vector towards it.
vec3 light_incident(vec3 p, out vec3 to_light) {
    if (light_kind == LIGHT_DIRECTIONAL) {
        to_light = -light_dir;
        return light_power;
    }
    vec3 v = light_pos - p;
    float d2 = max(dot(v, v), 1e-12);
    to_light = v * inversesqrt(d2);
    if (light_kind == LIGHT_POINT) return light_power / d2;  // E = I / d^2
    return light_power * (spot_falloff(dot(-to_light, light_dir)) / d2);
}
