"""The renderer: owns the GPU resources, runs the passes in order, returns a Frame."""
from __future__ import annotations

import math
import time
import weakref
from dataclasses import dataclass, field

import moderngl
import numpy as np

from . import cascades, lamps as lamp_lights, limits, transforms
from .errors import InputError
from .gpu import context as glctx
from .gpu.brdf_table import make_brdf_table
from .gpu.lamp_buffer import LampBuffer
from .gpu.lights import follows_focus, light_views
from .gpu.meshes import SceneBuffers
from .gpu.passes.direct import DirectPass
from .gpu.passes.emission import EmissionPass
from .gpu.passes.gather import GatherPass
from .gpu.passes.geometry import FaceBlocking, GeometryPass
from .gpu.passes.gbuffer import GBufferPass
from .gpu.passes.inject import InjectPass, fixed_point_scale
from .gpu.passes.point_lights import PointLightPass, max_coefficient_sum
from .gpu.passes.propagate import PropagatePass
from .gpu.passes.rsm import RSMPass
from .gpu.passes.shade import GLOSSY_CELLS, ShadePass
from .gpu.passes.shadow import ShadowPass
from .gpu.passes.tiled_direct import TiledDirectPass
from .gpu.passes.tonemap import TonemapPass
from .gpu.programs import Programs
from .gpu.timing import PassTimer
from .gpu.tracking import TrackedContext, is_live
from .gpu.volume import LightVolume, VolumeTextures
from .grid import Grid
from .scene.model import Camera, Scene
from .settings import Settings

AOVS = ("color", "direct", "indirect", "albedo", "normal")  # what `--aovs DIR` writes
# On request: world position [m], zero where no surface; glossy, the specular part of
# indirect (zero for Lambertian surfaces, with --no-glossy and without the LPV).
EXTRA_AOVS = ("position", "glossy")


@dataclass
class Frame:
    """One rendered frame. AOVs are linear float32 (H, W, 3), rows top to bottom; `image` is
    the tone-mapped sRGB picture (H, W, 3) uint8; timings are milliseconds per pass (summed
    over the cascades); `grids` are the light volumes' placements, finest first (none
    without the LPV)."""
    image: np.ndarray | None
    aovs: dict
    timings: dict
    grids: list
    settings: Settings
    info: dict = field(default_factory=dict)


