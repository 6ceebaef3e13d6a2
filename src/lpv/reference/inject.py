"""VPL injection: each VPL adds its intensity lobe to the cell it falls in."""

from __future__ import annotations

import math

import numpy as np

from .. import sh
from ..grid import Grid


def inject(grid: Grid, positions, normals, flux) -> np.ndarray:
    """Volume of the VPLs (positions, unit normals (V, 3), reflected flux (V, 3) in W).

    A diffuse VPL of flux Phi radiates the intensity I(w) = Phi/pi max(0, n.w) [W/sr]
    (its integral over the sphere is Phi), so its SH coefficients are Phi/pi * lobe(n).
    It is moved half a cell along its normal first, so that its light starts in front of the
    surface it sits on; VPLs that then fall outside the grid are dropped.
    """
    positions = np.asarray(positions, np.float64)
    normals = np.asarray(normals, np.float64)
    flux = np.asarray(flux, np.float64)
    cells = grid.cell_of(positions + 0.5 * grid.cell_size * normals)
    inside = np.all((cells >= 0) & (cells < grid.n), axis=1)
    coeffs = flux[:, :, None] / math.pi * sh.cosine_lobe(normals)[:, None, :]
    volume = np.zeros((grid.n,) * 3 + (3, 4))
    c = cells[inside]
    np.add.at(volume, (c[:, 0], c[:, 1], c[:, 2]), coeffs[inside])
    return volume
