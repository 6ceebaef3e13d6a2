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

from . import cascades
from .renderer import Renderer
from .scene.model import Camera, Scene
from .settings import Settings


def camera_path(scene: Scene, settings: Settings, frames: int, step_cells: float) -> list[Camera]:
    """The scene's camera moved sideways (perpendicular to its view, level) by `step_cells`
    of the finest cascade's cell per frame."""
    lo, hi = scene.bounds()
    cam = scene.camera
    count = cascades.count_for(settings.cascades, lo, hi, cam)
    h = cascades.place(lo, hi, cam, settings.grid, count, settings.cascade_extent)[0].cell_size
    side = np.cross(cam.forward, cam.up)
    side /= np.linalg.norm(side)
    path = []
    for k in range(frames):
        shift = side * (k * step_cells * h)
        path.append(Camera(position=cam.position + shift, target=cam.target + shift,
                           up=cam.up, fov=cam.fov))
    return path


def flicker(renderer: Renderer, scene: Scene, path: list[Camera]) -> float:
    images = [renderer.render(scene, cam, aovs=("indirect",), image=False).aovs["indirect"]
              for cam in path]
    changes = [np.abs(b - a).mean() / max(float(b.mean()), 1e-30)
               for a, b in zip(images, images[1:])]
    return float(np.mean(changes))


def run_stability(scene: Scene, settings: Settings, frames: int = 12, step_cells: float = 0.1,
                  renderer: Renderer | None = None) -> dict:
    """The metric on the same sub-cell camera path, snapped and unsnapped, with the
    geometry volume as the settings have it and from the RSMs alone (the camera's surfels
    change with the view, the RSMs' do not)."""
    renderer = renderer or Renderer(settings)
    path = camera_path(scene, settings, frames, step_cells)
    out = {"scene": scene.name, "frames": frames, "step_cells": step_cells,
           "size": [settings.width, settings.height], "grid": settings.grid}
    for name, snap, camera_surfels in (("snapped", True, settings.camera_surfels),
                                       ("unsnapped", False, settings.camera_surfels),
                                       ("snapped_rsm_surfels", True, False),
                                       ("unsnapped_rsm_surfels", False, False)):
        renderer.settings = replace(settings, snap=snap, camera_surfels=camera_surfels)
        out[name] = flicker(renderer, scene, path)
    renderer.settings = settings
    return out
