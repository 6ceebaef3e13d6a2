"""glTF's metallicRoughness and normal textures, as trimesh reads them (PIL images), into the
arrays Material holds. Both are linear data (not sRGB): metallicRoughness has roughness in
G and metallic in B (R, occlusion, is not read); a normal map holds tangent-space unit
vectors as (n + 1) / 2 in RGB (glTF: +x along u, +y along v, +z out of the surface)."""

from __future__ import annotations

import numpy as np


def _linear(image) -> np.ndarray:
    a = np.asarray(image.convert("RGB"), np.float32) / 255.0
    return np.ascontiguousarray(a)


def metal_rough_map(mat) -> np.ndarray | None:
    """(H, W, 2) [roughness, metallic] in [0, 1], multiplied by the factors when drawn."""
    image = getattr(mat, "metallicRoughnessTexture", None)
    return None if image is None else np.ascontiguousarray(_linear(image)[..., 1:3])


def normal_map(mat) -> np.ndarray | None:
    """(H, W, 3) tangent-space unit normals (normalTexture.scale is not read: 1)."""
    image = getattr(mat, "normalTexture", None)
    if image is None:
        return None
    n = _linear(image) * 2.0 - 1.0
    length = np.linalg.norm(n, axis=2, keepdims=True)
    flat = np.zeros_like(n)
    flat[..., 2] = 1.0
    return np.where(length > 1e-6, n / np.maximum(length, 1e-6), flat).astype(np.float32)
