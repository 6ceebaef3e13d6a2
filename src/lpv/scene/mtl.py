"""Alpha masks of OBJ materials: the MTL `map_d` (dissolve) map and `d` factor.

trimesh reads Kd and map_Kd and hands every other MTL statement over as its tokens
(SimpleMaterial.kwargs); the dissolve map is read here.

Choices, where MTL is loose:
- opacity = d * map_d(uv), the dissolve factor scaling its map as in the MTL definition.
- map_d's channel: `-imfchan r|g|b|m|l` where given; otherwise the image's alpha if it has
  one (exporters such as Blender's point map_d at the RGBA base-colour image), else its
  luminance (the MTL default for scalar maps). Map values are linear, not sRGB-decoded.
- `d` < 1 without a map_d leaves the material opaque: a constant dissolve is translucency
  (glass, a veil), which an alpha test could only render as all there or all gone.
- Alpha cutoff 0.5, the glTF default (MTL has no cutoff).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image

from .images import alpha, has_alpha

# Options of MTL map statements and how many arguments each takes; -o, -s and -t take one
# to three numbers.
_OPTION_ARGS = {
    "-blendu": 1,
    "-blendv": 1,
    "-bm": 1,
    "-boost": 1,
    "-cc": 1,
    "-clamp": 1,
    "-imfchan": 1,
    "-mm": 2,
    "-texres": 1,
    "-o": 3,
    "-s": 3,
    "-t": 3,
}
_VARIADIC = ("-o", "-s", "-t")


def _is_number(token: str) -> bool:
    try:
        float(token)
    except ValueError:
        return False
    return True


def map_file(tokens: list[str]) -> tuple[str, dict]:
    """The file name (which may hold spaces) and the options of an MTL map statement's
    arguments, e.g. ['-clamp', 'on', 'leaf mask.png'] -> ('leaf mask.png', {'-clamp': ['on']})."""
    options, i = {}, 0
    while i < len(tokens) and tokens[i].lower() in _OPTION_ARGS:
        key = tokens[i].lower()
        count = _OPTION_ARGS[key]
        args = []
        for token in tokens[i + 1 : i + 1 + count]:
            if key in _VARIADIC and args and not _is_number(token):
                break
            args.append(token)
        options[key] = args
        i += 1 + len(args)
    return " ".join(tokens[i:]), options


def _channel(image: Image.Image, imfchan: str | None) -> np.ndarray:
    """The scalar channel of `image` that a dissolve map means, in [0, 1]."""
    if imfchan in ("r", "g", "b"):
        return np.asarray(image.convert("RGB"), np.float32)[..., "rgb".index(imfchan)] / 255.0
    if imfchan == "m" or (imfchan is None and has_alpha(image)):
        return alpha(image)
    return np.asarray(image.convert("L"), np.float32) / 255.0


def obj_opacity(material, folder: Path) -> np.ndarray | None:
    """(H, W) opacity of a trimesh SimpleMaterial from OBJ/MTL, or None where it is opaque.

    Raises ValueError for a dissolve value outside [0, 1] and OSError for a map that cannot
    be read (the caller turns both into the one-line error)."""
    extra = {k.lower(): v for k, v in (getattr(material, "kwargs", None) or {}).items()}
    tokens = extra.get("map_d")
    if not tokens:
        return None
    d = 1.0
    if extra.get("d"):
        d = float(extra["d"][0])
        if not 0.0 <= d <= 1.0:
            raise ValueError(f"material {material.name!r}: dissolve d must be in [0, 1]")
    name, options = map_file(list(tokens))
    imfchan = (options.get("-imfchan") or [None])[0]
    with Image.open(folder / name) as image:
        return d * _channel(image, imfchan.lower() if imfchan else None)
