"""The viewer: a scripted run in a real glfw window under Xvfb, and the viewer's parts on
moderngl-window's headless EGL window (view modes, light motion, resizing, memory)."""

import gc
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip("moderngl_window", reason="the viewer extra is not installed")
pytest.importorskip("imgui_bundle", reason="the viewer extra is not installed")

import moderngl  # noqa: E402
from PIL import Image  # noqa: E402

from lpv import Renderer, Settings, load_scene  # noqa: E402
from lpv.viewer.app import Script, Viewer  # noqa: E402
from lpv.viewer.display import VIEWS  # noqa: E402
from lpv.viewer.panel import apply_edits  # noqa: E402
from lpv.viewer.window import open_window  # noqa: E402

# Small and quick: the viewer's plumbing does not depend on the image or grid size.
SMALL = dict(width=160, height=90, grid=16, rsm=64, shadow_map=256)
LPV = [sys.executable, "-m", "lpv"]


def _xvfb_run():
    path = shutil.which("xvfb-run")
    if path is None and os.geteuid() != 0:
        pytest.skip(
            "xvfb-run is missing (Debian: apt-get install xvfb xauth; `make test` "
            "installs it when run as root)"
        )
    assert path, "xvfb-run is missing although `make test` installs it when run as root"
    return [path, "-a", "-s", "-screen 0 1024x768x24"]


def test_scripted_run_in_a_glfw_window_under_xvfb(tmp_path):
    shot, aovs = tmp_path / "S.png", tmp_path / "aovs"
    cmd = (
        _xvfb_run()
        + LPV
        + [
            "view",
            "cornell",
            "--frames",
            "30",
            "--screenshot",
            str(shot),
            "--aovs",
            str(aovs),
            "--size",
            "192x108",
            "--grid",
            "16",
            "--rsm",
            "128",
            "--shadow-map",
            "256",
            "--no-vsync",
        ]
    )
    run = subprocess.run(cmd, capture_output=True, text=True, timeout=240)
    assert run.returncode == 0, run.stderr
    assert "30 frames" in run.stdout
    picture = np.asarray(Image.open(shot), np.float64)
    assert picture.shape == (108, 192, 3)
    assert picture.std() > 20 and picture.max() > 200  # lit, not blank
    direct, indirect = np.load(aovs / "direct.npy"), np.load(aovs / "indirect.npy")
    assert np.abs(indirect - direct).mean() > 0.1 * direct.mean()
    # Colour bleeding: the indirect light is redder beside the red wall (left third of the
    # picture) than beside the green one (right third), and greener there.
    left, right = indirect[:, :64].mean((0, 1)), indirect[:, -64:].mean((0, 1))
    assert left[0] / left[1] > 1.5 * right[0] / right[1]


def test_bad_view_arguments_are_one_line_errors():
    for args in (
        ["--backend", "headless"],
        ["--frames", "0"],
        ["--view", "nope", "--frames", "1"],
        ["--screenshot", "x.jpg", "--frames", "1"],
        ["--screenshot", "x.png"],
    ):
        run = subprocess.run(
            LPV + ["view", "cornell", *args], capture_output=True, text=True, timeout=60
        )
        assert run.returncode == 2, (args, run.stderr)
        assert run.stderr.count("\n") == 1 and run.stderr.startswith("lpv: error:")


@pytest.fixture(scope="module")
def _viewer(ctx):
    settings = Settings(**SMALL)
    window = open_window("headless", settings.size)
    v = Viewer(window, load_scene("cornell"), settings, script=Script(frames=10**9))
    v.panel.visible = False  # the window's pixels are then the view alone
    # moderngl's calls go to the current context: the window's is made current only inside
    # the viewer's tests, the session's everywhere else. (Leaving a `with ctx:` block does not
    # bring the previous EGL context back here, so each switch enters the one wanted.)
    ctx.__enter__()
    yield v
    v.ctx.__enter__()
    v.close()
    window.destroy()
    ctx.__enter__()


@pytest.fixture
def viewer(_viewer, ctx):
    _viewer.ctx.__enter__()
    yield _viewer
    assert _viewer.ctx.error == "GL_NO_ERROR"
    ctx.__enter__()


def _show(viewer, mode):
    viewer.view.mode = mode
    viewer.step()
    assert viewer.ctx.error == "GL_NO_ERROR", mode
    return viewer.read_view(viewer.renderer.settings.size).astype(np.float64)


def test_every_view_mode_draws_and_direct_differs_from_indirect(viewer):
    pictures = {mode: _show(viewer, mode) for mode in VIEWS}
    for mode, picture in pictures.items():
        assert picture.std() > 5, f"view {mode} is blank"
    assert np.abs(pictures["direct"] - pictures["indirect"]).mean() > 10
    # The final view is the renderer's own tone-mapped picture, pixel for pixel.
    frame = viewer.renderer.render(viewer.scene, viewer.fly.camera(), aovs=(), image=True)
    assert np.array_equal(pictures["final"], frame.image.astype(np.float64))
    # A slice through the middle of the light volume differs from one through its edge.
    viewer.view.slice = 0.0
    edge = _show(viewer, "lpv-slice")
    viewer.view.slice = 0.5
    assert np.abs(edge - pictures["lpv-slice"]).mean() > 1
    # The panel draws over the view (its fonts reach the GPU through imgui_gl).
    viewer.panel.visible = True
    viewer.step()  # Dear ImGui sizes a new window in its first frame and shows it in the next
    with_panel = _show(viewer, "final")
    viewer.panel.visible = False
    assert np.abs(with_panel - pictures["final"]).mean() > 5


