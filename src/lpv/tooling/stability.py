"""Temporal stability: how much the indirect light changes from frame to frame while the
camera moves in small steps, with the cascades snapped and, for contrast, not.

The metric of a camera path is the mean over consecutive frames of
    mean |I_t - I_(t-1)| / mean I
on the indirect image I (linear radiance): 0 for a perfectly steady picture. Part of it is
the view's own change (the camera moves); both paths share that part, so the difference
between them is the flicker that snapping removes.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from .. import cascades, transforms
from ..renderer import Renderer
from ..scene.model import Camera, Scene
from ..settings import Settings


def _moves(scene: Scene, settings: Settings, path: list[Camera]) -> float:
    """How far [cells] the finest unsnapped grid moves along the path: grids held at the
    scene's bounds stay put, and a path along which they do cannot show what snapping does."""
    lo, hi = scene.bounds()
    count = cascades.count_for(settings.cascades, lo, hi, path[0])
    first, last = (
        cascades.place(lo, hi, cam, settings.grid, count, settings.cascade_extent, snap=False)[0]
        for cam in (path[0], path[-1])
    )
    return float(np.linalg.norm(np.subtract(last.origin, first.origin))) / first.cell_size


def camera_path(
    scene: Scene, settings: Settings, frames: int, step_cells: float, camera: Camera | None = None
) -> tuple[list[Camera], str]:
    """`camera` (default the scene's) moved by `step_cells` of the finest cascade's cell per
    frame: sideways (perpendicular to the view, level), or forward where the grids cannot
    follow a sideways move (held at the scene's bounds). Returns the path and which way."""
    lo, hi = scene.bounds()
    cam = camera or scene.camera
    count = cascades.count_for(settings.cascades, lo, hi, cam)
    h = cascades.place(lo, hi, cam, settings.grid, count, settings.cascade_extent)[0].cell_size
    side = transforms.cross3(cam.forward, cam.up)
    side /= np.linalg.norm(side)
    for name, direction in (("sideways", side), ("forward", cam.forward)):  # noqa: B007 (returned)
        path = [
            Camera(
                position=cam.position + direction * (k * step_cells * h),
                target=cam.target + direction * (k * step_cells * h),
                up=cam.up,
                fov=cam.fov,
            )
            for k in range(frames)
        ]
        if _moves(scene, settings, path) >= 0.9 * step_cells * (frames - 1):
            break
    return path, name


def flicker(renderer: Renderer, scene: Scene, path: list[Camera]) -> float:
    images = [
        renderer.render(scene, cam, aovs=("indirect",), image=False).aovs["indirect"]
        for cam in path
    ]
    changes = [
        np.abs(b - a).mean() / max(float(b.mean()), 1e-30) for a, b in zip(images, images[1:])
    ]
    return float(np.mean(changes))


def run_stability(
    scene: Scene,
    settings: Settings,
    frames: int = 12,
    step_cells: float = 0.1,
    renderer: Renderer | None = None,
    camera: Camera | None = None,
) -> dict:
    """The metric on the same sub-cell camera path, snapped and unsnapped, with the
    geometry volume as the settings have it and from the RSMs alone (the camera's surfels
    change with the view, the RSMs' do not)."""
    renderer = renderer or Renderer(settings)
    path, direction = camera_path(scene, settings, frames, step_cells, camera)
    out = {
        "scene": scene.name,
        "frames": frames,
        "step_cells": step_cells,
        "direction": direction,
        "grid_moves_cells": _moves(scene, settings, path),
        "size": [settings.width, settings.height],
        "grid": settings.grid,
    }
    for name, snap, camera_surfels in (
        ("snapped", True, settings.camera_surfels),
        ("unsnapped", False, settings.camera_surfels),
        ("snapped_rsm_surfels", True, False),
        ("unsnapped_rsm_surfels", False, False),
    ):
        renderer.settings = replace(settings, snap=snap, camera_surfels=camera_surfels)
        out[name] = flicker(renderer, scene, path)
    renderer.settings = settings
    return out
