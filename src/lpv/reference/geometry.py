"""The geometry volume: how much of each cell surfels cover, shared out over the axes by
their normals (their blocking potential in any direction, see blocking()), and their mean
albedo."""

from __future__ import annotations

import numpy as np

from ..grid import Grid


def geometry_grid(grid: Grid) -> Grid:
    """Where the geometry volume lies: n + 1 cells per side, centred on `grid`'s corners."""
    h = grid.cell_size
    return Grid(tuple(np.asarray(grid.origin) - 0.5 * h), h, grid.n + 1)


def _splat(grid: Grid, positions, values, areas) -> np.ndarray:
    """(n+1, n+1, n+1, V): values (S, V) of surfels at positions (S, 3) shared out to the 8
    geometry cells around each with trilinear weights (cells centred on `grid`'s corners);
    surfels of no area are left out."""
    gv = geometry_grid(grid)
    vol = np.zeros((gv.n,) * 3 + (np.shape(values)[1],))
    # Position in geometry cells, whose centres lie at integers (grid's corners).
    f = (np.asarray(positions, np.float64) - np.asarray(grid.origin)) / grid.cell_size
    base = np.floor(f).astype(np.int64)
    frac = f - base
    for corner in np.ndindex(2, 2, 2):
        c = base + np.array(corner)
        weight = np.prod(np.where(np.array(corner) == 1, frac, 1 - frac), axis=1)
        inside = np.all((c >= 0) & (c < gv.n), axis=1) & (np.asarray(areas) > 0)
        np.add.at(
            vol, (c[inside, 0], c[inside, 1], c[inside, 2]), weight[inside, None] * values[inside]
        )
    return vol


def sided_geometry(grid: Grid, positions, normals, areas, albedos, sides: bool = True):
    """inject_geometry() for the surfels of the scene's triangles (GeometryPass.voxelize),
    whose normals point to the surfaces' front sides: per axis k, the shares of the faces
    towards +k and those towards -k are summed apart and, with `sides` (geometry.py SIDES),
    the larger kept (else both added). A closed solid thinner than a cell has its front
    and back faces in the same cells, and a ray through it crosses both, yet it is stopped
    once: counted once (docs/geometry_volume.md, "Two sides"). The albedo volume holds
    every face."""
    normals = np.asarray(normals, np.float64)
    normals = normals / np.linalg.norm(normals, axis=1, keepdims=True)
    coverage = np.minimum(np.asarray(areas, np.float64) / grid.cell_size**2, 1.0)[:, None]
    shares = coverage * normals**2
    ahead = np.where(normals >= 0, shares, 0.0)
    values = np.concatenate([ahead, shares - ahead, coverage * np.asarray(albedos)], 1)
    vol = _splat(grid, positions, values, areas)
    axes = np.maximum(vol[..., :3], vol[..., 3:6]) if sides else vol[..., :3] + vol[..., 3:6]
    return axes, np.concatenate([vol[..., 6:], (vol[..., :6]).sum(-1, keepdims=True)], -1)


def inject_geometry(grid: Grid, sources) -> tuple[np.ndarray, np.ndarray]:
    """The occluders' axis shares (n+1, n+1, n+1, 3) [x, y, z, axis] and the albedo volume
    (n+1, n+1, n+1, 4): (sum of coverage * albedo, sum of coverage), from surfel sources,
    each (positions (S, 3), normals (S, 3), areas (S,) [m^2], albedos (S, 3)).

    A surfel of area A covers c = A / h^2 (capped at 1) of a cell's cross-section, shared
    out to the 8 cells around it with trilinear weights (cells centred on `grid`'s
    corners), and along each axis k it adds c n_k^2 (the shares add up to c), from which
    blocking() evaluates how much it stops light travelling in any direction. Per cell, the
    source that saw more coverage is kept, so that a surface seen by both the light and the
    camera counts once."""
    per_source = []
    for positions, normals, areas, albedos in sources:
        normals = np.asarray(normals, np.float64)
        n2 = normals**2 / np.sum(normals**2, axis=1, keepdims=True)
        coverage = np.minimum(np.asarray(areas, np.float64) / grid.cell_size**2, 1.0)
        values = np.concatenate(
            [coverage[:, None] * n2, coverage[:, None] * np.asarray(albedos, np.float64)], 1
        )
        per_source.append(_splat(grid, positions, values, areas))
    if not per_source:
        m = grid.n + 1
        return np.zeros((m,) * 3 + (3,)), np.zeros((m,) * 3 + (4,))
    stacked = np.stack(per_source)
    coverage = stacked[..., :3].sum(-1)
    best = np.argmax(coverage, axis=0)  # first source wins ties, as on the GPU
    chosen = np.take_along_axis(stacked, best[None, ..., None], axis=0)[0]
    total = chosen[..., :3].sum(-1, keepdims=True)
    return chosen[..., :3], np.concatenate([chosen[..., 3:], total], axis=-1)


def blocking(axes, w) -> np.ndarray:
    """Blocking potential, in [0, 1], for light travelling along unit w (3,) of occluders
    whose coverage's axis shares are `axes` (..., 3). The surfels block sum c |n.w|: its
    2-band projection is c / 2 whatever w (|x| is even), to bands 0 and 2 it is
    3/16 c + 15/16 sum c (n.w)^2, with sum c (n.w)^2 taken as sum_k w_k^2 axes_k (the
    diagonal of sum c n n^T; exact along the axes). The larger of the two is used: the
    second for light crossing a surface, the first keeps grazing light blocked as in 2
    bands (gpu/shaders/geometry_volume.glsl has the reasons and the measurements)."""
    axes = np.asarray(axes, np.float64)
    w2 = np.asarray(w, np.float64) ** 2
    c = axes.sum(-1)
    return np.clip(np.maximum(0.5 * c, 3 / 16 * c + 15 / 16 * (axes @ w2)), 0.0, 1.0)


def face_blocking(axes, w, axis: int) -> np.ndarray:
    """blocking() of light that crosses a face across `axis` (normal e_axis) along w: at
    least the coverage's share along that axis. Occluders facing the face lie across it and
    cover it, so they stop all light that crosses it, whatever its direction; blocking()
    alone, which weighs a surfel by |n.w|, lets a wall across the face pass 1/16 of the
    light of a side face (w 27 degrees off the axis: 3/16 + 15/16 0.8 = 0.9375). For the
    front face (w = e_axis) blocking() is already at least that share."""
    axes = np.asarray(axes, np.float64)
    return np.maximum(blocking(axes, w), np.minimum(axes[..., axis], 1.0))


def crossing(axes, w) -> np.ndarray:
    """The part of blocking() that meets the surfels face on, bands 0 and 2 alone: what
    is reflected (bounces > 1); never more than blocking()."""
    axes = np.asarray(axes, np.float64)
    w2 = np.asarray(w, np.float64) ** 2
    return np.clip(3 / 16 * axes.sum(-1) + 15 / 16 * np.sum(axes * w2, -1), 0.0, 1.0)
