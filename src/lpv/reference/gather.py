"""The gathered light volume in numpy (--gi gathered): every cell gathers the light that
reaches its centre from a hierarchy of VPL clusters. docs/gathered_volume.md derives it.

A map (an RSM, or the camera's patches lit by lamps) of flux, normal (w: patch area) and
position (w: 1 where valid) becomes LEVELS levels of records: level 0 (the leaves) joins
LEAF x LEAF texels, every level above FAN x FAN records of the one below. A record is a
diffuse patch: flux-weighted centroid p, unit mean normal n, flux Phi [W] (RGB), the
flux-weighted mean area A [m^2] of its texels and radius r (a sphere about p that holds
its patches). Records are stored in block order, so that the children of record i are
records [i F^2, (i + 1) F^2) of the level below: the GPU walks the tree with no pointers.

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
from .lookup import irradiance, sample

# Leaves of 2 x 2 texels, 4 x 4 of a level to a record of the next, tops of 32 x 32 texels.
# LEVELS is at most 5 (gather_volume.glsl nests a loop per level). A quadtree (2, 2, 5)
# reads 0.62x the records but costs the same and is less accurate (docs/gathered_volume.md).
LEAF, FAN, LEVELS = 2, 4, 3
SPAN = LEAF * FAN ** (LEVELS - 1)  # texels per side of a top record
K_CELL = 0.1303  # the mean of 1/d^2 over a unit cube about its centre is 1 / K_CELL
OPEN_FROM, OPEN_TO = 0.5, 1.0
# Visibility between a cell and a top record (transmittance()): by the planes of geometry
# cells the segment crosses (VIS_PLANES, the default: they keep the light out of `leak`'s
# dark room), or by samples along it. A middle record (one level below the top) has its
# own by MIDDLE_SAMPLES samples (0: its top's, which on planes left cornell 19% worse,
# blocked as a whole where a top spans a box and the floor; docs/gathered_volume.md,
# "Near surfaces" and "Middle records' own visibility").
VIS_PLANES = True
VIS_SAMPLES = 4  # the most geometry-volume samples between a cell and a top record
MIDDLE_SAMPLES = 1
VIS_MARGIN = 1.0  # cells left out at the cell's end of that segment (and by samples the other)
VIS_REACH = 0.25  # by samples, it stops this many record radii (and VIS_MARGIN cells) short
VIS_END = 0.5  # by planes, the segment stops this many cells short of the record
VIS_SPLIT = 1e-3  # cells: past where the segment leaves the cascade, its planes still count
# By planes, the segment ends this many record radii out from the record's centroid along
# its normal: a record over a convex edge (a box's top and the floor beside it) has its
# centroid inside the solid, up to 0.45 r deep for a right angle with equal faces
# (docs/gathered_volume.md, "Near surfaces").
VIS_LIFT = 0.5


def level_shapes(width: int, height: int) -> list[tuple[int, int]]:
    """(columns, rows) of the blocks of every level, top first, for a width x height map;
    every level's shape is the one above times FAN, so edge blocks may hold no texels."""
    top = (math.ceil(width / SPAN), math.ceil(height / SPAN))
    return [(top[0] * FAN**k, top[1] * FAN**k) for k in range(LEVELS)]


