"""Edge antialiasing by subpixel reconstruction, the oracle of edge_resolve.glsl.

The frame is shaded at one sample per pixel (its centre); the geometry is drawn again at
2 x 2 samples per pixel (a quarter pixel off the centre). A pixel's value is the mean of
its 4 samples' values: a sample on the pixel's own surface takes the pixel's value;
another takes the bilinear interpolation, at the sample, of the other 3 pixels around it
(the corner's side, top or bottom and diagonal neighbours) over those whose surface it
lies on, or the pixel's own value where none is. A pixel whose samples all lie on its
surface keeps its value exactly. This is Chajdas, McGuire and Luebke's subpixel
reconstruction antialiasing (2011) with a geometric test in place of their bilateral
weights; docs/antialiasing.md says why and what it measured."""

from __future__ import annotations

import numpy as np

NORMAL_COS = 0.9  # a sample's normal within about 26 degrees of the pixel's
PLANE_TOLERANCE = 0.5  # and its distance to the pixel's tangent plane, in patch sides
# A sample a quarter pixel from its pixel's centre, towards the corner: the bilinear weights
# of the side neighbour, the top or bottom one and the diagonal one (the pixel's is 9/16).
CORNER_WEIGHTS = (3 / 16, 3 / 16, 1 / 16)


def on_surface(ps, ns, pq, nq) -> np.ndarray:
    """Whether the samples (position (..., 4), normal (..., 4), G-buffer layout) lie on the
    surfaces of the pixels (pq, nq): background only on background."""
    valid_s, valid_q = ps[..., 3] != 0, pq[..., 3] != 0
    plane = np.abs(np.sum((ps[..., :3] - pq[..., :3]) * nq[..., :3], -1))
    same = (np.sum(ns[..., :3] * nq[..., :3], -1) >= NORMAL_COS) & (
        plane <= PLANE_TOLERANCE * np.sqrt(np.maximum(nq[..., 3], 0.0))
    )
    return np.where(valid_s & valid_q, same, valid_s == valid_q)


def weights(position, normal, samples_position, samples_normal) -> np.ndarray:
    """Each pixel's weights of the 3 x 3 pixels around it (H, W, 9, row by row from the
    bottom as GL stores them, summing to 1) from the frame's G-buffer (H, W, 4) and the
    samples' (2H, 2W, 4)."""
    h, w = position.shape[:2]
    pp = np.pad(position, ((1, 1), (1, 1), (0, 0)))
    pn = np.pad(normal, ((1, 1), (1, 1), (0, 0)))
    inside = np.pad(np.ones((h, w), bool), 1)
    out = np.zeros((h, w, 9))
    for s in range(4):
        sx, sy = s & 1, s >> 1
        ps, ns = samples_position[sy::2, sx::2], samples_normal[sy::2, sx::2]
        own = on_surface(ps, ns, position, normal)
        side_x, side_y = 2 * sx - 1, 2 * sy - 1
        share = np.zeros((h, w, 9))
        for (dx, dy), weight in zip(
            ((side_x, 0), (0, side_y), (side_x, side_y)), CORNER_WEIGHTS, strict=True
        ):
            q = np.s_[1 + dy : 1 + dy + h, 1 + dx : 1 + dx + w]
            ok = inside[q] & on_surface(ps, ns, pp[q], pn[q])
            share[..., (dy + 1) * 3 + dx + 1] = np.where(ok, weight, 0.0)
        total = share.sum(-1)
        alone = own | (total == 0)
        out[..., 4] += 0.25 * alone
        spread = share / np.where(total > 0, total, 1.0)[..., None]
        out += 0.25 * np.where(alone[..., None], 0.0, spread)
    return out


def resolve(aov: np.ndarray, weights_: np.ndarray) -> np.ndarray:
    """The AOV (H, W, C) resolved with weights() (H, W, 9)."""
    h, w = aov.shape[:2]
    padded = np.pad(aov.astype(np.float64), ((1, 1), (1, 1), (0, 0)))
    out = np.zeros(aov.shape, np.float64)
    for k in range(9):
        dx, dy = k % 3 - 1, k // 3 - 1
        out += weights_[..., k : k + 1] * padded[1 + dy : 1 + dy + h, 1 + dx : 1 + dx + w]
    return out
