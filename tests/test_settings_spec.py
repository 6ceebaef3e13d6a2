"""Settings described once (lpv/settings_spec.py): every field's Option makes its flag, its
help, its checks and its panel control. No GL context: parsing and Settings only."""

import dataclasses
import math

import pytest

from lpv import cli
from lpv.errors import InputError
from lpv.settings import Settings
from lpv.settings_cli import SIZE_FIELDS, flag, settings_from_args, to_argv
from lpv.settings_spec import Checkbox, Combo, Option, Slider, kind, options

SETTINGS_COMMANDS = ("render", "bench", "compare", "view")


def _help(command, capsys):
    with pytest.raises(SystemExit) as exit:
        cli.build_parser().parse_args([command, "--help"])
    assert exit.value.code == 0
    return " ".join(capsys.readouterr().out.split())  # argparse's line breaks undone


def test_every_field_has_an_option_and_a_flag_of_its_own():
    flags = [flag(f, o) for f, o in options(Settings) if f.name not in SIZE_FIELDS]
    assert len(flags) == len(dataclasses.fields(Settings)) - len(SIZE_FIELDS)
    assert len(set(flags)) == len(flags)
    for f, o in options(Settings):
        assert isinstance(o, Option) and o.help, f.name
        assert flag(f, o).startswith("--"), f.name
        assert kind(f) in ("int", "float", "bool", "str"), f.name
        assert (f.default is None) == bool(o.auto), f.name  # what None means is said
    assert {flag(f, o) for f, o in options(Settings) if f.name in SIZE_FIELDS} == {"--size"}


@pytest.mark.parametrize("command", SETTINGS_COMMANDS)
def test_help_lists_every_setting_with_its_default(command, capsys):
    text = _help(command, capsys)
    for f, o in options(Settings):
        assert flag(f, o) in text, (command, f.name)
        if f.default is not None and kind(f) in ("int", "float") and f.name not in SIZE_FIELDS:
            assert f"(default {f.default})" in text, (command, f.name)
        if f.default is None and o.auto:
            assert f"(default: {o.auto})" in text, (command, f.name)
        for choice in o.choices or ():
            assert choice in text, (command, f.name, choice)
    assert "(default 32)" in text and "gathered (default: cells gather from the VPLs)" in text


@pytest.mark.parametrize("command", SETTINGS_COMMANDS)
def test_no_flags_give_the_default_settings(command):
    args = cli.build_parser().parse_args([command, "--size", "640x360"])
    assert settings_from_args(args) == Settings()
    if command in ("render", "bench"):  # their --size default is the Settings'
        assert settings_from_args(cli.build_parser().parse_args([command])) == Settings()


@pytest.mark.parametrize(
    "settings",
    [
        Settings(),
        Settings(width=33, height=17, grid=8, iterations=0, rsm=16, shadow_map=64),
        Settings(
            exposure=2.5,
            gi="lpv",
            kernel="paper",
            occlusion=False,
            damping=False,
            camera_surfels=False,
            snap=False,
            glossy=False,
            lamp_bounce=False,
            light_cutoff=0.0,
            cascades=0,
            cascade_extent=12.5,
            shadow_cascades=0,
            max_lights=7,
            gather_vpls=5,
            sh_bands=2,
            edge_aa=False,
            geometry="surfels",
        ),
        Settings(bounces=3, cascades=4, iterations=128, exposure=1e-4, ssaa=2),
    ],
)
def test_settings_to_flags_and_back(settings):
    for command in SETTINGS_COMMANDS:
        argv = [command, *to_argv(settings)]
        assert settings_from_args(cli.build_parser().parse_args(argv)) == settings, argv


