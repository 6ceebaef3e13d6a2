"""Real spherical harmonics (2 bands, and a third for the gathered volume) and the LPV
propagation constants.

This module is the one source of truth: the numpy reference uses these functions and the
GLSL side gets the same constants from `glsl_header()`, which shaders include as "sh.glsl".

Basis (real SH with the Condon-Shortley phase, the order most LPV code uses):
    Y00 = 1/(2 sqrt(pi)),  Y1-1 = -c1 y,  Y10 = c1 z,  Y11 = -c1 x,  c1 = sqrt(3/(4 pi)).
A function f on the sphere is stored as the 4 coefficients <f, Y_k>; it is evaluated as
sum_k coeff_k Y_k(w).

Clamped cosine max(0, n.w): its coefficients are A_l Y_k(n), with the band factors
A_0 = pi and A_1 = 2 pi / 3 (the zonal coefficients sqrt(pi)/2 and sqrt(pi/3) rotated to n).

Band 2 (the gathered volume's --sh-bands 3: 9 coefficients, the first 4 as above):
    Y2-2 = c2 x y,  Y2-1 = c2 y z,  Y20 = c20 (3 z^2 - 1),  Y21 = c2 x z,
    Y22 = c2/2 (x^2 - y^2),  c2 = sqrt(15/pi)/2,  c20 = sqrt(5/pi)/4;  A_2 = pi/4.
Dropping band 2 leaves the 2-band projection of the same function (the bands are
orthogonal), so whatever reads 4 coefficients reads a 9-coefficient volume's first 4.
"""

from __future__ import annotations

import math

import numpy as np

Y00 = 1.0 / (2.0 * math.sqrt(math.pi))
Y1 = math.sqrt(3.0 / (4.0 * math.pi))

# Each basis function is a constant times one coordinate of the direction (None: constant).
BASIS = ((Y00, None), (-Y1, 1), (Y1, 2), (-Y1, 0))
COSINE_BAND = (math.pi, 2.0 * math.pi / 3.0, 2.0 * math.pi / 3.0, 2.0 * math.pi / 3.0)

C2 = math.sqrt(15.0 / math.pi) / 2.0
C20 = math.sqrt(5.0 / math.pi) / 4.0
COSINE_BAND2 = math.pi / 4.0

# Propagation geometry for unit cells, seen from the centre of the source cell: the
# destination cell's far face is a unit square at distance 1.5, its side faces fill the rest
# of the solid angle of the shared face (2 pi / 3, a unit square at distance 0.5).
FRONT_SOLID_ANGLE = 4.0 * math.asin(0.25 / (0.25 + 1.5**2))  # = 4 asin(1/10)
SIDE_SOLID_ANGLE = (2.0 * math.pi / 3.0 - FRONT_SOLID_ANGLE) / 4.0
# A side face's centre lies at m + s/2 from the source centre: direction (2m + s)/sqrt(5).
SIDE_MAIN = 2.0 / math.sqrt(5.0)
SIDE_SIDE = 1.0 / math.sqrt(5.0)


def basis(w: np.ndarray) -> np.ndarray:
    """SH basis at unit directions w (..., 3) -> (..., 4)."""
    w = np.asarray(w, np.float64)
    return np.stack(
        [c * (np.ones(w.shape[:-1]) if axis is None else w[..., axis]) for c, axis in BASIS],
        axis=-1,
    )


def cosine_lobe(n: np.ndarray) -> np.ndarray:
    """SH coefficients of max(0, n.w) for unit normals n (..., 3) -> (..., 4)."""
    return basis(n) * np.asarray(COSINE_BAND)


def basis3(w: np.ndarray) -> np.ndarray:
    """The 3-band basis at unit directions w (..., 3) -> (..., 9): basis(w), then band 2."""
    w = np.asarray(w, np.float64)
    x, y, z = w[..., 0], w[..., 1], w[..., 2]
    band2 = [C2 * x * y, C2 * y * z, C20 * (3 * z * z - 1), C2 * x * z, C2 / 2 * (x * x - y * y)]
    return np.concatenate([basis(w), np.stack(band2, -1)], -1)


