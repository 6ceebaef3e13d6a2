"""OpenEXR files through the OpenEXR package: linear colour (R, G, B) and multi-layer AOV
files (channels NAME.R, NAME.G, NAME.B per AOV, as Nuke, Blender and oiiotool read layers),
in half or full float, ZIP-compressed. Written to a temporary name and renamed."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .errors import InputError
from .output import write_atomically

PRECISIONS = {"half": np.float16, "float": np.float32}


def _rgb(array, name: str, dtype) -> np.ndarray:
    a = np.asarray(array)
    if a.ndim != 3 or a.shape[2] != 3:
        raise ValueError(f"{name}: an EXR layer needs (H, W, 3) data, got {a.shape}")
    return np.ascontiguousarray(a, dtype=dtype)


def _write(path: Path, channels: dict) -> None:
    import OpenEXR

    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}

    def write(tmp):
        with OpenEXR.File(header, channels) as f:
            f.write(str(tmp))

    write_atomically(Path(path), write)


def write_rgb(path: str | Path, rgb: np.ndarray, precision: str = "float") -> None:
    """Linear (H, W, 3) colour as the channels R, G, B."""
    _write(Path(path), {"RGB": _rgb(rgb, "colour", PRECISIONS[precision])})


def write_layers(path: str | Path, layers: dict, precision: str = "float") -> None:
    """Each (H, W, 3) AOV as the layer NAME (channels NAME.R, NAME.G, NAME.B) of one file."""
    dtype = PRECISIONS[precision]
    _write(Path(path), {name: _rgb(a, name, dtype) for name, a in layers.items()})


def read(path: str | Path) -> dict:
    """{layer: (H, W, 3) float32} of an EXR file; a file of plain R, G, B channels is the
    layer "color". Layers missing one of R, G, B are left out."""
    import OpenEXR

    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: no such file")
    try:
        with OpenEXR.File(str(path), separate_channels=True) as f:
            channels = {name: np.array(c.pixels) for name, c in f.channels().items()}
    except Exception as exc:  # noqa: BLE001 (the bindings raise RuntimeError and others)
        raise InputError(f"{path}: cannot read EXR ({str(exc).strip().splitlines()[0]})") from None
    layers: dict = {}
    for name, pixels in channels.items():
        layer, _, channel = name.rpartition(".")
        layers.setdefault(layer or "color", {})[channel] = pixels
    return {
        name: np.stack([c[k] for k in "RGB"], axis=2).astype(np.float32)
        for name, c in layers.items()
        if all(k in c for k in "RGB")
    }