def test_every_field_differs_from_its_default_somewhere_in_the_round_trips():
    # The round trips above change each field: none is left to its default in all of them.
    changed = {"width", "height", "grid", "iterations", "rsm", "shadow_map", "bounces", "ssaa"}
    changed |= {
        "exposure", "gi", "kernel", "occlusion", "damping", "camera_surfels", "snap", "glossy",
        "lamp_bounce", "light_cutoff", "cascades", "cascade_extent", "shadow_cascades",
        "max_lights", "gather_vpls", "sh_bands", "edge_aa", "geometry",
    }  # fmt: skip
    assert changed == {f.name for f in dataclasses.fields(Settings)}


def _below(f, o):
    return o.low if o.above else (o.low - 1 if kind(f) == "int" else o.low * (1 - 1e-9) - 1e-12)


def test_the_checks_take_their_ranges_from_the_options():
    """Each bound an Option declares is the one Settings checks: the bound itself passes,
    just past it fails with a one-line message naming the field."""
    bounded = [(f, o) for f, o in options(Settings) if o.range_text()]
    assert len(bounded) >= 14
    for f, o in bounded:
        base = {"grid": 256} if f.name == "iterations" else {}
        if o.low is not None:
            if not o.above:
                Settings(**base, **{f.name: o.low})
            with pytest.raises(InputError) as bad:
                Settings(**base, **{f.name: _below(f, o)})
            assert "\n" not in str(bad.value)
            assert (o.words or f.name) in str(bad.value) or f.name in SIZE_FIELDS
        if o.high is not None:
            Settings(**base, **{f.name: o.high})
            with pytest.raises(InputError):
                Settings(**base, **{f.name: o.high + 1})
        if kind(f) == "float":
            for value in (math.inf, math.nan):
                with pytest.raises(InputError):
                    Settings(**{f.name: value})


def test_choices_and_types_are_checked():
    for f, o in options(Settings):
        for choice in o.choices or ():
            Settings(**{f.name: choice})
        if o.choices:
            with pytest.raises(InputError, match="is not one of"):
                Settings(**{f.name: "nope"})
            with pytest.raises(InputError):
                Settings(**{f.name: ["unhashable"]})
        if kind(f) == "bool":
            with pytest.raises(InputError, match="True or False"):
                Settings(**{f.name: 1})
        if kind(f) == "int":
            with pytest.raises(InputError, match="integer"):
                Settings(**{f.name: 2.0})
        if kind(f) == "float":
            with pytest.raises(InputError, match="number"):
                Settings(**{f.name: "1"})


@pytest.mark.parametrize(
    "argv, words",
    [
        (["--rsm", "0"], "rsm must be between 1 and 8192, got 0"),
        (["--cascades", "9"], "cascades must be between 0 and 8, got 9"),
        (["--exposure", "0"], "exposure must be a finite number above 0, got 0.0"),
        (["--gather-vpls", "0"], "gather_vpls must be at least 1, got 0"),
    ],
)
def test_range_errors_on_the_command_line(argv, words, capsys):
    assert cli.main(["render", "cornell", *argv]) == 2
    assert capsys.readouterr().err == f"lpv: error: {words}\n"


def test_properties():
    assert Settings(gi="lpv").propagates and not Settings(gi="gathered").propagates
    assert Settings(grid=8).steps == 8 and Settings(grid=8, iterations=3).steps == 3


# The panel's controls, from the same Options (needs the viewer extra for the module).


@pytest.fixture
def panel():
    pytest.importorskip("imgui_bundle", reason="the viewer extra is not installed")
    from lpv.viewer import panel

    return panel


def test_panel_controls_stay_inside_what_settings_accepts(panel):
    names = [f.name for f, _ in panel.controls()]
    assert {"gi", "grid", "iterations", "cascades", "bounces", "occlusion", "rsm"} <= set(names)
    assert len({o.label or f.name for f, o in panel.controls()}) == len(names)
    for grid in (8, 32):
        s = Settings(grid=grid)
        for f, o in panel.controls():
            if isinstance(o.panel, Slider):
                low, high = panel.slider_range(f, o, s)
                assert low < high, f.name
                for value in (low, high):
                    Settings(grid=grid, **{f.name: value})
                assert o.low is None or low >= o.low
                assert o.high is None or high <= o.high
            elif isinstance(o.panel, Combo):
                values = o.panel.values or tuple(o.choices)
                assert f.default in values, f.name
                for value in values:
                    Settings(**{f.name: value})
            else:
                assert isinstance(o.panel, Checkbox) and kind(f) == "bool", f.name


