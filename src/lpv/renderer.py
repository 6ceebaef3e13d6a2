"""The renderer: owns the GPU resources, runs the passes in order, returns a Frame."""

from __future__ import annotations

import math
import time
import weakref
from dataclasses import dataclass, field

import numpy as np

from . import exposure as auto_exposure
from . import limits, supersample
from .errors import InputError
from .frame_plan import FramePlan
from .gi import METHODS, FrameInputs
from .gpu import context as glctx
from .gpu.brdf_table import make_brdf_table
from .gpu.lamp_buffer import LampBuffer
from .gpu.meshes import SceneBuffers
from .gpu.passes.direct import DirectPass
from .gpu.passes.edge_resolve import EdgeResolvePass
from .gpu.passes.emission import EmissionPass
from .gpu.passes.exposure import HistogramPass
from .gpu.passes.gbuffer import GBufferPass
from .gpu.passes.geometry import SUMS_BYTES
from .gpu.passes.point_lights import PointLightPass, max_coefficient_sum
from .gpu.passes.propagate import PropagatePass
from .gpu.passes.rsm import RSMPass
from .gpu.passes.shade import ShadePass
from .gpu.passes.shadow import ShadowPass
from .gpu.passes.tiled_direct import TiledDirectPass
from .gpu.passes.tonemap import TonemapPass
from .gpu.programs import Programs
from .gpu.resources import Resources
from .gpu.timing import PassTimer
from .gpu.tracking import TrackedContext, is_live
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
        # The passes and volumes sized by the settings, made again when those change.
        self.resources = Resources(self.ctx.framebuffer([self.ctx.renderbuffer((1, 1))]))
        self.propagate_pass = PropagatePass(self.ctx, self.programs)
        self.lamp_buffer = LampBuffer(self.ctx)  # unshadowed point lights, one upload a frame
        self.point_light_pass = PointLightPass(self.ctx, self.programs)
        self.tiled_direct_pass = TiledDirectPass(self.ctx, self.programs)
        self._methods: dict = {}  # Settings.gi -> its GI method, made on first use
        self._radiance: dict = {}  # the last frame's radiance textures (for textures())
        self._light = None  # and its gi.VolumeLight (for cascades())
        self._ran = None  # and its GI method (for volumes())
        self._vpl_maps: list = []  # the RSMs that see the whole scene (for vpl_flux)
        self._grids: list = []  # the last frame's cascades (for cascades())
        self._metered = auto_exposure.FALLBACK  # the last automatic exposure
        self._checked = None  # the settings last checked against the driver (limits.py)
        # What release() frees. moderngl re-binds the framebuffer used last (ctx.fbo), which
        # must not be one of ours once released: the caller's is bound again first. Holds
        # neither self nor a scene: the scene's meshes may outlive the renderer.
        self._owned = (self.ctx, self.buffers, raw if ctx is None else None, raw.fbo)
        # Dropped without release(): freed at the next safe point (_release_dropped), not
        # from inside whatever GL work was running when the last reference went.
        self._collected = weakref.finalize(self, _DROPPED.append, self._owned)

    def volumes(self):
        """The light volumes of the GI method of the frame just rendered (gi.propagation's
        PropagationVolumes, gi.gathering's GatheredVolumes), or None."""
        kind = self._ran.volumes_kind if self._ran is not None else None
        return self.resources.find(kind) if kind else None

    def check_grid(self, n: int, occlusion: bool, light: int):
        """The driver caps one storage buffer: a light volume is `light` bytes
        (gpu/volume.py volume_bytes), the geometry volume's sums SUMS_BYTES (n + 1)^3."""
        limit = int(self.ctx.info.get("GL_MAX_SHADER_STORAGE_BLOCK_SIZE") or 2**24)
        need = max(light, SUMS_BYTES * (n + 1) ** 3 if occlusion else 0)
        if need > limit:
            largest = int((limit / (need / n**3)) ** (1 / 3))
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
        out, made = {}, self.resources
        if "volumes" in made:
            v = made.propagation_volumes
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
        if "gathered" in made:  # the VPL tree, and one cascade's light before upload
            out["gather_tree"] = made.find("gathered").nbytes
            v = made.gathered_volumes
            out["cascades"] = v.textures.layers
            out["accumulated_per_cascade"] = v.textures.layer_nbytes
            out["volumes_total"] = v.nbytes
            if "gathered_reflectors" in made:  # bounces > 1: the camera's geometry volume
                out["volumes_total"] += sum(made.find("gathered_reflectors").nbytes.values())
        if "shadow" in made:  # every light's maps: a sun's cascades, a point's faces
            out["shadow_maps"] = made.shadow.nbytes
        if "inject" in made:
            out["injection_sums"] = made.find("inject").nbytes
        if "glossy_early" in made:  # the glossy march's earlier accumulation
            out["glossy_early_total"] = made.glossy_early.nbytes
        if self.settings.occlusion and "geometry" in made:
            out.update({f"geometry_{k}_per_cascade": b for k, b in made.geometry[0].nbytes.items()})
            if "faces" in made:  # the propagation's (the gathered volume has none)
                out["face_blocking"] = made.find("faces").buffer.size
        return out

    def render(
        self, scene: Scene, camera: Camera | None = None, aovs=AOVS, image: bool = True
    ) -> Frame:
        """Render `scene` from `camera` (default: the scene's). Reads back only the AOVs
        named in `aovs` and the tone-mapped image if `image`."""
        if self.settings.ssaa > 1:  # renders at ssaa times the size and filters down
            return supersample.render(self, scene, camera, aovs, image)
        if not self._collected.alive:
            raise RuntimeError("this renderer was released: make a new one")
        unknown = set(aovs) - set(AOVS + EXTRA_AOVS)
        if unknown:
            raise ValueError(f"unknown AOVs {sorted(unknown)}; choose from {AOVS + EXTRA_AOVS}")
        _release_dropped()
        self.ctx.make_current()  # moderngl's calls go to the current context, not to ctx's
        method = self._method()
        method.check(self.settings)
        plan = FramePlan.build(
            scene, camera or scene.camera, self.settings, type(method), self._metered
        )
        return self.execute(plan, aovs, image)

    def execute(self, plan: FramePlan, aovs=AOVS, image: bool = True) -> Frame:
        """Run the passes of `plan` step by step (the plan of this renderer's settings: the
        GI method reads those)."""
        s, timer = plan.settings, self.timer
        if s != self.settings:
            raise ValueError("the plan was made for other settings than the renderer's")
        self._check_limits(plan)
        passes = self._passes(plan)
        self._grids = plan.grids
        timer.start_frame()
        self.ctx.finish()
        t0 = time.perf_counter()
        self.lamp_buffer.upload(plan.lamps)
        self._gbuffer(plan, passes.gbuffer)
        shadow_maps = self._shadows(plan, passes.shadow)
        rsms = self._rsms(plan, passes.rsm)
        self._direct(plan, passes, shadow_maps)
        bounce = self._lamps_and_emission(plan, passes.gbuffer, passes.direct)
        inputs = FrameInputs(
            plan,
            rsms,
            passes.gbuffer,
            passes.direct,
            max_coefficient_sum(plan.lamps.intensities),
            bounce,
        )
        final = self._indirect_and_shade(inputs, passes.table)
        radiance = self._radiance = self._antialias(plan, passes, final)
        exposure = self._exposure(plan, radiance["color"])
        with timer("tonemap"):
            passes.tonemap.run(radiance["color"], exposure)
        out, picture = self._readback(plan, passes, radiance, aovs, image)
        self.ctx.finish()
        timings = timer.results_ms()
        timings["frame"] = (time.perf_counter() - t0) * 1e3
        glctx.check_error(self.ctx, "render")
        info = {
            "renderer": glctx.renderer_name(self.ctx),
            "timing": timer.method,
            "programs_compiled": self.programs.compiled,
            "uploads": self.buffers.uploads,
            "lights": len(plan.light_views),
            "rsm_maps": len({id(m) for m in rsms}),
            "point_lights": len(plan.lamps),
            "exposure": exposure,
            "exposure_auto": plan.exposure is None,
        }
        return Frame(picture, out, timings, plan.grids, s, info)

    def _check_limits(self, plan: FramePlan) -> None:
        """The driver's limits (limits.py), checked once per change of what they depend on."""
        s, grids, views = plan.settings, len(plan.cascades), len(plan.light_views)
        if self._checked != (s, grids, views):
            limits.check_settings(self.ctx, s, views, max(grids, 1))
            self._checked = (s, grids, views)

    def _passes(self, plan: FramePlan) -> _FramePasses:
        """The frame's passes, made (or remade for new settings) before the frame is timed."""
        s, ctx, programs, made = plan.settings, self.ctx, self.programs, self.resources
        return _FramePasses(
            made.get("gbuffer", s.size, lambda: GBufferPass(ctx, programs, s.size)),
            made.get("shadow", s.shadow_map, lambda: ShadowPass(ctx, programs, s.shadow_map)),
            made.get("rsm", s.rsm, lambda: RSMPass(ctx, programs, s.rsm)),
            made.get("direct", s.size, lambda: DirectPass(ctx, programs, s.size)),
            made.get("tonemap", s.size, lambda: TonemapPass(ctx, programs, s.size)),
            # Glossy materials: the BRDF table (and with a volume the glossy march).
            made.get("brdf_table", 0, lambda: make_brdf_table(ctx))
            if any(not m.diffuse for m in plan.scene.materials)
            else None,
        )

    def _gbuffer(self, plan: FramePlan, gbuffer: GBufferPass) -> None:
        with self.timer("gbuffer"):
            gbuffer.run(self.buffers, plan.scene, plan.camera, *plan.clip)

    def _shadows(self, plan: FramePlan, shadow: ShadowPass) -> list:
        with self.timer("shadow"):
            return shadow.run(self.buffers, plan.scene, list(plan.shadow_views))

    def _rsms(self, plan: FramePlan, rsm: RSMPass) -> list:
        """One RSM per plan.rsm_views; those that see the whole scene are kept for vpl_flux."""
        with self.timer("rsm"):
            rsms = rsm.run(self.buffers, plan.scene, list(plan.rsm_views), plan.rsm_min_sizes)
        self._vpl_maps = [rsms[i] for i in plan.scene_rsms]
        return rsms

    def _direct(self, plan: FramePlan, passes: _FramePasses, shadow_maps: list) -> None:
        s, camera = plan.settings, plan.camera
        with self.timer("direct"):
            passes.direct.run(
                passes.gbuffer,
                shadow_maps,
                list(plan.shadow_views),
                s.shadow_map,
                camera.position,
                passes.table,
                camera=camera,
            )

    def _indirect_and_shade(self, inputs: FrameInputs, table):
        """The GI method's light (kept for cascades()) and the final pass, run."""
        method, s = self._method(), inputs.plan.settings
        self._ran = method
        light = self._light = method.indirect(inputs, glossy=table is not None and s.glossy)
        return method.shade(inputs, light, table, inputs.plan.camera.position)

    def _antialias(self, plan: FramePlan, passes: _FramePasses, final) -> dict:
        """The frame's radiance textures by AOV (color, direct, indirect, glossy; None where
        it has none: the RSM gather's glossy), resolved at the edges with Settings.edge_aa
        (gpu/passes/edge_resolve.py); the G-buffer's AOVs stay one sample per pixel."""
        radiance = {
            "color": final.color,
            "direct": passes.direct.radiance,
            "indirect": final.indirect,
            "glossy": getattr(final, "glossy", None),
        }
        s = plan.settings
        if not s.edge_aa:
            return radiance
        edges = self.resources.get(
            "edges", s.size, lambda: EdgeResolvePass(self.ctx, self.programs, s.size)
        )
        with self.timer("edges"):
            edges.draw(self.buffers, plan.scene, plan.camera, *plan.clip)
            return {**radiance, **edges.resolve(passes.gbuffer, radiance)}

    def _exposure(self, plan: FramePlan, color) -> float:
        """The plan's fixed exposure, or automatic (lpv/exposure.py): metered on the GPU
        from the frame's `color` texture."""
        if plan.exposure is not None:
            return plan.exposure
        with self.timer("exposure"):
            return self._meter(color)

    def _readback(self, plan: FramePlan, passes: _FramePasses, radiance: dict, aovs, image):
        """The AOVs named in `aovs` (zero where this frame has none) and, if `image`, the
        tone-mapped picture."""
        s, gbuffer = plan.settings, passes.gbuffer
        with self.timer("readback"):
            sources = {
                **radiance,
                "albedo": gbuffer.albedo,
                "normal": gbuffer.normal,
                "position": gbuffer.position,
            }
            out = {
                name: _read_rgb(sources[name], s.size)
                if sources[name] is not None
                else np.zeros((s.height, s.width, 3), np.float32)
                for name in aovs
            }
            picture = passes.tonemap.read() if image else None
        return out, picture

    def _method(self):
        """The GI method of the current settings (one object per method, kept)."""
        name = self.settings.gi
        if name not in self._methods:
            self._methods[name] = METHODS[name](self)
        return self._methods[name]

    def _meter(self, color) -> float:
        """Automatic exposure of this frame's linear colour; kept for the next frame's lamp
        cut-off (which is chosen before the frame is lit)."""
        counts = self.resources.get("histogram", 0, lambda: HistogramPass(self.ctx, self.programs))
        self._metered = auto_exposure.from_histogram(counts.run(color))
        return self._metered

    def _lamps_and_emission(self, plan: FramePlan, gbuffer, direct):
        """The unshadowed lamps' direct light (tiled) and the emissive surfaces' radiance,
        added to the direct light. Returns the G-buffer patches whose reflected lamp light
        goes into the volume as VPLs (with the GI method's lamp_bounce), or None (the lamps
        themselves go in, or there are none)."""
        s, ctx, timer, lamps = plan.settings, self.ctx, self.timer, plan.lamps
        bounce = (
            self.resources.get("lamp_bounce", s.size, lambda: _Surfels(ctx, gbuffer))
            if s.lamp_bounce and self._method().lamp_bounce and len(lamps)
            else None
        )
        if len(lamps):
            with timer("direct_lamps"):
                self.tiled_direct_pass.run(
                    gbuffer, direct.radiance, self.lamp_buffer, bounce.flux if bounce else None
                )
        if any(any(m.emission) for m in plan.scene.materials):
            emission = self.resources.get(
                "emission", direct, lambda: EmissionPass(ctx, self.programs, direct.radiance)
            )
            with timer("emission"):
                emission.run(self.buffers, plan.scene, gbuffer, plan.camera.position)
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
        made, gbuffer = self.resources, self.resources.gbuffer
        return {
            **self._radiance,  # color, direct, indirect, glossy
            "image": made.tonemap.output,
            "albedo": gbuffer.albedo,
            "normal": gbuffer.normal,
            "position": gbuffer.position,
            "material": gbuffer.material,
            "rsm": made.rsm.maps,
        }

    def cascades(self) -> list[dict]:
        """The volumes of the frame just rendered, one dict per cascade, finest first:
        "grid", its placement; "light", the summed light's lookup textures (VolumeTextures:
        R, G, B rgba32f 3D textures of the 4 SH coefficients [W/sr] per cell, every
        cascade's stacked along z) and "layer", this cascade's layer of them; "geometry",
        its geometry volume's (n+1)^3 rgba8 texture (None without occlusion): rgb the
        coverage's axis shares, a the coverage, over GV_RANGE (gpu/passes/geometry.py).
        Empty for a method without volumes. Read-only, valid as long as textures()."""
        s = self.settings
        if self._light is None:
            return []
        occlusion = s.occlusion and self._method().uses_occlusion
        geometry = self.resources.geometry if occlusion else None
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
        self.resources.forget()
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


@dataclass(frozen=True)
class _FramePasses:
    """The passes every frame runs, and the BRDF table (None: every surface Lambertian)."""

    gbuffer: GBufferPass
    shadow: ShadowPass
    rsm: RSMPass
    direct: DirectPass
    tonemap: TonemapPass
    table: object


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
