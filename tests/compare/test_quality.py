"""The ground-truth harness end to end: `lpv compare` and `lpv reference`, and the quality
gate on cornell, which later work may only tighten."""
import importlib.util
import json
import subprocess
import sys

import numpy as np
import pytest

import lpv

if importlib.util.find_spec("mitsuba") is None:
    pytest.skip("Mitsuba 3 is not installed", allow_module_level=True)


@pytest.fixture(scope="module")
def cornell_report(ctx, cache):
    from lpv.compare.report import run_compare

    renderer = lpv.Renderer(lpv.Settings(width=64, height=64), ctx=ctx)
    report, images = run_compare(lpv.load_scene("cornell"), renderer.settings, spp=64,
                                 renderer=renderer, progress=False)
    renderer.release()
    return report, images


def test_report_has_finite_scores_for_every_method(cornell_report):
    report, _ = cornell_report
    assert set(report["scores"]) == {"lpv", "rsm_gather", "direct_only", "ambient"}
    for method, score in report["scores"].items():
        for key in ("nrmse_total", "nrmse_indirect", "flip_total"):
            assert np.isfinite(score[key]), (method, key)
    assert set(report["regions"]) == set(lpv.load_scene("cornell").regions)
    json.dumps(report)  # serialisable as it stands


def test_quality_gate_on_cornell(cornell_report):
    """NRMSE of the whole image against the 1-bounce path tracer, 64x64, 64 spp, default
    settings (32^3, 32 steps, occlusion and damping on). Measured 0.574 (LPV; 0.636 with
    one volume fitted to the scene, propagating wavefronts (each step from the last) and
    every order of reflection at 2 bounces; 0.689 with each face's light re-emitted as a
    cosine lobe along its travel direction, 0.730 about the face normals, 0.735 before the
    first step read the VPLs' lobes, 0.768 with the 2-band blocking potential alone, 1.411
    before the geometry volume), 0.313 (RSM gather), 0.774 (direct only), 0.541 (ambient).
    Most of the LPV's error: the light stays near where it starts; of the reference's
    indirect light the floor gets 0.34, the walls 0.38-0.43, the ceiling 0.23 (the floor
    got 0.69 before, most of it its own light). Lower these bounds as the LPV improves;
    never raise them."""
    s = cornell_report[0]["scores"]
    assert s["lpv"]["nrmse_total"] < 0.59
    assert s["rsm_gather"]["nrmse_total"] < 0.33
    # The baselines are what they are; they only check that the harness is sane.
    assert s["rsm_gather"]["nrmse_total"] < s["ambient"]["nrmse_total"] < s["direct_only"]["nrmse_total"]


def test_ambient_baseline_is_derived_not_fitted(cornell_report):
    """Its level is the VPLs' flux spread over the scene's area: check it by hand."""
    report, images = cornell_report
    scene = lpv.load_scene("cornell")
    albedo = images["lpv"]["albedo"]
    expected = albedo / np.pi * np.asarray(report["vpl_flux_w"]) / scene.surface_area()
    np.testing.assert_allclose(images["ambient"]["indirect"], expected, rtol=1e-6)


