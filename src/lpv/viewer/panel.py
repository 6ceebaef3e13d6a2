"""The on-screen panel (Dear ImGui): settings that apply live, view modes, light and
animation controls, per-pass timings. Settings changes go through apply_edits(), the one
path from the panel to the renderer."""

from __future__ import annotations

from dataclasses import replace

from imgui_bundle import imgui

from ..errors import InputError
from ..settings import GI_MODES, Settings
from .display import VIEWS, VOLUME_VIEWS

GRIDS = (8, 16, 24, 32, 48, 64)
MAPS = (64, 128, 256, 512, 1024)
HELP = """Mouse: hold the right button and move to look; left drag turns the light
W A S D  move   Q E  down / up   Shift  4x faster   scroll  speed
Arrows   turn the light (azimuth, elevation)
F1 this help   F2 screenshot (PNG + AOVs)   F3 hide the panel
R  reset camera   Esc quit"""


def apply_edits(renderer, edits: dict) -> str | None:
    """Give the renderer its settings with `edits` applied (Settings is frozen: a new
    one). Returns None, or the one-line reason why the combination was refused, in which
    case the renderer keeps its settings."""
    if not edits:
        return None
    try:
        renderer.settings = replace(renderer.settings, **edits)
    except InputError as exc:
        return str(exc)
    return None


def _choice(label: str, value, choices, fmt=str):
    names = [fmt(c) for c in choices]
    index = choices.index(value) if value in choices else 0
    changed, index = imgui.combo(label, index, names)
    return changed, choices[index]


class Panel:
    def __init__(self):
        self.message = None  # the last refused settings change
        self.show_help = False
        self.visible = True

    def draw(self, viewer) -> None:
        if self.show_help:
            self._help(viewer)
        if not self.visible:
            return
        s = viewer.renderer.settings
        edits: dict = {}
        imgui.set_next_window_pos((8, 8), imgui.Cond_.first_use_ever)
        imgui.set_next_window_size((330, 0), imgui.Cond_.first_use_ever)
        imgui.begin("lpv")
        frame = viewer.last_frame
        imgui.text(
            f"{viewer.fps:5.1f} fps   frame {viewer.frame_ms:6.1f} ms   {s.width}x{s.height}"
        )
        if imgui.collapsing_header("Settings", imgui.TreeNodeFlags_.default_open):
            self._settings(viewer, s, edits)
        if imgui.collapsing_header("View", imgui.TreeNodeFlags_.default_open):
            self._view(viewer)
        if imgui.collapsing_header("Light and motion", imgui.TreeNodeFlags_.default_open):
            self._motion(viewer)
        if frame is not None and imgui.collapsing_header(
            "Timings (ms)", imgui.TreeNodeFlags_.default_open
        ):
            imgui.text_disabled(frame.info.get("timing", ""))
            for name, ms in frame.timings.items():
                imgui.text(f"{name:<10} {ms:8.2f}")
        if self.message:
            imgui.text_colored((1.0, 0.45, 0.35, 1.0), self.message)
        imgui.end()
        if edits:
            self.message = apply_edits(viewer.renderer, edits)

    def _settings(self, viewer, s: Settings, edits: dict) -> None:
        changed, gi = _choice("GI", s.gi, GI_MODES)
        if changed:
            edits["gi"] = gi
        changed, grid = _choice("grid", s.grid, GRIDS, lambda n: f"{n}^3")
        if changed:
            edits["grid"] = grid
        auto = s.iterations is None
        changed, auto = imgui.checkbox("iterations = grid", auto)
        if changed:
            edits["iterations"] = None if auto else s.grid
        if not auto:
            changed, k = imgui.slider_int("iterations", s.iterations, 0, 2 * s.grid)
            if changed:
                edits["iterations"] = k
        # 0: one volume fitted to the scene; None (the default) picks by the camera.
        current = s.cascades if s.cascades is not None else len(viewer.renderer.cascades())
        changed, c = imgui.slider_int("cascades", current, 0, 4)
        if changed:
            edits["cascades"] = c
        changed, b = imgui.slider_int("bounces", s.bounces, 1, 4)
        if changed:
            edits["bounces"] = b
        changed, occlusion = imgui.checkbox("occlusion", s.occlusion)
        if changed:
            edits["occlusion"] = occlusion
            if not occlusion:
                edits["bounces"] = 1  # more bounces need the geometry volume
        imgui.same_line()
        changed, damping = imgui.checkbox("damping", s.damping)
        if changed:
            edits["damping"] = damping
        changed, rsm = _choice("RSM", s.rsm, MAPS, lambda n: f"{n}^2")
        if changed:
            edits["rsm"] = rsm
        exposure = (
            s.exposure
            if s.exposure is not None
            else (viewer.last_frame.info["exposure"] if viewer.last_frame else 1.0)
        )
        changed, exposure = imgui.slider_float(
            "exposure", exposure, 0.05, 32.0, "%.2f", imgui.SliderFlags_.logarithmic
        )
        if changed:
            edits["exposure"] = max(exposure, 1e-3)

    def _view(self, viewer) -> None:
        v = viewer.view
        _, v.mode = _choice("view", v.mode, VIEWS)
        if v.mode in VOLUME_VIEWS:
            count = max(len(viewer.renderer.cascades()), 1)
            _, v.cascade = imgui.slider_int("cascade", v.cascade, 0, count - 1)
            for i, name in enumerate("xyz"):
                if imgui.radio_button(name, v.axis == i):
                    v.axis = i
                imgui.same_line()
            imgui.text("axis")
            _, v.slice = imgui.slider_float("slice", v.slice, 0.0, 1.0)
        if v.mode != "final":
            _, v.gain = imgui.slider_float(
                "gain", v.gain, 0.01, 100.0, "%.2f", imgui.SliderFlags_.logarithmic
            )

    def _motion(self, viewer) -> None:
        rig = viewer.rig
        if rig is not None:
            changed, az = imgui.slider_float("azimuth", rig.azimuth, 0.0, 360.0)
            if changed:
                rig.azimuth = az
            changed, el = imgui.slider_float("elevation", rig.elevation, -89.9, 89.9)
            if changed:
                rig.elevation = el
            if rig.is_spot:
                changed, off = imgui.drag_float3("spot offset", list(rig.offset), 0.01)
                if changed:
                    rig.offset[:] = off
        _, viewer.animate = imgui.checkbox("animate", viewer.animate)
        imgui.same_line()
        if imgui.button("reset camera"):
            viewer.fly.reset()
        imgui.same_line()
        if imgui.button("screenshot"):
            viewer.request_screenshot()

    def _help(self, viewer) -> None:
        w, h = viewer.window_size
        imgui.set_next_window_pos((w / 2, h / 2), imgui.Cond_.always, (0.5, 0.5))
        imgui.set_next_window_focus()
        imgui.begin(
            "help", None, imgui.WindowFlags_.always_auto_resize | imgui.WindowFlags_.no_collapse
        )
        imgui.text(HELP)
        imgui.end()