class Renderer:
    """Owns the GL objects it makes, and the context when it made one (`ctx` None).
    release(), or leaving `with Renderer(...) as r:`, frees all of them (a context the
    caller passed in stays); a renderer dropped without either frees them when collected."""

    def __init__(self, settings: Settings | None = None, ctx=None):
        self.settings = settings or Settings()
        _release_dropped()
        raw = ctx if ctx is not None else glctx.create_context()
        # Every object made through self.ctx is remembered, to count and release it.
        self.ctx = TrackedContext(raw)
        self.ctx.make_current()  # a released renderer's context may be the current one
        self.programs = Programs(self.ctx)
        self.buffers = SceneBuffers(self.ctx)
        self.timer = PassTimer(self.ctx, use_queries=not glctx.is_software(self.ctx))
        self._sized: dict = {}  # (kind, key) -> pass or volume, rebuilt when the key changes
        # Bound while sized resources are released: moderngl re-binds the framebuffer that was
        # bound last, and that must not be one we just deleted.
        self._parking = self.ctx.framebuffer([self.ctx.renderbuffer((1, 1))])
        self.propagate_pass = PropagatePass(self.ctx, self.programs)
        self.lamp_buffer = LampBuffer(self.ctx)  # unshadowed point lights, one upload a frame
        self.point_light_pass = PointLightPass(self.ctx, self.programs)
        self.tiled_direct_pass = TiledDirectPass(self.ctx, self.programs)
        self._vpl_maps: list = []  # the RSMs that see the whole scene (for vpl_flux)
        self._grids: list = []     # the last frame's cascades (for cascades())
        self._checked = None  # the settings last checked against the driver (limits.py)
        # Holds neither self nor a scene: the scene's meshes may outlive the renderer.
        # What release() frees. moderngl re-binds the framebuffer used last (ctx.fbo), which
        # must not be one of ours once released: the caller's is bound again first. Holds
        # neither self nor a scene: the scene's meshes may outlive the renderer.
        self._owned = (self.ctx, self.buffers, raw if ctx is None else None, raw.fbo)
        # Dropped without release(): freed at the next safe point (_release_dropped), not
        # from inside whatever GL work was running when the last reference went.
        self._collected = weakref.finalize(self, _DROPPED.append, self._owned)

    # Resources that depend on a setting are made on first use and remade when it changes.
    def _resource(self, kind: str, key, make):
        old = self._sized.get(kind)
        if old is None or old[0] != key:
            if old is not None:
                self._parking.use()
                old[1].release()
            try:
                self._sized[kind] = (key, make())
            except moderngl.Error as exc:  # limits.py's estimate let through what the driver refused
                self._sized.pop(kind, None)
                detail = str(exc).strip().splitlines()[0] if str(exc).strip() else "no reason given"
                raise InputError(f"the OpenGL driver could not allocate the {kind} resources for "
                                 f"these settings ({detail}): try a smaller size or grid") from None
        return self._sized[kind][1]

    def _check_grid(self, n: int, occlusion: bool):
        """The driver caps one storage buffer: a light volume is 48 n^3 bytes, the geometry
        volume's sums 32 (n + 1)^3."""
        limit = int(self.ctx.info.get("GL_MAX_SHADER_STORAGE_BLOCK_SIZE") or 2 ** 24)
        need = max(48 * n ** 3, 32 * (n + 1) ** 3 if occlusion else 0)
        if need > limit:
            largest = int((limit / 48) ** (1 / 3))
            raise InputError(f"grid {n} needs {need / 2**20:.0f} MiB storage buffers, this OpenGL "
                             f"allows {limit / 2**20:.0f} MiB: use --grid {largest} or less")

    def _volumes(self, n: int, layers: int) -> "_Volumes":
        return self._resource("volumes", (n, layers), lambda: _Volumes(self.ctx, n, layers))

    def memory_bytes(self) -> dict:
        """GPU memory of the volumes allocated so far (render a frame first). The working
        volumes (injected, ping-pong, accumulation, staging) and the injection sums are
        shared by the cascades, which run one after the other; each cascade keeps its
        accumulated light (a layer of the textures the shading reads) and its geometry."""
        out = {}
        if "volumes" in self._sized:
            v = self._sized["volumes"][1]
            out["cascades"] = v.textures.layers
            out["light_volume"] = v.a.nbytes
            out["accumulated_per_cascade"] = v.textures.layer_nbytes
            out["volumes_total"] = (v.a.nbytes + v.b.nbytes + v.acc.nbytes + v.textures.nbytes
                                    + self.propagate_pass.nbytes)  # its first step's light, snapshot
            if v.reflected_volume is not None:  # the next bounce's light (bounces > 1)
                out["volumes_total"] += v.reflected_volume.nbytes
            if v.fars is not None:  # each cascade's light after its first far_from(near) steps
                out["far_per_cascade"] = v.fars.layer_nbytes
                out["volumes_total"] += v.far.nbytes + v.fars.nbytes
        if "inject" in self._sized:
            out["injection_sums"] = self._sized["inject"][1].nbytes
        if "glossy_early" in self._sized:  # the glossy march's earlier accumulation
            out["glossy_early_total"] = self._sized["glossy_early"][1].nbytes
        if self.settings.occlusion and "geometry" in self._sized:
            out.update({f"geometry_{k}_per_cascade": b
                        for k, b in self._sized["geometry"][1][0].nbytes.items()})
            out["face_blocking"] = self._sized["faces"][1].buffer.size
        return out

    def _cascade_rsm_views(self, scene: Scene, lo, hi, grids: list[Grid], own: list):
        """The RSM views of camera-centred cascades, per cascade and light (cascade-major),
        and the smallest mesh each RSM draws. A cascade's sun RSM covers that cascade
        (within the scene), snapped to whole texels (unless settings.snap is off); a spot's
        or point light's views (six, its cube's faces) do not depend on the cascade, and
        every cascade takes the same objects, `own` (per light, as the shadow maps'), so
        that RSMPass renders them once where the cascades draw the same meshes. A cascade
        coarser than the finest leaves out meshes smaller than one of its cells."""
        s = self.settings
        views, min_sizes = [], []
        radius = float(np.linalg.norm(hi - lo)) / 2
        for c, grid in enumerate(grids):
            g_lo = np.maximum(np.asarray(grid.origin), lo)
            g_hi = np.minimum(np.asarray(grid.origin) + grid.cell_size * grid.n, hi)
            focus = ((g_lo + g_hi) / 2, min(math.sqrt(3) / 2 * grid.cell_size * grid.n, radius))
            for light, light_own in zip(scene.lights, own):
                cascade_views = (light_views(light, lo, hi, focus=focus,
                                             texels=s.rsm if s.snap else None)
                                 if follows_focus(light) else light_own)
                views += cascade_views
                min_sizes += [grid.cell_size if c > 0 else 0.0] * len(cascade_views)
        return views, min_sizes

    def render(self, scene: Scene, camera: Camera | None = None, aovs=AOVS,
               image: bool = True) -> Frame:
        """Render `scene` from `camera` (default: the scene's). Reads back only the AOVs
        named in `aovs` and the tone-mapped image if `image`."""
        s, ctx = self.settings, self.ctx
        if not self._collected.alive:
            raise RuntimeError("this renderer was released: make a new one")
        _release_dropped()
        ctx.make_current()  # moderngl's calls go to the current context, not to ctx's
        unknown = set(aovs) - set(AOVS + EXTRA_AOVS)
        if unknown:
            raise ValueError(f"unknown AOVs {sorted(unknown)}; choose from {AOVS + EXTRA_AOVS}")
        if s.gi == "lpv":
            self._check_grid(s.grid, s.occlusion)
        camera = camera or scene.camera
        # Unshadowed point lights skip the shadow maps and RSMs: injected and lit directly.
        # Emissive surfaces light the scene the same way (lamps.emissive).
        scene, lamps = lamp_lights.split(scene)
        lamps = lamp_lights.select(lamps, s.max_lights,
                                   s.exposure if s.exposure is not None else scene.exposure,
                                   s.light_cutoff, extra=lamp_lights.emissive(scene))
        lo, hi = scene.bounds()
        # Direct light: a view per shadow map (a shadowed point light has six; one without
        # shadows has none here).
        own = [light_views(light, lo, hi) for light in scene.lights]
        views = [v for light_own in own for v in light_own]
        count = cascades.count_for(s.cascades, lo, hi, camera)
        if self._checked != (s, count, len(views)):  # the driver's limits, once per change
            limits.check_settings(ctx, s, len(views), max(count, 1))
            self._checked = (s, count, len(views))
        grids = (cascades.place(lo, hi, camera, s.grid, count, s.cascade_extent, s.snap)
                 if s.gi == "lpv" else [])
        self._grids = grids
        # Without camera-centred cascades the RSMs see the whole scene, as the shadow maps do.
        rsm_views, rsm_min_sizes = (self._cascade_rsm_views(scene, lo, hi, grids, own)
                                    if grids and count > 0 else (views, None))
        far = float(np.max(np.linalg.norm(transforms.box_corners(lo, hi) - camera.position,
                                          axis=1))) * 1.01
        near = far * 1e-3

        gbuffer = self._resource("gbuffer", s.size, lambda: GBufferPass(ctx, self.programs, s.size))
        shadow = self._resource("shadow", s.shadow_map,
                                lambda: ShadowPass(ctx, self.programs, s.shadow_map))
        rsm = self._resource("rsm", s.rsm, lambda: RSMPass(ctx, self.programs, s.rsm))
        direct = self._resource("direct", s.size, lambda: DirectPass(ctx, self.programs, s.size))
        tonemap = self._resource("tonemap", s.size, lambda: TonemapPass(ctx, self.programs, s.size))
        # Glossy materials: the BRDF table, and for the glossy march an earlier accumulation.
        table = (self._resource("brdf_table", 0, lambda: make_brdf_table(ctx))
                 if any(not m.diffuse for m in scene.materials) else None)
        early = (self._resource("glossy_early", (s.grid, len(grids)),
                                lambda: VolumeTextures(ctx, s.grid, len(grids)))
                 if table is not None and s.glossy and s.gi == "lpv" else None)

        timer = self.timer
        timer.start_frame()
        ctx.finish()
        t0 = time.perf_counter()
        self.lamp_buffer.upload(lamps)
        with timer("gbuffer"):
            gbuffer.run(self.buffers, scene, camera, near, far)
        with timer("shadow"):
            shadow_maps = shadow.run(self.buffers, scene, views)
        with timer("rsm"):
            rsms = rsm.run(self.buffers, scene, rsm_views, rsm_min_sizes)
        lights = len(views)  # RSMs per cascade
        self._vpl_maps = rsms[-lights:] if lights else []  # the coarsest sees the whole scene
        with timer("direct"):
            direct.run(gbuffer, shadow_maps, views, s.shadow_map, camera.position, table)
        bounce = self._lamps_and_emission(scene, lamps, gbuffer, direct, camera)
        volumes = None
        if s.gi == "lpv":
            volumes = self._volumes(s.grid, len(grids))
            self._indirect(grids, rsms, rsm_views, lights, gbuffer, volumes, (lo, hi),
                           max_coefficient_sum(lamps.intensities), bounce, early)
        if s.gi == "rsm-gather":
            side = min(s.gather_vpls, s.rsm)
            final = self._resource("gather", (s.size, side),
                                   lambda: GatherPass(ctx, self.programs, s.size, side))
            with timer("gather"):
                final.run(gbuffer, direct.radiance, rsms)
        else:
            final = self._resource("shade", s.size, lambda: ShadePass(ctx, self.programs, s.size))
            with timer("shade"):
                final.run(gbuffer, direct.radiance,
                          (volumes.textures, volumes.fars) if volumes else None,
                          grids or [Grid.fit(lo, hi, s.grid)], s.damping,
                          (table, camera.position, early) if table is not None else None)
        with timer("tonemap"):
            tonemap.run(final.color, s.exposure if s.exposure is not None else scene.exposure)
        with timer("readback"):
            sources = {"color": final.color, "direct": direct.radiance,
                       "indirect": final.indirect, "albedo": gbuffer.albedo,
                       "normal": gbuffer.normal, "position": gbuffer.position,
                       "glossy": getattr(final, "glossy", None)}  # the RSM gather has none
            out = {name: _read_rgb(sources[name], s.size) if sources[name] is not None
                   else np.zeros((s.height, s.width, 3), np.float32) for name in aovs}
            picture = tonemap.read() if image else None
        ctx.finish()
        timings = timer.results_ms()
        timings["frame"] = (time.perf_counter() - t0) * 1e3
        glctx.check_error(ctx, "render")
        info = {"renderer": glctx.renderer_name(ctx), "timing": timer.method,
                "programs_compiled": self.programs.compiled, "uploads": self.buffers.uploads,
                "lights": len(views), "rsm_maps": len({id(m) for m in rsms}),
                "point_lights": len(lamps)}
        return Frame(picture, out, timings, grids, s, info)

    def _lamps_and_emission(self, scene: Scene, lamps, gbuffer, direct, camera: Camera):
        """The unshadowed lamps' direct light (tiled) and the emissive surfaces' radiance,
        added to the direct light. Returns the G-buffer patches whose reflected lamp light
        goes into the volume as VPLs (lamp_bounce), or None (the lamps themselves go in,
        or there are none)."""
        s, ctx, timer = self.settings, self.ctx, self.timer
        bounce = (self._resource("lamp_bounce", s.size, lambda: _Surfels(ctx, gbuffer))
                  if s.lamp_bounce and len(lamps) and s.gi == "lpv" else None)
        if len(lamps):
            with timer("direct_lamps"):
                self.tiled_direct_pass.run(gbuffer, direct.radiance, self.lamp_buffer,
                                           bounce.flux if bounce else None)
        if any(any(m.emission) for m in scene.materials):
            emission = self._resource("emission", direct, lambda: EmissionPass(
                ctx, self.programs, direct.radiance))
            with timer("emission"):
                emission.run(self.buffers, scene, gbuffer, camera.position)
        return bounce

    def _indirect(self, grids, rsms, rsm_views, lights: int, gbuffer, volumes: "_Volumes",
                  bounds, lamp_bound: float = 0.0, bounce: "_Surfels | None" = None,
                  early: VolumeTextures | None = None):
        """Inject (the RSMs' VPLs, and the lamp buffer's lamps, whose largest per-cell sum
        is `lamp_bound` [W/sr], or with `bounce` the G-buffer patches' VPLs of their light
        instead), build the geometry volume and propagate, cascade by cascade; leave every
        cascade's accumulated light in its layer of volumes.textures, that beyond its first
        far_from(near_steps) steps in its layer of volumes.fars (lpv/cascades.py: the split
        of the light between cascades), and with `early` the accumulation GLOSSY_CELLS steps
        before the last in its layer of that (the glossy march's). Light is kept within a
        cell of the scene's `bounds` (lo, hi): Grid.cells_around."""
        s, ctx, timer = self.settings, self.ctx, self.timer
        inject = self._resource("inject", s.grid, lambda: InjectPass(ctx, self.programs, s.grid))
        geometry = None
        if s.occlusion:
            geometry = self._resource("geometry", (s.grid, len(grids)), lambda: _PassList(
                GeometryPass(ctx, self.programs, s.grid) for _ in grids))
            face_blocking = self._resource("faces", s.grid,
                                           lambda: FaceBlocking(ctx, self.programs, s.grid))
        # Coarsest first: a nested cascade's light enters from its parent. Nested cascades
        # carry their light near_steps steps, the coarsest all the way.
        near = cascades.near_steps(s.steps)
        for c in reversed(range(len(grids))):
            grid = grids[c]
            maps, cviews = rsms[c * lights:(c + 1) * lights], rsm_views[c * lights:(c + 1) * lights]
            # Patches larger than a cell go to coarser cascades; the coarsest takes all.
            max_area = grid.cell_size ** 2 if c < len(grids) - 1 else math.inf
            # The sums' fixed-point scale: bounded by the VPLs, and by the lamps (injected as
            # they are, or their bounce as VPLs of the G-buffer's patches).
            vpl_flux = sum(v.max_flux for v in cviews)
            scale = (fixed_point_scale(vpl_flux, lamp_bound) if bounce is None
                     else fixed_point_scale(vpl_flux + bounce.max_flux(lamp_bound)))
            with timer("inject"):
                inject.add(maps + ([bounce] if bounce else []), grid, scale, max_area)
            if self.lamp_buffer.count and bounce is None:
                # Every cascade that contains a lamp gets it, as every cascade gets the VPLs.
                with timer("inject_lamps"):
                    self.point_light_pass.run(self.lamp_buffer, grid, scale, inject.sums)
            with timer("inject"):
                inject.resolve(grid, scale, volumes.a, volumes.acc)
            occluders = albedo = faces = None
            if geometry is not None:
                with timer("geometry"):
                    geometry[c].run(grid, [(m.position, m.normal, m.albedo) for m in maps],
                                    [(gbuffer.position, gbuffer.normal, gbuffer.albedo)]
                                    if s.camera_surfels else [],
                                    albedo=s.bounces > 1, max_area=max_area)
                    face_blocking.run(geometry[c].occluders)
                occluders, faces = geometry[c].occluders, face_blocking.buffer
                albedo = geometry[c].albedo if s.bounces > 1 else None
            inflow = ((volumes.textures, volumes.fars, grids, c + 1)
                      if c < len(grids) - 1 else None)
            steps = s.steps if c == len(grids) - 1 else near
            snapshot = None
            if early is not None:
                snapshot = (max(steps - GLOSSY_CELLS, 0), lambda acc, c=c: early.upload(acc, c))
            far = (volumes.far, cascades.far_from(near)) if volumes.far is not None else None
            with timer("propagate"):
                self.propagate_pass.run(grid, steps, volumes.a, volumes.b, volumes.acc,
                                        occluders, albedo, inflow, snapshot, faces, far,
                                        bounces=s.bounces if albedo is not None else 1,
                                        reflected=volumes.reflected(ctx) if albedo is not None else None,
                                        keep=grid.cells_around(*bounds))
                volumes.textures.upload(volumes.acc, c)
                if far is not None:
                    volumes.fars.upload(volumes.far, c)

    def vpl_flux(self, frame: Frame) -> np.ndarray:
        """Total flux [W, RGB] of the VPLs of the RSMs that see the whole scene, in the
        frame just rendered: the light that the first bounce reflects."""
        total = np.zeros(3)
        self.ctx.make_current()
        for m in self._vpl_maps:
            n = m.flux.size[0]
            total += np.frombuffer(m.flux.read(), np.float32).reshape(n, n, 4)[..., :3].sum((0, 1))
        return total

    def textures(self) -> dict:
        """The GPU textures of the frame just rendered, by name, for display and debugging
        (the viewer draws them). Read them, never write them; they are valid until the next
        render(), settings change or release(). Linear HDR RGB: color, direct, indirect;
        tone-mapped sRGB RGBA8: image; glossy, the specular part of indirect (None with the
        RSM gather); G-buffer: albedo, normal (w: pixel area), position (w: 1 on a surface),
        material (RG8: roughness, metallic); "rsm": the RSM of each light view (flux, normal,
        position textures; see gpu/passes/rsm.py), the first frame.info["lights"] of them
        this frame's (a shadowed point light has six views, its cube's faces +x, -x, +y, -y,
        +z, -z)."""
        s, sized = self.settings, self._sized
        gbuffer, direct = sized["gbuffer"][1], sized["direct"][1]
        final = sized["gather" if s.gi == "rsm-gather" else "shade"][1]
        return {"color": final.color, "direct": direct.radiance, "indirect": final.indirect,
                "glossy": getattr(final, "glossy", None),
                "image": sized["tonemap"][1].output, "albedo": gbuffer.albedo,
                "normal": gbuffer.normal, "position": gbuffer.position,
                "material": gbuffer.material,
                "rsm": sized["rsm"][1].maps}

    def cascades(self) -> list[dict]:
        """The volumes of the frame just rendered, one dict per cascade, finest first:
        "grid", its placement; "light", the summed light's lookup textures (VolumeTextures:
        R, G, B rgba32f 3D textures of the 4 SH coefficients [W/sr] per cell, every
        cascade's stacked along z) and "layer", this cascade's layer of them; "geometry",
        its geometry volume's (n+1)^3 rgba8 texture (None without occlusion): rgb the
        coverage's axis shares, a the coverage, over GV_RANGE (gpu/passes/geometry.py).
        Empty unless gi is lpv. Read-only, valid as long as textures()."""
        s, sized = self.settings, self._sized
        if s.gi != "lpv" or "volumes" not in sized:
            return []
        geometry = sized["geometry"][1] if s.occlusion and "geometry" in sized else None
        return [{"grid": grid, "light": sized["volumes"][1].textures, "layer": c,
                 "geometry": geometry[c].occluders if geometry else None}
                for c, grid in enumerate(self._grids)]

    def release(self):
        """Free every GL object this renderer made, and its context if it made that;
        calling it again does nothing."""
        self._sized.clear()
        self._vpl_maps, self._grids = [], []
        if self._collected.detach() is not None:
            _release_all(*self._owned)

    def live_objects(self) -> dict:
        """GL objects made by this renderer and not released, by type (for leak checks)."""
        return dict(self.ctx.live())

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.release()


