"""Cell-to-cell propagation with 6 neighbours x 5 faces (lpv.sh for the geometry)."""
from __future__ import annotations

import math

import numpy as np

from .. import sh
from ..grid import Grid
from .geometry import blocking as blocking_of
from .geometry import crossing
from .lookup import sample


def _from_neighbour(volume: np.ndarray, m: np.ndarray, outside: np.ndarray | None = None) -> np.ndarray:
    """out[d] = volume[d - m]: what each cell's neighbour on the -m side holds. Beyond the
    grid that is 0, or what `outside` (n+2)^3, the grid with a shell of one cell around
    it, holds in its shell (a parent cascade's inflow; its interior is ignored)."""
    n = volume.shape[0]
    padded = np.zeros((n + 2,) * 3 + volume.shape[3:]) if outside is None else outside.copy()
    padded[1:-1, 1:-1, 1:-1] = volume
    return padded[tuple(slice(1 - int(k), 1 - int(k) + n) for k in m)]


def _at_shared_faces(volume: np.ndarray, m: np.ndarray) -> np.ndarray:
    """A geometry-grid volume (n+1)^3 (x ...) interpolated at the face each cell shares with
    its neighbour on the -m side: c + 1/2 - m/2 in cell units; geometry cell k is on corner k."""
    n = volume.shape[0] - 1
    corners = Grid((-0.5, -0.5, -0.5), 1.0, n + 1)
    idx = np.stack(np.meshgrid(*(np.arange(n),) * 3, indexing="ij"), axis=-1).reshape(-1, 3)
    faces = idx + 0.5 - 0.5 * m
    return sample(volume, corners, faces).reshape((n, n, n) + volume.shape[3:])


def _reflected(volume: np.ndarray, axes: np.ndarray, albedo: np.ndarray) -> np.ndarray:
    """Light each cell sends towards each neighbour c + m that meets the geometry at their
    shared face face on (geometry.crossing, each face's light in its own direction), times
    the occluders' mean albedo,
    re-emitted in the cell as a cosine lobe back along -m (the occluder faces the light it
    blocks)."""
    out = np.zeros_like(volume)
    for m, faces in sh.propagation_faces():
        at_face, a = _at_shared_faces(axes, -m), _at_shared_faces(albedo, -m)
        blocked = np.zeros(volume.shape[:3] + (3,))
        for solid_angle, w, _ in faces:
            b = crossing(at_face, w)[..., None]
            blocked += solid_angle * b * np.maximum(0.0, volume @ sh.basis(w))
        mean_albedo = np.where(a[..., 3:] > 0, a[..., :3] / np.maximum(a[..., 3:], 1e-30), 0.0)
        out += (mean_albedo * blocked)[..., None] * sh.cosine_lobe(-m) / math.pi
    return out


def propagate_step(volume: np.ndarray, axes: np.ndarray | None = None,
                   albedo: np.ndarray | None = None, outside: np.ndarray | None = None) -> np.ndarray:
    """One iteration: every cell gathers from its 6 neighbours.

    Light leaving source s towards its neighbour d = s + m crosses the 5 faces of d other
    than the shared one. Through a face of solid angle dOmega (seen from s's centre) in
    direction w_f flows the flux Phi_f = dOmega * max(0, I_s(w_f)); d re-emits it as a
    clamped cosine lobe about the face's outward normal n_f, whose intensity integrates to
    Phi_f when scaled by 1/pi: coeffs += dOmega/pi * max(0, I_s(w_f)) * lobe(n_f).

    With the occluders' axis shares (n+1)^3 x 3 (geometry.inject_geometry), each face's
    flux is multiplied by 1 - B(w_f), the blocking potential at the shared face in the
    face's direction (geometry.blocking); with the albedo volume too, what is blocked is
    reflected. With
    `outside` (see _from_neighbour), light also enters from beyond the grid's faces.
    """
    out = np.zeros_like(volume)
    for m, faces in sh.propagation_faces():
        src = _from_neighbour(volume, m, outside)
        at_face = None if axes is None else _at_shared_faces(axes, m)
        for solid_angle, w, normal in faces:
            transmitted = 1.0 if axes is None else (1.0 - blocking_of(at_face, w))[..., None]
            intensity = transmitted * np.maximum(0.0, src @ sh.basis(w))  # (n, n, n, 3)
            out += (solid_angle / math.pi) * intensity[..., None] * sh.cosine_lobe(normal)
    if axes is not None and albedo is not None:
        out += _reflected(volume, axes, albedo)
    return out


def propagate(volume: np.ndarray, iterations: int, axes: np.ndarray | None = None,
              albedo: np.ndarray | None = None, inflow: np.ndarray | None = None
              ) -> tuple[np.ndarray, np.ndarray]:
    """(sum of the injected volume and all iterations, last iteration alone).

    Each iteration starts from the previous one, not from the injected volume; the
    shading uses the sum, in which each cell has seen the light wavefront pass once.
    `inflow` (n+2)^3 (lpv.reference.cascades.inflow_shell): light that enters through the
    grid's faces in the first iteration, from a parent cascade."""
    accumulated = volume.copy()
    current = volume
    for k in range(iterations):
        current = propagate_step(current, axes, albedo, inflow if k == 0 else None)
        accumulated += current
    return accumulated, current
