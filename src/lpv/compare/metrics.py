"""Image metrics against a reference, on linear RGB images (H, W, 3)."""

from __future__ import annotations

import numpy as np


def _mse(x: np.ndarray, y: np.ndarray) -> float:
    x, y = np.asarray(x, np.float64), np.asarray(y, np.float64)
    if x.shape != y.shape:
        raise ValueError(f"image shapes differ: {x.shape} vs {y.shape}")
    return float(np.mean((x - y) ** 2))


def _ref_mean(ref: np.ndarray) -> float:
    mean = float(np.mean(ref, dtype=np.float64))
    if mean <= 0:
        raise ValueError("the reference image is black: NRMSE is undefined")
    return mean


def nrmse(test: np.ndarray, ref: np.ndarray) -> float:
    """sqrt(mean((test - ref)^2)) / mean(ref) over every pixel and channel: no cropping,
    no exposure or gain fitting (the metric of the published LPV study in REFERENCE.md)."""
    mse = _mse(test, ref)
    return float(np.sqrt(mse) / _ref_mean(ref))


# A reference in two independent halves a, b (same expectation T, noise of variance s^2
# per pixel each): ref = (a + b) / 2 has noise variance s^2 / 2, so for any test image
# E[MSE(test, ref)] = MSE(test, T) + s^2 / 2, and E[MSE(a, b)] = 2 s^2. Subtracting
# MSE(a, b) / 4 leaves the test's own error against the noiseless T.


def nrmse_corrected(test: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    """NRMSE of `test` against the noise-free image that the halves a and b estimate:
    sqrt(max(0, MSE(test, (a + b) / 2) - MSE(a, b) / 4)) / mean((a + b) / 2)."""
    a, b = np.asarray(a, np.float64), np.asarray(b, np.float64)
    ref = (a + b) / 2
    excess = _mse(test, ref) - _mse(a, b) / 4
    return float(np.sqrt(max(0.0, excess)) / _ref_mean(ref))


def noise_floor(a: np.ndarray, b: np.ndarray) -> float:
    """The reference's own noise, sqrt(MSE(a, b) / 4) / mean((a + b) / 2): the NRMSE that
    (a + b) / 2 has against its noise-free image, what nrmse_corrected takes away."""
    a, b = np.asarray(a, np.float64), np.asarray(b, np.float64)
    return float(np.sqrt(_mse(a, b) / 4) / _ref_mean((a + b) / 2))


def flip(test: np.ndarray, ref: np.ndarray) -> tuple[float, np.ndarray]:
    """Mean HDR-FLIP error and its per-pixel map (NVIDIA's flip-evaluator)."""
    import flip_evaluator

    error_map, mean, _ = flip_evaluator.evaluate(
        np.ascontiguousarray(np.maximum(ref, 0), np.float32),
        np.ascontiguousarray(np.maximum(test, 0), np.float32),
        "HDR",
        applyMagma=False,
    )
    return float(mean), np.asarray(error_map)


def region_masks(position: np.ndarray, regions: dict) -> dict[str, np.ndarray]:
    """Pixels whose world position (H, W, 3) lies in each named box ((min), (max))."""
    masks = {}
    for name, (lo, hi) in regions.items():
        lo, hi = np.asarray(lo), np.asarray(hi)
        masks[name] = np.all((position >= lo) & (position <= hi), axis=-1)
    return masks


def region_means(image: np.ndarray, masks: dict) -> dict[str, float]:
    """Mean over pixels and channels of `image` in each mask (NaN for an empty mask)."""
    return {name: float(image[m].mean()) if m.any() else float("nan") for name, m in masks.items()}
