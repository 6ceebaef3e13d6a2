"""Cascaded shadow maps for a directional light: where its K orthographic views look.

The camera's view frustum is cut by distance along its forward axis into K slices (the
"practical" split: a blend of logarithmic and uniform split distances), each slice is
clipped to the scene's bounds, and each cascade's light view is the smallest square across
the light that holds its clipped slice, reaching back towards the light to the scene's
bounds so that every caster between the slice and the sun is in its map. The square's side
is rounded up to a step of a fixed geometric ladder and its centre to whole texels, so that
as the camera moves a world point keeps its texel (no shimmering edges) until the side
steps, which a sub-texel move almost never makes it do.

Numpy only: gpu/lights.py makes the LightViews of these fits.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from . import transforms

# Split distances: d_i = BLEND * log_i + (1 - BLEND) * uniform_i
# (docs/direct_light.md#sun-shadow-cascades).
BLEND = 0.5
# The split's near distance, as a fraction of the far one: the logarithmic part would
# otherwise spend its first cascades on the few centimetres in front of the lens.
NEAR_FRACTION = 0.01
# The side of a cascade's square is a whole power of this step (2^(1/8): up to 9% looser
# than the tightest fit), so that small camera moves leave it, and the texel grid, as it is.
LADDER = 2.0**0.125
# Texels of margin on every side of the fitted slice, for the direct pass's 2 x 2 taps
# (1.5 texels reach), its offset of the lookup point and the centre's snap (half a texel).
MARGIN_TEXELS = 4

# The 12 edges of a box or frustum whose 8 corners are numbered as transforms.box_corners
# does (bit 0: x, bit 1: y, bit 2: z), or as slice_corners does (bit 0: right, bit 1: up,
# bit 2: far).
_EDGES = np.array([(a, a | bit) for bit in (1, 2, 4) for a in range(8) if not a & bit])


def split_distances(near: float, far: float, count: int, blend: float = BLEND) -> np.ndarray:
    """count + 1 distances along the view axis from near to far: the practical split scheme
    (Zhang et al. 2006), `blend` of the logarithmic split, the rest uniform."""
    i = np.arange(count + 1) / count
    log = near * (far / near) ** i
    uniform = near + (far - near) * i
    out = blend * log + (1 - blend) * uniform
    out[0], out[-1] = near, far
    return out


def _camera_basis(camera, aspect: float):
    f = camera.forward
    r = transforms.cross3(f, camera.up)
    r /= np.linalg.norm(r)
    u = transforms.cross3(r, f)
    ty = math.tan(math.radians(camera.fov) / 2)
    return f, r, u, ty * aspect, ty


def slice_corners(camera, aspect: float, d0: float, d1: float) -> np.ndarray:
    """The 8 corners (8, 3) of the part of the camera's view frustum between distances d0
    and d1 along its forward axis; corner k is right if bit 0, up if bit 1, far if bit 2."""
    f, r, u, tx, ty = _camera_basis(camera, aspect)
    k = np.arange(8)
    sx, sy = np.where(k & 1, 1.0, -1.0), np.where(k & 2, 1.0, -1.0)
    d = np.where(k & 4, d1, d0)
    return (
        np.asarray(camera.position, np.float64)
        + d[:, None] * f
        + (sx * d * tx)[:, None] * r
        + (sy * d * ty)[:, None] * u
    )


def _slice_planes(camera, aspect: float, d0: float, d1: float):
    """The slice as half-spaces normal . x <= offset: (6, 3) normals, (6,) offsets."""
    f, r, u, tx, ty = _camera_basis(camera, aspect)
    normals = np.array([-f, f, r - tx * f, -r - tx * f, u - ty * f, -u - ty * f])
    e = np.asarray(camera.position, np.float64)
    return normals, normals @ e + np.array([-d0, d1, 0, 0, 0, 0])


def _box_planes(lo, hi):
    eye = np.eye(3)
    return np.concatenate([eye, -eye]), np.concatenate(
        [np.asarray(hi, np.float64), -np.asarray(lo, np.float64)]
    )


def _edge_hits(corners, normals, offsets) -> np.ndarray:
    """Where the 12 edges of a hexahedron with these corners cross the planes (every
    crossing, inside the other solid or not)."""
    p0, p1 = corners[_EDGES[:, 0]], corners[_EDGES[:, 1]]  # (12, 3)
    a = p0 @ normals.T - offsets  # (12, 6) signed, at each end
    b = p1 @ normals.T - offsets
    crossing = a * b < 0  # the ends on either side: a - b is not 0
    t = np.where(crossing, a, 0.0) / np.where(crossing, a - b, 1.0)
    points = p0[:, None] + t[..., None] * (p1 - p0)[:, None]
    return points[crossing]


def clip_to_box(
    corners: np.ndarray, camera, aspect: float, d0: float, d1: float, lo, hi
) -> np.ndarray:
    """The vertices (M, 3) of the frustum slice [d0, d1] intersected with the box [lo, hi]
    (M = 0 where they do not meet): the slice's corners inside the box, the box's inside the
    slice, and where each solid's edges cross the other's faces. Their bounds are the
    intersection's bounds along any axis."""
    sn, so = _slice_planes(camera, aspect, d0, d1)
    bn, bo = _box_planes(lo, hi)
    box = transforms.box_corners(lo, hi)
    candidates = np.concatenate(
        [corners, box, _edge_hits(corners, bn, bo), _edge_hits(box, sn, so)]
    )
    scale = max(float(np.max(np.abs(candidates))), 1.0)
    tol = 1e-9 * scale
    inside = np.all(candidates @ sn.T - so <= tol * (1 + np.abs(sn).sum(1)), axis=1) & np.all(
        candidates @ bn.T - bo <= tol, axis=1
    )
    return candidates[inside]


