"""Per-vertex tangent frames from positions, normals and UVs, for normal maps.

Each triangle's tangent is the direction of increasing u on it (from the UV derivatives:
dP = T du + B dv over two edges); a vertex sums the tangents of its triangles weighted by
their area, is made orthogonal to its normal (Gram-Schmidt) and gets the handedness sign
of its bitangent in w, as glTF's TANGENT attribute: B = w * cross(N, T). Vectorised over
triangles (np.bincount), no Python loop."""

from __future__ import annotations

import numpy as np


def vertex_tangents(
    positions: np.ndarray, normals: np.ndarray, uvs: np.ndarray, indices: np.ndarray
) -> np.ndarray:
    """(V, 4) float32 unit tangents with handedness; (0, 0, 0, 1) where the UVs are
    degenerate (no direction of u on any of the vertex's triangles)."""
    p = positions.astype(np.float64)[indices]  # (T, 3, 3)
    t = uvs.astype(np.float64)[indices]  # (T, 3, 2)
    e1, e2 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    d1, d2 = t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]
    det = d1[:, 0] * d2[:, 1] - d2[:, 0] * d1[:, 1]
    ok = np.abs(det) > 1e-20
    inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)[:, None]
    # Unnormalised: the sum over a vertex's triangles weights each by its size in uv.
    tangent = (e1 * d2[:, 1:2] - e2 * d1[:, 1:2]) * inv * np.abs(det)[:, None]
    bitangent = (e2 * d1[:, 0:1] - e1 * d2[:, 0:1]) * inv * np.abs(det)[:, None]
    n_vertices = len(positions)
    flat = indices.reshape(-1)
    sums = np.zeros((n_vertices, 3))
    bsums = np.zeros((n_vertices, 3))
    for c in range(3):
        sums[:, c] = np.bincount(flat, weights=np.repeat(tangent[:, c], 3), minlength=n_vertices)
        bsums[:, c] = np.bincount(flat, weights=np.repeat(bitangent[:, c], 3), minlength=n_vertices)
    n = normals.astype(np.float64)
    sums -= n * np.einsum("ij,ij->i", n, sums)[:, None]
    length = np.linalg.norm(sums, axis=1)
    good = length > 1e-12
    out = np.zeros((n_vertices, 4))
    out[:, 3] = 1.0
    out[good, :3] = sums[good] / length[good, None]
    handed = np.einsum("ij,ij->i", np.cross(n, out[:, :3]), bsums)
    out[:, 3] = np.where(handed < 0, -1.0, 1.0)
    return out.astype(np.float32)
