"""The glossy lookup in numpy (as glossy.glsl): the radiance arriving at surface points
from their mirror direction, marched for through the cascades' accumulated light."""

from __future__ import annotations

import numpy as np

from .. import sh
from .cascades import shares, weight
from .lookup import sample


def volume_radiance(final, early, grid, points, w_in, back) -> np.ndarray:
    """Radiance [W/(m^2 sr)] (P, 3) arriving at points from unit directions w_in (P, 3):
    the cell's intensity I(-w_in) [W/sr] over its cross-section h^2, read `back` (P,) of
    the way from the final accumulation to the earlier one, clamped at 0. Volumes of 9
    coefficients (3 SH bands) are read with all 9."""
    basis = sh.basis if np.shape(final)[-1] == 4 else sh.basis3
    y = basis(-np.asarray(w_in, np.float64))
    now = np.einsum("pck,pk->pc", sample(final, grid, points), y)
    before = np.einsum("pck,pk->pc", sample(early, grid, points), y)
    b = np.asarray(back, np.float64)[:, None]
    return np.maximum(0.0, (1.0 - b) * now + b * before) / grid.cell_size**2


def cascaded_radiance(finals, earlies, grids, points, w_in, back, fars=None) -> np.ndarray:
    """volume_radiance from the cascades in the shares (cascades.shares) that
    reference.cascaded_irradiance takes them in; with `fars`, the coarser cascades' light
    beyond their first far_from(NEAR_STEPS) steps, read as it is."""
    out = np.zeros((len(points), 3))
    for c, (near, far) in enumerate(shares(grids, points)):
        if fars is not None and np.any(far > 0):
            out += far[:, None] * volume_radiance(fars[c], fars[c], grids[c], points, w_in, back)
        if np.any(near > 0):
            out += near[:, None] * volume_radiance(
                finals[c], earlies[c], grids[c], points, w_in, back
            )
    return out


def march_cell(grids, points) -> np.ndarray:
    """(P,) the cell size of the finest cascade that takes each point."""
    h = np.full(len(points), grids[-1].cell_size)
    for grid in reversed(grids[:-1]):
        h = np.where(weight(grid, points) > 0, grid.cell_size, h)
    return h


def glossy_radiance(
    finals, earlies, grids, points, directions, cells: int = 4, fars=None
) -> np.ndarray:
    """Radiance [W/(m^2 sr)] (P, 3) arriving at points from unit directions (P, 3): the mean
    of the lookups 1 .. `cells` cells out along each direction, the one k cells out read
    k / cells of the way back to the earlier accumulation (volumes and grids finest first;
    `earlies` the accumulations `cells` steps before the last; `fars` as in
    cascaded_radiance)."""
    points, directions = np.asarray(points, np.float64), np.asarray(directions, np.float64)
    h = march_cell(grids, points)
    total = np.zeros((len(points), 3))
    for k in range(1, cells + 1):
        q = points + (k * h)[:, None] * directions
        total += cascaded_radiance(
            finals, earlies, grids, q, directions, np.full(len(points), k / cells), fars
        )
    return total / cells
