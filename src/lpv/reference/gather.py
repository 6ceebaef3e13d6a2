"""The gathered light volume in numpy (--gi gathered): every cell gathers the light that
reaches its centre from a hierarchy of VPL clusters. docs/gathered_volume.md derives it.

A map (an RSM, or the camera's patches lit by lamps) of flux, normal (w: patch area) and
position (w: 1 where valid) becomes three levels of records: level 0 joins LEAF x LEAF
texels, level 1 FAN1 x FAN1 level-0 records, level 2 FAN2 x FAN2 level-1 records. A record
is a diffuse patch: flux-weighted centroid p, unit mean normal n, flux Phi [W] (RGB), area
A [m^2] and radius r (a sphere about p that holds its patches). Records are stored in
block order, so that the children of record i are records [i F^2, (i + 1) F^2) of the level
below: the GPU walks the tree with no pointers.

A cell of side h at x reads a record at distance d along w = (x - p) / d as the beam of
irradiance E = Phi max(0, n.w) / (pi (max(d^2, K h^2) + A / pi)), stored as intensity
h^2 E Y(w) [W/sr] (shade.glsl reads E back as <I, lobe(-n)> / h^2). K h^2 is the mean of
1/d^2 over a cube of side h about its centre (K = 0.1303): no spike next to a VPL. A record
opens into its children where it looks large from the cell, r / max(d, h) over OPEN_FROM,
fully from OPEN_TO on, blended in between so that nothing jumps as the scene moves.
"""

from __future__ import annotations

import math

import numpy as np

from .. import sh
from ..grid import Grid
from .geometry import crossing, geometry_grid
from .lookup import sample

LEAF, FAN1, FAN2 = 2, 4, 4
K_CELL = 0.1303  # the mean of 1/d^2 over a unit cube about its centre is 1 / K_CELL
OPEN_FROM, OPEN_TO = 0.5, 1.0
VIS_SAMPLES = 4  # the most geometry-volume samples between a cell and a top record
VIS_MARGIN = 1.0  # cells left out at either end of that segment


def level_shapes(width: int, height: int) -> list[tuple[int, int]]:
    """(columns, rows) of level 2, 1 and 0 blocks for a width x height map; every level's
    shape is the one above times its fan-out, so edge blocks may hold no texels."""
    top = (math.ceil(width / (LEAF * FAN1 * FAN2)), math.ceil(height / (LEAF * FAN1 * FAN2)))
    return [top, (top[0] * FAN2, top[1] * FAN2), (top[0] * FAN2 * FAN1, top[1] * FAN2 * FAN1)]


