"""The renderer: owns the GPU resources, runs the passes in order, returns a Frame."""

from __future__ import annotations

import math
import time
import weakref
from dataclasses import dataclass, field

import moderngl
import numpy as np

from . import exposure as auto_exposure
from . import lamp_set as lamp_lights
from . import limits, supersample, transforms
from .errors import InputError
from .gi import METHODS, FrameInputs
from .gpu import context as glctx
from .gpu.brdf_table import make_brdf_table
from .gpu.lamp_buffer import LampBuffer
from .gpu.lights import follows_focus, light_views, shadow_views
from .gpu.meshes import SceneBuffers
from .gpu.passes.direct import DirectPass
from .gpu.passes.emission import EmissionPass
from .gpu.passes.exposure import HistogramPass
from .gpu.passes.gbuffer import GBufferPass
from .gpu.passes.point_lights import PointLightPass, max_coefficient_sum
from .gpu.passes.propagate import PropagatePass
from .gpu.passes.rsm import RSMPass
from .gpu.passes.shade import ShadePass
from .gpu.passes.shadow import ShadowPass
from .gpu.passes.tiled_direct import TiledDirectPass
from .gpu.passes.tonemap import TonemapPass
from .gpu.programs import Programs
from .gpu.timing import PassTimer
from .gpu.tracking import TrackedContext, is_live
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
        self._methods: dict = {}  # Settings.gi -> its GI method, made on first use
        self._final = None  # the last frame's final pass (for textures())
        self._light = None  # and its gi.VolumeLight (for cascades())
        self._vpl_maps: list = []  # the RSMs that see the whole scene (for vpl_flux)
        self._grids: list = []  # the last frame's cascades (for cascades())
        self._metered = auto_exposure.FALLBACK  # the last automatic exposure
        self._checked = None  # the settings last checked against the driver (limits.py)
        # Holds neither self nor a scene: the scene's meshes may outlive the renderer.
        # What release() frees. moderngl re-binds the framebuffer used last (ctx.fbo), which
        # must not be one of ours once released: the caller's is bound again first. Holds
        # neither self nor a scene: the scene's meshes may outlive the renderer.
        self._owned = (self.ctx, self.buffers, raw if ctx is None else None, raw.fbo)
        # Dropped without release(): freed at the next safe point (_release_dropped), not
        # from inside whatever GL work was running when the last reference went.
        self._collected = weakref.finalize(self, _DROPPED.append, self._owned)

    def resource(self, kind: str, key, make):
        """The resource `kind` (a pass or volumes), made by make() on first use and made
        again when its `key` (the settings it depends on) changes."""
        old = self._sized.get(kind)
        if old is None or old[0] != key:
            if old is not None:
                self._parking.use()
                old[1].release()
            try:
                self._sized[kind] = (key, make())
            except (
                moderngl.Error
            ) as exc:  # limits.py's estimate let through what the driver refused
                self._sized.pop(kind, None)
                detail = str(exc).strip().splitlines()[0] if str(exc).strip() else "no reason given"
                raise InputError(
                    f"the OpenGL driver could not allocate the {kind} resources for "
                    f"these settings ({detail}): try a smaller size or grid"
                ) from None
        return self._sized[kind][1]

    def check_grid(self, n: int, occlusion: bool):
        """The driver caps one storage buffer: a light volume is 48 n^3 bytes, the geometry
        volume's sums 32 (n + 1)^3."""
        limit = int(self.ctx.info.get("GL_MAX_SHADER_STORAGE_BLOCK_SIZE") or 2**24)
        need = max(48 * n**3, 32 * (n + 1) ** 3 if occlusion else 0)
        if need > limit:
            largest = int((limit / 48) ** (1 / 3))
            raise InputError(
                f"grid {n} needs {need / 2**20:.0f} MiB storage buffers, this OpenGL "
                f"allows {limit / 2**20:.0f} MiB: use --grid {largest} or less"
            )

    def make_shade(self) -> ShadePass:
        return ShadePass(self.ctx, self.programs, self.settings.size)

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
            out["volumes_total"] = (
                v.a.nbytes
                + v.b.nbytes
                + v.acc.nbytes
                + v.textures.nbytes
                + self.propagate_pass.nbytes
            )  # its first step's light, snapshot
            if v.reflected_volume is not None:  # the next bounce's light (bounces > 1)
                out["volumes_total"] += v.reflected_volume.nbytes
            if v.fars is not None:  # each cascade's light after its first far_from(near) steps
                out["far_per_cascade"] = v.fars.layer_nbytes
                out["volumes_total"] += v.far.nbytes + v.fars.nbytes
        if "gathered" in self._sized:  # the VPL tree, and one cascade's light before upload
            out["gather_tree"] = self._sized["gathered"][1].nbytes
            v = self._sized["gathered_volumes"][1]
            out["cascades"] = v.textures.layers
            out["accumulated_per_cascade"] = v.textures.layer_nbytes
            out["volumes_total"] = v.nbytes
        if "shadow" in self._sized:  # every light's maps: a sun's cascades, a point's faces
            out["shadow_maps"] = self._sized["shadow"][1].nbytes
        if "inject" in self._sized:
            out["injection_sums"] = self._sized["inject"][1].nbytes
        if "glossy_early" in self._sized:  # the glossy march's earlier accumulation
            out["glossy_early_total"] = self._sized["glossy_early"][1].nbytes
        if self.settings.occlusion and "geometry" in self._sized:
            out.update(
                {
                    f"geometry_{k}_per_cascade": b
                    for k, b in self._sized["geometry"][1][0].nbytes.items()
                }
            )
            if "faces" in self._sized:  # the propagation's (the gathered volume has none)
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
                cascade_views = (
                    light_views(light, lo, hi, focus=focus, texels=s.rsm if s.snap else None)
                    if follows_focus(light)
                    else light_own
                )
                views += cascade_views
                min_sizes += [grid.cell_size if c > 0 else 0.0] * len(cascade_views)
        return views, min_sizes

    def render(
        self, scene: Scene, camera: Camera | None = None, aovs=AOVS, image: bool = True
    ) -> Frame:
        """Render `scene` from `camera` (default: the scene's). Reads back only the AOVs
        named in `aovs` and the tone-mapped image if `image`."""
        if self.settings.ssaa > 1:  # renders at ssaa times the size and filters down
            return supersample.render(self, scene, camera, aovs, image)
        s, ctx = self.settings, self.ctx
        if not self._collected.alive:
            raise RuntimeError("this renderer was released: make a new one")
        _release_dropped()
        ctx.make_current()  # moderngl's calls go to the current context, not to ctx's
        unknown = set(aovs) - set(AOVS + EXTRA_AOVS)
        if unknown:
            raise ValueError(f"unknown AOVs {sorted(unknown)}; choose from {AOVS + EXTRA_AOVS}")
        method = self._method()
        method.check(s)
        camera = camera or scene.camera
        # Unshadowed point lights skip the shadow maps and RSMs: injected and lit directly.
        # Emissive surfaces light the scene the same way (lamps.emissive).
        scene, lamps = lamp_lights.split(scene)
        lamps = lamp_lights.select(
            lamps,
            s.max_lights,
            s.exposure_for(scene) or self._metered,
            s.light_cutoff,
            extra=lamp_lights.emissive(scene),
        )
        lo, hi = scene.bounds()
        # Direct light: a view per shadow map (a shadowed point light has six; one without
        # shadows has none here).
        own = [light_views(light, lo, hi) for light in scene.lights]
        views = [v for light_own in own for v in light_own]
        # Shadow maps: a sun's fitted to what the camera sees (its cascades), the rest as own.
        shadowed = [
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
        ]
        grids = method.place(lo, hi, camera, s) if method.volume else []
        if self._checked != (s, len(grids), len(views)):  # the driver's limits, once per change
            limits.check_settings(ctx, s, len(views), max(len(grids), 1))
            self._checked = (s, len(grids), len(views))
        self._grids = grids
        # Without camera-centred cascades the RSMs see the whole scene, as the shadow maps do.
        rsm_views, rsm_min_sizes = (
            self._cascade_rsm_views(scene, lo, hi, grids, own)
            if grids and s.cascades != 0
            else (views, None)
        )
        far = (
            float(np.max(np.linalg.norm(transforms.box_corners(lo, hi) - camera.position, axis=1)))
            * 1.01
        )
        near = far * 1e-3

        gbuffer = self.resource("gbuffer", s.size, lambda: GBufferPass(ctx, self.programs, s.size))
        shadow = self.resource(
            "shadow", s.shadow_map, lambda: ShadowPass(ctx, self.programs, s.shadow_map)
        )
        rsm = self.resource("rsm", s.rsm, lambda: RSMPass(ctx, self.programs, s.rsm))
        direct = self.resource("direct", s.size, lambda: DirectPass(ctx, self.programs, s.size))
        tonemap = self.resource("tonemap", s.size, lambda: TonemapPass(ctx, self.programs, s.size))
        # Glossy materials: the BRDF table (and with a volume the glossy march).
        table = (
            self.resource("brdf_table", 0, lambda: make_brdf_table(ctx))
            if any(not m.diffuse for m in scene.materials)
            else None
        )

        timer = self.timer
        timer.start_frame()
        ctx.finish()
        t0 = time.perf_counter()
        self.lamp_buffer.upload(lamps)
        with timer("gbuffer"):
            gbuffer.run(self.buffers, scene, camera, near, far)
        with timer("shadow"):
            shadow_maps = shadow.run(self.buffers, scene, shadowed)
        with timer("rsm"):
            rsms = rsm.run(self.buffers, scene, rsm_views, rsm_min_sizes)
        lights = len(views)  # RSMs per cascade
        self._vpl_maps = rsms[-lights:] if lights else []  # the coarsest sees the whole scene
        with timer("direct"):
            direct.run(
                gbuffer, shadow_maps, shadowed, s.shadow_map, camera.position, table, camera=camera
            )
        bounce = self._lamps_and_emission(scene, lamps, gbuffer, direct, camera, method.lamp_bounce)
        inputs = FrameInputs(
            scene,
            grids,
            rsms,
            rsm_views,
            lights,
            gbuffer,
            direct,
            (lo, hi),
            max_coefficient_sum(lamps.intensities),
            bounce,
            tuple(camera.position),
        )
        light = self._light = method.indirect(inputs, glossy=table is not None and s.glossy)
        final = self._final = method.shade(inputs, light, table, camera.position)
        exposure = s.exposure_for(scene)
        if exposure is None:  # automatic (lpv/exposure.py): metered on the GPU
            with timer("exposure"):
                exposure = self._meter(final.color)
        with timer("tonemap"):
            tonemap.run(final.color, exposure)
        with timer("readback"):
            sources = {
                "color": final.color,
                "direct": direct.radiance,
                "indirect": final.indirect,
                "albedo": gbuffer.albedo,
                "normal": gbuffer.normal,
                "position": gbuffer.position,
                "glossy": getattr(final, "glossy", None),
            }  # the RSM gather has none
            out = {
                name: _read_rgb(sources[name], s.size)
                if sources[name] is not None
                else np.zeros((s.height, s.width, 3), np.float32)
                for name in aovs
            }
            picture = tonemap.read() if image else None
        ctx.finish()
        timings = timer.results_ms()
        timings["frame"] = (time.perf_counter() - t0) * 1e3
        glctx.check_error(ctx, "render")
        info = {
            "renderer": glctx.renderer_name(ctx),
            "timing": timer.method,
            "programs_compiled": self.programs.compiled,
            "uploads": self.buffers.uploads,
            "lights": len(views),
            "rsm_maps": len({id(m) for m in rsms}),
            "point_lights": len(lamps),
            "exposure": exposure,
            "exposure_auto": s.exposure_for(scene) is None,
        }
        return Frame(picture, out, timings, grids, s, info)

    def _method(self):
        """The GI method of the current settings (one object per method, kept)."""
        name = self.settings.gi
        if name not in self._methods:
            self._methods[name] = METHODS[name](self)
        return self._methods[name]

    def _meter(self, color) -> float:
        """Automatic exposure of this frame's linear colour; kept for the next frame's lamp
        cut-off (which is chosen before the frame is lit)."""
        counts = self.resource("histogram", 0, lambda: HistogramPass(self.ctx, self.programs))
        self._metered = auto_exposure.from_histogram(counts.run(color))
        return self._metered

    def _lamps_and_emission(
        self, scene: Scene, lamps, gbuffer, direct, camera: Camera, lamp_bounce: bool
    ):
        """The unshadowed lamps' direct light (tiled) and the emissive surfaces' radiance,
        added to the direct light. Returns the G-buffer patches whose reflected lamp light
        goes into the volume as VPLs (lamp_bounce), or None (the lamps themselves go in,
        or there are none)."""
        s, ctx, timer = self.settings, self.ctx, self.timer
        bounce = (
            self.resource("lamp_bounce", s.size, lambda: _Surfels(ctx, gbuffer))
            if s.lamp_bounce and lamp_bounce and len(lamps)
            else None
        )
        if len(lamps):
            with timer("direct_lamps"):
                self.tiled_direct_pass.run(
                    gbuffer, direct.radiance, self.lamp_buffer, bounce.flux if bounce else None
                )
        if any(any(m.emission) for m in scene.materials):
            emission = self.resource(
                "emission", direct, lambda: EmissionPass(ctx, self.programs, direct.radiance)
            )
            with timer("emission"):
                emission.run(self.buffers, scene, gbuffer, camera.position)
        return bounce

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
        sized, final = self._sized, self._final
        gbuffer, direct = sized["gbuffer"][1], sized["direct"][1]
        return {
            "color": final.color,
            "direct": direct.radiance,
            "indirect": final.indirect,
            "glossy": getattr(final, "glossy", None),
            "image": sized["tonemap"][1].output,
            "albedo": gbuffer.albedo,
            "normal": gbuffer.normal,
            "position": gbuffer.position,
            "material": gbuffer.material,
            "rsm": sized["rsm"][1].maps,
        }

    def cascades(self) -> list[dict]:
        """The volumes of the frame just rendered, one dict per cascade, finest first:
        "grid", its placement; "light", the summed light's lookup textures (VolumeTextures:
        R, G, B rgba32f 3D textures of the 4 SH coefficients [W/sr] per cell, every
        cascade's stacked along z) and "layer", this cascade's layer of them; "geometry",
        its geometry volume's (n+1)^3 rgba8 texture (None without occlusion): rgb the
        coverage's axis shares, a the coverage, over GV_RANGE (gpu/passes/geometry.py).
        Empty for a method without volumes. Read-only, valid as long as textures()."""
        s, sized = self.settings, self._sized
        if self._light is None:
            return []
        occlusion = s.occlusion and self._method().uses_occlusion
        geometry = sized["geometry"][1] if occlusion and "geometry" in sized else None
        return [
            {
                "grid": grid,
                "light": self._light.textures,
                "layer": c,
                "geometry": geometry[c].occluders if geometry else None,
            }
            for c, grid in enumerate(self._grids)
        ]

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


def _read_rgb(texture, size) -> np.ndarray:
    w, h = size
    dtype = {"f4": np.float32, "f2": np.float16}[texture.dtype]
    rgba = np.frombuffer(texture.read(), dtype).reshape(h, w, 4)
    return np.ascontiguousarray(rgba[::-1, :, :3], dtype=np.float32)
