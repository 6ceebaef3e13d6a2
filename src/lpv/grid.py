"""Placement of a light propagation volume in the world."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Grid:
    """An n^3 grid of cubic cells of side `cell_size`; cell (i, j, k) spans
    origin + [i, i+1) x [j, j+1) x [k, k+1) cells, its centre at origin + (ijk + 0.5) h."""

    origin: tuple
    cell_size: float
    n: int

    @classmethod
    def fit(cls, lo, hi, n: int) -> Grid:
        """Cubic grid around the box [lo, hi] with one spare cell on each side, so that VPLs
        offset by half a cell along their normal still land inside."""
        lo, hi = np.asarray(lo, np.float64), np.asarray(hi, np.float64)
        extent = float(np.max(hi - lo))
        if extent <= 0.0:
            extent = 1.0
        spare = 2 if n > 4 else 0
        h = extent / (n - spare)
        origin = (lo + hi) / 2 - 0.5 * n * h
        return cls(tuple(float(x) for x in origin), h, int(n))

    def cell_of(self, p: np.ndarray) -> np.ndarray:
        """Integer cell index of world points p (..., 3); may lie outside [0, n)."""
        return np.floor((np.asarray(p) - np.asarray(self.origin)) / self.cell_size).astype(np.int64)

    def to_texture(self, p: np.ndarray) -> np.ndarray:
        """Normalised 3D-texture coordinates of world points (cell centres at (i+0.5)/n)."""
        return (np.asarray(p) - np.asarray(self.origin)) / (self.cell_size * self.n)

    def cells_around(self, lo, hi) -> tuple[tuple, tuple]:
        """The first and last cell index (each (3,), inclusive, clipped to the grid) of the
        cells within one cell of the box [lo, hi]: where propagation keeps light
        (reference.propagate `keep`). Light that leaves a scene's bounding box never comes
        back, since the box is convex and nothing outside it reflects; the LPV's light,
        which spreads as it goes, would drift back in, above all in a coarse cascade that
        spans more than the scene. One cell of margin holds the VPLs offset half a cell
        along their normals and the cells a lookup inside the box interpolates."""
        first = np.clip(self.cell_of(np.asarray(lo, np.float64) - self.cell_size), 0, self.n - 1)
        last = np.clip(self.cell_of(np.asarray(hi, np.float64) + self.cell_size), 0, self.n - 1)
        return tuple(int(x) for x in first), tuple(int(x) for x in last)
