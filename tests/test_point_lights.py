"""Unshadowed point lights: which lamps a frame uses, their range, the settings and CLI
that choose them, the `lamps` scene, and their direct light in a rendered frame against
the brute-force sum over its own G-buffer."""

import math
from dataclasses import replace

import numpy as np
import pytest
from cli_in_process import run

import lpv
from lpv import lamp_set as lamps
from lpv.reference.point_lights import direct_radiance
from lpv.scene.builtin import _Builder


def _lamp(i, pos=(0, 1, 0)):
    return lpv.PointLight(position=pos, intensity=i, shadows=False)


def test_select_takes_the_brightest_by_largest_channel():
    lights = [
        _lamp((0.1, 0.2, 0.1)),
        _lamp((0.5, 0, 0)),
        _lamp((0, 0, 0.2)),
        _lamp((0.3, 0.3, 0.3)),
    ]
    chosen = lamps.select(lights, 3, exposure=1.0)
    np.testing.assert_array_equal(
        chosen.intensities, [(0.5, 0, 0), (0.3, 0.3, 0.3), (0.1, 0.2, 0.1)]
    )
    assert len(lamps.select(lights, 0, 1.0)) == 0 and len(lamps.select([], 5, 1.0)) == 0
    packed = chosen.packed()
    assert packed.shape == (3, 12) and packed.dtype == np.float32
    np.testing.assert_allclose(packed[:, 3], chosen.ranges)


def test_range_is_where_a_white_surface_shows_the_cutoff():
    intensity = np.array([[0.2, 0.5, 0.1]])
    r = lamps.cutoff_range(intensity, exposure=3.0, cutoff=2e-3)[0]
    # A white surface facing the lamp at its range: exposure * (1/pi) * I_max / r^2.
    assert 3.0 / math.pi * 0.5 / r**2 == pytest.approx(2e-3)
    assert np.isinf(lamps.cutoff_range(intensity, 3.0, 0.0)).all()


def test_split_leaves_shadowed_lights_in_the_scene():
    scene = lpv.load_scene("cornell")
    assert lamps.split(scene) == (scene, [])
    unshadowed = _lamp((1, 1, 1))
    shadowed = lpv.PointLight(position=(0, 0.5, 0), shadows=True)
    with_lamps = replace(scene, lights=scene.lights + [unshadowed, shadowed])
    rest, found = lamps.split(with_lamps)
    assert found == [unshadowed] and rest.lights == scene.lights + [shadowed]


@pytest.mark.parametrize(
    "field, value",
    [
        ("max_lights", -1),
        ("max_lights", 1.5),
        ("max_lights", True),
        ("max_lights", 2**21),
        ("light_cutoff", -1e-3),
        ("light_cutoff", float("nan")),
        ("light_cutoff", float("inf")),
    ],
)
def test_settings_reject_bad_lamp_values(field, value):
    with pytest.raises(lpv.InputError, match=field.replace("_", "[ _]")):
        lpv.Settings(**{field: value})


@pytest.mark.parametrize(
    "flag, value", [("--max-lights", "-1"), ("--max-lights", "abc"), ("--light-cutoff", "-0.1")]
)
def test_bad_lamp_flags_exit_2_with_one_line(tmp_path, flag, value):
    r = run("render", flag, value, cwd=tmp_path)
    assert r.returncode == 2 and r.stderr.startswith("lpv: error:")
    assert len(r.stderr.strip().splitlines()) == 1 and flag.strip("-").split("-")[-1] in r.stderr
    assert not list(tmp_path.iterdir())


def test_lamps_scene_has_500_seeded_unshadowed_lamps_and_regions():
    scene = lpv.load_scene("lamps")
    assert len(scene.lights) >= 500
    assert all(lamps.is_unshadowed(light) for light in scene.lights)
    assert {"floor", "ceiling", "back_wall"} <= set(scene.regions)
    again = lpv.load_scene("lamps")
    np.testing.assert_array_equal(
        [l.position for l in scene.lights], [l.position for l in again.lights]
    )
    colours = np.array([l.intensity / l.intensity.max() for l in scene.lights])
    assert colours.std(axis=0).min() > 0.1  # coloured, not all white


