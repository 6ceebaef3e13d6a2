"""The interface every indirect-light method implements, and what a frame hands it."""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass
from functools import cached_property

from .. import cascades
from ..frame_plan import CascadePlan, FramePlan
from ..gpu.passes.geometry import GeometryPass
from ..gpu.passes.shade import Materials
from ..gpu.volume import volume_bytes
from ..grid import Grid


@dataclass(frozen=True)
class CascadeInputs:
    """One cascade's plan (its grid, RSM views and stretch of the path) and its RSMs, one
    per view."""

    plan: CascadePlan
    rsms: tuple

    @property
    def grid(self) -> Grid:
        return self.plan.grid


@dataclass(frozen=True)
class FrameInputs:
    """What a frame has made before its indirect light: its plan, the RSMs of every view
    in plan.rsm_views, the camera's G-buffer and direct light, a bound on the lamps'
    largest per-cell sum [W/sr], and with lamp_bounce the camera patches lit by the
    lamps."""

    plan: FramePlan
    rsms: list
    gbuffer: object
    direct: object
    lamp_bound: float = 0.0
    bounce: object = None

    @cached_property
    def cascades(self) -> tuple[CascadeInputs, ...]:
        """Per cascade, finest first."""
        return tuple(
            CascadeInputs(c, tuple(self.rsms[i] for i in c.rsms)) for c in self.plan.cascades
        )

    @property
    def grids(self) -> list[Grid]:
        return self.plan.grids

    @property
    def bounds(self) -> tuple:
        return self.plan.bounds

    @property
    def eye(self) -> tuple:
        """The camera's position."""
        return tuple(self.plan.camera.position)

    def scene_rsms(self) -> list:
        """The RSMs that see the whole scene: the coarsest cascade's."""
        return [self.rsms[i] for i in self.plan.scene_rsms]


@dataclass(frozen=True)
class VolumeLight:
    """SH light per cascade, as shade.glsl reads it: `textures` (a layer per cascade), with
    more than one cascade of the propagation `fars` (the light beyond the first
    far_from(near) steps, lpv/cascades.py; else None), `early` for the glossy march (None:
    no glossy term), the lookup's offset along the normal [cells] and `occluders`, each
    cascade's geometry volume texture for a visibility-aware lookup (None: trilinear)."""

    textures: object
    fars: object = None
    early: object = None
    lookup_offset: float = 0.0
    occluders: tuple | None = None


class GIMethod:
    """One way to light a frame indirectly. `volume`: it fills SH cascades that the shade
    pass, the glossy march, the viewer and cascades() read; else it has no grids.
    `lamp_bounce`: it takes the lamps' first bounce as the camera's lit patches."""

    volume = True
    lamp_bounce = True
    volumes_kind: str | None = None  # the Renderer.resources kind of its light volumes

    def __init__(self, renderer):
        self.renderer = weakref.proxy(renderer)  # no cycle: a dropped renderer is freed at once

    def check(self, settings) -> None:
        """Raise InputError where the settings cannot run on this context."""
        self.renderer.check_grid(
            settings.grid,
            settings.occlusion and self.uses_occlusion,
            self.light_volume_bytes(settings),
        )

    uses_occlusion = True
    # What its geometry volumes are built from where the settings leave it open
    # (Settings.geometry): the propagation's were tuned on the paper's surfels.
    geometry_default = "surfels"

    def geometry_source(self, settings) -> str:
        return settings.geometry or self.geometry_default

    @classmethod
    def light_volume_bytes(cls, settings) -> int:
        """One light volume's storage buffer [bytes] (gpu/volume.py), 0 without volumes."""
        return volume_bytes(settings.grid) if cls.volume else 0

    @classmethod
    def volume_bytes(cls, settings, cascades: int) -> int:
        """An estimate of the GPU memory of its volumes and geometry volumes [bytes]."""
        return 0

    @classmethod
    def beyond(cls, lo, hi, camera) -> int:
        """Cascades coarser than the scene, beside those that cover it (cascades.BEYOND:
        the propagation's light reaches farther in them)."""
        return cascades.BEYOND

    @classmethod
    def place(cls, lo, hi, camera, settings) -> list[Grid]:
        """The method's cascades (finest first), decided before any GL call (FramePlan)."""
        beyond = cls.beyond(lo, hi, camera)
        count = cascades.count_for(settings.cascades, lo, hi, camera, beyond)
        return cascades.place(
            lo,
            hi,
            camera,
            settings.grid,
            count,
            settings.cascade_extent,
            settings.snap,
            beyond,
        )

    def geometry(self, count: int) -> PassList:
        """A geometry volume per cascade (gpu/passes/geometry.py), kept between frames."""
        r, n = self.renderer, self.renderer.settings.grid
        return r.resources.get(
            "geometry",
            (n, count),
            lambda: PassList(GeometryPass(r.ctx, r.programs, n) for _ in range(count)),
        )

    def build_geometry(
        self, geometry: GeometryPass, frame: FrameInputs, c: int, albedo: bool = False
    ) -> None:
        """Cascade c's geometry volume from the scene's triangles (Settings.geometry), or
        from its RSMs' surfels (those of patches larger than a cell go to coarser cascades;
        the coarsest takes all) and the camera's."""
        s, cascade = self.renderer.settings, frame.cascades[c]
        gbuffer, grid = frame.gbuffer, cascade.grid
        if self.geometry_source(s) == "triangles":
            geometry.voxelize(self.renderer.buffers, frame.plan.scene, grid, albedo=albedo)
            return
        max_area = grid.cell_size**2 if c < len(frame.grids) - 1 else math.inf
        geometry.run(
            grid,
            [(m.position, m.normal, m.albedo) for m in cascade.rsms],
            [(gbuffer.position, gbuffer.normal, gbuffer.albedo)] if s.camera_surfels else [],
            albedo=albedo,
            max_area=max_area,
        )

    def indirect(self, frame: FrameInputs, glossy: bool) -> VolumeLight | None:
        """Run the method's passes; return what the shade pass reads (None: no indirect)."""
        raise NotImplementedError

    def shade(self, frame: FrameInputs, light: VolumeLight | None, table, eye):
        """The final pass (its color, indirect and glossy textures), run."""
        r, s = self.renderer, self.renderer.settings
        final = r.resources.get("shade", s.size, lambda: r.make_shade())
        grids = frame.grids or [Grid.fit(*frame.bounds, s.grid)]
        with r.timer("shade"):
            final.run(
                frame.gbuffer,
                frame.direct.radiance,
                light,
                grids,
                s.damping,
                Materials(table, eye) if table is not None else None,
            )
        return final


class PassList(list):
    """Passes kept per cascade, released together."""

    def release(self):
        for p in self:
            p.release()