def cosine_lobe3(n: np.ndarray) -> np.ndarray:
    """The 9 coefficients of max(0, n.w) for unit normals n (..., 3)."""
    bands = np.asarray(COSINE_BAND + (COSINE_BAND2,) * 5)
    return basis3(n) * bands


def beam(w: np.ndarray) -> np.ndarray:
    """SH coefficients of a unit-flux beam along unit w (..., 3) -> (..., 4): the
    projection of a delta at w, <delta_w, Y_k> = Y_k(w). Its band 1 is 3/2 that of the
    cosine lobe of the same flux (lobe / pi), which spreads its light over a hemisphere."""
    return basis(w)


def evaluate(coeffs: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Value of the SH function `coeffs` (..., 4) in direction(s) w (..., 3)."""
    return np.sum(np.asarray(coeffs) * basis(w), axis=-1)


def propagation_faces() -> list[tuple[np.ndarray, list[tuple[float, np.ndarray]]]]:
    """For each of the 6 axial directions m: the 5 faces of the destination cell as
    (solid angle, direction w from the source centre to the face centre). The light
    through a face goes on as a beam along w (reference/propagate.py; the paper re-emits
    it as a cosine lobe about the face's normal, m for the front face and the side axis s
    for a side face)."""
    out = []
    for axis in range(3):
        for sign in (1.0, -1.0):
            m = np.zeros(3)
            m[axis] = sign
            faces = [(FRONT_SOLID_ANGLE, m.copy())]
            for side_axis in range(3):
                if side_axis == axis:
                    continue
                for side_sign in (1.0, -1.0):
                    s = np.zeros(3)
                    s[side_axis] = side_sign
                    faces.append((SIDE_SOLID_ANGLE, SIDE_MAIN * m + SIDE_SIDE * s))
            out.append((m, faces))
    return out


def _glsl_float(x: float) -> str:
    return f"{x:.9g}" if "e" in f"{x:.9g}" or "." in f"{x:.9g}" else f"{x:.9g}.0"


def glsl_header() -> str:
    """GLSL constants and functions generated from the values above."""
    terms = []
    for c, axis in BASIS:
        terms.append(_glsl_float(c) if axis is None else f"{_glsl_float(c)} * w.{'xyz'[axis]}")
    band = ", ".join(_glsl_float(a) for a in COSINE_BAND)
    return "\n".join(
        [
            "// Generated by lpv.sh.glsl_header(): edit lpv/sh.py, not this text.",
            f"const float FRONT_SOLID_ANGLE = {_glsl_float(FRONT_SOLID_ANGLE)};",
            f"const float SIDE_SOLID_ANGLE = {_glsl_float(SIDE_SOLID_ANGLE)};",
            f"const float SIDE_MAIN = {_glsl_float(SIDE_MAIN)};",
            f"const float SIDE_SIDE = {_glsl_float(SIDE_SIDE)};",
            f"const float PI = {_glsl_float(math.pi)};",
            f"const vec4 SH_COSINE_BAND = vec4({band});",
            f"vec4 sh_basis(vec3 w) {{ return vec4({', '.join(terms)}); }}",
            "vec4 sh_cosine_lobe(vec3 n) { return SH_COSINE_BAND * sh_basis(n); }",
            "// Band 2: coefficients 4-7 in a vec4, 8 alone (see lpv/sh.py).",
            f"const float SH_COSINE_BAND2 = {_glsl_float(COSINE_BAND2)};",
            f"vec4 sh_band2(vec3 w) {{ return vec4({_glsl_float(C2)} * w.x * w.y, "
            f"{_glsl_float(C2)} * w.y * w.z, {_glsl_float(C20)} * (3.0 * w.z * w.z - 1.0), "
            f"{_glsl_float(C2)} * w.x * w.z); }}",
            f"float sh_band2_last(vec3 w) {{ return {_glsl_float(C2 / 2)} * "
            "(w.x * w.x - w.y * w.y); }",
            "",
        ]
    )
