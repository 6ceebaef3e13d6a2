"""A coarse voxel occupancy grid of a scene's surfaces, for the first-view heuristics
(scene/first_view.py): which cells hold a surface, which way the surfaces there face, how far
open space reaches along a ray. Built once per loaded file; numpy throughout."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

CELLS = 64  # cells along the scene's longest side
MAX_SPLIT = 64  # a triangle is sampled on at most a 64 x 64 barycentric lattice


@dataclass
class Occupancy:
    origin: np.ndarray  # world position of cell (0, 0, 0)'s low corner
    cell: float  # cell side [scene units]
    filled: np.ndarray  # (nx, ny, nz) bool: a surface passes through the cell
    normal: np.ndarray  # (nx, ny, nz, 3) sum of the unit face normals of those surfaces

    def index(self, points: np.ndarray) -> np.ndarray:
        return np.floor((points - self.origin) / self.cell).astype(np.int64)

    def centre(self, ijk) -> np.ndarray:
        return self.origin + (np.asarray(ijk, np.float64) + 0.5) * self.cell

    def march(self, origin, directions: np.ndarray, reach: float | None = None):
        """For rays from `origin` along unit `directions` (R, 3): the distance to the first
        filled cell (inf where a ray leaves the grid or goes past `reach` first) and that
        cell's summed normal (zero where none)."""
        shape = np.array(self.filled.shape)
        reach = reach if reach is not None else float(np.linalg.norm(shape)) * self.cell
        t = np.arange(0.5, reach / self.cell * 2 + 1) * (self.cell / 2)  # half-cell steps
        points = np.asarray(origin)[None, None, :] + directions[:, None, :] * t[None, :, None]
        ijk = self.index(points)
        inside = np.all((ijk >= 0) & (ijk < shape), axis=2)
        clipped = np.clip(ijk, 0, shape - 1)
        hit = inside & self.filled[clipped[..., 0], clipped[..., 1], clipped[..., 2]]
        # A ray that has left the grid stays out (the grid is a box): later samples miss.
        first = np.argmax(hit, axis=1)
        any_hit = hit[np.arange(len(directions)), first]
        distance = np.where(any_hit, t[first], np.inf)
        cells = clipped[np.arange(len(directions)), first]
        normals = np.where(
            any_hit[:, None], self.normal[cells[:, 0], cells[:, 1], cells[:, 2]], 0.0
        )
        return distance, normals


def world_triangles(scene) -> tuple[np.ndarray, np.ndarray]:
    """(T, 3, 3) world-space triangles of every mesh and their (T, 3) unit normals."""
    tris = []
    for m in scene.meshes:
        p = m.positions.astype(np.float64) @ m.transform[:3, :3].T + m.transform[:3, 3]
        tris.append(p[m.indices])
    tris = np.concatenate(tris)
    n = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
    length = np.linalg.norm(n, axis=1, keepdims=True)
    return tris, n / np.where(length > 0, length, 1.0)


def build(scene, cells: int = CELLS) -> Occupancy:
    """Mark every cell a triangle passes through, sampling each triangle on a barycentric
    lattice finer than half a cell (triangles grouped by lattice size, so the loop runs over
    at most MAX_SPLIT sizes, not over triangles). One empty cell pads each side."""
    lo, hi = scene.bounds()
    cell = max(float(np.max(hi - lo)), 1e-9) / cells
    origin = lo - cell
    shape = tuple(np.ceil((hi - lo) / cell).astype(int) + 2)
    filled = np.zeros(shape, bool)
    normal = np.zeros(shape + (3,))
    tris, normals = world_triangles(scene)
    edges = np.linalg.norm(tris - np.roll(tris, 1, axis=1), axis=2).max(axis=1)
    splits = np.clip(np.ceil(edges / (0.5 * cell)), 1, MAX_SPLIT).astype(int)
    grid = Occupancy(origin, cell, filled, normal)
    for k in np.unique(splits):
        a, b = np.meshgrid(np.arange(k + 1), np.arange(k + 1), indexing="ij")
        keep = a + b <= k
        bary = np.stack([a[keep], b[keep]], axis=1) / k  # (P, 2)
        group = tris[splits == k]
        corner = group[:, None, 0]
        points = (
            corner
            + bary[None, :, 0, None] * (group[:, None, 1] - corner)
            + bary[None, :, 1, None] * (group[:, None, 2] - corner)
        )
        ijk = np.clip(grid.index(points.reshape(-1, 3)), 0, np.array(shape) - 1)
        flat = np.ravel_multi_index(ijk.T, shape)
        filled.reshape(-1)[flat] = True
        n = np.repeat(normals[splits == k], bary.shape[0], axis=0)
        for c in range(3):
            normal.reshape(-1, 3)[:, c] += np.bincount(flat, weights=n[:, c], minlength=filled.size)
    return grid


def sphere_directions(count: int) -> np.ndarray:
    """`count` unit vectors spread evenly over the sphere (a Fibonacci lattice)."""
    i = np.arange(count) + 0.5
    y = 1 - 2 * i / count
    r = np.sqrt(1 - y * y)
    phi = np.pi * (3 - np.sqrt(5)) * i
    return np.stack([r * np.cos(phi), y, r * np.sin(phi)], axis=1)
