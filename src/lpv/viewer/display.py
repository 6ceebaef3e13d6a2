"""The view modes: what the window shows of the last frame, drawn from the renderer's GPU
textures (Renderer.textures(), Renderer.cascades()) without reading anything back."""

from __future__ import annotations

from dataclasses import dataclass

import moderngl
import numpy as np

from .. import transforms
from ..gpu.bindings import Bindings
from ..gpu.lights import light_views
from ..gpu.passes.geometry import GV_RANGE
from .programs import render_program

# Texture units of the viewer's programs (compiled into their GLSL as BINDING_* defines).
IMAGE_BINDINGS = Bindings(textures={"source": 0})
SLICE_BINDINGS = Bindings(textures={"vol_r": 0, "vol_g": 1, "vol_b": 2})
VPL_BINDINGS = Bindings(textures={"rsm_position": 0, "rsm_flux": 1, "g_position": 2})

VIEWS = (
    "final",
    "direct",
    "indirect",
    "albedo",
    "normal",
    "rsm-flux",
    "rsm-normal",
    "rsm-depth",
    "lpv-slice",
    "gv-slice",
    "vpls",
)
VOLUME_VIEWS = ("lpv-slice", "gv-slice")
# display.glsl's modes, per 2D view: (texture name, mode)
SRGB, HDR, LINEAR, NORMAL, DISTANCE = range(5)
_IMAGE_VIEWS = {
    "final": ("image", SRGB),
    "direct": ("direct", HDR),
    "indirect": ("indirect", HDR),
    "albedo": ("albedo", LINEAR),
    "normal": ("normal", NORMAL),
    "rsm-flux": ("flux", HDR),
    "rsm-normal": ("normal", NORMAL),
    "rsm-depth": ("position", DISTANCE),
}
DIM = 0.35  # the picture behind the VPL points


@dataclass
class ViewState:
    """What to show; edited by the panel and the command line."""

    mode: str = "final"
    cascade: int = 0
    axis: int = 2  # volume slices: perpendicular to x, y, z
    slice: float = 0.5  # position of the slice along the axis, 0..1
    gain: float = 1.0  # extra exposure for the debug views


def fit_square(size) -> tuple[int, int, int, int]:
    """The largest centred square inside a window of `size`: x, y, side, side."""
    w, h = size
    s = min(w, h)
    return (w - s) // 2, (h - s) // 2, s, s


