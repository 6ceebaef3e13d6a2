"""Cascades in numpy: the light a nested grid takes from its parent, the light it hands
back, and the blended lookup (as propagate.glsl, transfer.glsl and shade.glsl do)."""
from __future__ import annotations

import numpy as np

from ..grid import Grid
from .lookup import irradiance, sample

BLEND = 3.0  # cells over which a cascade fades into its parent, after its outermost cell


def inflow_shell(parent: np.ndarray, parent_grid: Grid, grid: Grid) -> np.ndarray:
    """(n+2)^3: `grid` with a shell of one cell, holding there the parent's accumulated
    light at the shell cells' centres, as intensity of a cell of the nested grid: radiance
    I / h^2 is kept, so I = (h / H)^2 I_parent. The interior is zero."""
    n = grid.n
    idx = np.stack(np.meshgrid(*(np.arange(-1, n + 1),) * 3, indexing="ij"), -1).reshape(-1, 3)
    centres = np.asarray(grid.origin) + (idx + 0.5) * grid.cell_size
    scale = (grid.cell_size / parent_grid.cell_size) ** 2
    shell = scale * sample(parent, parent_grid, centres).reshape((n + 2,) * 3 + parent.shape[3:])
    shell[1:-1, 1:-1, 1:-1] = 0.0
    return shell


def transfer(child: np.ndarray, child_grid: Grid, parent: np.ndarray, parent_grid: Grid) -> np.ndarray:
    """The parent's accumulated light with every cell that lies wholly inside the nested
    grid replaced by (H / h)^2 times the mean of the 8 nested cells in it (same radiance)."""
    out = parent.copy()
    n, ratio = parent_grid.n, parent_grid.cell_size / child_grid.cell_size
    for c in np.ndindex(n, n, n):
        lo = np.asarray(parent_grid.origin) + np.asarray(c) * parent_grid.cell_size
        first = np.round((lo - np.asarray(child_grid.origin)) / child_grid.cell_size).astype(int)
        if np.any(first < 0) or np.any(first + 2 > child_grid.n):
            continue
        block = child[first[0]:first[0] + 2, first[1]:first[1] + 2, first[2]:first[2] + 2]
        out[c] = ratio ** 2 * block.mean(axis=(0, 1, 2))
    return out


def weight(grid: Grid, points) -> np.ndarray:
    """1 deep inside the grid, 0 in and beyond its outermost cell, linear over BLEND cells."""
    local = grid.to_texture(np.asarray(points, np.float64))
    cells = np.min(np.minimum(local, 1.0 - local), axis=1) * grid.n
    return np.clip((cells - 1.0) / BLEND, 0.0, 1.0)


def cascaded_irradiance(volumes, grids, points, normals, damping: bool = False) -> np.ndarray:
    """Irradiance [W/m^2] from the finest cascade containing each point, fading into the
    next coarser one near its border (volumes and grids finest first)."""
    points = np.asarray(points, np.float64)
    e = np.zeros((len(points), 3))
    rest = np.ones(len(points))
    for c, (volume, grid) in enumerate(zip(volumes, grids)):
        w = np.ones(len(points)) if c == len(grids) - 1 else weight(grid, points)
        take = rest * w
        if np.any(take > 0):
            e += take[:, None] * irradiance(volume, grid, points, normals, damping)
        rest = rest * (1.0 - w)
    return e
