"""Pixels of texture images (PIL) as the float arrays the scene model holds."""

from __future__ import annotations

import numpy as np
from PIL import Image


def srgb_to_linear(c: np.ndarray) -> np.ndarray:
    """IEC 61966-2-1 decoding of values in [0, 1]."""
    c = np.asarray(c, np.float32)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4).astype(np.float32)


def linear_rgb(image: Image.Image) -> np.ndarray:
    """(H, W, 3) linear RGB of an sRGB-encoded colour image, row 0 at the top."""
    return srgb_to_linear(np.asarray(image.convert("RGB"), np.float32) / 255.0)


def has_alpha(image: Image.Image) -> bool:
    return image.mode in ("RGBA", "LA", "PA") or "transparency" in image.info


def alpha(image: Image.Image) -> np.ndarray:
    """(H, W) alpha in [0, 1] (linear: alpha is never sRGB-encoded); 1 without a channel."""
    return np.asarray(image.convert("RGBA"), np.float32)[..., 3] / 255.0
