"""Cascades in numpy: the light a nested grid takes from its parent, and the lookup that
takes each stretch of the light's path from one cascade (as propagate.glsl and shade.glsl
do; lpv/cascades.py explains the split, and its CascadeSchedule decides each cascade's
steps and far light)."""

from __future__ import annotations

import numpy as np

from ..grid import Grid
from .lookup import irradiance, sample

BLEND = 3.0  # cells over which a cascade fades into its parent, after its outermost cell


def inflow_shell(parent: np.ndarray, parent_grid: Grid, grid: Grid) -> np.ndarray:
    """(n+2)^3: `grid` with a shell of one cell, holding there the parent's light `parent`
    (that of its first far_from(NEAR_STEPS) steps, the stretch of path the nested grid covers:
    accumulated less far) at the shell cells' centres, as intensity of a cell of the
    nested grid: radiance I / h^2 is kept, so I = (h / H)^2 I_parent. The interior is
    zero."""
    n = grid.n
    idx = np.stack(np.meshgrid(*(np.arange(-1, n + 1),) * 3, indexing="ij"), -1).reshape(-1, 3)
    centres = np.asarray(grid.origin) + (idx + 0.5) * grid.cell_size
    scale = (grid.cell_size / parent_grid.cell_size) ** 2
    shell = scale * sample(parent, parent_grid, centres).reshape((n + 2,) * 3 + parent.shape[3:])
    shell[1:-1, 1:-1, 1:-1] = 0.0
    return shell


def weight(grid: Grid, points) -> np.ndarray:
    """1 deep inside the grid, 0 in and beyond its outermost cell, linear over BLEND cells."""
    local = grid.to_texture(np.asarray(points, np.float64))
    cells = np.min(np.minimum(local, 1.0 - local), axis=1) * grid.n
    return np.clip((cells - 1.0) / BLEND, 0.0, 1.0)


def shares(grids, points) -> list[tuple[np.ndarray, np.ndarray]]:
    """Per cascade (grids finest first), the shares (P,) of its light that points take:
    (near, far). near of its whole light: the finest cascade containing a point, fading
    into the next coarser one near its border; far of its light beyond its first
    far_from(NEAR_STEPS) steps: what finer cascades took (lpv/cascades.py CascadeSchedule)."""
    points = np.asarray(points, np.float64)
    out, rest = [], np.ones(len(points))
    for c, grid in enumerate(grids):
        w = np.ones(len(points)) if c == len(grids) - 1 else weight(grid, points)
        out.append((rest * w, 1.0 - rest))
        rest = rest * (1.0 - w)
    return out


def cascaded_irradiance(
    volumes, grids, points, normals, damping: bool = False, fars=None
) -> np.ndarray:
    """Irradiance [W/m^2] at points from the cascades (volumes, their accumulated light, and
    grids finest first), in the shares() of each; with `fars` (each cascade's light beyond
    its first far_from(NEAR_STEPS) steps) the coarser cascades' far light too, not damped
    (shade.glsl says why)."""
    points = np.asarray(points, np.float64)
    e = np.zeros((len(points), 3))
    for c, (near, far) in enumerate(shares(grids, points)):
        if fars is not None and np.any(far > 0):
            e += far[:, None] * irradiance(fars[c], grids[c], points, normals)
        if np.any(near > 0):
            e += near[:, None] * irradiance(volumes[c], grids[c], points, normals, damping)
    return e