class _FakeImgui:
    """Records the panel's widgets; the one labelled `target` reports the value `to`."""

    class SliderFlags_:  # noqa: N801 (imgui's name)
        logarithmic = 32

    def __init__(self, target=None, to=None):
        self.target, self.to, self.drawn = target, to, {}

    def _widget(self, kind, label, value, *rest):
        self.drawn[label] = (kind, value, *rest)
        return (True, self.to) if label == self.target else (False, value)

    def checkbox(self, label, value):
        return self._widget("checkbox", label, value)

    def combo(self, label, index, names):
        return self._widget("combo", label, index, names)

    def slider_int(self, label, value, low, high):
        return self._widget("slider", label, value, low, high)

    def slider_float(self, label, value, low, high, fmt, flags):
        return self._widget("slider", label, value, low, high, flags)

    def same_line(self):
        pass


class _Viewer:
    def __init__(self, settings):
        self.renderer = type("R", (), {"settings": settings, "cascades": lambda self: [0, 1]})()
        self.last_frame = None


def _draw(panel, monkeypatch, settings, target=None, to=None):
    fake = _FakeImgui(target, to)
    monkeypatch.setattr(panel, "imgui", fake)
    edits = {}
    panel.Panel()._settings(_Viewer(settings), settings, edits)
    return fake.drawn, edits


def test_panel_draws_each_control_from_its_option(panel, monkeypatch):
    s = Settings(grid=16)
    drawn, edits = _draw(panel, monkeypatch, s)
    assert edits == {}
    for f, o in panel.controls():
        kind_, value, *rest = drawn[o.label or f.name]
        if isinstance(o.panel, Slider):
            assert kind_ == "slider" and tuple(rest[:2]) == panel.slider_range(f, o, s)
            if f.default is None:
                assert drawn[f"auto##{f.name}"][1] is (getattr(s, f.name) is None)
        elif isinstance(o.panel, Combo):
            values = o.panel.values or tuple(o.choices)
            names = ["auto" if v is None else o.panel.fmt.format(v) for v in values]
            assert kind_ == "combo" and rest[0] == names
            assert values[value] == getattr(s, f.name)
        else:
            assert kind_ == "checkbox" and value == getattr(s, f.name)
    assert drawn["iterations"][1:4] == (16, 0, 32)  # auto: the grid's steps, up to 2 x grid
    assert drawn["cascades"][1:4] == (2, 0, 4)  # auto: the renderer's count
    assert drawn["exposure"][1:] == (1.0, 0.05, 32.0, _FakeImgui.SliderFlags_.logarithmic)


@pytest.mark.parametrize(
    "target, to, edits",
    [
        ("GI", 0, {"gi": "lpv"}),
        ("grid", 5, {"grid": 64}),
        ("RSM", 0, {"rsm": 64}),
        ("bounces", 3, {"bounces": 3}),
        ("iterations", 7, {"iterations": 7}),
        ("auto##iterations", False, {"iterations": 32}),
        ("auto##cascades", False, {"cascades": 2}),
        ("exposure", 0.0, {"exposure": 0.05}),
        ("damping", False, {"damping": False}),
        ("occlusion", False, {"occlusion": False, "bounces": 1}),
        ("geometry", 2, {"geometry": "surfels"}),
    ],
)
def test_panel_changes_become_edits(panel, monkeypatch, target, to, edits):
    s = Settings(bounces=2)
    assert _draw(panel, monkeypatch, s, target, to)[1] == edits
    Settings(**{**dataclasses.asdict(s), **edits})  # each edit is one Settings accepts
