"""Supersampling (--ssaa N): render N x N larger, box-filter every AOV down."""

import math

import numpy as np
import pytest
from cli_in_process import run

import lpv
from lpv.reference.tonemap import tonemap
from lpv.scene.builtin import _Builder
from lpv.scene.model import Camera, DirectionalLight, Scene
from lpv.supersample import box_filter

SIDE = 16
EYE_HEIGHT, FOV = 5.0, 40.0
ALBEDO = (0.8, 0.6, 0.4)


def test_box_filter_averages_blocks():
    image = np.zeros((8, 8, 3), np.float32)
    image[:, :3] = 1.0  # an edge 3/4 of the way into the first block column
    image[4:, :, 2] = 2.0
    out = box_filter(image, 4)
    assert out.shape == (2, 2, 3) and out.dtype == np.float32
    np.testing.assert_allclose(out[:, 0, 0], 0.75)
    np.testing.assert_allclose(out[:, 1, 0], 0.0)
    np.testing.assert_allclose(out[:, :, 2], [[0.75, 0.0], [2.0, 2.0]])
    np.testing.assert_array_equal(box_filter(image, 1), image)
    with pytest.raises(ValueError):
        box_filter(image[:7], 4)


def _edge_scene(edge_x: float) -> Scene:
    """A sunlit floor seen from straight above, covering x < edge_x of the view."""
    b = _Builder()
    floor = b.material("floor", ALBEDO)
    b.quad(floor, [(-4, 0, -4), (edge_x, 0, -4), (edge_x, 0, 4), (-4, 0, 4)], (0, 1, 0))
    return Scene(
        [b.mesh("floor")],
        b.materials,
        [DirectionalLight((0.2, -1, 0.1), (1, 1, 1))],
        Camera(position=(0, EYE_HEIGHT, 0), target=(0, 0, 0), up=(0, 0, -1), fov=FOV),
        "edge",
    )


def test_an_edge_a_quarter_into_a_pixel_filters_to_a_quarter(ctx):
    """Image x is world +x here. The floor's edge lies a quarter of a pixel into column
    SIDE / 2: at 4x4 supersampling one of that column's four sample columns (at 1/8, 3/8,
    5/8, 7/8 of the pixel) sees the floor, so its albedo is a quarter of the floor's; one
    sample at the pixel's centre sees none of it."""
    pixel = 2 * EYE_HEIGHT * math.tan(math.radians(FOV / 2)) / SIDE  # [m] at the floor
    scene = _edge_scene(0.25 * pixel)
    aovs = {}
    for ssaa in (1, 4):
        r = lpv.Renderer(lpv.Settings(width=SIDE, height=SIDE, gi="none", ssaa=ssaa), ctx=ctx)
        aovs[ssaa] = r.render(scene, aovs=("albedo",), image=False).aovs["albedo"]
        r.release()
    c = SIDE // 2
    floor = aovs[1][:, c - 1]  # the G-buffer's albedo (half floats: 0.7998, 0.5996, 0.3999)
    np.testing.assert_allclose(floor, np.tile(ALBEDO, (SIDE, 1)), atol=1e-3)
    np.testing.assert_array_equal(aovs[4][:, c - 1], floor)
    np.testing.assert_allclose(aovs[4][:, c], floor / 4, rtol=1e-6)
    np.testing.assert_array_equal(aovs[4][:, c + 1], 0.0)
    np.testing.assert_array_equal(aovs[1][:, c], 0.0)


def test_every_aov_is_the_filtered_large_frame(ctx):
    """ssaa 2 at 24x16 is the 48x32 frame, every AOV box-filtered, and the picture is the
    filtered colour tone-mapped."""
    scene = lpv.load_scene("cornell")
    names = lpv.renderer.AOVS + lpv.renderer.EXTRA_AOVS
    small = lpv.Renderer(lpv.Settings(width=24, height=16, ssaa=2), ctx=ctx)
    frame = small.render(scene, aovs=names, image=True)
    large = lpv.Renderer(lpv.Settings(width=48, height=32), ctx=ctx)
    big = large.render(scene, aovs=names, image=False)
    for name in names:
        assert frame.aovs[name].shape == (16, 24, 3) and frame.aovs[name].dtype == np.float32
        np.testing.assert_allclose(
            frame.aovs[name], box_filter(big.aovs[name], 2), rtol=1e-5, atol=1e-6, err_msg=name
        )
    np.testing.assert_array_equal(frame.image, tonemap(frame.aovs["color"], scene.exposure))
    assert frame.image.shape == (16, 24, 3)
    assert frame.settings.ssaa == 2 and frame.settings.size == (24, 16)
    assert small.settings.size == (24, 16)  # the renderer's settings are left as they were
    assert frame.timings["downsample"] > 0 and frame.info["ssaa"] == 2
    # Only what was asked for is read back.
    assert set(small.render(scene, aovs=("direct",), image=False).aovs) == {"direct"}
    small.release()
    large.release()


def test_ssaa_1_takes_the_one_sample_path(ctx):
    r = lpv.Renderer(lpv.Settings(width=24, height=16), ctx=ctx)
    assert r.settings.ssaa == 1
    frame = r.render(lpv.load_scene("cornell"), aovs=("color",), image=True)
    r.release()
    assert "downsample" not in frame.timings and "ssaa" not in frame.info
    assert frame.aovs["color"].shape == (16, 24, 3) and frame.image.shape == (16, 24, 3)


@pytest.mark.parametrize("value", [0, -1, 1.5, True])
def test_bad_ssaa_is_an_input_error(value):
    with pytest.raises(lpv.InputError, match="ssaa"):
        lpv.Settings(ssaa=value)
    with pytest.raises(lpv.InputError, match="ssaa 8 at 4096x10"):
        lpv.Settings(width=4096, height=10, ssaa=8)


def test_render_cli_supersamples(tmp_path):
    r = run(
        "render",
        "cornell",
        "--size",
        "32x24",
        "--ssaa",
        "2",
        "--iterations",
        "2",
        "--aovs",
        str(tmp_path / "aovs"),
        "-o",
        str(tmp_path / "c.png"),
    )
    assert r.returncode == 0, r.stderr
    assert np.load(tmp_path / "aovs" / "normal.npy").shape == (24, 32, 3)
    for bad in (
        ["render", "--ssaa", "0"],
        ["view", "--ssaa", "2", "--backend", "headless", "--frames", "1"],
    ):
        r = run(*bad, "-o" if bad[0] == "render" else "--screenshot", str(tmp_path / "x.png"))
        assert r.returncode == 2 and "ssaa" in r.stderr and r.stderr.count("\n") == 1, r.stderr
    assert not (tmp_path / "x.png").exists()
