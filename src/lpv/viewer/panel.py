"""The on-screen panel (Dear ImGui): settings that apply live, view modes, light and
animation controls, per-pass timings. The settings' controls are made from their fields'
Options (lpv/settings.py: which control, its range); changes go through apply_edits(), the
one path from the panel to the renderer."""

from __future__ import annotations

from dataclasses import replace

from imgui_bundle import imgui

from ..errors import InputError
from ..settings import Settings
from ..settings_spec import Checkbox, Combo, kind, options
from .display import VIEWS, VOLUME_VIEWS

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
    names = ["auto" if c is None else fmt(c) for c in choices]  # None: the automatic value
    index = choices.index(value) if value in choices else 0
    changed, index = imgui.combo(label, index, names)
    return changed, choices[index]


def controls() -> list:
    """(field, Option) of each setting the panel shows: those whose Option has a panel
    control (lpv/settings.py), in the order of the fields."""
    return [(f, o) for f, o in options(Settings) if o.panel is not None]


def slider_range(f, o, s: Settings) -> tuple:
    """The slider's [low, high]: its own bounds, else its Option's (the range Settings
    checks); a callable high is one of the settings (iterations: twice the grid)."""
    ui = o.panel
    low = ui.low if ui.low is not None else o.low
    high = ui.high(s) if callable(ui.high) else ui.high if ui.high is not None else o.high
    return low, high


def _resolved(viewer, name: str):
    """What an automatic (None) setting comes to in this frame: its slider starts there."""
    if name == "iterations":
        return viewer.renderer.settings.steps
    if name == "cascades":
        return len(viewer.renderer.cascades())
    if name == "exposure":
        return viewer.last_frame.info["exposure"] if viewer.last_frame else 1.0
    raise KeyError(name)


def _control(f, o, value, s: Settings, edits: dict, resolved) -> None:
    """Draw the field's control; a change goes into `edits`. A field whose default is None
    has an "auto" box beside its slider (ticked: None)."""
    ui, label, name = o.panel, o.label or f.name, f.name
    if isinstance(ui, Checkbox):
        if ui.same_line:
            imgui.same_line()
        changed, value = imgui.checkbox(label, value)
    elif isinstance(ui, Combo):
        changed, value = _choice(label, value, ui.values or tuple(o.choices), ui.fmt.format)
    else:
        if f.default is None:
            changed, auto = imgui.checkbox(f"auto##{name}", value is None)
            if changed:
                edits[name] = None if auto else resolved()
            imgui.same_line()
        low, high = slider_range(f, o, s)
        shown = resolved() if value is None else value
        if kind(f) == "int":
            changed, value = imgui.slider_int(label, int(shown), int(low), int(high))
        else:
            flags = imgui.SliderFlags_.logarithmic if ui.log else 0
            changed, value = imgui.slider_float(label, shown, low, high, "%.2f", flags)
            value = max(value, low)  # a logarithmic slider can reach 0
    if changed:
        edits[name] = value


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
        for f, o in controls():
            _control(f, o, getattr(s, f.name), s, edits, lambda n=f.name: _resolved(viewer, n))
        if edits.get("occlusion") is False:
            edits["bounces"] = 1  # more bounces need the geometry volume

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