class Display:
    def __init__(self, ctx: moderngl.Context):
        self.ctx = ctx
        self.image = render_program(ctx, "display.glsl", IMAGE_BINDINGS)
        self.slice = render_program(ctx, "slice.glsl", SLICE_BINDINGS)
        self.vpls = render_program(ctx, "vpls.glsl", VPL_BINDINGS)
        self._vaos = [ctx.vertex_array(p, []) for p in (self.image, self.slice, self.vpls)]

    def draw(self, view: ViewState, renderer, frame, scene, camera, size, exposure: float):
        """Draw `view` of the frame just rendered into the bound framebuffer of `size`."""
        ctx = self.ctx
        ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE | moderngl.BLEND)
        textures = renderer.textures()
        lights = frame.info["lights"]
        mode = view.mode
        if mode in VOLUME_VIEWS:
            cascades = renderer.cascades()
            cascade = cascades[min(view.cascade, len(cascades) - 1)] if cascades else None
            volume = cascade and (cascade["light"] if mode == "lpv-slice" else cascade["geometry"])
            if volume is None:  # no volume this frame (gi is not lpv, or no occlusion)
                mode = "final"
            else:
                layer = cascade["layer"] if mode == "lpv-slice" else 0
                return self._slice(view, volume, cascade["grid"].cell_size, size, exposure, layer)
        if mode.startswith("rsm") or mode == "vpls":
            if not lights:
                mode = "final"
        if mode == "vpls":
            self._image(textures["image"], SRGB, (0, 0, *size), exposure=1.0, dim=DIM)
            return self._points(view, textures, scene, camera, size, exposure)
        name, kind = _IMAGE_VIEWS[mode]
        if mode.startswith("rsm"):
            rsm = textures["rsm"][0]
            gain = view.gain * _texel_flux_scale(scene, rsm.flux.size[0]) if kind == HDR else 1.0
            self._image(
                getattr(rsm, name),
                kind,
                fit_square(size),
                gain,
                light_pos=_light_eye(scene),
                max_distance=_scene_reach(scene),
            )
        else:
            gain = exposure * (view.gain if mode != "final" else 1.0)
            self._image(textures[name], kind, (0, 0, *size), gain)

    def _image(self, texture, kind, rect, exposure, light_pos=(0, 0, 0), max_distance=1.0, dim=1.0):
        p = self.image
        texture.use(IMAGE_BINDINGS["source"])
        p["rect"].value = tuple(float(v) for v in rect)
        p["mode"].value = kind
        p["exposure"].value = float(exposure)
        if kind == DISTANCE:
            p["light_pos"].value = tuple(float(v) for v in light_pos)
            p["max_distance"].value = float(max_distance)
        p["brightness"].value = float(dim)
        self._vaos[0].render(moderngl.TRIANGLES, vertices=3)

    def _slice(self, view, volume, cell: float, size, exposure: float, layer: int = 0):
        p = self.slice
        light = hasattr(volume, "channels")
        channels = volume.channels[:3] if light else [volume] * 3  # bands 0-1: R, G, B
        for unit, tex in zip(SLICE_BINDINGS.rgb("vol"), channels, strict=True):
            tex.use(unit)
        n = channels[0].size[0]
        values = {
            "kind": 0 if light else 1,
            "axis": int(view.axis),
            "slice": min(int(view.slice * n), n - 1),
            "layer": layer,
            "cell": float(cell),
            "exposure": float(exposure * view.gain if light else view.gain),
            "geometry_range": GV_RANGE,
            "rect": tuple(float(v) for v in fit_square(size)),
        }
        for k, v in values.items():
            if k in p:
                p[k].value = v
        self._vaos[1].render(moderngl.TRIANGLES, vertices=3)

    def _points(self, view, textures, scene, camera, size, exposure):
        rsm = textures["rsm"][0]
        side = rsm.position.size[0]
        p = self.vpls
        b = VPL_BINDINGS
        rsm.position.use(b["rsm_position"]), rsm.flux.use(b["rsm_flux"])
        textures["position"].use(b["g_position"])
        lo, hi = scene.bounds()
        far = float(np.linalg.norm(hi - lo)) + float(
            np.linalg.norm(camera.position - (lo + hi) / 2)
        )
        vp = transforms.perspective(
            camera.fov, size[0] / size[1], far * 1e-4, far
        ) @ transforms.look_at(camera.position, camera.target, camera.up)
        p["view_proj"].write(transforms.gl_bytes(vp))
        for k, v in {
            "flux_scale": view.gain * _texel_flux_scale(scene, side),
            "eye": tuple(float(x) for x in camera.position),
        }.items():
            p[k].value = v
        self._vaos[2].render(moderngl.POINTS, vertices=side * side)

    def release(self):
        for obj in (*self._vaos, self.image, self.slice, self.vpls):
            obj.release()


def _first_view(scene):
    """The view of the first RSM: the first light's that has maps (a point light's +x
    cube face; point lights without shadows have none)."""
    lo, hi = scene.bounds()
    return next(v for light in scene.lights for v in light_views(light, lo, hi))


def _texel_flux_scale(scene, side: int) -> float:
    """1 / the mean flux per RSM texel if all the light's flux fell on the map: makes a
    typical VPL's flux about 1 for display."""
    return side * side / max(_first_view(scene).max_flux, 1e-30)


def _light_eye(scene) -> np.ndarray:
    return np.asarray(_first_view(scene).uniforms["light_pos"])


def _scene_reach(scene) -> float:
    lo, hi = scene.bounds()
    return float(np.linalg.norm(hi - lo)) + float(np.linalg.norm(_light_eye(scene) - (lo + hi) / 2))