def _indirect(viewer):
    return viewer.renderer.render(
        viewer.scene, viewer.fly.camera(), aovs=("indirect",), image=False
    ).aovs["indirect"]


def test_scripted_light_rotation_moves_the_indirect_light(viewer):
    viewer.rig.reset()
    viewer.rig.turn(0.0, -55.0 - viewer.rig.elevation)  # the spot aims at the +x (green) wall
    viewer.step()
    before = _indirect(viewer)
    viewer.script.orbit_light = 180.0  # one scripted frame: now it aims at the red wall
    viewer.step()
    viewer.script.orbit_light = 0.0
    after = _indirect(viewer)
    viewer.rig.reset()
    green_before, green_after = before[..., 1].mean(), after[..., 1].mean()
    red_before, red_after = before[..., 0].mean(), after[..., 0].mean()
    assert red_after / green_after > 1.2 * red_before / green_before


def test_resizing_reallocates_the_screen_sized_buffers(viewer):
    viewer.step()
    old = viewer.renderer.textures()["albedo"]
    viewer.resize(120, 80)
    viewer.step()
    textures = viewer.renderer.textures()
    assert all(textures[k].size == (120, 80) for k in ("albedo", "normal", "position", "image"))
    assert isinstance(old.mglo, moderngl.InvalidObject)  # the old target was released
    assert viewer.read_view((120, 80)).shape == (80, 120, 3)
    viewer.resize(SMALL["width"], SMALL["height"])


def test_panel_edits_reach_the_renderer(ctx):
    renderer = Renderer(Settings(**SMALL), ctx=ctx)
    scene = load_scene("cornell")
    edits = {"grid": 8, "iterations": 3, "damping": False, "gi": "lpv"}  # the propagation
    assert apply_edits(renderer, edits) is None
    frame = renderer.render(scene, aovs=(), image=False)
    assert (frame.settings.grid, frame.settings.steps, frame.settings.damping) == (8, 3, False)
    assert frame.grids[0].n == 8 and renderer.memory_bytes()["light_volume"] == 48 * 8**3
    assert renderer.cascades()[0]["light"].n == 8
    # An impossible combination is refused with its reason; the settings stay as they were.
    message = apply_edits(renderer, {"bounces": 2, "occlusion": False})
    assert "occlusion" in message and renderer.settings.bounces == 1
    renderer.release()


def _live_gl(ctx):
    """Live moderngl objects of `ctx` (not released) and the bytes of their storage."""
    count, size = 0, 0
    for obj in gc.get_objects():
        if (
            isinstance(
                obj,
                (
                    moderngl.Buffer,
                    moderngl.Texture,
                    moderngl.Texture3D,
                    moderngl.Framebuffer,
                    moderngl.VertexArray,
                    moderngl.Renderbuffer,
                    moderngl.Program,
                    moderngl.ComputeShader,
                ),
            )
            and getattr(obj, "ctx", None) is ctx
            and not isinstance(obj.mglo, moderngl.InvalidObject)
        ):
            count += 1
            if isinstance(obj, moderngl.Buffer):
                size += obj.size
            elif isinstance(obj, (moderngl.Texture, moderngl.Texture3D)):
                depth = obj.depth if isinstance(obj, moderngl.Texture3D) else 1
                size += obj.width * obj.height * depth * obj.components * int(obj.dtype[1])
    return count, size


def test_toggling_settings_and_resizing_does_not_grow_gpu_memory(viewer):
    ctx = viewer.ctx
    ctx.gc_mode = "context_gc"  # objects dropped without release() land in ctx.objects
    toggles = [
        {"grid": 8},
        {"width": 128, "height": 64},
        {"gi": "none"},
        {"occlusion": False},
        {"rsm": 32},
        {"gi": "rsm-gather"},
        {"gi": "gathered"},
        {"grid": 24},
        {"gi": "lpv", "occlusion": True, "bounces": 2},
    ]

    def cycle():
        for edit in toggles:
            assert apply_edits(viewer.renderer, edit) is None
            viewer.step()
        assert (
            apply_edits(viewer.renderer, {**SMALL, "gi": "lpv", "occlusion": True, "bounces": 1})
            is None
        )
        viewer.animate = not viewer.animate
        viewer.step()
        gc.collect()
        return _live_gl(ctx)

    try:
        first = cycle()
        for _ in range(3):
            again = cycle()
        leaked = [o for o in ctx.objects if not isinstance(o, moderngl.InvalidObject)]
    finally:
        ctx.gc_mode = None
        ctx.objects.clear()
    assert first[0] > 20 and first[1] > 1e6  # the count sees the renderer's resources
    assert again == first, f"GL objects, bytes grew from {first} to {again}"
    assert not leaked, f"{len(leaked)} GL objects were dropped without release()"


def test_animate_plays_the_scenes_own_animation_without_uploads(viewer):
    """cornell has an animation (its tall box slides): with animate on the viewer poses the
    scene by it, as `lpv render --animate` does, instead of adding its own box; the moved
    mesh is drawn from the same buffers."""
    assert viewer.box is None and viewer.scene.animation is not None
    tall = next(m for m in viewer.scene.meshes if m.name == "tall box")
    viewer.animate = False
    viewer.step()
    still, uploads = tall.transform.copy(), viewer.last_frame.info["uploads"]
    viewer.animate = True
    try:
        for _ in range(10):
            viewer.step()
    finally:
        viewer.animate = False
    assert np.abs(tall.transform - still).max() > 0.01  # it moved
    assert viewer.last_frame.info["uploads"] == uploads
    assert len(viewer.scene.meshes) == len(load_scene("cornell").meshes)  # nothing added
