"""A shadowed point light seen through the six faces of a cube (gpu/lights.py point_faces):
which face a direction belongs to and the solid angle of a face's texels, in plain numpy.
The GPU's RSM faces are tested against it; its unshadowed direct light is
point_lights.direct_radiance's."""

from __future__ import annotations

import numpy as np

from .point_lights import direct_radiance as direct_radiance_of_lamps

# Face i looks along AXES[i] (as gpu/lights.py CUBE_AXES, lights.glsl cube_face).
AXES = np.array([(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)], float)


def cube_face(v: np.ndarray) -> np.ndarray:
    """The face (0 .. 5) whose 90-degree pyramid holds each direction v (..., 3): the axis
    of the largest |component|, ties going to x, then y; the sign picks + or -."""
    v = np.asarray(v, np.float64)
    a = np.abs(v)
    axis = np.where(
        (a[..., 0] >= a[..., 1]) & (a[..., 0] >= a[..., 2]),
        0,
        np.where(a[..., 1] >= a[..., 2], 1, 2),
    )
    negative = np.take_along_axis(v, axis[..., None], -1)[..., 0] < 0
    return 2 * axis + negative


def texel_solid_angles(n: int) -> np.ndarray:
    """Solid angle [sr] of each texel (n, n) of a 90-degree face, as rsm.glsl takes it: the
    texel's centre t on the image plane at distance 1 (t in (-1, 1)^2), its side 2/n, seen
    at angle theta from the axis: dw = side^2 cos^3(theta) = side^2 (1 + |t|^2)^(-3/2)."""
    t = (np.arange(n) + 0.5) / n * 2 - 1
    tx, ty = np.meshgrid(t, t)
    return (2.0 / n) ** 2 * (1 + tx**2 + ty**2) ** -1.5


def exact_texel_solid_angles(n: int) -> np.ndarray:
    """The same solid angles exactly: a rectangle [x0, x1] x [y0, y1] on the plane at
    distance 1 subtends F(x1, y1) - F(x0, y1) - F(x1, y0) + F(x0, y0) with
    F(x, y) = atan(x y / sqrt(1 + x^2 + y^2)); a whole face is 4 pi / 6."""
    e = np.linspace(-1.0, 1.0, n + 1)
    x, y = np.meshgrid(e, e)
    f = np.arctan(x * y / np.sqrt(1 + x**2 + y**2))
    return f[1:, 1:] - f[1:, :-1] - f[:-1, 1:] + f[:-1, :-1]


def direct_radiance(position, normal, albedo, light_pos, intensity) -> np.ndarray:
    """Unshadowed radiance [W/(m^2 sr)] one point light of `intensity` [W/sr] gives diffuse
    surfaces: point_lights.direct_radiance for arrays (..., 3) of any shape, no range."""
    shape = np.shape(position)
    flat = [np.reshape(np.asarray(a, np.float64), (-1, 3)) for a in (position, normal, albedo)]
    out = direct_radiance_of_lamps(
        *flat, np.reshape(light_pos, (1, 3)), np.reshape(intensity, (1, 3)), np.array([np.inf])
    )
    return out.reshape(shape)
