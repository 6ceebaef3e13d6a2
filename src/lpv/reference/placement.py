"""A mesh placed in the world by its transform, in numpy: what surface_vertex.glsl does per
vertex, the oracle for it and the geometry the Mitsuba export hands over."""

from __future__ import annotations

import numpy as np

from .. import transforms


def world_vertices(mesh) -> tuple[np.ndarray, np.ndarray]:
    """World positions (V, 3) and unit normals (V, 3), float64, of `mesh` under its
    transform: p' = M p (affine), n' = normal_matrix(M's linear part) n, normalised (the
    cofactor keeps normals perpendicular under non-uniform scales and on their side under
    mirroring)."""
    m = mesh.transform
    positions = mesh.positions.astype(np.float64) @ m[:3, :3].T + m[:3, 3]
    normals = mesh.normals.astype(np.float64) @ transforms.normal_matrix(m[:3, :3]).T
    length = np.linalg.norm(normals, axis=1, keepdims=True)
    return positions, normals / np.where(length > 0, length, 1.0)
