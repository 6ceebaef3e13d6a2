"""--gi lpv: the VPLs are injected into each cascade and propagate cell to cell
(gpu/passes/inject.py, geometry.py, propagate.py); a nested cascade's light enters from
its parent (lpv/cascades.py has the split of the light between cascades)."""

from __future__ import annotations

import math

from ..cascades import CascadeSchedule
from ..gpu.passes.geometry import FaceBlocking, geometry_bytes
from ..gpu.passes.inject import InjectPass, fixed_point_scale
from ..gpu.passes.propagate import (
    FarSplit,
    Inflow,
    Occlusion,
    Reflection,
    Snapshot,
    Volumes,
)
from ..gpu.passes.shade import GLOSSY_CELLS
from ..gpu.volume import LightVolume, VolumeTextures, volume_bytes
from .base import FrameInputs, GIMethod, VolumeLight


class Propagation(GIMethod):
    @classmethod
    def volume_bytes(cls, settings, cascades: int) -> int:
        """Six working volumes, per cascade its accumulated, far and glossy layers, and its
        geometry volume (sums, occluders, albedo)."""
        n = settings.grid
        return (6 + 3 * cascades) * volume_bytes(n) + geometry_bytes(n) * cascades

    volumes_kind = "volumes"

    def indirect(self, frame: FrameInputs, glossy: bool) -> VolumeLight:
        """Inject (the RSMs' VPLs, and the lamp buffer's lamps, or with frame.bounce the
        camera patches' VPLs of their light instead), build the geometry volume and
        propagate, cascade by cascade, coarsest first; leave every cascade's accumulated
        light in its layer of the textures, that beyond its first far_from steps in its
        layer of fars and, for the glossy march, the accumulation GLOSSY_CELLS steps before
        the last in its layer of early; each cascade's steps, inflow and far split are its
        stretch of the plan's CascadeSchedule. Light is kept within a cell of the scene's
        bounds: Grid.cells_around."""
        r, s = self.renderer, self.renderer.settings
        ctx, timer, grids = r.ctx, r.timer, frame.grids
        volumes = r.resources.get(
            "volumes",
            (s.grid, len(grids)),
            lambda: PropagationVolumes(ctx, s.grid, len(grids), frame.plan.schedule),
        )
        early = (
            r.resources.get(
                "glossy_early",
                (s.grid, len(grids)),
                lambda: VolumeTextures(ctx, s.grid, len(grids)),
            )
            if glossy
            else None
        )
        inject = r.resources.get("inject", s.grid, lambda: InjectPass(ctx, r.programs, s.grid))
        geometry = self.geometry(len(grids)) if s.occlusion else None
        if geometry is not None:
            face_blocking = r.resources.get(
                "faces", s.grid, lambda: FaceBlocking(ctx, r.programs, s.grid)
            )
        bounce = frame.bounce
        for c in reversed(range(len(grids))):
            cascade = frame.cascades[c]
            grid, stretch = cascade.grid, cascade.plan.stretch
            # Patches larger than a cell go to coarser cascades; the coarsest takes all.
            max_area = grid.cell_size**2 if c < len(grids) - 1 else math.inf
            # The sums' fixed-point scale: bounded by the VPLs, and by the lamps (injected as
            # they are, or their bounce as VPLs of the camera's patches).
            vpl_flux = sum(v.max_flux for v in cascade.plan.rsm_views)
            scale = (
                fixed_point_scale(vpl_flux, frame.lamp_bound)
                if bounce is None
                else fixed_point_scale(vpl_flux + bounce.max_flux(frame.lamp_bound))
            )
            with timer("inject"):
                inject.add(list(cascade.rsms) + ([bounce] if bounce else []), grid, scale, max_area)
            if r.lamp_buffer.count and bounce is None:
                # Every cascade that contains a lamp gets it, as every cascade gets the VPLs.
                with timer("inject_lamps"):
                    r.point_light_pass.run(r.lamp_buffer, grid, scale, inject.sums)
            with timer("inject"):
                inject.resolve(grid, scale, volumes.a, volumes.acc)
            occlusion = None
            if geometry is not None:
                with timer("geometry"):
                    self.build_geometry(geometry[c], frame, c, albedo=s.bounces > 1)
                    face_blocking.run(geometry[c].occluders)
                reflection = (
                    Reflection(s.bounces, geometry[c].albedo, volumes.reflected(ctx))
                    if s.bounces > 1
                    else None
                )
                occlusion = Occlusion(geometry[c].occluders, face_blocking.buffer, reflection)
            inflow = (
                Inflow(volumes.textures, volumes.fars, grids, stretch.parent)
                if stretch.parent is not None
                else None
            )
            snapshot = None
            if early is not None:
                after = max(stretch.steps - GLOSSY_CELLS, 0)
                snapshot = Snapshot(after, lambda acc, c=c: early.upload(acc, c))
            far = FarSplit(volumes.far, stretch.far_from) if stretch.far_from is not None else None
            with timer("propagate"):
                r.propagate_pass.run(
                    grid,
                    stretch.steps,
                    Volumes(volumes.a, volumes.b, volumes.acc),
                    occlusion,
                    inflow,
                    snapshot,
                    far,
                    keep=grid.cells_around(*frame.bounds),
                    kernel=s.kernel,
                )
                volumes.textures.upload(volumes.acc, c)
                if far is not None:
                    volumes.fars.upload(volumes.far, c)
        return VolumeLight(volumes.textures, volumes.fars, early)


class PropagationVolumes:
    """The light volumes of one grid size: two for ping-pong steps, their sum, and the
    sums' textures for the trilinear lookup, a layer per cascade."""

    def __init__(self, ctx, n: int, layers: int, schedule: CascadeSchedule):
        self.n = n
        self.a, self.b, self.acc = (LightVolume(ctx, n) for _ in range(3))
        self.textures = VolumeTextures(ctx, n, layers)
        # Each cascade's light beyond its first schedule.far_from steps, summed in `far` as it
        # propagates; one volume has no far light.
        split = schedule.far_from is not None
        self.far = LightVolume(ctx, n) if split else None
        self.fars = VolumeTextures(ctx, n, layers) if split else None
        self.reflected_volume = None  # made on first use (bounces > 1)

    def _made(self) -> list:
        return [
            v
            for v in (
                self.a,
                self.b,
                self.acc,
                self.textures,
                self.far,
                self.fars,
                self.reflected_volume,
            )
            if v is not None
        ]

    @property
    def nbytes(self) -> int:
        return sum(v.nbytes for v in self._made())

    def reflected(self, ctx) -> LightVolume:
        """The next bounce's light, summed as a bounce propagates (bounces > 1)."""
        if self.reflected_volume is None:
            self.reflected_volume = LightVolume(ctx, self.n)
        return self.reflected_volume

    def release(self):
        for v in self._made():
            v.release()
