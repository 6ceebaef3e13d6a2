"""Temporal stability: how much the indirect light changes from frame to frame while the
camera moves in small steps, with the cascades snapped and, for contrast, not.

The metric of a camera path is the mean over consecutive frames of
    mean |I_t - I_(t-1)| / mean I
on the indirect image I (linear radiance): 0 for a perfectly steady picture. Part of it is
the view's own change (the camera moves); both paths share that part, so the difference
between them is the flicker that snapping removes.

`world_matched` removes the view's part: it compares the light at the same surface points,
each pixel of frame t matched to where its world position falls in frame t-1 (bilinear,
where all four neighbours lie on the same surface), as the camera moves a fixed distance
(3 cm by default) a frame.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from .. import transforms
from ..gi import METHODS
from ..renderer import Renderer
from ..scene.model import Camera, Scene
from ..settings import Settings


def _moves(scene: Scene, settings: Settings, path: list[Camera]) -> float:
    """How far [cells] the finest unsnapped grid moves along the path: grids held at the
    scene's bounds stay put, and a path along which they do cannot show what snapping does."""
    lo, hi = scene.bounds()
    method, unsnapped = METHODS[settings.gi], replace(settings, snap=False)
    first, last = (method.place(lo, hi, cam, unsnapped)[0] for cam in (path[0], path[-1]))
    return float(np.linalg.norm(np.subtract(last.origin, first.origin))) / first.cell_size


def _side(cam: Camera) -> np.ndarray:
    """The unit direction perpendicular to the view, level."""
    side = transforms.cross3(cam.forward, cam.up)
    return side / np.linalg.norm(side)


def _moved(cam: Camera, step, frames: int) -> list[Camera]:
    """`cam` moved by the vector `step` [m] a frame, looking the same way."""
    return [
        Camera(cam.position + k * step, cam.target + k * step, cam.up, cam.fov)
        for k in range(frames)
    ]


def camera_path(
    scene: Scene, settings: Settings, frames: int, step_cells: float, camera: Camera | None = None
) -> tuple[list[Camera], str]:
    """`camera` (default the scene's) moved by `step_cells` of the finest cascade's cell per
    frame: sideways (perpendicular to the view, level), or forward where the grids cannot
    follow a sideways move (held at the scene's bounds). Returns the path and which way."""
    lo, hi = scene.bounds()
    cam = camera or scene.camera
    h = METHODS[settings.gi].place(lo, hi, cam, settings)[0].cell_size
    for name, direction in (("sideways", _side(cam)), ("forward", cam.forward)):  # noqa: B007
        path = _moved(cam, direction * (step_cells * h), frames)
        if _moves(scene, settings, path) >= 0.9 * step_cells * (frames - 1):
            break
    return path, name


def _reproject(prev: dict, cam: Camera, position: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Frame `prev`'s indirect light at world points `position` (P, 3) seen by `cam`
    (bilinear between pixel centres), and which points it found: inside the image, with all
    four neighbours on the surface through the point (normals within 8 degrees, the
    interpolated position within a quarter of the neighbours' spacing)."""
    h, w = prev["indirect"].shape[:2]
    clip = transforms.perspective(cam.fov, w / h, 0.01, 100.0) @ transforms.look_at(
        cam.position, cam.target, cam.up
    )
    q = np.c_[position, np.ones(len(position))] @ clip.T
    ok = q[:, 3] > 1e-6
    ndc = q[:, :2] / np.where(ok, q[:, 3], 1.0)[:, None]
    x = (ndc[:, 0] + 1) / 2 * w - 0.5  # pixel centres at i + 0.5; rows top to bottom
    y = (1 - ndc[:, 1]) / 2 * h - 0.5
    x0, y0 = np.floor(x).astype(int), np.floor(y).astype(int)
    ok &= (x0 >= 0) & (y0 >= 0) & (x0 < w - 1) & (y0 < h - 1)
    x0, y0 = np.where(ok, x0, 0), np.where(ok, y0, 0)
    fx, fy = (x - x0)[:, None], (y - y0)[:, None]
    corners = [(y0, x0, (1 - fx) * (1 - fy)), (y0, x0 + 1, fx * (1 - fy))]
    corners += [(y0 + 1, x0, (1 - fx) * fy), (y0 + 1, x0 + 1, fx * fy)]
    light = sum(wt * prev["indirect"][r, c] for r, c, wt in corners)
    at = sum(wt * prev["position"][r, c] for r, c, wt in corners)
    n0 = prev["normal"][y0, x0]
    for r, c, _ in corners:
        ok &= np.einsum("pk,pk->p", prev["normal"][r, c], n0) > np.cos(np.radians(8.0))
    spacing = np.linalg.norm(prev["position"][y0, x0 + 1] - prev["position"][y0, x0], axis=1)
    ok &= np.linalg.norm(at - position, axis=1) <= 0.25 * spacing + 1e-6
    return light, ok


def world_matched(
    renderer: Renderer, scene: Scene, frames: int = 12, step_m: float = 0.03, camera=None
) -> dict:
    """Mean over consecutive frames of sum |I_t(p) - I_(t-1)(p)| / sum I_t(p) over the
    surface points p that both frames see, the camera moving sideways `step_m` a frame;
    and the share of the pixels matched. Rendered with one sample per pixel: an edge
    pixel's antialiased light (Settings.edge_aa) blends surfaces, and is at no one point."""
    cam = camera or scene.camera
    path = _moved(cam, _side(cam) * step_m, frames)
    names = ("indirect", "position", "normal")
    settings = renderer.settings
    renderer.settings = replace(settings, edge_aa=False)
    try:
        shots = [renderer.render(scene, cam, aovs=names, image=False).aovs for cam in path]
    finally:
        renderer.settings = settings
    changes, matched = [], []
    for cam, prev, cur in zip(path, shots, shots[1:]):
        surface = np.abs(cur["position"]).sum(axis=2).ravel() > 0
        points = cur["position"].reshape(-1, 3)[surface]
        light, ok = _reproject(prev, cam, points)
        now = cur["indirect"].reshape(-1, 3)[surface][ok]
        changes.append(float(np.abs(now - light[ok]).sum() / max(now.sum(), 1e-30)))
        matched.append(float(ok.sum()) / surface.size)
    return {"step_m": step_m, "change": float(np.mean(changes)), "matched": min(matched)}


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
    out["world_matched"] = world_matched(renderer, scene, frames, camera=camera)
    return out
