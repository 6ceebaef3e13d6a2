// The geometry volume's integer sums, shared by its injection and resolve: per source
// (0: RSMs, 1: camera) and cell, GV_VALUES fixed-point values: the coverage's share along
// each axis, sum of c n_x^2, c n_y^2, c n_z^2 (which add up to the coverage c, as
// |n| = 1), then coverage * albedo (RGB). Value k of source s for cell i:
// (GV_VALUES s + k) m^3 + i.
const int GV_VALUES = 6;
const int GV_AXES = 3;  // the first three values; the albedo sums follow
layout(std430, binding = BINDING_GEOMETRY_SUMS) buffer GeometrySums { int gv_sums[]; };
