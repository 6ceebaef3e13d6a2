"""--gi lpv: the VPLs are injected into each cascade and propagate cell to cell
(gpu/passes/inject.py, geometry.py, propagate.py); a nested cascade's light enters from
its parent (lpv/cascades.py has the split of the light between cascades)."""

from __future__ import annotations

import math

from .. import cascades
from ..gpu.passes.geometry import FaceBlocking
from ..gpu.passes.inject import InjectPass, fixed_point_scale
from ..gpu.passes.shade import GLOSSY_CELLS
from ..gpu.volume import LightVolume, VolumeTextures
from .base import FrameInputs, GIMethod, VolumeLight


class Propagation(GIMethod):
    def indirect(self, frame: FrameInputs, glossy: bool) -> VolumeLight:
        """Inject (the RSMs' VPLs, and the lamp buffer's lamps, or with frame.bounce the
        camera patches' VPLs of their light instead), build the geometry volume and
        propagate, cascade by cascade, coarsest first; leave every cascade's accumulated
        light in its layer of the textures, that beyond its first far_from(near) steps in
        its layer of fars and, for the glossy march, the accumulation GLOSSY_CELLS steps
        before the last in its layer of early. Light is kept within a cell of the scene's
        bounds: Grid.cells_around."""
        r, s = self.renderer, self.renderer.settings
        ctx, timer, grids = r.ctx, r.timer, frame.grids
        volumes = r.resource(
            "volumes", (s.grid, len(grids)), lambda: PropagationVolumes(ctx, s.grid, len(grids))
        )
        early = (
            r.resource(
                "glossy_early",
                (s.grid, len(grids)),
                lambda: VolumeTextures(ctx, s.grid, len(grids)),
            )
            if glossy
            else None
        )
        inject = r.resource("inject", s.grid, lambda: InjectPass(ctx, r.programs, s.grid))
        geometry = self.geometry(len(grids)) if s.occlusion else None
        if geometry is not None:
            face_blocking = r.resource(
                "faces", s.grid, lambda: FaceBlocking(ctx, r.programs, s.grid)
            )
        bounce = frame.bounce
        near = cascades.near_steps(s.steps)
        for c in reversed(range(len(grids))):
            grid = grids[c]
            maps = frame.cascade_rsms(c)
            cviews = frame.rsm_views[c * frame.lights : (c + 1) * frame.lights]
            # Patches larger than a cell go to coarser cascades; the coarsest takes all.
            max_area = grid.cell_size**2 if c < len(grids) - 1 else math.inf
            # The sums' fixed-point scale: bounded by the VPLs, and by the lamps (injected as
            # they are, or their bounce as VPLs of the camera's patches).
            vpl_flux = sum(v.max_flux for v in cviews)
            scale = (
                fixed_point_scale(vpl_flux, frame.lamp_bound)
                if bounce is None
                else fixed_point_scale(vpl_flux + bounce.max_flux(frame.lamp_bound))
            )
            with timer("inject"):
                inject.add(maps + ([bounce] if bounce else []), grid, scale, max_area)
            if r.lamp_buffer.count and bounce is None:
                # Every cascade that contains a lamp gets it, as every cascade gets the VPLs.
                with timer("inject_lamps"):
                    r.point_light_pass.run(r.lamp_buffer, grid, scale, inject.sums)
            with timer("inject"):
                inject.resolve(grid, scale, volumes.a, volumes.acc)
            occluders = albedo = faces = None
            if geometry is not None:
                with timer("geometry"):
                    self.build_geometry(geometry[c], frame, c, albedo=s.bounces > 1)
                    face_blocking.run(geometry[c].occluders)
                occluders, faces = geometry[c].occluders, face_blocking.buffer
                albedo = geometry[c].albedo if s.bounces > 1 else None
            inflow = (volumes.textures, volumes.fars, grids, c + 1) if c < len(grids) - 1 else None
            steps = s.steps if c == len(grids) - 1 else near
            snapshot = None
            if early is not None:
                snapshot = (max(steps - GLOSSY_CELLS, 0), lambda acc, c=c: early.upload(acc, c))
            far = (volumes.far, cascades.far_from(near)) if volumes.far is not None else None
            with timer("propagate"):
                r.propagate_pass.run(
                    grid,
                    steps,
                    volumes.a,
                    volumes.b,
                    volumes.acc,
                    occluders,
                    albedo,
                    inflow,
                    snapshot,
                    faces,
                    far,
                    bounces=s.bounces if albedo is not None else 1,
                    reflected=volumes.reflected(ctx) if albedo is not None else None,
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

    def __init__(self, ctx, n: int, layers: int):
        self.n = n
        self.a, self.b, self.acc = (LightVolume(ctx, n) for _ in range(3))
        self.textures = VolumeTextures(ctx, n, layers)
        # Each cascade's light beyond its first far_from(near_steps) steps (lpv/cascades.py),
        # summed in `far` as it propagates; one volume needs none.
        self.far = LightVolume(ctx, n) if layers > 1 else None
        self.fars = VolumeTextures(ctx, n, layers) if layers > 1 else None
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
