"""Rendering an animation: frame i is the scene posed at t = i / fps (Scene.pose), and every
pass (G-buffer, shadow maps, RSMs, geometry volume, injection, propagation, shading) is run
again on it. Meshes keep their GPU copies; only their transforms change."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from . import output
from .errors import InputError
from .renderer import AOVS
from .tooling.progress import Progress
from .tooling.video import check_target, write_sequence


def render_sequence(
    renderer, scene, frames: int, fps: float, out, aovs_dir=None, progress: bool = True
) -> dict:
    """Render `frames` frames of `scene`'s animation with `renderer` into `out` (.mp4, .gif
    or a numbered-PNG pattern, lpv.tooling.video); with `aovs_dir`, frame i's AOVs also go to
    aovs_dir/0000.../color.npy etc. (lpv.output.save_aovs). A bar on stderr shows progress.

    Returns {"frames": n, "frame_ms": per-frame times, "median_ms", "uploads": the
    renderer's upload count after each frame}: it stays flat when only transforms change.
    """
    if frames < 1:
        raise InputError(f"--frames must be at least 1, got {frames}")
    if not (0 < fps < float("inf")):
        raise InputError(f"--fps must be a positive number, got {fps}")
    if scene.animation is None:
        raise InputError(f"scene {scene.name} has no animation to render (--animate)")
    check_target(out)
    width, height = renderer.settings.size
    bar = Progress(frames, progress, f"{scene.name} {width}x{height}")
    frame_ms, uploads = [], []

    def images():
        for i in range(frames):
            scene.pose(i / fps)
            frame = renderer.render(scene, aovs=AOVS if aovs_dir else ())
            if aovs_dir:
                output.save_aovs(Path(aovs_dir) / f"{i:04d}", frame.aovs)
            frame_ms.append(frame.timings["frame"])
            uploads.append(frame.info["uploads"])
            bar.step()
            yield frame.image

    try:
        written = write_sequence(out, fps, images())
    finally:
        bar.close()
    return {
        "frames": written,
        "frame_ms": frame_ms,
        "median_ms": float(np.median(frame_ms)),
        "uploads": uploads,
    }