def test_reference_cli_writes_five_aovs(tmp_path, cache):
    out = tmp_path / "ref"
    r = subprocess.run([sys.executable, "-m", "lpv", "reference", "cornell", "--size", "32x32",
                        "--spp", "4", "--bounces", "1", "--aovs", str(out)],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    for name in lpv.AOVS:
        a = np.load(out / f"{name}.npy")
        assert a.shape == (32, 32, 3) and a.dtype == np.float32 and np.all(np.isfinite(a))


def test_reference_cli_takes_the_lpv_renders_view(tmp_path, cache):
    """--eye/--target as `lpv render` reads them: the reference's G-buffer is the LPV's."""
    def lpv_cli(*args):
        return subprocess.run([sys.executable, "-m", "lpv", *args], capture_output=True,
                              text=True, timeout=300)

    view = ["--eye=0.5,0.2,3.5", "--target=-0.2,-0.3,0"]
    common = ["cornell", "--size", "32x32", *view]
    for args in (["reference", *common, "--spp", "4", "--aovs", str(tmp_path / "ref")],
                 ["render", *common, "--aovs", str(tmp_path / "mine"), "-o", str(tmp_path / "m.png")],
                 ["reference", "cornell", "--size", "32x32", "--spp", "4", "--aovs",
                  str(tmp_path / "default")]):
        r = lpv_cli(*args)
        assert r.returncode == 0, r.stderr
    ref, mine, default = (np.load(tmp_path / d / "normal.npy") for d in ("ref", "mine", "default"))
    agree = np.abs(ref - mine).max(axis=-1) < 0.1
    # Measured 0.86 (edge pixels blend surfaces in Mitsuba's antialiased AOVs); the
    # reference from the scene's own camera agrees on 0.37: the view did move.
    assert agree.mean() > 0.8
    assert (np.abs(default - mine).max(axis=-1) < 0.1).mean() < 0.6
    bad = lpv_cli("reference", "cornell", "--camera", "nope", "--aovs", str(tmp_path / "x"))
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1


def test_compare_cli_writes_report_and_figure(tmp_path, cache):
    report, figure = tmp_path / "r.json", tmp_path / "f.png"
    r = subprocess.run([sys.executable, "-m", "lpv", "compare", "cornell", "--size", "32x32",
                        "--spp", "8", "--iterations", "4", "--json", str(report),
                        "--figure", str(figure)], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    data = json.loads(report.read_text())
    assert np.isfinite(data["scores"]["lpv"]["nrmse_total"])
    assert data["lpv_settings"]["iterations"] == 4
    assert figure.stat().st_size > 10_000


@pytest.mark.parametrize("name", ["cornell", "sunroom", "atrium"])
def test_second_bounce_brings_the_image_closer_to_two_bounce_light(ctx, cache, name):
    """NRMSE of the whole image against the 2-bounce path tracer, 64x64, 64 spp: measured
    cornell 1 bounce 0.670, 2 bounces 0.619; sunroom 0.2491, 0.2463; atrium 0.720, 0.705.
    Propagating wavefronts (each step from the last), with every order of reflection at 2
    bounces: cornell 0.708, 0.630; sunroom 0.262, 0.263, worse with 2 (its sunlit floor lit
    itself, 0.0048 of indirect radiance against the path tracer's 1.3e-5 at 1 bounce, about
    the 2-bounce light that floor should get, 0.0035, so that the second bounce put it
    over); atrium 0.856, 0.800. On sunroom half of the squared error is the direct light at
    the sun patch's edges, which a path tracer's pixels antialias (benchmarks/README.md,
    "Ablation"), so the second bounce's gain there is small. Before the reflection took only
    the light that meets the occluders face on (geometry_volume.glsl, crossing()), 2 bounces
    were worse on cornell too: 0.842 against 0.769 at 128^2."""
    from lpv.compare.metrics import nrmse
    from lpv.compare.mitsuba import reference_aovs

    scene = lpv.load_scene(name)
    ref = reference_aovs(scene, scene.camera, 64, 64, 64, bounces=2, progress=False)["color"]
    scores = {}
    for bounces in (1, 2):
        renderer = lpv.Renderer(lpv.Settings(width=64, height=64, bounces=bounces), ctx=ctx)
        color = renderer.render(scene, aovs=("color",), image=False).aovs["color"]
        scores[bounces] = nrmse(color, ref)
        renderer.release()
    assert scores[2] < scores[1], scores


def test_damping_does_not_raise_cornells_error(ctx, cache):
    """NRMSE against the 1-bounce path tracer, 64x64, 64 spp, damping on and off: measured
    0.574 on, 0.573 off (propagating wavefronts 0.636, 0.639; with cosine-lobe re-emission
    0.689, 0.694; about the face normals 0.730, 0.740; on atrium, at 128^2 then, 0.951
    against 1.613: light from behind the galleries' walls). The bound: damping may not
    raise cornell's error by more than 2%. On `leak` see the next test."""
    from lpv.compare.metrics import nrmse
    from lpv.compare.mitsuba import reference_aovs

    scene = lpv.load_scene("cornell")
    ref = reference_aovs(scene, scene.camera, 64, 64, 64, progress=False)["color"]
    scores = {}
    for damping in (True, False):
        renderer = lpv.Renderer(lpv.Settings(width=64, height=64, damping=damping), ctx=ctx)
        scores[damping] = nrmse(renderer.render(scene, aovs=("color",), image=False).aovs["color"], ref)
        renderer.release()
    assert scores[True] <= 1.02 * scores[False], scores
    assert scores[True] != scores[False]  # it does act


def test_damping_reduces_the_error_in_leak(ctx, cache):
    """`leak` from its dark_room camera, which sees the shared wall's dark face: the lookup
    there reads the lit room's cells across a wall thinner than a cell (occlusion stops the
    propagation through it, not the trilinear lookup). NRMSE against the 1-bounce path
    tracer, 64x64, 64 spp: measured 3.89 off, 2.90 on; the wall's dark face gets 0.0033 of
    indirect light off, 0.00032 on, the reference 5.4e-5 (propagating wavefronts 3.91,
    2.98, 0.0032, 0.00027; with cosine-lobe re-emission 4.11, 3.06, 0.0037, 0.00034; about
    the face normals 4.88, 3.14, 0.0051, 0.00046). From the scene's own camera, which sees
    no surface lit from behind, damping changes nothing measurable (0.964 either way at
    64^2): the dark room's leftover light reaches its floor and walls from the front."""
    from lpv.compare.metrics import nrmse, region_masks, region_means
    from lpv.compare.mitsuba import reference_aovs

    scene = lpv.load_scene("leak")
    camera = scene.cameras["dark_room"]
    ref = reference_aovs(scene, camera, 64, 64, 64, progress=False)["color"]
    scores, wall = {}, {}
    for damping in (False, True):
        renderer = lpv.Renderer(lpv.Settings(width=64, height=64, damping=damping), ctx=ctx)
        f = renderer.render(scene, camera=camera, aovs=("color", "indirect", "position"), image=False)
        renderer.release()
        scores[damping] = nrmse(f.aovs["color"], ref)
        masks = region_masks(f.aovs["position"], scene.regions)
        wall[damping] = region_means(f.aovs["indirect"], masks)["shared_wall"]
    assert scores[True] < 0.8 * scores[False], scores
    assert wall[True] < wall[False] / 5, wall
