"""The ground-truth harness end to end: `lpv compare` and `lpv reference`, and the quality
gates on cornell and sunroom, which later work may only tighten."""

import importlib.util
import json
import subprocess
import sys

import numpy as np
import pytest

import lpv
from lpv.compare.metrics import nrmse_corrected

if importlib.util.find_spec("mitsuba") is None:
    pytest.skip("Mitsuba 3 is not installed", allow_module_level=True)

# Quality gates: 64x64 images against references of 1024 spp in two halves of 512.
GATE_SIZE, GATE_SPP = 64, 1024


def _report(ctx, name):
    from lpv.compare.report import run_compare

    renderer = lpv.Renderer(lpv.Settings(width=GATE_SIZE, height=GATE_SIZE), ctx=ctx)
    report, images = run_compare(
        lpv.load_scene(name), renderer.settings, spp=GATE_SPP, renderer=renderer, progress=False
    )
    renderer.release()
    return report, images


@pytest.fixture(scope="module")
def cornell_report(ctx, cache, gate_variant):
    return _report(ctx, "cornell")


@pytest.fixture(scope="module")
def sunroom_report(ctx, cache, gate_variant):
    return _report(ctx, "sunroom")


def test_report_has_finite_scores_for_every_method(cornell_report):
    report, _ = cornell_report
    gi = {mode.replace("-", "_") for mode in lpv.settings.GI_MODES if mode != "none"}
    assert set(report["scores"]) == gi | {"direct_only", "ambient"}
    for method, score in report["scores"].items():
        for key in (
            "nrmse_total",
            "nrmse_indirect",
            "nrmse_direct",
            "nrmse_total_uncorrected",
            "flip_total",
        ):
            assert np.isfinite(score[key]), (method, key)
        # Taking the reference's noise out can only lower a score.
        assert score["nrmse_total"] <= score["nrmse_total_uncorrected"]
    floor = report["noise_floor"]
    assert 0 < floor["direct"] < floor["total"] < floor["indirect"]
    assert set(report["regions"]) == set(lpv.load_scene("cornell").regions)
    json.dumps(report)  # serialisable as it stands


# The quality gates: noise-corrected NRMSE against the 1-bounce path tracer, 64x64,
# 2 x 512 spp, default settings, Mitsuba llvm_ad_rgb (gate_variant); each an upper bound at
# least 10% over the value measured 2026-12-16 19:40 UTC (edge antialiasing, the gathered
# volume's geometry from the triangles; its own at 21:05, visibility by planes), which the
# comment gives (the history is in
# benchmarks/README.md, "Quality gates and the export's agreement"). Lower them as the
# methods improve; never raise one without the measured number beside it.
CORNELL_GATES = {
    "lpv": {"nrmse_total": 0.56, "nrmse_indirect": 1.31},  # 0.501, 1.185
    # before edge antialiasing and the triangles: 0.197, 0.207; before planes 0.116, 0.174
    "gathered": {"nrmse_total": 0.125, "nrmse_indirect": 0.18},  # 0.112, 0.161
    "rsm_gather": {"nrmse_total": 0.18, "nrmse_indirect": 0.33},  # 0.159, 0.293
    "direct_only": {"nrmse_direct": 0.18},  # 0.158 (one sample a pixel: 0.314)
}
SUNROOM_GATES = {
    "lpv": {"nrmse_total": 0.107, "nrmse_indirect": 1.54},  # 0.0952, 1.390
    "gathered": {"nrmse_total": 0.025, "nrmse_indirect": 0.16},  # 0.0218, 0.141 (before:
    # 0.058, 0.192; before planes 0.0224, 0.160)
    "rsm_gather": {"nrmse_total": 0.023, "nrmse_indirect": 0.11},  # 0.0206, 0.0988
    "direct_only": {"nrmse_direct": 0.024},  # 0.0210 (one sample a pixel: 0.061)
}


