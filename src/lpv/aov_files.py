"""AOVs on disk in either format the command line offers (--aov-format): one NAME.npy per AOV
(float32) or one multi-layer EXR, DIR/aovs.exr (lpv/exr.py); and the pictures (-o): PNG
(tone-mapped) or EXR (linear colour)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from . import exr, output
from .errors import InputError

FORMATS = ("npy", "exr")
EXR_NAME = "aovs.exr"
PICTURES = (".png", ".exr")


def add_arguments(p, aovs_help: str | None = None) -> None:
    p.add_argument(
        "--aov-format",
        default="npy",
        choices=FORMATS,
        help="--aovs as one NAME.npy per AOV (default) or one multi-layer "
        f"{EXR_NAME} (layers NAME.R/G/B)",
    )
    p.add_argument(
        "--exr-precision",
        default="float",
        choices=tuple(exr.PRECISIONS),
        help="EXR channels as 32-bit float (default) or half",
    )


def check_picture(path) -> None:
    if path and Path(path).suffix.lower() not in PICTURES:
        raise InputError(f"output {path} must be a .png or .exr file")


def save_picture(path, image: np.ndarray | None, color: np.ndarray, precision: str) -> None:
    """PNG: the tone-mapped `image`; EXR: the linear `color`."""
    if Path(path).suffix.lower() == ".exr":
        exr.write_rgb(path, color, precision)
    else:
        output.save_png(path, image)


def save(directory, aovs: dict, fmt: str = "npy", precision: str = "float") -> list[Path]:
    if fmt == "exr":
        path = Path(directory) / EXR_NAME
        exr.write_layers(path, aovs, precision)
        return [path]
    return output.save_aovs(directory, aovs)


def load(path) -> dict:
    """AOVs saved by `save`: a directory of NAME.npy, a directory holding aovs.exr, or an
    .exr file."""
    path = Path(path)
    if path.is_dir() and (path / EXR_NAME).is_file():
        path = path / EXR_NAME
    if path.suffix.lower() == ".exr":
        return exr.read(path)
    if not path.is_dir():
        raise InputError(f"{path}: neither a folder of .npy AOVs nor an .exr file")
    out = {}
    for f in sorted(path.glob("*.npy")):
        try:
            out[f.stem] = np.load(f, allow_pickle=False).astype(np.float32)
        except (OSError, ValueError) as exc:
            raise InputError(f"{f}: cannot read ({exc})") from None
    if not out:
        raise InputError(f"{path}: no .npy AOVs in it")
    return out