_DROPPED: list = []  # what renderers collected without release() hold, to be freed


def _release_dropped() -> None:
    while _DROPPED:
        _release_all(*_DROPPED.pop())


def _release_all(ctx: TrackedContext, buffers: SceneBuffers, own_context, callers_fbo) -> None:
    """Free a renderer's objects in its own context (moderngl's calls go to the current
    one), then the context if the renderer made it."""
    if not is_live(ctx.raw):
        return  # the caller released its context, and our objects with it
    ctx.make_current()
    buffers.release()  # detaches the finalizers it put on the scene's meshes and materials
    if own_context is None:  # framebuffer 0 where the caller had none bound
        (callers_fbo if is_live(callers_fbo) else ctx.raw.detect_framebuffer(0)).use()
    ctx.release_all()
    if own_context is not None:
        own_context.release()


class _Volumes:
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

    def reflected(self, ctx) -> LightVolume:
        """The next bounce's light, summed as a bounce propagates (bounces > 1)."""
        if self.reflected_volume is None:
            self.reflected_volume = LightVolume(ctx, self.n)
        return self.reflected_volume

    def release(self):
        for v in (self.a, self.b, self.acc, self.textures, self.far, self.fars,
                  self.reflected_volume):
            if v is not None:
                v.release()


class _Surfels:
    """The camera G-buffer's patches as VPLs of the lamps' light: its position and normal
    (w: the patch's area) textures, and `flux`, which the tiled direct pass fills."""

    def __init__(self, ctx, gbuffer):
        self.position, self.normal = gbuffer.position, gbuffer.normal
        self.flux = ctx.texture(gbuffer.size, 4, dtype="f4")

    @staticmethod
    def max_flux(lamp_bound: float) -> float:
        """A bound on the patches' total flux [W] for the fixed-point scale: each lamp's flux
        4 pi I (lamp_bound is 2 sqrt(pi) I summed) reflected at most once per surface a ray
        from it crosses in view; unshadowed, those add up, and 4 of them are allowed."""
        return 4.0 * 4.0 * math.pi * lamp_bound / (2.0 * math.sqrt(math.pi))

    def release(self):
        self.flux.release()


class _PassList(list):
    """Passes kept per cascade, released together."""

    def release(self):
        for p in self:
            p.release()


def _read_rgb(texture, size) -> np.ndarray:
    w, h = size
    dtype = {"f4": np.float32, "f2": np.float16}[texture.dtype]
    rgba = np.frombuffer(texture.read(), dtype).reshape(h, w, 4)
    return np.ascontiguousarray(rgba[::-1, :, :3], dtype=np.float32)
