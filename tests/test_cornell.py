"""End to end on the built-in Cornell box: AOVs, direct vs indirect, colour bleeding, with
the propagated and the gathered volume."""

import numpy as np
import pytest

import lpv


@pytest.fixture(scope="module", params=["lpv", "gathered"])
def frame(make_renderer, request):
    return make_renderer(gi=request.param).render(lpv.load_scene("cornell"))


def _mask(frame, normal):
    return np.linalg.norm(frame.aovs["normal"] - np.asarray(normal, np.float32), axis=-1) < 0.05


def test_all_aovs_finite_and_consistent(frame):
    assert set(frame.aovs) == set(lpv.AOVS)
    for name, a in frame.aovs.items():
        assert a.shape == (128, 128, 3) and a.dtype == np.float32, name
        assert np.all(np.isfinite(a)), name
        assert np.all(a[..., :3] >= 0) or name == "normal", name
    np.testing.assert_allclose(
        frame.aovs["color"], frame.aovs["direct"] + frame.aovs["indirect"], rtol=1e-5, atol=1e-7
    )
    assert frame.image.shape == (128, 128, 3) and frame.image.dtype == np.uint8


def test_red_wall_is_on_the_left_and_the_floor_at_the_bottom(frame):
    albedo = frame.aovs["albedo"]
    left, right = albedo[64, 3], albedo[64, 124]
    assert left[0] > 5 * left[1] and right[1] > 2 * right[0]
    assert _mask(frame, (0, 1, 0))[120].mean() > 0.5  # floor in the bottom rows
    assert _mask(frame, (0, -1, 0))[2].mean() > 0.5  # ceiling in the top rows


def test_ceiling_is_lit_only_indirectly(frame):
    ceiling = _mask(frame, (0, -1, 0))
    assert ceiling.sum() > 500
    assert frame.aovs["direct"][ceiling].max() == 0.0
    indirect = frame.aovs["indirect"][ceiling].sum(axis=-1)
    assert indirect.mean() > 0 and np.mean(indirect > 0) > 0.9


def test_floor_is_lit_directly_and_indirectly(frame):
    floor = _mask(frame, (0, 1, 0))
    assert frame.aovs["direct"][floor].mean() > 0
    assert frame.aovs["indirect"][floor].mean() > 0


def test_colour_bleeding_from_the_red_and_green_walls(frame):
    """On the floor, near the red wall the indirect light is redder than near the green.
    (Not on the ceiling: Mitsuba's red/green there is 2.16 near the red wall and 2.11 near
    the green one, 128^2 at 256 spp; the walls' lit parts are low and face it edge-on.)"""
    mask = _mask(frame, (0, 1, 0))
    cols = np.arange(128)[None, :].repeat(128, axis=0)
    ind = frame.aovs["indirect"]

    def red_over_green(where):
        sel = ind[mask & where]
        return sel[:, 0].sum() / sel[:, 1].sum()

    near_red, near_green = red_over_green(cols < 32), red_over_green(cols >= 96)
    # Measured at 128^2: Mitsuba 7.6 vs 0.91; propagated (32^3, 32 steps) 3.55 vs 1.06,
    # gathered 4.29 vs 1.30, the per-pixel RSM gather 3.32 vs 1.44.
    assert near_red > 1.25 * near_green, (near_red, near_green)


def test_second_frame_reuses_programs_and_meshes(renderer):
    scene = lpv.load_scene("cornell")
    first = renderer.render(scene, aovs=())
    second = renderer.render(scene, aovs=())
    assert second.info["programs_compiled"] == first.info["programs_compiled"]
    assert second.info["uploads"] == first.info["uploads"]
    np.testing.assert_array_equal(first.image, second.image)  # deterministic


def test_only_requested_aovs_are_read(renderer):
    f = renderer.render(lpv.load_scene("cornell"), aovs=("indirect",), image=False)
    assert list(f.aovs) == ["indirect"] and f.image is None
    with pytest.raises(ValueError):
        renderer.render(lpv.load_scene("cornell"), aovs=("depth",))


def test_sunroom_renders_with_a_sunlit_patch(renderer):
    f = renderer.render(lpv.load_scene("sunroom"))
    assert all(np.all(np.isfinite(a)) for a in f.aovs.values())
    lit = f.aovs["direct"].sum(axis=-1) > 0
    assert 0.01 < lit.mean() < 0.5  # the patch of sun, not the whole room
    assert f.aovs["indirect"][~lit].sum() > 0


def test_gpu_tonemap_matches_reference(frame):
    from lpv.reference import tonemap

    expected = tonemap(frame.aovs["color"], lpv.load_scene("cornell").exposure)
    diff = np.abs(frame.image.astype(int) - expected.astype(int))
    assert diff.max() <= 1  # 8-bit rounding


def test_changing_settings_reallocates(ctx):
    r = lpv.Renderer(lpv.Settings(width=64, height=48, grid=8, iterations=2), ctx=ctx)
    scene = lpv.load_scene("cornell")
    assert r.render(scene, aovs=("color",)).aovs["color"].shape == (48, 64, 3)
    for width, height, grid in ((32, 32, 12), (64, 48, 8)):
        r.settings = lpv.Settings(width=width, height=height, grid=grid, iterations=2)
        f = r.render(scene, aovs=("color",))
        assert f.aovs["color"].shape == (height, width, 3) and f.grids[0].n == grid
        assert np.all(np.isfinite(f.aovs["color"]))
    r.release()