def leaf_index(y: np.ndarray, x: np.ndarray, top_columns: int) -> np.ndarray:
    """Storage index of the level-0 record in row y, column x of its level: records are
    grouped by their level-1 parent, and level-1 records by their level-2 parent, which
    are row-major with `top_columns` per row."""
    y1, x1 = y // FAN1, x // FAN1
    top = (y1 // FAN2) * top_columns + x1 // FAN2
    middle = top * FAN2 * FAN2 + (y1 % FAN2) * FAN2 + x1 % FAN2
    return middle * FAN1 * FAN1 + (y % FAN1) * FAN1 + x % FAN1


def _join(position, normal, flux, area, radius, groups):
    """Records from their members: `groups` (R, M) indexes (P,) members, -1 for none."""
    valid = groups >= 0
    g = np.where(valid, groups, 0)
    phi = np.where(valid[..., None], flux[g], 0.0)  # (R, M, 3)
    a = np.where(valid, area[g], 0.0)
    weight = phi.sum(-1)  # flux, all colours
    total = weight.sum(1)
    ok = total > 0
    safe = np.where(ok, total, 1.0)[:, None]
    p = np.einsum("rm,rmk->rk", weight, position[g]) / safe
    n_sum = np.einsum("rm,rmk->rk", weight, normal[g])
    n_len = np.linalg.norm(n_sum, axis=1)
    ok &= n_len > 0
    n = n_sum / np.where(n_len > 0, n_len, 1.0)[:, None]
    reach = np.linalg.norm(position[g] - p[:, None], axis=-1) + radius[g]
    r = np.max(np.where(valid & (weight > 0), reach, 0.0), axis=1)
    return (
        np.where(ok[:, None], p, 0.0),
        np.where(ok[:, None], n, 0.0),
        np.where(ok[:, None], phi.sum(1), 0.0),
        np.where(ok, a.sum(1), 0.0),
        np.where(ok, r, 0.0),
    )


def build_levels(flux, normal, position) -> list[dict]:
    """The three levels of records, top (level 2) first, of one map: flux (H, W, 3),
    normal (H, W, 4) with the area in w, position (H, W, 4) with w 1 where valid; rows in
    the order the GPU stores them (row 0 first). Each level is a dict of arrays in storage
    order: position (R, 3), normal (R, 3), flux (R, 3), area (R,), radius (R,)."""
    h, w = np.shape(flux)[:2]
    flux = np.asarray(flux, np.float64)
    valid = np.asarray(position)[..., 3] > 0
    texel = {
        "position": np.asarray(position, np.float64)[..., :3].reshape(-1, 3),
        "normal": np.asarray(normal, np.float64)[..., :3].reshape(-1, 3),
        "flux": np.where(valid[..., None], flux, 0.0).reshape(-1, 3),
        "area": np.where(valid, np.asarray(normal, np.float64)[..., 3], 0.0).reshape(-1),
    }
    texel["radius"] = np.sqrt(texel["area"] / math.pi)
    shapes = level_shapes(w, h)
    # Level 0: LEAF x LEAF texels each, in block order.
    cols, rows = shapes[2]
    y, x = np.mgrid[0 : rows * LEAF, 0 : cols * LEAF]
    inside = (y < h) & (x < w)
    owner = leaf_index(y // LEAF, x // LEAF, shapes[0][0])
    members = np.full((cols * rows, LEAF * LEAF), -1)
    slot = (y % LEAF) * LEAF + x % LEAF
    members[owner[inside], slot[inside]] = (y * w + x)[inside]
    levels = [
        dict(
            zip(
                ("position", "normal", "flux", "area", "radius"),
                _join(**_fields(texel), groups=members),
            )
        )
    ]
    for fan, parent_shape in ((FAN1, shapes[1]), (FAN2, shapes[0])):
        child = levels[0]
        count = parent_shape[0] * parent_shape[1]
        groups = np.arange(count * fan * fan).reshape(count, fan * fan)
        levels.insert(
            0,
            dict(
                zip(
                    ("position", "normal", "flux", "area", "radius"),
                    _join(**_fields(child), groups=groups),
                )
            ),
        )
    return levels


def _fields(level: dict) -> dict:
    return {k: level[k] for k in ("position", "normal", "flux", "area", "radius")}


def _beam(level: dict, idx: np.ndarray, points: np.ndarray, h: float):
    """(C, R, 3) irradiance E of records idx (C, R) at cells points (C, 3), and their unit
    directions w (C, R, 3) from the record to the cell."""
    v = points[:, None, :] - level["position"][idx]
    d2 = np.sum(v * v, -1)
    w = v / np.sqrt(np.maximum(d2, 1e-30))[..., None]
    cos = np.maximum(0.0, np.sum(level["normal"][idx] * w, -1))
    e = (
        level["flux"][idx]
        * (cos / (math.pi * (np.maximum(d2, K_CELL * h * h) + level["area"][idx] / math.pi)))[
            ..., None
        ]
    )
    return e, w, np.sqrt(d2)


def _openness(level: dict, idx: np.ndarray, dist: np.ndarray, h: float) -> np.ndarray:
    size = level["radius"][idx] / np.maximum(dist, h)
    return np.clip((size - OPEN_FROM) / (OPEN_TO - OPEN_FROM), 0.0, 1.0)


def transmittance(grid: Grid, points, level: dict, idx, occluders) -> np.ndarray:
    """(C, R): the share of the light of records idx (C, R) that reaches cell centres
    points (C, 3) through the geometry volumes: occluders = (the axis shares of `grid`'s
    geometry volume, those of the coarsest cascade's, the coarsest grid), each
    (n+1)^3 x 3 (geometry.inject_geometry). At most VIS_SAMPLES samples a cell apart
    between VIS_MARGIN cells from the cell centre and as far from the record's sphere;
    each lets 1 - crossing() through per geometry cell its step spans; a sample inside
    `grid` reads its volume, one beyond it the coarsest's."""
    own, coarse, coarse_grid = occluders
    h = grid.cell_size
    v = level["position"][idx] - points[:, None, :]
    d = np.linalg.norm(v, axis=-1)
    w = v / np.maximum(d, 1e-30)[..., None]
    start, stop = VIS_MARGIN * h, d - level["radius"][idx] - VIS_MARGIN * h
    samples = np.clip(np.ceil((stop - start) / h), 1, VIS_SAMPLES)
    dt = (stop - start) / samples
    t = np.ones(d.shape)
    for k in range(VIS_SAMPLES):
        active = (k < samples) & (stop > start)
        q = points[:, None, :] + (start + (k + 0.5) * dt)[..., None] * w
        cells = (q - np.asarray(grid.origin)) / h
        inside = np.all((cells >= 0) & (cells <= grid.n), axis=-1)
        axes = np.where(
            inside[..., None],
            sample(own, geometry_grid(grid), q.reshape(-1, 3)).reshape(q.shape),
            sample(coarse, geometry_grid(coarse_grid), q.reshape(-1, 3)).reshape(q.shape),
        )
        cell = np.where(inside, h, coarse_grid.cell_size)
        through = np.maximum(1.0 - crossing(axes, w), 0.0) ** (dt / cell)
        t = np.where(active, t * through, t)
    return t


def gather(grid: Grid, maps: list[list[dict]], occluders=None, bands: int = 2) -> np.ndarray:
    """The volume (n, n, n, 3, bands^2) [W/sr] that every cell centre of `grid` gathers
    from the records of `maps` (build_levels of each); with `occluders` (transmittance()'s)
    each top record's light, and its descendants', through the geometry volumes."""
    n = grid.n
    cells = np.stack(np.meshgrid(*(np.arange(n),) * 3, indexing="ij"), -1).reshape(-1, 3)
    basis = sh.basis if bands == 2 else sh.basis3
    return gather_cells(grid, cells, maps, occluders, basis).reshape((n, n, n, 3, bands**2))


def gather_cells(grid: Grid, cells, maps, occluders=None, basis=sh.basis) -> np.ndarray:
    """gather() for the cells (C, 3) of `grid` (integer indices) alone: (C, 3, K), K the
    coefficients of `basis` (sh.basis: 4, sh.basis3: 9)."""
    h = grid.cell_size
    points = np.asarray(grid.origin) + (np.asarray(cells) + 0.5) * h
    volume = np.zeros((len(points), 3, basis(np.zeros((1, 3))).shape[-1]))

    def add(level, nodes, weight):
        e, w, _ = _beam(level, nodes, points, h)
        volume[:] += h * h * np.einsum("cr,crk,crs->cks", weight, e, basis(w))

    for top, middle, leaves in maps:
        nodes2 = np.broadcast_to(np.arange(len(top["area"])), (len(points), len(top["area"])))
        _, _, d2 = _beam(top, nodes2, points, h)
        s2 = _openness(top, nodes2, d2, h) * (top["area"][nodes2] > 0)
        seen = (
            np.ones(nodes2.shape)
            if occluders is None
            else transmittance(grid, points, top, nodes2, occluders)
        )
        add(top, nodes2, (1.0 - s2) * (top["area"][nodes2] > 0) * seen)
        nodes1 = (nodes2[..., None] * FAN2**2 + np.arange(FAN2**2)).reshape(len(points), -1)
        w1 = np.repeat(s2 * seen, FAN2**2, axis=1)
        _, _, d1 = _beam(middle, nodes1, points, h)
        s1 = _openness(middle, nodes1, d1, h) * (middle["area"][nodes1] > 0)
        add(middle, nodes1, w1 * (1.0 - s1) * (middle["area"][nodes1] > 0))
        nodes0 = (nodes1[..., None] * FAN1**2 + np.arange(FAN1**2)).reshape(len(points), -1)
        w0 = np.repeat(w1 * s1, FAN1**2, axis=1) * (leaves["area"][nodes0] > 0)
        add(leaves, nodes0, w0)
    return volume
