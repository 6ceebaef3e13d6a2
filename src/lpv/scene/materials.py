"""trimesh's materials (glTF's PBRMaterial, OBJ's SimpleMaterial) as our Material."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image

from .images import alpha, has_alpha, linear_rgb
from .model import Material
from .mtl import obj_opacity
from .pbr_maps import metal_rough_map, normal_map
from .references import _gltf_json

GLTF_DEFAULT_CUTOFF = 0.5  # glTF 2.0's alphaCutoff when a MASK material gives none


def _unit_colour(value) -> np.ndarray:
    """RGB(A) in [0, 1]: trimesh keeps material colours as uint8 (so a glTF factor arrives
    rounded to 1/255), floats are taken as they are."""
    a = np.asarray(value).reshape(-1)
    return a / 255.0 if a.dtype.kind in "iu" else a.astype(np.float64)


def _gltf_opacity(mat, factor_alpha: float, image) -> tuple[np.ndarray | None, float]:
    """glTF alpha = baseColorFactor[3] * base-colour texture alpha, for MASK and BLEND.

    BLEND (sorted transparency) has no place in a deferred renderer whose lights see
    surfaces through shadow maps: it is treated as MASK with the cutoff 0.5, so the more
    opaque half of a blended surface stays and the rest is a hole. OPAQUE ignores alpha,
    as glTF says."""
    mode = str(getattr(mat, "alphaMode", None) or "OPAQUE").upper()
    if mode == "OPAQUE":
        return None, GLTF_DEFAULT_CUTOFF
    cutoff = getattr(mat, "alphaCutoff", None) if mode == "MASK" else None
    cutoff = GLTF_DEFAULT_CUTOFF if cutoff is None else float(cutoff)
    texels = alpha(image) if image is not None and has_alpha(image) else np.ones((1, 1), np.float32)
    return np.clip(factor_alpha * texels, 0.0, 1.0).astype(np.float32), cutoff


def _metallic_roughness(mat) -> tuple[float, float]:
    """glTF's roughnessFactor and metallicFactor (trimesh keeps None for an absent one).

    A file that gives neither is read as our Lambertian material (roughness 1, metallic 0),
    although glTF's default metallicFactor is 1: trimesh cannot tell whether the file had
    a pbrMetallicRoughness block at all, and many files (trimesh's own exports, OBJ
    conversions) leave the factors out of materials meant as plain colours; taking the
    default literally would turn them all into metal. A file that gives either factor gets
    glTF's default (1) for the other. The metallicRoughness texture multiplies them where
    it is drawn (pbr_maps.py; convert takes both defaults, 1, for a file with the map and
    neither factor)."""
    rough, metal = getattr(mat, "roughnessFactor", None), getattr(mat, "metallicFactor", None)
    if rough is None and metal is None:
        return 1.0, 0.0
    clip = lambda v: float(np.clip(1.0 if v is None else float(v), 0.0, 1.0))
    return clip(rough), clip(metal)


def convert(
    visual, name: str, folder: Path, emissive_strengths: dict | None = None, lenient: bool = False
) -> Material:
    """Base colour factor (linear, as glTF defines it), texture (sRGB, decoded), mask,
    roughness/metallic factors and emission (times the strength that `emissive_strengths`
    gives for the material's name). A texture that cannot be decoded is a ValueError, or
    with `lenient` left out (scene/texture_files.py has said so in its warning)."""
    mat = getattr(visual, "material", None)
    factor, image, opacity, cutoff = np.ones(4), None, None, GLTF_DEFAULT_CUTOFF
    roughness, metallic, maps = 1.0, 0.0, (None, None)
    if mat is not None and (hasattr(mat, "baseColorFactor") or hasattr(mat, "baseColorTexture")):
        roughness, metallic = _metallic_roughness(mat)
        maps = metal_rough_map(mat), normal_map(mat)
        if (
            maps[0] is not None
            and getattr(mat, "roughnessFactor", None) is None
            and getattr(mat, "metallicFactor", None) is None
        ):
            roughness, metallic = 1.0, 1.0  # glTF's defaults: the map alone decides
        if getattr(mat, "baseColorFactor", None) is not None:
            f = _unit_colour(mat.baseColorFactor)
            factor = np.append(f[:3], f[3] if len(f) > 3 else 1.0)
        image = getattr(mat, "baseColorTexture", None)
        if image is not None and not isinstance(image, Image.Image):  # trimesh kept an index
            raise ValueError(f"material {name!r}: its base colour texture could not be read")
        image = _decodable(image, name, lenient)
        opacity, cutoff = _gltf_opacity(mat, float(factor[3]), image)
    elif mat is not None:  # SimpleMaterial from OBJ/MTL
        if getattr(mat, "diffuse", None) is not None:
            factor[:3] = _unit_colour(mat.diffuse)[:3]
        image = _decodable(getattr(mat, "image", None), name, lenient)
        opacity = obj_opacity(mat, folder)
    texture = linear_rgb(image) if image is not None else None
    # Filtering and mipmaps average texels, so a map at or above the cutoff everywhere has
    # no hole anywhere: drawn as opaque, it costs nothing.
    if opacity is not None and opacity.min() >= cutoff:
        opacity = None
    return Material(
        name=name,
        albedo=tuple(np.clip(factor[:3], 0.0, 1.0)),
        texture=texture,
        opacity=opacity,
        alpha_cutoff=cutoff,
        roughness=roughness,
        metallic=metallic,
        emission=_gltf_emission(mat, emissive_strengths or {}),
        metal_rough=maps[0],
        normal_map=maps[1],
    )


def _decodable(image, name: str, lenient: bool):
    """`image` once its pixels are decoded (trimesh decodes lazily), None if they cannot be
    and `lenient`."""
    if image is None:
        return None
    try:
        image.load()
    except Exception:  # noqa: BLE001 - PIL's decoders raise many kinds: all mean corrupt
        if lenient:
            return None
        raise ValueError(
            f"material {name!r}: its base colour texture cannot be decoded "
            f"(--lenient renders without it)"
        ) from None
    return image


def _gltf_emission(mat, strengths: dict) -> tuple:
    """glTF's emissiveFactor (linear RGB, in [0, 1]) times KHR_materials_emissive_strength's
    emissiveStrength, as radiance: glTF gives emission no physical unit, we read 1 as
    1 W/(m^2 sr). Not read: emissiveTexture (the factor alone is used)."""
    factor = getattr(mat, "emissiveFactor", None)
    if factor is None:
        return (0.0, 0.0, 0.0)
    strength = strengths.get(getattr(mat, "name", None), 1.0)
    return tuple(float(x) * strength for x in np.clip(_unit_colour(factor)[:3], 0.0, None))


def gltf_emissive_strengths(path: Path) -> dict:
    """{material name: emissiveStrength} of a .gltf/.glb's KHR_materials_emissive_strength,
    read from its JSON (trimesh drops the extension; its materials keep their names). A name
    used by more than one material is left out: it would not say which one is meant."""
    tree = _gltf_json(path) if path.suffix.lower() in (".gltf", ".glb") else None
    materials = tree.get("materials") if isinstance(tree, dict) else None
    if not isinstance(materials, list):
        return {}
    names = [m.get("name") if isinstance(m, dict) else None for m in materials]
    out = {}
    for name, m in zip(names, materials):
        ext = (
            (m.get("extensions") or {}).get("KHR_materials_emissive_strength") or {}
            if isinstance(m, dict)
            else {}
        )
        value = ext.get("emissiveStrength") if isinstance(ext, dict) else None
        if (
            isinstance(name, str)
            and names.count(name) == 1
            and isinstance(value, (int, float))
            and 0 <= value < float("inf")
        ):
            out[name] = float(value)
    return out
