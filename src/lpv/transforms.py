"""4x4 matrices (numpy, row-major, column vectors: p' = M @ p) in OpenGL's clip conventions."""

from __future__ import annotations

import math

import numpy as np


def look_at(eye, target, up) -> np.ndarray:
    """World -> view: the eye at the origin looking down -z, `up` roughly +y."""
    eye, target, up = (np.asarray(v, np.float64) for v in (eye, target, up))
    f = target - eye
    f /= np.linalg.norm(f)
    if abs(np.dot(f, up / np.linalg.norm(up))) > 0.999:  # up parallel to the view direction
        up = np.array([1.0, 0.0, 0.0]) if abs(f[0]) < 0.9 else np.array([0.0, 0.0, 1.0])
    r = cross3(f, up)
    r /= np.linalg.norm(r)
    u = cross3(r, f)
    m = np.eye(4)
    m[0, :3], m[1, :3], m[2, :3] = r, u, -f
    m[:3, 3] = -m[:3, :3] @ eye
    return m


def cross3(a, b) -> np.ndarray:
    """a x b of two 3-vectors: np.cross's axis handling costs ten times this per call, and
    the renderer builds several views a frame."""
    return np.array(
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    )


def perspective(fov_y_deg: float, aspect: float, near: float, far: float) -> np.ndarray:
    t = 1.0 / math.tan(math.radians(fov_y_deg) / 2)
    m = np.zeros((4, 4))
    m[0, 0], m[1, 1] = t / aspect, t
    m[2, 2], m[2, 3] = (far + near) / (near - far), 2 * far * near / (near - far)
    m[3, 2] = -1.0
    return m


def orthographic(half_width: float, half_height: float, near: float, far: float) -> np.ndarray:
    m = np.eye(4)
    m[0, 0], m[1, 1] = 1.0 / half_width, 1.0 / half_height
    m[2, 2], m[2, 3] = -2.0 / (far - near), -(far + near) / (far - near)
    return m


def gl_bytes(m: np.ndarray) -> bytes:
    """A matrix as GLSL's column-major mat4 uniform expects it."""
    return np.ascontiguousarray(m.T, dtype=np.float32).tobytes()


def box_corners(lo, hi) -> np.ndarray:
    """The 8 corners (8, 3) of the axis-aligned box [lo, hi]."""
    lo, hi = np.asarray(lo, np.float64), np.asarray(hi, np.float64)
    return np.array(
        [[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
    )


def normal_matrix(linear: np.ndarray) -> np.ndarray:
    """The matrix that carries normals through the linear part of a node transform: the
    inverse transpose, as the cofactor matrix (it exists for singular matrices too) with the
    sign of the determinant, so that a mirroring transform keeps normals on the side of the
    surface they were on, and a non-uniform scale keeps them perpendicular to it."""
    cofactor = np.stack(
        [
            np.cross(linear[1], linear[2]),
            np.cross(linear[2], linear[0]),
            np.cross(linear[0], linear[1]),
        ]
    )
    return cofactor * (-1.0 if np.linalg.det(linear) < 0 else 1.0)


def translation(offset) -> np.ndarray:
    m = np.eye(4)
    m[:3, 3] = np.asarray(offset, np.float64)
    return m


def transform_box(matrix: np.ndarray, lo, hi) -> tuple[np.ndarray, np.ndarray]:
    """The axis-aligned bounds of the box [lo, hi] under an affine 4x4 `matrix`: those of its
    8 transformed corners, which contain every point of the transformed box."""
    corners = box_corners(lo, hi) @ matrix[:3, :3].T + matrix[:3, 3]
    return corners.min(axis=0), corners.max(axis=0)
