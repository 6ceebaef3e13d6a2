"""Unshadowed point lights: their injection into the volume and their direct light, written
for clarity (the GPU passes point_lights.glsl and tiled_direct.glsl are tested against it)."""

from __future__ import annotations

import math

import numpy as np

from .. import sh
from ..grid import Grid


def inject_point_lights(grid: Grid, positions, intensities, axes=None) -> np.ndarray:
    """Volume (n, n, n, 3, 4) of lamps at `positions` (L, 3) with radiant intensities
    (L, 3) [W/sr], each added to the cell that contains it (lamps outside the grid are
    dropped). An isotropic lamp (axis zero, or no `axes`) adds the SH projection of the
    constant I(w) = I; a lamp with a unit axis a (an emissive triangle) that of
    I max(0, a.w), after moving half a cell along a, as a VPL."""
    positions = np.asarray(positions, np.float64)
    intensities = np.asarray(intensities, np.float64)
    axes = np.zeros_like(positions) if axes is None else np.asarray(axes, np.float64)
    isotropic = ~np.any(axes != 0, axis=1)
    # <I, Y_k> = I * integral of Y_k over the sphere: 4 pi Y00 for k = 0, 0 for band 1.
    projection = np.where(
        isotropic[:, None], np.array([4.0 * math.pi * sh.Y00, 0.0, 0.0, 0.0]), sh.cosine_lobe(axes)
    )
    cells = grid.cell_of(positions + 0.5 * grid.cell_size * axes)
    inside = np.all((cells >= 0) & (cells < grid.n), axis=1)
    volume = np.zeros((grid.n,) * 3 + (3, 4))
    c = cells[inside]
    np.add.at(
        volume,
        (c[:, 0], c[:, 1], c[:, 2]),
        intensities[inside][:, :, None] * projection[inside][:, None, :],
    )
    return volume


def direct_radiance(
    points, normals, albedo, positions, intensities, ranges, axes=None, soft=None
) -> np.ndarray:
    """Radiance [W/(m^2 sr)] (P, 3) that diffuse surface points (P, 3) with unit normals and
    albedo (P, 3) reflect from lamps (L, 3) of on-axis intensities (L, 3) [W/sr]: each lamp
    within its range r (L,) gives the irradiance I(-l) max(0, n.l) / d^2 (l the unit vector
    to the lamp; I(w) = I, or I max(0, a.w) for a lamp with a unit axis a; with `soft` (L,)
    [m^2], d^2 + soft in the denominator), and L = albedo / pi * E. A brute-force sum over
    every lamp and point."""
    to_lamp = np.asarray(positions)[None, :, :] - np.asarray(points)[:, None, :]  # (P, L, 3)
    d2 = np.sum(to_lamp**2, axis=-1)
    l = to_lamp / np.sqrt(np.maximum(d2, 1e-24))[..., None]
    soft = np.zeros(len(to_lamp[0])) if soft is None else np.asarray(soft)
    cos_i = np.sum(np.asarray(normals)[:, None, :] * l, axis=-1)
    axes = np.zeros_like(np.asarray(positions, np.float64)) if axes is None else np.asarray(axes)
    isotropic = ~np.any(axes != 0, axis=1)
    towards = np.where(isotropic[None, :], 1.0, np.maximum(0.0, -np.sum(axes[None] * l, axis=-1)))
    weight = np.where(
        (cos_i > 0) & (d2 <= np.asarray(ranges)[None, :] ** 2),
        np.maximum(cos_i, 0) * towards / np.maximum(d2 + soft[None, :], 1e-12),
        0.0,
    )
    return np.asarray(albedo) / math.pi * (weight @ np.asarray(intensities))
