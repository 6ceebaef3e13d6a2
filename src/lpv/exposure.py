"""Automatic exposure from a frame's luminance, for scenes that set none (files).

As real-time engines meter (a luminance histogram, then a key value), but on a high
percentile rather than the mean: exposure = KEY / L_p, where L_p is the PERCENTILE-th
percentile of the luminance of the pixels that show a surface (luminance > 0; the empty
background does not count). The brightest (1 - PERCENTILE) of the surfaces may burn out
(a sun patch, a lamp), the rest keeps its contrast. KEY is the exposed value that the ACES
curve of the tone mapper (gpu/shaders/tonemap_curve.glsl) shows at about 90% of white in
sRGB. The histogram is built on the GPU (gpu/passes/exposure.py) with BINS bins of log2
luminance; `histogram` builds the same from an image in memory (the Mitsuba reference).
"""

from __future__ import annotations

import numpy as np

PERCENTILE = 0.9
KEY = 0.6
LOG_MIN, LOG_MAX = -24.0, 16.0  # log2 luminance range of the bins [log2 W/(m^2 sr)]
BINS = 160  # a quarter stop per bin
SHADER_DEFINES = {"BINS": BINS, "LOG_MIN": f"{LOG_MIN:.1f}", "LOG_MAX": f"{LOG_MAX:.1f}"}
FALLBACK = 1.0  # for a frame with no lit surface at all


def luminance(color: np.ndarray) -> np.ndarray:
    c = np.maximum(np.asarray(color, np.float64), 0.0)
    return c @ np.array([0.2126, 0.7152, 0.0722])


def histogram(color: np.ndarray) -> np.ndarray:
    """The GPU pass's histogram of a linear (H, W, 3) image."""
    y = luminance(color).reshape(-1)
    y = y[(y > 0) & np.isfinite(y)]
    t = (np.log2(y) - LOG_MIN) / (LOG_MAX - LOG_MIN)
    return np.bincount(np.clip((t * BINS).astype(np.int64), 0, BINS - 1), minlength=BINS)


def percentile_luminance(counts: np.ndarray, q: float = PERCENTILE) -> float | None:
    """The q-quantile of the histogrammed luminance, linear within its bin; None if empty."""
    counts = np.asarray(counts, np.float64)
    total = counts.sum()
    if total <= 0:
        return None
    cumulative = np.cumsum(counts)
    b = int(np.searchsorted(cumulative, q * total))
    below = cumulative[b] - counts[b]
    inside = (q * total - below) / counts[b] if counts[b] > 0 else 0.5
    log_y = LOG_MIN + (b + inside) * (LOG_MAX - LOG_MIN) / BINS
    return float(2.0**log_y)


def from_histogram(counts: np.ndarray) -> float:
    """exposure = KEY / L_PERCENTILE (FALLBACK for a frame with no lit surface)."""
    y = percentile_luminance(counts)
    return FALLBACK if y is None else KEY / y


def auto_exposure(color: np.ndarray) -> float:
    """from_histogram of a linear image in memory."""
    return from_histogram(histogram(color))
