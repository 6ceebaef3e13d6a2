"""Reading the volume at surface points: trilinear sample, the visibility-aware sample that
weighs the 8 cells by the geometry volume between them and the point, and irradiance."""

from __future__ import annotations

import numpy as np

from .. import sh
from ..grid import Grid
from .geometry import crossing, geometry_grid

AHEAD = 1e-3  # cells: the damping's slope is the one just ahead of the point (irradiance())


def corners(grid: Grid, points, toward=None):
    """The 8 cells around world points (P, 3) that the trilinear lookup reads: per corner,
    their indices (P, 3), clamped at the border like GL_CLAMP_TO_EDGE, their weights (P,)
    and the weights' gradients (P, 3) [per cell]. toward (P, 3): the 8 around the points
    moved AHEAD cells along these unit vectors (the same but on the planes through cell
    centres, where the gradient jumps: there the one on that side)."""
    t = grid.to_texture(np.asarray(points, np.float64)) * grid.n - 0.5
    ahead = 0.0 if toward is None else AHEAD * np.asarray(toward, np.float64)
    i0 = np.floor(t + ahead).astype(np.int64)
    f = t - i0
    for corner in np.ndindex(2, 2, 2):
        c = np.asarray(corner)
        axis = np.where(c == 1, f, 1.0 - f)  # each axis' factor of the weight
        slope = np.where(c == 1, 1.0, -1.0)  # its derivative
        gradient = np.stack(
            [slope[k] * np.prod(np.delete(axis, k, axis=1), axis=1) for k in range(3)], 1
        )
        yield np.clip(i0 + c, 0, grid.n - 1), np.prod(axis, axis=1), gradient


def sample(volume: np.ndarray, grid: Grid, points, toward=None) -> np.ndarray:
    """Trilinear interpolation of the cell-centred volume (n, n, n, ...) at world points
    (P, 3) -> (P, ...), clamped at the border like GL_CLAMP_TO_EDGE (toward: corners())."""
    out = 0.0
    for idx, weight, _ in corners(grid, points, toward):
        out = (
            out
            + weight.reshape((-1,) + (1,) * (volume.ndim - 3))
            * volume[idx[:, 0], idx[:, 1], idx[:, 2]]
        )
    return out


def sample_slope(volume: np.ndarray, grid: Grid, points, directions) -> np.ndarray:
    """The derivative of sample() along unit `directions` (P, 3) [per cell] -> (P, ...):
    of the trilinear polynomial of the 8 cells around each point, just ahead of it along
    them."""
    out = 0.0
    for idx, _, gradient in corners(grid, points, directions):
        along = np.einsum("pk,pk->p", gradient, np.asarray(directions, np.float64))
        out = (
            out
            + along.reshape((-1,) + (1,) * (volume.ndim - 3))
            * volume[idx[:, 0], idx[:, 1], idx[:, 2]]
        )
    return out


LOOKUP_FLOOR = 1e-3  # of each cell's trilinear weight, kept however blocked it is
LOOKUP_SAMPLES = 1  # geometry samples per cell's segment (planes=False)


def transmittance(axes: np.ndarray, grid: Grid, points, centres, planes: bool = True, keep=1.0):
    """The share (P,) of light that the geometry volume `axes` ((n+1)^3 x 3 axis shares on
    `grid`'s corners, GeometryPass.read()) lets through from the cell centres (P, 3) to the
    points (P, 3).

    planes: the occluders lie in the planes through the geometry cells' centres; per axis
    k, the plane between centre and point (at most one: the centre is half a cell from the
    planes either side, the point within a cell of it) blocks its coverage's share facing
    along k, read (trilinearly) where the segment crosses it. Else LOOKUP_SAMPLES samples
    along the segment, each letting (1 - crossing())^(step / h) through, as the gather's
    transmittance() (reference/gather.py). keep (P, 3) or 1: the share of each axis share
    counted (visible_sample() leaves out the surface's own plane)."""
    points, centres = np.asarray(points, np.float64), np.asarray(centres, np.float64)
    gv, h = geometry_grid(grid), grid.cell_size
    t = np.ones(len(points))
    if planes:
        gp, gq = ((x - np.asarray(grid.origin)) / h for x in (points, centres))
        for k in range(3):
            m = np.floor(np.maximum(gp[:, k], gq[:, k]))
            crossed = m >= np.minimum(gp[:, k], gq[:, k])
            if not np.any(crossed):
                continue
            a = (m - gq[:, k])[crossed] / (gp[:, k] - gq[:, k])[crossed]
            s = gq[crossed] + a[:, None] * (gp[crossed] - gq[crossed])
            held = sample(axes, gv, np.asarray(grid.origin) + s * h)
            held = held * np.broadcast_to(keep, points.shape)[crossed]
            share = held[:, k]
            t[crossed] *= np.maximum(1.0 - share, 0.0)
        return t
    v = points - centres
    d = np.linalg.norm(v, axis=1)
    w = v / np.maximum(d, 1e-30)[:, None]
    for k in range(LOOKUP_SAMPLES):
        q = centres + ((k + 0.5) / LOOKUP_SAMPLES) * v
        b = crossing(sample(axes, gv, q) * keep, w)
        t *= np.maximum(1.0 - b, 0.0) ** (d / (LOOKUP_SAMPLES * h))
    return np.where(d < 1e-4 * h, 1.0, t)