def light_basis(direction) -> np.ndarray:
    """(2, 3): the right and up axes across a light travelling along `direction`, as the
    light's look_at view has them."""
    return transforms.look_at(np.zeros(3), np.asarray(direction, np.float64), (0, 1, 0))[:2, :3]


def fit_square(points: np.ndarray, direction, texels: int) -> tuple[np.ndarray, float]:
    """(centre (2,) across the light, half side) of the snapped square map that holds
    `points` with MARGIN_TEXELS to spare: the side a power of LADDER, the centre on whole
    texels of that side."""
    across = points @ light_basis(direction).T
    a_lo, a_hi = across.min(axis=0), across.max(axis=0)
    tight = max(float(np.max(a_hi - a_lo)) / 2, 1e-6)
    half = tight * texels / max(texels - 2 * MARGIN_TEXELS, 1)
    half = LADDER ** math.ceil(math.log(half, LADDER) - 1e-9)
    texel = 2 * half / texels
    centre = np.round((a_lo + a_hi) / 2 / texel) * texel
    return centre, half


def cascade_fits(
    camera, aspect: float, lo, hi, direction, count: int, texels: int, blend: float = BLEND
) -> list[tuple[np.ndarray, float]]:
    """The (centre across the light, half side) of each of `count` cascades, nearest first,
    for a sun travelling along `direction` and a camera seeing the box [lo, hi]: the slices
    of split_distances from NEAR_FRACTION of the far side of the box to it, the first from
    the lens on. A slice that misses the box gets the previous cascade's fit (or, for the
    first, the whole box's)."""
    lo, hi = np.asarray(lo, np.float64), np.asarray(hi, np.float64)
    f, e = camera.forward, np.asarray(camera.position, np.float64)
    depth = (transforms.box_corners(lo, hi) - e) @ f
    far = float(depth.max())
    near = max(float(depth.min()), far * NEAR_FRACTION)
    fits = []
    if far <= 0:  # the scene lies behind the camera: one whole-scene square for each
        return [fit_square(transforms.box_corners(lo, hi), direction, texels)] * count
    splits = split_distances(near, far, count, blend)
    # The first cascade reaches back to the lens (or the box): what lies nearer than the
    # split's near distance is seen too.
    splits[0] = max(float(depth.min()), 0.0)
    for d0, d1 in itertools.pairwise(splits):
        points = clip_to_box(slice_corners(camera, aspect, d0, d1), camera, aspect, d0, d1, lo, hi)
        if len(points):
            fits.append(fit_square(points, direction, texels))
        else:
            fits.append(
                fits[-1] if fits else fit_square(transforms.box_corners(lo, hi), direction, texels)
            )
    return fits