def _plane_with_lamps(count, seed):
    b = _Builder()
    floor = b.material("floor", (0.7, 0.6, 0.5))
    b.quad(floor, [(-3, 0, -3), (3, 0, -3), (3, 0, 3), (-3, 0, 3)], (0, 1, 0))
    rng = np.random.default_rng(seed)
    lights = [
        _lamp(i, p)
        for p, i in zip(
            np.column_stack(
                [rng.uniform(-3, 3, count), rng.uniform(0.2, 1.0, count), rng.uniform(-3, 3, count)]
            ),
            rng.uniform(0, 0.05, (count, 3)),
        )
    ]
    camera = lpv.Camera(position=(0, 6, 0.01), target=(0, 0, 0), fov=50)
    return lpv.Scene([b.mesh("plane")], b.materials, lights, camera, "lamp_plane", exposure=2.0)


@pytest.mark.parametrize("max_lights", [4096, 40])
def test_frame_direct_light_is_the_sum_over_the_brightest_lamps(ctx, max_lights):
    scene = _plane_with_lamps(300, 1)
    renderer = lpv.Renderer(
        lpv.Settings(width=64, height=64, grid=16, gi="none", max_lights=max_lights), ctx=ctx
    )
    frame = renderer.render(scene, aovs=("direct", "albedo", "normal", "position"), image=False)
    renderer.release()
    a = frame.aovs
    assert frame.info["point_lights"] == min(300, max_lights) and frame.info["lights"] == 0
    valid = a["position"].any(axis=-1)
    assert valid.all()
    used = lamps.select(scene.lights, max_lights, scene.exposure)
    expected = direct_radiance(
        a["position"][valid],
        a["normal"][valid],
        a["albedo"][valid],
        used.positions,
        used.intensities,
        used.ranges,
    )
    np.testing.assert_allclose(a["direct"][valid], expected, rtol=1e-4, atol=1e-7)


def test_render_lamps_shows_their_indirect_light(tmp_path):
    out, aovs = tmp_path / "lamps.png", tmp_path / "D"
    r = run("render", "lamps", "--size", "64x36", "--grid", "16", "--aovs", aovs, "-o", out)
    assert r.returncode == 0, r.stderr
    direct, indirect = np.load(aovs / "direct.npy"), np.load(aovs / "indirect.npy")
    # No light but the lamps: every bit of the volume's light is theirs.
    assert direct.mean() > 0 and indirect.mean() > 0.1 * direct.mean()
    assert np.mean(indirect.max(axis=-1) > 0) > 0.9


def test_every_cascade_injects_the_lamps_into_its_own_grid(ctx):
    scene = lpv.load_scene("lamps")
    renderer = lpv.Renderer(
        lpv.Settings(
            width=32, height=32, grid=8, iterations=1, cascades=3, lamp_bounce=False, gi="lpv"
        ),
        ctx=ctx,
    )
    seen = []
    run = renderer.point_light_pass.run
    renderer.point_light_pass.run = lambda lamps, grid, scale, sums: (
        seen.append(grid),
        run(lamps, grid, scale, sums),
    )
    frame = renderer.render(scene, aovs=(), image=False)
    renderer.release()
    assert len(frame.grids) == 3 and seen == frame.grids[::-1]  # coarsest first


def test_lamp_bounce_injects_the_flux_the_visible_surfaces_reflect(ctx):
    from lpv import sh

    scene = _plane_with_lamps(200, 3)
    renderer = lpv.Renderer(
        lpv.Settings(
            width=32,
            height=32,
            grid=8,
            cascades=0,
            iterations=0,
            occlusion=False,
            lamp_bounce=True,
            gi="lpv",
        ),
        ctx=ctx,
    )
    calls = []
    run = renderer.point_light_pass.run
    renderer.point_light_pass.run = lambda *args: (calls.append(args), run(*args))
    frame = renderer.render(scene, aovs=("direct",), image=False)
    assert not calls  # the lamps themselves stay out of the volume
    # Each pixel's patch reflects albedo E A = pi L A [W] (L its direct radiance, A its area,
    # the G-buffer normal's w), injected as a VPL whose band 0 is Phi Y00. With no step
    # and one volume, the volume holds just that.
    normal = renderer.textures()["normal"]
    area = np.frombuffer(normal.read(), np.float32).reshape(32, 32, 4)[::-1, :, 3]
    flux = (np.pi * frame.aovs["direct"] * area[..., None]).sum(axis=(0, 1))
    light = renderer.cascades()[0]["light"]
    band0 = [np.frombuffer(t.read(), np.float32).reshape(-1, 4)[:, 0].sum() for t in light.channels]
    renderer.release()
    np.testing.assert_allclose(band0, flux * sh.Y00, rtol=1e-3)
