"""The geometry volume: how much of each cell surfels cover (their 2-band blocking
potential, see blocking()) and their mean albedo."""
from __future__ import annotations

import numpy as np

from ..grid import Grid


def geometry_grid(grid: Grid) -> Grid:
    """Where the geometry volume lies: n + 1 cells per side, centred on `grid`'s corners."""
    h = grid.cell_size
    return Grid(tuple(np.asarray(grid.origin) - 0.5 * h), h, grid.n + 1)


def inject_geometry(grid: Grid, sources) -> tuple[np.ndarray, np.ndarray]:
    """The coverage volume (n+1, n+1, n+1) [x, y, z] and the albedo volume (n+1, n+1, n+1, 4):
    (sum of coverage * albedo, sum of coverage), from surfel sources, each (positions (S, 3),
    areas (S,) [m^2], albedos (S, 3)).

    A surfel of area A covers A / h^2 (capped at 1) of a cell's cross-section, shared out
    to the 8 cells around it with trilinear weights (cells centred on `grid`'s corners); it
    blocks
    light travelling along w by A / h^2 |n.w|, whose 2-band projection is A / (2 h^2) in
    every direction (see blocking()). Per cell, the source that saw more coverage is kept,
    so that a surface seen by both the light and the camera counts once."""
    gv = geometry_grid(grid)
    per_source = []
    for positions, areas, albedos in sources:
        positions = np.asarray(positions, np.float64)
        coverage = np.minimum(np.asarray(areas, np.float64) / grid.cell_size ** 2, 1.0)
        values = np.concatenate([coverage[:, None], coverage[:, None] * np.asarray(albedos, np.float64)], 1)
        vol = np.zeros((gv.n,) * 3 + (4,))
        # Position in geometry cells, whose centres lie at integers (grid's corners).
        f = (positions - np.asarray(grid.origin)) / grid.cell_size
        base = np.floor(f).astype(np.int64)
        frac = f - base
        for corner in np.ndindex(2, 2, 2):
            c = base + np.array(corner)
            weight = np.prod(np.where(np.array(corner) == 1, frac, 1 - frac), axis=1)
            inside = np.all((c >= 0) & (c < gv.n), axis=1) & (np.asarray(areas) > 0)
            np.add.at(vol, (c[inside, 0], c[inside, 1], c[inside, 2]),
                      weight[inside, None] * values[inside])
        per_source.append(vol)
    if not per_source:
        return np.zeros((gv.n,) * 3), np.zeros((gv.n,) * 3 + (4,))
    stacked = np.stack(per_source)
    best = np.argmax(stacked[..., 0], axis=0)  # first source wins ties, as on the GPU
    chosen = np.take_along_axis(stacked, best[None, ..., None], axis=0)[0]
    return chosen[..., 0], np.concatenate([chosen[..., 1:], chosen[..., :1]], axis=-1)


def blocking(coverage) -> np.ndarray:
    """2-band blocking potential of a cell, the same in every direction: the SH projection
    of A / h^2 |n.w| evaluated anywhere is coverage / 2, clamped to [0, 1]."""
    return np.clip(0.5 * np.asarray(coverage), 0.0, 1.0)