@pytest.mark.parametrize("name, gates", [("cornell", CORNELL_GATES), ("sunroom", SUNROOM_GATES)])
def test_quality_gates(request, name, gates):
    report = request.getfixturevalue(f"{name}_report")[0]
    s = report["scores"]
    for method, bounds in gates.items():
        for key, bound in bounds.items():
            assert s[method][key] < bound, (name, method, key, s[method][key])
    # The baselines are what they are; they only check that the harness is sane
    # (measured cornell 0.159 < 0.472 < 0.715, sunroom 0.021 < 0.083 < 0.110).
    assert (
        s["rsm_gather"]["nrmse_total"]
        < s["ambient"]["nrmse_total"]
        < s["direct_only"]["nrmse_total"]
    )


def test_ambient_baseline_is_derived_not_fitted(cornell_report):
    """Its level is the VPLs' flux spread over the scene's area: check it by hand."""
    report, images = cornell_report
    scene = lpv.load_scene("cornell")
    albedo = images["lpv"]["albedo"]
    expected = albedo / np.pi * np.asarray(report["vpl_flux_w"]) / scene.surface_area()
    np.testing.assert_allclose(images["ambient"]["indirect"], expected, rtol=1e-6)


def test_reference_cli_writes_five_aovs_and_both_halves(tmp_path, cache):
    """The mean under `lpv render`'s AOV names, the independent halves in a/ and b/."""
    out = tmp_path / "ref"
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "lpv",
            "reference",
            "cornell",
            "--size",
            "32x32",
            "--spp",
            "8",
            "--bounces",
            "1",
            "--aovs",
            str(out),
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr
    for name in lpv.AOVS:
        mean, a, b = (np.load(folder / f"{name}.npy") for folder in (out, out / "a", out / "b"))
        for x in (mean, a, b):
            assert x.shape == (32, 32, 3) and x.dtype == np.float32 and np.all(np.isfinite(x))
        np.testing.assert_allclose(mean, (a + b) / 2, rtol=1e-6, atol=1e-7)
    a, b = (np.load(out / half / "color.npy") for half in ("a", "b"))
    assert np.mean(a != b) > 0.5  # other samples: noise of its own
    odd = subprocess.run(
        [sys.executable, "-m", "lpv", "reference", "--spp", "3", "--aovs", str(tmp_path / "x")],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert odd.returncode == 2 and "even" in odd.stderr and odd.stderr.count("\n") == 1
    assert not (tmp_path / "x").exists()


def test_reference_cli_takes_the_lpv_renders_view(tmp_path, cache):
    """--eye/--target as `lpv render` reads them: the reference's G-buffer is the LPV's."""

    def lpv_cli(*args):
        return subprocess.run(
            [sys.executable, "-m", "lpv", *args], capture_output=True, text=True, timeout=300
        )

    view = ["--eye=0.5,0.2,3.5", "--target=-0.2,-0.3,0"]
    common = ["cornell", "--size", "32x32", *view]
    for args in (
        ["reference", *common, "--spp", "4", "--aovs", str(tmp_path / "ref")],
        ["render", *common, "--aovs", str(tmp_path / "mine"), "-o", str(tmp_path / "m.png")],
        [
            "reference",
            "cornell",
            "--size",
            "32x32",
            "--spp",
            "4",
            "--aovs",
            str(tmp_path / "default"),
        ],
    ):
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
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "lpv",
            "compare",
            "cornell",
            "--size",
            "32x32",
            "--spp",
            "8",
            "--iterations",
            "4",
            "--json",
            str(report),
            "--figure",
            str(figure),
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr
    data = json.loads(report.read_text())
    assert np.isfinite(data["scores"]["lpv"]["nrmse_total"])
    assert data["lpv_settings"]["iterations"] == 4
    assert figure.stat().st_size > 10_000
    # A line per method and the noise floor's, each with total, indirect and direct.
    lines = r.stdout.splitlines()
    for method, score in data["scores"].items():
        line = next(x for x in lines if x.split()[1] == method)
        assert f"{score['nrmse_total']:7.4f}" in line and f"{score['nrmse_direct']:7.4f}" in line
    floor = next(x for x in lines if "noise floor" in x)
    assert f"{data['noise_floor']['indirect']:7.4f}" in floor


def _color_scores(ctx, scene, camera, pair, variants: dict) -> dict:
    """Noise-corrected NRMSE of the colour for each name -> Settings overrides."""
    scores = {}
    for key, overrides in variants.items():
        renderer = lpv.Renderer(
            lpv.Settings(width=GATE_SIZE, height=GATE_SIZE, **overrides), ctx=ctx
        )
        color = renderer.render(scene, camera=camera, aovs=("color",), image=False).aovs["color"]
        renderer.release()
        scores[key] = nrmse_corrected(color, pair.a["color"], pair.b["color"])
    return scores


@pytest.mark.parametrize("name", ["cornell", "sunroom", "atrium"])
def test_second_bounce_brings_the_image_closer_to_two_bounce_light(ctx, gate_variant, name):
    """Noise-corrected NRMSE of the whole image against the 2-bounce path tracer, 64x64,
    2 x 512 spp: measured 2026-12-16 cornell 1 bounce 0.6316, 2 bounces 0.5767 (2 is 8.7%
    lower); sunroom 0.1485, 0.1441 (2.9%); atrium 0.6062, 0.5892 (2.8%): the margins are
    what the second bounce brings, under 10% on each scene. Before sunroom's shadow
    cascades: cornell 0.635, 0.580; sunroom 0.2246, 0.2216; atrium 0.642, 0.625 (noise
    floors 0.050, 0.025, 0.079). Uncorrected against 64 spp
    before: cornell 0.670, 0.619; sunroom 0.2491, 0.2463; atrium 0.720, 0.705; propagating
    wavefronts (each step from the last), with every order of reflection at 2 bounces:
    cornell 0.708, 0.630; sunroom 0.262, 0.263, worse with 2 (its sunlit floor lit itself,
    0.0048 of indirect radiance against the path tracer's 1.3e-5 at 1 bounce, about the
    2-bounce light that floor should get, 0.0035, so that the second bounce put it over);
    atrium 0.856, 0.800. On sunroom half of the squared error is the direct light at the sun
    patch's edges, which a path tracer's pixels antialias (benchmarks/README.md,
    "Ablation"), so the second bounce's gain there is small. Before the reflection took only
    the light that meets the occluders face on (geometry_volume.glsl, crossing()), 2 bounces
    were worse on cornell too: 0.842 against 0.769 at 128^2."""
    from lpv.compare.mitsuba import reference_halves

    scene = lpv.load_scene(name)
    pair = reference_halves(
        scene, scene.camera, GATE_SIZE, GATE_SIZE, GATE_SPP, bounces=2, progress=False
    )
    scores = _color_scores(
        ctx, scene, None, pair, {1: {"bounces": 1, "gi": "lpv"}, 2: {"bounces": 2, "gi": "lpv"}}
    )
    assert scores[2] < scores[1], scores


def test_damping_does_not_raise_cornells_error(ctx, gate_variant):
    """Noise-corrected NRMSE against the 1-bounce path tracer, 64x64, 2 x 512 spp, damping
    on and off, with the default GI (gathered): measured 2026-12-16 0.1980 on, 0.2053 off
    (on / off 0.964: 5.8% under the 1.02 bound). With the propagation (lpv, the default
    when this was written): 0.5304 on, 0.5293 off (uncorrected against 64 spp before: 0.574,
    0.573; propagating wavefronts 0.636, 0.639; with cosine-lobe re-emission 0.689, 0.694;
    about the face normals 0.730, 0.740; on atrium, at 128^2 then, 0.951 against 1.613:
    light from behind the galleries' walls). The bound: damping may not raise cornell's
    error by more than 2%. On `leak` see the next test."""
    from lpv.compare.mitsuba import reference_halves

    scene = lpv.load_scene("cornell")
    pair = reference_halves(scene, scene.camera, GATE_SIZE, GATE_SIZE, GATE_SPP, progress=False)
    scores = _color_scores(
        ctx, scene, None, pair, {True: {"damping": True}, False: {"damping": False}}
    )
    assert scores[True] <= 1.02 * scores[False], scores
    assert scores[True] != scores[False]  # it does act


def test_damping_reduces_the_error_in_leak(ctx, gate_variant):
    """`leak` from its dark_room camera, which sees the shared wall's dark face: the lookup
    there reads the lit room's cells across a wall thinner than a cell (occlusion stops the
    propagation through it, not the trilinear lookup). Noise-corrected NRMSE against the
    1-bounce path tracer, 64x64, 2 x 512 spp (noise floor 0.21): measured 2026-12-16 3.494
    off, 2.361 on (ratio 0.676, bound 0.8), before 3.69 and 2.64 (0.716); the wall's dark
    face gets 0.0033 of indirect light off, 0.00032 on (ratio 10.2, bound 5), the
    reference 5.4e-5 (uncorrected against 64 spp before: 3.89, 2.90; propagating
    wavefronts 3.91, 2.98, 0.0032, 0.00027; with cosine-lobe re-emission 4.11, 3.06,
    0.0037, 0.00034; about the face normals 4.88, 3.14, 0.0051, 0.00046). From the scene's
    own camera, which sees no surface lit from behind, damping changes nothing measurable
    (0.964 either way at 64^2): the dark room's leftover light reaches its floor and walls
    from the front."""
    from lpv.compare.metrics import region_masks, region_means
    from lpv.compare.mitsuba import reference_halves

    scene = lpv.load_scene("leak")
    camera = scene.cameras["dark_room"]
    pair = reference_halves(scene, camera, GATE_SIZE, GATE_SIZE, GATE_SPP, progress=False)
    scores = _color_scores(
        ctx,
        scene,
        camera,
        pair,
        {False: {"damping": False, "gi": "lpv"}, True: {"damping": True, "gi": "lpv"}},
    )
    wall = {}
    for damping in (False, True):
        renderer = lpv.Renderer(
            lpv.Settings(width=GATE_SIZE, height=GATE_SIZE, damping=damping, gi="lpv"), ctx=ctx
        )
        f = renderer.render(scene, camera=camera, aovs=("indirect", "position"), image=False)
        renderer.release()
        masks = region_masks(f.aovs["position"], scene.regions)
        wall[damping] = region_means(f.aovs["indirect"], masks)["shared_wall"]
    assert scores[True] < 0.8 * scores[False], scores
    assert wall[True] < wall[False] / 5, wall


def test_supersampling_halves_cornells_direct_error(ctx, gate_variant):
    """Cornell's direct error is its edges, which the path tracer's pixels average: --ssaa 4
    renders 16 samples a pixel and box-filters them (here without edge antialiasing, which
    would resolve each of them again). Noise-corrected NRMSE of the direct light, 64x64,
    2 x 512 spp: measured 2026-12-16 19:35 UTC 0.308 at 1 sample, 0.095 at 4x4 (bound
    0.115); 2x2 0.154, edge antialiasing (the default) 0.158, both with 4x4 0.037; before,
    0.339, 0.170 at 2x2, 0.104 at 4x4 (sunroom 0.208, 0.133, 0.127: its shadow map's
    texels, not the pixels, limit it)."""
    from lpv.compare.mitsuba import reference_halves

    scene = lpv.load_scene("cornell")
    pair = reference_halves(scene, scene.camera, GATE_SIZE, GATE_SIZE, GATE_SPP, progress=False)
    errors = {}
    for ssaa in (1, 4):
        renderer = lpv.Renderer(
            lpv.Settings(width=GATE_SIZE, height=GATE_SIZE, gi="none", ssaa=ssaa, edge_aa=False),
            ctx=ctx,
        )
        direct = renderer.render(scene, aovs=("direct",), image=False).aovs["direct"]
        renderer.release()
        errors[ssaa] = nrmse_corrected(direct, pair.a["direct"], pair.b["direct"])
    assert errors[4] < 0.115 and errors[4] < 0.5 * errors[1], errors