def record_index(y: np.ndarray, x: np.ndarray, top_columns: int, depth: int) -> np.ndarray:
    """Storage index of the record in row y, column x of the level `depth` below the top
    (0: the top, LEVELS - 1: the leaves): the tops are row-major with `top_columns` per row,
    and each record's FAN x FAN children follow one another, row-major."""
    scale = FAN**depth
    index = (y // scale) * top_columns + x // scale
    for k in range(depth - 1, -1, -1):
        index = index * FAN * FAN + ((y // FAN**k) % FAN) * FAN + (x // FAN**k) % FAN
    return index


def leaf_index(y: np.ndarray, x: np.ndarray, top_columns: int) -> np.ndarray:
    """Storage index of the leaf in row y, column x of level 0."""
    return record_index(y, x, top_columns, LEVELS - 1)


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
        np.where(ok, np.einsum("rm,rm->r", weight, a) / safe[:, 0], 0.0),
        np.where(ok, r, 0.0),
    )


def build_levels(flux, normal, position) -> list[dict]:
    """The LEVELS levels of records, top first, of one map: flux (H, W, 3), normal (H, W, 4)
    with the area in w, position (H, W, 4) with w 1 where valid; rows in the order the GPU
    stores them (row 0 first). Each level is a dict of arrays in storage order: position
    (R, 3), normal (R, 3), flux (R, 3), area (R,: the flux-weighted mean of its texels'),
    radius (R,)."""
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
    # The leaves: LEAF x LEAF texels each, in block order.
    cols, rows = shapes[-1]
    y, x = np.mgrid[0 : rows * LEAF, 0 : cols * LEAF]
    inside = (y < h) & (x < w)
    owner = leaf_index(y // LEAF, x // LEAF, shapes[0][0])
    members = np.full((cols * rows, LEAF * LEAF), -1)
    slot = (y % LEAF) * LEAF + x % LEAF
    members[owner[inside], slot[inside]] = (y * w + x)[inside]
    levels = [_record_level(texel, members)]
    for parent_shape in shapes[-2::-1]:
        count = parent_shape[0] * parent_shape[1]
        groups = np.arange(count * FAN * FAN).reshape(count, FAN * FAN)
        levels.insert(0, _record_level(levels[0], groups))
    return levels


def _record_level(members: dict, groups: np.ndarray) -> dict:
    """A level of records joined from `members` (a level or the texels) by `groups`."""
    fields = ("position", "normal", "flux", "area", "radius")
    return dict(zip(fields, _join(**_fields(members), groups=groups)))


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


def occupied_planes(axes) -> np.ndarray:
    """(3, m) bool: per axis k, the planes of geometry cells (those whose k index is j) of
    an m^3 volume of axis shares (m, m, m, 3) [x, y, z] with a share along k anywhere
    (gather_planes.glsl): the only ones that transmittance() reads."""
    held = np.asarray(axes) > 0
    return np.stack([held[..., k].any(axis=tuple(a for a in range(3) if a != k)) for k in range(3)])


def _near_record(q, p, r, cell) -> np.ndarray:
    """How much of the record's own plane (centre p, radius r) a visibility read at q, in a
    lattice of cells `cell`, leaves out: all within r + one cell of p, none from one cell
    further, linear between (so that nothing jumps as records move)."""
    return np.clip(2.0 - (np.linalg.norm(q - p, axis=-1) - r) / cell, 0.0, 1.0)


def _across(k, ga, gb, active, volume, held, lattice: Grid, p, r, rn) -> np.ndarray:
    """(C, R): what the planes `held` (occupied_planes() of `volume`, the axis shares of
    `lattice`'s geometry volume) across axis k let through along the segments from ga to
    gb (C, R, 3), in its cells, where `active`: 1 - the largest share a_k among the planes
    crossed (transmittance_planes())."""
    lo, hi = np.minimum(ga[..., k], gb[..., k]), np.maximum(ga[..., k], gb[..., k])
    t = np.ones(lo.shape)
    for plane in np.flatnonzero(held[k]):
        crossed = active & (lo < plane) & (plane < hi)
        if not np.any(crossed):
            continue
        s = (plane - ga[..., k]) / np.where(crossed, gb[..., k] - ga[..., k], 1.0)
        g = ga + s[..., None] * (gb - ga)
        g[..., k] = plane  # exactly on it
        q = np.asarray(lattice.origin) + g * lattice.cell_size
        share = sample(volume, geometry_grid(lattice), q.reshape(-1, 3))[:, k].reshape(lo.shape)
        near = _near_record(q, p, r, lattice.cell_size)
        front = (q[..., k] - p[..., k]) * rn[..., k] >= 0
        share = np.where(front, share * (1.0 - near * rn[..., k] ** 2), share)
        t = np.where(crossed, np.minimum(t, np.maximum(1.0 - share, 0.0)), t)
    return t


def transmittance_planes(grid: Grid, points, level: dict, idx, occluders) -> np.ndarray:
    """transmittance() by planes (VIS_PLANES on). (C, R): the share of the light of records
    idx (C, R) that reaches cell centres points (C, 3) through the geometry volumes:
    occluders as transmittance_samples() takes them.

    The occluders are taken to lie on the planes of geometry cells. The segment runs from
    VIS_MARGIN cells off the cell centre to VIS_END cells short of the record's centroid
    moved VIS_LIFT r out along its normal n (radius r: a record over a convex edge has its
    centroid inside the solid). Per axis k, of the planes it crosses that hold occluders
    along k (occupied_planes()), the one with the largest share a_k, read (bilinearly)
    where it is crossed, lets 1 - a_k through, and the axes multiply: a wall on a plane
    stops what crosses it, however obliquely, where samples along the segment through its
    two-cell trilinear profile let a quarter or more by; and the planes along one axis
    that a segment crosses mostly hold one surface (a tilted face spread over several, a
    solid's two faces, a splat over two planes), which multiplying them as layers counted
    again and again. Up to VIS_SPLIT cells past where the segment leaves `grid` the
    crossings are with its planes, beyond with the coarsest's. Within r + one of their
    cells of the record, crossings in front of it (along k, on its normal's side) leave out
    the share of its own plane (n_k^2 of a_k: its own surface), less of it over the next
    cell; behind it they do not, so that a record beside a wall does not see through it
    (docs/gathered_volume.md, "The leak through thin walls", "Near surfaces")."""
    own, coarse, coarse_grid = occluders
    h, n = grid.cell_size, grid.n
    p, r, rn = level["position"][idx], level["radius"][idx], level["normal"][idx]
    x = np.asarray(points, np.float64)[:, None, :]
    v = p + VIS_LIFT * r[..., None] * rn - x
    d = np.linalg.norm(v, axis=-1)
    w = v / np.maximum(d, 1e-30)[..., None]
    start, stop = VIS_MARGIN * h, d - VIS_END * h
    gx = (x - np.asarray(grid.origin)) / h
    safe = np.where(w == 0, 1.0, w)
    exits = np.where(w == 0, np.inf, (np.where(w > 0, n, 0.0) - gx) / safe)
    leave = h * (np.min(exits, axis=-1) + VIS_SPLIT)
    mid = np.minimum(stop, leave)
    axes = np.ones(d.shape + (3,))
    for volume, lattice, a, b in (
        (own, grid, start, mid),
        (coarse, coarse_grid, np.maximum(leave, start), stop),
    ):
        active = b > a
        o, cell = np.asarray(lattice.origin), lattice.cell_size
        ga = (x + np.asarray(a)[..., None] * w - o) / cell
        gb = (x + np.asarray(b)[..., None] * w - o) / cell
        held = occupied_planes(volume)
        for k in range(3):
            axes[..., k] = np.minimum(
                axes[..., k], _across(k, ga, gb, active, volume, held, lattice, p, r, rn)
            )
    return np.prod(axes, axis=-1)


def transmittance_samples(
    grid: Grid, points, level: dict, idx, occluders, most: int = VIS_SAMPLES
) -> np.ndarray:
    """transmittance() by samples (VIS_PLANES off; the middle records' own, and the later
    bounces'). (C, R): the share of the light of records idx (C, R) that reaches cell
    centres points (C, 3) through the geometry volumes: occluders = (the axis shares of `grid`'s
    geometry volume, those of the coarsest cascade's, the coarsest grid), each
    (n+1)^3 x 3 (geometry.inject_geometry). At most `most` samples a cell apart, from
    VIS_MARGIN cells off the cell centre to VIS_REACH r + VIS_MARGIN cells short of the
    record (radius r; a whole radius short, `leak`'s largest record held the wall it lit
    through); each lets 1 - crossing() through per geometry cell its step spans. Samples
    within r + one of their cells of the record leave out the share of the occluders in
    the record's own plane (n^2 of each axis share, n its normal: its own surface), less
    of it over the next cell. A sample inside `grid` reads its volume, one beyond it the
    coarsest's (docs/gathered_volume.md, "The leak through thin walls")."""
    own, coarse, coarse_grid = occluders
    h = grid.cell_size
    p, r = level["position"][idx], level["radius"][idx]
    own_plane = level["normal"][idx] ** 2  # (C, R, 3): the record's own plane's shares
    v = p - points[:, None, :]
    d = np.linalg.norm(v, axis=-1)
    w = v / np.maximum(d, 1e-30)[..., None]
    start, stop = VIS_MARGIN * h, d - VIS_REACH * r - VIS_MARGIN * h
    samples = np.clip(np.ceil((stop - start) / h), 1, most)
    dt = (stop - start) / samples
    t = np.ones(d.shape)
    for k in range(most):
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
        near = _near_record(q, p, r, cell)
        axes = axes * (1.0 - near[..., None] * own_plane)
        through = np.maximum(1.0 - crossing(axes, w), 0.0) ** (dt / cell)
        t = np.where(active, t * through, t)
    return t


def transmittance(grid: Grid, points, level: dict, idx, occluders, planes=None) -> np.ndarray:
    """(C, R): the share of the light of records idx (C, R) that reaches cell centres points
    (C, 3) through the geometry volumes, by transmittance_planes() with `planes` (default
    VIS_PLANES), else by transmittance_samples()."""
    planes = VIS_PLANES if planes is None else planes
    model = transmittance_planes if planes else transmittance_samples
    return model(grid, points, level, idx, occluders)


def gather(
    grid: Grid, trees: list[list[dict]], occluders=None, bands: int = 2, surfaces: bool = True
) -> np.ndarray:
    """The volume (n, n, n, 3, bands^2) [W/sr] that every cell centre of `grid` gathers
    from the record trees `trees` (build_levels() of each map); with `occluders`
    (transmittance()'s) each top record's light, and its descendants', through the
    geometry volumes. `surfaces`: the trees' records are surface patches (RSMs); False for
    the emitter cells of later bounces, which take visibility by samples, the top records'
    alone (docs/gathered_volume.md, "Middle records' own visibility")."""
    n = grid.n
    cells = np.stack(np.meshgrid(*(np.arange(n),) * 3, indexing="ij"), -1).reshape(-1, 3)
    basis = sh.basis if bands == 2 else sh.basis3
    volume = gather_cells(grid, cells, trees, occluders, basis, surfaces)
    return volume.reshape((n, n, n, 3, bands**2))


def gather_cells(
    grid: Grid, cells, trees, occluders=None, basis=sh.basis, surfaces: bool = True
) -> np.ndarray:
    """gather() for the cells (C, 3) of `grid` (integer indices) alone: (C, 3, K), K the
    coefficients of `basis` (sh.basis: 4, sh.basis3: 9)."""
    planes, middle = (VIS_PLANES, MIDDLE_SAMPLES) if surfaces else (False, 0)
    h = grid.cell_size
    points = np.asarray(grid.origin) + (np.asarray(cells) + 0.5) * h
    volume = np.zeros((len(points), 3, basis(np.zeros((1, 3))).shape[-1]))

    def add(level, nodes, weight):
        e, w, _ = _beam(level, nodes, points, h)
        volume[:] += h * h * np.einsum("cr,crk,crs->cks", weight, e, basis(w))

    for levels in trees:
        top = levels[0]
        nodes = np.broadcast_to(np.arange(len(top["area"])), (len(points), len(top["area"])))
        # share: the openings of a record's ancestors; seen: its top's transmittance (with
        # MIDDLE_SAMPLES, its depth-1 ancestor's own)
        share = np.ones(nodes.shape)
        seen = (
            share
            if occluders is None
            else transmittance(grid, points, top, nodes, occluders, planes)
        )
        for depth, level in enumerate(levels):
            held = level["area"][nodes] > 0
            if depth == 1 and middle > 0 and occluders is not None:
                seen = transmittance_samples(grid, points, level, nodes, occluders, middle)
            if depth == len(levels) - 1:  # the leaves stay closed
                add(level, nodes, share * seen * held)
                break
            _, _, dist = _beam(level, nodes, points, h)
            opening = _openness(level, nodes, dist, h) * held
            add(level, nodes, share * seen * (1.0 - opening) * held)
            nodes = (nodes[..., None] * FAN**2 + np.arange(FAN**2)).reshape(len(points), -1)
            share = np.repeat(share * opening, FAN**2, axis=1)
            seen = np.repeat(seen, FAN**2, axis=1)
    return volume


# Second and later bounces (docs/gathered_volume.md, "Second and later bounces"): every
# cell of a geometry volume with surfaces in it becomes a diffuse emitter of what they
# reflect of the bounce before, laid out as a map whose record tree is spatially compact:
# a leaf holds 2 x 2 x 1 cells, a record of 8 x 8 texels a 4^3 block, a top record 16 such
# blocks, consecutive in Morton order.
BLOCK = 4  # cells per side of the blocks that records of 8 x 8 texels hold


def _spread(v: np.ndarray, every: int, bits: int) -> np.ndarray:
    """Bit i of v moved to bit every * i (Morton interleaving)."""
    out = np.zeros_like(v)
    for i in range(bits):
        out |= ((v >> i) & 1) << (every * i)
    return out


def emitter_layout(n: int) -> np.ndarray:
    """(H, W) int: the geometry cell (index (z m + y) m + x, m = n + 1) at each texel of
    the emitter map of an n^3 light volume, -1 where none. The tree's records of 8 x 8
    texels hold BLOCK^3 cells each, texel (u, v) of one at 3D Morton code = its 2D Morton
    code; the blocks go in 3D Morton order in the order the tree stores those records."""
    m = n + 1
    side = math.ceil(m / BLOCK)
    b = np.stack(np.meshgrid(*(np.arange(side),) * 3, indexing="ij"), -1).reshape(-1, 3)
    bits = max(1, math.ceil(math.log2(side)))
    code = sum(_spread(b[:, k], 3, bits) << k for k in range(3))
    blocks = b[np.argsort(code, kind="stable")]
    texels = 8  # per side of a block: 2D Morton codes of 3 bits per axis
    depth = round(math.log(SPAN / texels, FAN))  # the level of 8 x 8 texel records
    assert LEAF * FAN ** (LEVELS - 1 - depth) == texels, "the tree has no 8 x 8 level"
    per_top = (SPAN // texels) ** 2
    tops = math.ceil(len(blocks) / per_top)
    cols = math.ceil(math.sqrt(tops))
    rows = math.ceil(tops / cols)
    v, u = np.mgrid[0 : rows * SPAN, 0 : cols * SPAN]
    block = record_index(v // texels, u // texels, cols, depth)
    ok = block < len(blocks)
    code2 = _spread(u % texels, 2, 3) | (_spread(v % texels, 2, 3) << 1)
    offset = np.stack([(code2 >> k) & 1 | ((code2 >> (k + 3)) & 1) << 1 for k in range(3)], -1)
    cell = blocks[np.where(ok, block, 0)] * BLOCK + offset
    inside = ok & np.all(cell < m, axis=-1)
    index = (cell[..., 2] * m + cell[..., 1]) * m + cell[..., 0]
    return np.where(inside, index, -1)


def emitter_normals(volume: np.ndarray, grid: Grid, points, axes) -> np.ndarray:
    """(P, 3) unit normals of the surfaces at points (P, 3) whose coverage's axis shares
    are `axes` (P, 3): |n_k| = sqrt(axes_k / coverage), each turned to the side along its
    axis from which `volume` (the bounce before) brings more light (all colours), + on a
    tie. The geometry volume keeps no sides: the lit one is the one that reflects."""
    axes = np.asarray(axes, np.float64)
    total = axes.sum(-1, keepdims=True)
    size = np.sqrt(axes / np.where(total > 0, total, 1.0))
    light = sample(volume, grid, points).sum(1)  # (P, 4): every colour
    eye = np.eye(3)
    ahead = np.stack(
        [light @ sh.cosine_lobe(-eye[k]) - light @ sh.cosine_lobe(eye[k]) for k in range(3)], -1
    )
    return np.where(ahead >= 0, size, -size)


def emitters(
    grid: Grid, axes, albedo, volume, camera=None, damping: bool = True
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The emitter map (flux (H, W, 3), normal (H, W, 4) with the area in w, position
    (H, W, 4) with 1 in w where valid; emitter_layout(grid.n)) of the surfaces in `grid`'s
    geometry volume, axes (m, m, m, 3) and albedo (m, m, m, 4) as GeometryPass.read()
    gives them [x, y, z], lit by `volume` (n, n, n, 3, 4) [W/sr], the bounce before.

    A geometry cell at corner p holds surfaces of area A = c h^2 (c: its coverage), mean
    albedo rho and normal n (emitter_normals). They receive E (lookup.irradiance of the
    volume half a cell out along n, with `damping` damped, as the shade pass reads it) and
    reflect the flux Phi = rho E A diffusely to the side n: a patch like a VPL's. With
    `camera` (axes, albedo of a geometry volume of the camera's surfels alone), a cell
    that it holds takes its surfaces from there: the geometry volume keeps per cell the
    source that covers more, so a black shell seen by the light beside a wall seen by the
    camera took the wall's place. A 3-band volume is read through its first 2 bands, as
    gather_emitters.glsl reads it."""
    volume = np.asarray(volume)[..., :4]
    if camera is not None:
        seen = (np.asarray(camera[1])[..., 3] > 0)[..., None]
        axes = np.where(seen, camera[0], axes)
        albedo = np.where(seen, camera[1], albedo)
    m = grid.n + 1
    layout = emitter_layout(grid.n)
    index = np.where(layout >= 0, layout, 0).reshape(-1)
    cell = np.stack([index % m, (index // m) % m, index // (m * m)], -1)
    a = np.asarray(albedo, np.float64)[cell[:, 0], cell[:, 1], cell[:, 2]]
    ax = np.asarray(axes, np.float64)[cell[:, 0], cell[:, 1], cell[:, 2]]
    h = grid.cell_size
    p = np.asarray(grid.origin) + cell * h
    valid = (layout.reshape(-1) >= 0) & (a[:, 3] > 0) & (ax.sum(-1) > 0)
    n = emitter_normals(volume, grid, p, ax)
    e = irradiance(volume, grid, p + 0.5 * h * n, n, damping)
    area = np.where(valid, a[:, 3] * h * h, 0.0)
    rho = a[:, :3] / np.where(valid, a[:, 3], 1.0)[:, None]
    shape = layout.shape
    flux = np.where(valid[:, None], rho * e * area[:, None], 0.0).reshape(shape + (3,))
    normal = np.concatenate([np.where(valid[:, None], n, 0.0), area[:, None]], -1)
    position = np.concatenate([np.where(valid[:, None], p, 0.0), valid[:, None]], -1)
    return flux, normal.reshape(shape + (4,)), position.reshape(shape + (4,))


def occluder_marks(n: int, albedo) -> np.ndarray:
    """(n, n, n) bool [x, y, z]: the cells whose light emitters() reads, the 4^3 around
    each geometry cell (a corner of the light volume's cells) that holds surfaces, clamped
    to the volume as the lookup clamps. A point 0.5 cells from a corner along a unit
    normal lies, per axis, within half a cell of it: among the centres of the 2 cells on
    either side."""
    marks = np.zeros((n,) * 3, bool)
    held = np.argwhere(np.asarray(albedo)[..., 3] > 0)
    for corner in np.ndindex(4, 4, 4):
        c = np.clip(held + np.asarray(corner) - 2, 0, n - 1)
        marks[c[:, 0], c[:, 1], c[:, 2]] = True
    return marks
