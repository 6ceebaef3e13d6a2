"""Reading the volume at surface points: trilinear sample and irradiance."""

from __future__ import annotations

import numpy as np

from .. import sh
from ..grid import Grid


def sample(volume: np.ndarray, grid: Grid, points) -> np.ndarray:
    """Trilinear interpolation of the cell-centred volume (n, n, n, ...) at world points
    (P, 3) -> (P, ...), clamped at the border like GL_CLAMP_TO_EDGE."""
    t = grid.to_texture(np.asarray(points, np.float64)) * grid.n - 0.5
    i0 = np.floor(t).astype(np.int64)
    f = t - i0
    out = np.zeros((len(t),) + volume.shape[3:])
    for corner in np.ndindex(2, 2, 2):
        c = np.asarray(corner)
        idx = np.clip(i0 + c, 0, grid.n - 1)
        weight = np.prod(np.where(c == 1, f, 1.0 - f), axis=1)
        out += (
            weight.reshape((-1,) + (1,) * (volume.ndim - 3))
            * volume[idx[:, 0], idx[:, 1], idx[:, 2]]
        )
    return out


DAMPING_STEP = 0.2  # cells


def irradiance(
    volume: np.ndarray, grid: Grid, points, normals, damping: bool = False
) -> np.ndarray:
    """Irradiance [W/m^2] (P, 3) at surface points with unit normals (P, 3).

    A cell of side h whose light has intensity I(w) [W/sr] is, seen from inside, a radiance
    field L(w) = I(w) / h^2 (intensity per unit of the cell's cross-section). Light arriving
    from direction -w travels along w, so E = int L(w) max(0, -n.w) dw
    = <I, lobe(-n)> / h^2, clamped at 0 since truncated SH can go negative. The volume's
    last axis holds 4 coefficients (2 bands) or 9 (3 bands).

    Damping: light reaching the surface from its front does not shrink as one moves out
    along n towards where it comes from; light from behind (or the surface's own light
    piled up beside it) does. E is multiplied by min(E(p + d n) / E(p), 1)^(1/d) with
    d = 0.2 cells: its relative loss over one cell."""
    normals = np.asarray(normals, np.float64)
    lobe = (sh.cosine_lobe if volume.shape[-1] == 4 else sh.cosine_lobe3)(-normals)

    def at(p):
        coeffs = sample(volume, grid, p)
        return np.maximum(0.0, np.einsum("pck,pk->pc", coeffs, lobe)) / grid.cell_size**2

    e = at(np.asarray(points, np.float64))
    if damping:
        ahead = at(np.asarray(points, np.float64) + DAMPING_STEP * grid.cell_size * normals)
        ratio = np.minimum(ahead / np.maximum(e, 1e-30), 1.0)
        e = e * ratio ** (1.0 / DAMPING_STEP)
    return e