def visible_sample(
    volume, grid: Grid, axes, points, normals=None, planes: bool = True
) -> np.ndarray:
    """sample() with each of the 8 cells' trilinear weight times (its transmittance() to
    the point + LOOKUP_FLOOR), renormalised: a cell behind a wall from the point counts
    (almost) nothing, and a point blocked from all 8 reads the trilinear sample. With the
    points' unit `normals`, the occluders in their own plane (n_k^2 of each axis share)
    are left out."""
    points = np.asarray(points, np.float64)
    keep = 1.0 if normals is None else 1.0 - np.asarray(normals, np.float64) ** 2
    t = np.clip(grid.to_texture(points) * grid.n - 0.5, 0.0, grid.n - 1.0)
    i0 = np.minimum(np.floor(t).astype(np.int64), grid.n - 2)
    f = t - i0
    out = np.zeros((len(t),) + volume.shape[3:])
    total = np.zeros(len(t))
    for corner in np.ndindex(2, 2, 2):
        c = np.asarray(corner)
        idx = i0 + c
        centres = np.asarray(grid.origin) + (idx + 0.5) * grid.cell_size
        seen = transmittance(axes, grid, points, centres, planes, keep) + LOOKUP_FLOOR
        weight = np.prod(np.where(c == 1, f, 1.0 - f), axis=1) * seen
        total += weight
        out += (
            weight.reshape((-1,) + (1,) * (volume.ndim - 3))
            * volume[idx[:, 0], idx[:, 1], idx[:, 2]]
        )
    return out / total.reshape((-1,) + (1,) * (volume.ndim - 3))


def irradiance(
    volume: np.ndarray,
    grid: Grid,
    points,
    normals,
    damping: bool = False,
    axes: np.ndarray | None = None,
    planes: bool = True,
    own: bool = True,
) -> np.ndarray:
    """Irradiance [W/m^2] (P, 3) at surface points with unit normals (P, 3).

    A cell of side h whose light has intensity I(w) [W/sr] is, seen from inside, a radiance
    field L(w) = I(w) / h^2 (intensity per unit of the cell's cross-section). Light arriving
    from direction -w travels along w, so E = int L(w) max(0, -n.w) dw
    = <I, lobe(-n)> / h^2, clamped at 0 since truncated SH can go negative. The volume's
    last axis holds 4 coefficients (2 bands) or 9 (3 bands).

    Damping: light reaching the surface from its front does not shrink as one moves out
    along n towards where it comes from; light from behind (or the surface's own light
    piled up beside it) does. E is multiplied by exp(min(0, dE/dn / E)), dE/dn per cell
    of the trilinear lookup just ahead of p along n: its relative loss over one cell, read
    from the 8 cells that E is read from (docs/shading.md).

    axes: the geometry volume (transmittance()) for the visibility-aware lookup
    (visible_sample(); own: its occluders in the surface's own plane too), else trilinear;
    either is damped by the trilinear lookup's factor."""
    points, normals = np.asarray(points, np.float64), np.asarray(normals, np.float64)
    lobe = (sh.cosine_lobe if volume.shape[-1] == 4 else sh.cosine_lobe3)(-normals)

    def received(coeffs):
        return np.einsum("pck,pk->pc", coeffs, lobe) / grid.cell_size**2

    e = np.maximum(0.0, received(sample(volume, grid, points, normals if damping else None)))
    factor = 1.0
    if damping:
        slope = received(sample_slope(volume, grid, points, normals))
        factor = np.exp(np.minimum(0.0, slope / np.maximum(e, 1e-30)))
    if axes is not None:
        coeffs = visible_sample(volume, grid, axes, points, None if own else normals, planes)
        e = np.maximum(0.0, received(coeffs))
    return e * factor
