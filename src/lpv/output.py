"""Writing frames to disk: each file is written to a temporary name and renamed, so an
interrupted run leaves no half-written file. Within lpv.staging.outputs() (every CLI run),
the renames wait until all of the run's files are written."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image

from . import staging


def write_atomically(path: Path, write) -> None:
    """Call write(temporary name), then rename it onto `path`: at once, or with the rest of
    the run's outputs inside lpv.staging.outputs(). OS errors become an InputError naming
    `path`."""
    stage = staging.current()
    if stage is None:
        with staging.outputs():
            return write_atomically(path, write)
    path = Path(path)
    tmp = stage.temporary(path)
    try:
        write(tmp)
    except OSError as exc:
        raise staging.cannot_write(path, exc) from None


def save_png(path: str | Path, image: np.ndarray) -> None:
    write_atomically(Path(path), lambda tmp: Image.fromarray(image).save(tmp, format="PNG"))


def save_aovs(directory: str | Path, aovs: dict) -> list[Path]:
    """Each AOV as linear float32 (H, W, 3) NAME.npy in `directory`."""
    written = []
    for name, array in aovs.items():
        path = Path(directory) / f"{name}.npy"
        write_atomically(
            path, lambda tmp, a=array: np.save(tmp, np.asarray(a, np.float32), allow_pickle=False)
        )
        written.append(path)
    return written
