"""What a frame draws, decided in numpy before any GL call: Renderer.render builds a FramePlan
and then executes it pass by pass (as pygfx's renderer flattens the scene into a FlatScene
before it draws).

The plan holds the lamps the frame lights (chosen with the last metered exposure), the light
views (one per shadow map of the whole scene, a shadowed point light's six cube faces), the
shadow maps' views (a sun's fitted to the camera), the camera's clip planes, and per cascade
its grid, its RSM views and its stretch of the light's path (lpv/cascades.py
CascadeSchedule: steps, inflow parent, near/far split).

RSM layout: with camera-centred cascades each cascade has its own views, one per light view
(a sun's follow the cascade, the others are the light's own, shared); the RSM pass renders
them cascade after cascade, `rsm_views`. Otherwise (one grid fitted to the scene, or no
grid) the RSMs are the light views themselves.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import lamp_set, transforms
from .cascades import CascadeSchedule, Stretch
from .gpu.lights import LightView, follows_focus, light_views, shadow_views
from .grid import Grid
from .lamp_set import LampSet
from .scene.model import Camera, Scene
from .settings import Settings


@dataclass(frozen=True)
class CascadePlan:
    """One light volume: where it sits, its RSM views (one per light view, in the lights'
    order) and their place `rsms` in FramePlan.rsm_views, and its stretch of the path."""

    grid: Grid
    rsm_views: tuple[LightView, ...]
    rsms: range
    stretch: Stretch


@dataclass(frozen=True)
class FramePlan:
    """A frame's decisions (module docstring). `scene` has only the shadow-casting lights
    (lamp_set.split): its unshadowed point lights and emissive surfaces are `lamps`."""

    scene: Scene
    camera: Camera
    settings: Settings
    lamps: LampSet
    bounds: tuple  # the scene's (lo, hi)
    light_views: tuple[LightView, ...]
    shadow_views: tuple[LightView, ...]
    rsm_views: tuple[LightView, ...]
    rsm_min_sizes: tuple[float, ...] | None  # per RSM view: meshes smaller are left out [m]
    cascades: tuple[CascadePlan, ...]  # finest first; none for a method without volumes
    schedule: CascadeSchedule
    clip: tuple[float, float]  # the camera's near and far planes [m]
    exposure: float | None  # fixed (settings or scene), or None: metered from this frame

    @classmethod
    def build(
        cls, scene: Scene, camera: Camera, settings: Settings, method, metered: float
    ) -> FramePlan:
        """The plan of `scene` seen from `camera` with `settings`, for the GI method class
        `method` (gi.METHODS: its `volume` and place()); `metered` is the last frame's
        automatic exposure, which sets the lamps' cut-off when the exposure is automatic."""
        s = settings
        # Unshadowed point lights skip the shadow maps and RSMs: injected and lit directly.
        # Emissive surfaces light the scene the same way (lamp_set.emissive).
        scene, lamps = lamp_set.split(scene)
        exposure = s.exposure_for(scene)
        lamps = lamp_set.select(
            lamps,
            s.max_lights,
            exposure or metered,
            s.light_cutoff,
            extra=lamp_set.emissive(scene),
        )
        lo, hi = scene.bounds()
        # Direct light: a view per shadow map (a shadowed point light has six; one without
        # shadows has none here).
        own = [light_views(light, lo, hi) for light in scene.lights]
        views = tuple(v for light_own in own for v in light_own)
        # Shadow maps: a sun's fitted to what the camera sees (its cascades), the rest as own.
        shadowed = tuple(
            v
            for light, light_own in zip(scene.lights, own)
            for v in shadow_views(
                light,
                light_own,
                lo,
                hi,
                camera,
                s.width / s.height,
                s.shadow_cascades,
                s.shadow_map,
            )
        )
        grids = method.place(lo, hi, camera, s) if method.volume else []
        schedule = CascadeSchedule(s.steps, len(grids))
        if grids and s.cascades != 0:  # camera-centred cascades: RSM views per cascade
            per_cascade = [_cascade_rsm_views(scene, own, grid, lo, hi, s) for grid in grids]
            rsm_views = tuple(v for cascade_views in per_cascade for v in cascade_views)
            # A cascade coarser than the finest leaves out meshes smaller than its cells.
            min_sizes = tuple(
                grid.cell_size if c > 0 else 0.0
                for c, grid in enumerate(grids)
                for _ in range(len(views))
            )
            ranges = [range(c * len(views), (c + 1) * len(views)) for c in range(len(grids))]
        else:  # the RSMs see the whole scene, as the shadow maps do
            per_cascade = [views] * len(grids)
            rsm_views, min_sizes = views, None
            ranges = [range(len(views))] * len(grids)
        cascades = tuple(
            CascadePlan(grid, tuple(cv), r, schedule.stretch(c))
            for c, (grid, cv, r) in enumerate(zip(grids, per_cascade, ranges))
        )
        return cls(
            scene,
            camera,
            s,
            lamps,
            (lo, hi),
            views,
            shadowed,
            rsm_views,
            min_sizes,
            cascades,
            schedule,
            _clip_planes(lo, hi, camera),
            exposure,
        )

    @property
    def grids(self) -> list[Grid]:
        return [c.grid for c in self.cascades]

    @property
    def scene_rsms(self) -> range:
        """The RSMs that see the whole scene (the coarsest cascade's), in rsm_views."""
        lights = len(self.light_views)
        return range(len(self.rsm_views) - lights, len(self.rsm_views))


def _cascade_rsm_views(scene: Scene, own: list, grid: Grid, lo, hi, s: Settings) -> list:
    """A camera-centred cascade's RSM views, one per light view: a sun's covers the cascade
    (within the scene), snapped to whole texels (unless settings.snap is off); a spot's or
    point light's views (six, its cube's faces) do not depend on the cascade, and every
    cascade takes the same objects, `own` (per light, as the shadow maps'), so that RSMPass
    renders them once where the cascades draw the same meshes."""
    radius = float(np.linalg.norm(hi - lo)) / 2
    g_lo = np.maximum(np.asarray(grid.origin), lo)
    g_hi = np.minimum(np.asarray(grid.origin) + grid.cell_size * grid.n, hi)
    focus = ((g_lo + g_hi) / 2, min(math.sqrt(3) / 2 * grid.cell_size * grid.n, radius))
    views = []
    for light, light_own in zip(scene.lights, own):
        views += (
            light_views(light, lo, hi, focus=focus, texels=s.rsm if s.snap else None)
            if follows_focus(light)
            else light_own
        )
    return views


def _clip_planes(lo, hi, camera: Camera) -> tuple[float, float]:
    """Near and far planes that take in the whole scene's box from the camera."""
    corners = transforms.box_corners(lo, hi)
    far = float(np.max(np.linalg.norm(corners - camera.position, axis=1))) * 1.01
    return far * 1e-3, far
