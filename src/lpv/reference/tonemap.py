"""Display transform, as gpu/shaders/tonemap.glsl does it: exposure, Narkowicz's ACES
filmic fit, sRGB encoding, 8 bits."""

from __future__ import annotations

import numpy as np


def tonemap(color: np.ndarray, exposure: float) -> np.ndarray:
    """Linear radiance (H, W, 3) -> sRGB uint8 (H, W, 3)."""
    x = np.maximum(np.asarray(color, np.float64) * exposure, 0.0)
    mapped = np.clip(x * (2.51 * x + 0.03) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0)
    srgb = np.where(mapped < 0.0031308, mapped * 12.92, 1.055 * mapped ** (1 / 2.4) - 0.055)
    return np.round(srgb * 255.0).astype(np.uint8)
