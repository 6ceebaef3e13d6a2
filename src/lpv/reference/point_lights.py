"""Unshadowed point lights: their injection into the volume and their direct light, written
for clarity (the GPU passes point_lights.glsl and tiled_direct.glsl are tested against it)."""
from __future__ import annotations

import math

import numpy as np

from .. import sh
from ..grid import Grid


def inject_point_lights(grid: Grid, positions, intensities) -> np.ndarray:
    """Volume (n, n, n, 3, 4) of isotropic lamps at `positions` (L, 3) with radiant
    intensities (L, 3) [W/sr]: each adds the SH projection of the constant I(w) = I to the
    cell that contains it, lamps outside the grid are dropped."""
    positions = np.asarray(positions, np.float64)
    intensities = np.asarray(intensities, np.float64)
    # <I, Y_k> = I * integral of Y_k over the sphere: 4 pi Y00 for k = 0, 0 for band 1.
    projection = np.array([4.0 * math.pi * sh.Y00, 0.0, 0.0, 0.0])
    cells = grid.cell_of(positions)
    inside = np.all((cells >= 0) & (cells < grid.n), axis=1)
    volume = np.zeros((grid.n,) * 3 + (3, 4))
    c = cells[inside]
    np.add.at(volume, (c[:, 0], c[:, 1], c[:, 2]),
              intensities[inside][:, :, None] * projection)
    return volume


def direct_radiance(points, normals, albedo, positions, intensities, ranges) -> np.ndarray:
    """Radiance [W/(m^2 sr)] (P, 3) that diffuse surface points (P, 3) with unit normals and
    albedo (P, 3) reflect from lamps (L, 3) of intensities (L, 3) [W/sr]: each lamp within
    its range r (L,) gives the irradiance I max(0, n.l) / d^2, and L = albedo / pi * E. A
    brute-force sum over every lamp and point."""
    to_lamp = np.asarray(positions)[None, :, :] - np.asarray(points)[:, None, :]  # (P, L, 3)
    d2 = np.maximum(np.sum(to_lamp ** 2, axis=-1), 1e-12)
    cos_i = np.sum(np.asarray(normals)[:, None, :] * to_lamp, axis=-1) / np.sqrt(d2)
    weight = np.where((cos_i > 0) & (d2 <= np.asarray(ranges)[None, :] ** 2),
                      np.maximum(cos_i, 0) / d2, 0.0)
    return np.asarray(albedo) / math.pi * (weight @ np.asarray(intensities))
