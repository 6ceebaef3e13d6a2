"""Values from scene files checked before they reach the GPU: non-finite or absurd
coordinates, face indices beyond the vertices, zero or non-finite normals (recomputed from
the faces, with one warning), emission beyond what float32 shading can carry.

MAX_COORDINATE and MAX_EMISSION are bounds of sanity, not of the format: a scene a
million metres across, or a surface a million times brighter than a 1 W/(m^2 sr) panel,
is almost surely an error (a unit mix-up, a corrupt file); the numbers of one that is not
would overflow float32 sums on the GPU (1e38 coordinates gave a black image, emission
1e300 NaN)."""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..notices import warn

MAX_COORDINATE = 1e6  # [m] from the origin
MAX_EMISSION = 1e6  # [W/(m^2 sr)]


def faces(path, name: str, faces: np.ndarray, vertices: int) -> None:
    """Face indices in [0, vertices) (trimesh indexes with them unchecked)."""
    f = np.asarray(faces)
    if f.ndim != 2 or f.shape[1] != 3:
        raise InputError(f"{path}: mesh {name!r}: faces are not triangles")
    if f.size and (f.min() < 0 or f.max() >= vertices):
        raise InputError(
            f"{path}: mesh {name!r}: a face refers to vertex {int(f.max())}, "
            f"beyond its {vertices} vertices"
        )


def positions(path, name: str, p: np.ndarray) -> None:
    with np.errstate(all="ignore"):
        finite = np.isfinite(p).all()
        extent = float(np.abs(p).max()) if finite and p.size else 0.0
    if not finite:
        raise InputError(f"{path}: mesh {name!r} has vertex coordinates that are not finite")
    if extent > MAX_COORDINATE:
        raise InputError(
            f"{path}: mesh {name!r} has a vertex {extent:.3g} m from the origin "
            f"(at most {MAX_COORDINATE:g} m)"
        )


def normals(path, name: str, n: np.ndarray, p: np.ndarray, f: np.ndarray) -> np.ndarray:
    """Unit normals; rows that are zero or not finite are recomputed from the faces (area
    weighted), with one warning line."""
    with np.errstate(all="ignore"):
        length = np.linalg.norm(n, axis=1)
        bad = ~np.isfinite(length) | (length < 1e-12)
        if bad.any():
            a, b, c = p[f[:, 0]], p[f[:, 1]], p[f[:, 2]]
            face_n = np.cross(b - a, c - a)  # length: twice the area
            summed = np.zeros_like(p)
            for k in range(3):
                np.add.at(summed, f[:, k], face_n)
            n = np.where(bad[:, None], summed, n)
            length = np.linalg.norm(n, axis=1)
            warn(
                f"{path}: {int(bad.sum())} vertex normals of mesh {name!r} are zero or not "
                f"finite: recomputed from the faces",
                cause=(str(path), "normals"),
            )
        # Vertices of no face with area keep a zero normal: +z, never NaN.
        still = ~np.isfinite(length) | (length < 1e-30)
        n = np.where(still[:, None], (0.0, 0.0, 1.0), n)
        length = np.where(still, 1.0, length)
    return n / length[:, None]


def emission(path, name: str, radiance) -> None:
    e = np.asarray(radiance, np.float64)
    if not np.isfinite(e).all() or e.max() > MAX_EMISSION:
        raise InputError(
            f"{path}: material {name!r} emits {e.max():.3g} W/(m^2 sr), more than {MAX_EMISSION:g}"
        )


MAX_VIEW_DISTANCE = 1000.0  # camera to the scene, in scene diagonals


def camera(cam, scene) -> None:
    """A camera that would show nothing: beyond MAX_COORDINATE, looking along its up axis
    (the view has no defined orientation), or so far that the scene is under a pixel."""
    for name, point in (("eye", cam.position), ("target", cam.target)):
        if np.abs(point).max() > MAX_COORDINATE:
            raise InputError(
                f"camera {name} {tuple(float(v) for v in point)} is more than "
                f"{MAX_COORDINATE:g} m from the origin"
            )
    forward = cam.forward
    if np.linalg.norm(np.cross(forward, cam.up)) < 1e-6:
        raise InputError(
            f"the camera looks straight along its up axis {tuple(map(float, cam.up))}: "
            f"its view has no orientation (move --eye off the vertical through "
            f"--target)"
        )
    lo, hi = scene.bounds()
    diagonal = float(np.linalg.norm(hi - lo))
    gap = float(np.linalg.norm(np.maximum(np.maximum(lo - cam.position, cam.position - hi), 0)))
    if diagonal > 0 and gap > MAX_VIEW_DISTANCE * diagonal:
        raise InputError(
            f"the camera is {gap:.3g} m from the scene, which is {diagonal:.3g} m "
            f"across: it would be a speck (at most {MAX_VIEW_DISTANCE:g} x its size)"
        )
