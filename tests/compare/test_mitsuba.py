"""Mitsuba 3 as ground truth: the exported scene is the one we render (geometry, materials,
UVs, camera, light units and falloff), and references are cached.

Mitsuba antialiases (16 random samples per pixel, box filter) and our rasteriser samples
pixel centres, so pixels on an edge or a shadow boundary blend surfaces in Mitsuba only:
the G-buffer checks are made on interior pixels, and the direct-light bounds are measured.
"""

import importlib.util
import os
import sys

import numpy as np
import pytest
from numpy.lib.stride_tricks import sliding_window_view

import lpv
from lpv.compare import mitsuba as lm
from lpv.compare.metrics import nrmse
from lpv.scene.builtin import BUILTIN, _Builder
from lpv.scene.model import Camera, DirectionalLight, Material, PointLight, Scene, SpotLight

# Not imported here: lm.choose_variant() may have to set DRJIT_LIBLLVM_PATH before the
# first import of Mitsuba (Dr.Jit reads it then).
if importlib.util.find_spec("mitsuba") is None:
    pytest.skip("Mitsuba 3 is not installed", allow_module_level=True)

SIZE = 64
SPP = 16
AGREE = 0.02  # per channel, absolute: albedo in [0, 1], unit normals


@pytest.fixture(scope="module")
def small(ctx, gate_variant):
    """Our renderer at SIZE x SIZE on the session's context."""
    r = lpv.Renderer(lpv.Settings(width=SIZE, height=SIZE), ctx=ctx)
    yield r
    r.release()


def ours(renderer, scene, aovs=("direct", "albedo", "normal")) -> dict:
    return renderer.render(scene, aovs=aovs, image=False).aovs


def reference(scene) -> dict:
    return lm.reference_aovs(scene, scene.camera, SIZE, SIZE, SPP, progress=False)


def interior(*images) -> np.ndarray:
    """Pixels whose 3x3 neighbourhood shows one surface in all `images` (ours). The
    picture's outer ring is left out: what lies beyond it is unseen but may reach into it."""
    same = np.zeros(images[0].shape[:2], bool)
    same[1:-1, 1:-1] = True
    for img in images:
        window = sliding_window_view(img, (3, 3), axis=(0, 1))
        same[1:-1, 1:-1] &= np.all(
            np.abs(window - img[1:-1, 1:-1, :, None, None]).max(axis=2) < 1e-3, axis=(-2, -1)
        )
    return same


@pytest.fixture(scope="module", params=sorted(BUILTIN))
def builtin(request, small):
    scene = BUILTIN[request.param]()
    return request.param, scene, ours(small, scene), reference(scene)


def test_exported_scene_loads_with_every_range_and_light(builtin):
    _, scene, _, _ = builtin
    mi = lm.mitsuba_with_variant()
    loaded = mi.load_dict(lm.to_mitsuba(scene, scene.camera, SIZE, 2 * SIZE, 4, 2))
    assert len(loaded.shapes()) == sum(len(m.ranges) for m in scene.meshes)
    assert len(loaded.emitters()) == len(scene.lights)
    assert tuple(loaded.sensors()[0].film().size()) == (SIZE, 2 * SIZE)
    lo, hi = scene.bounds()
    box = loaded.bbox()
    np.testing.assert_allclose([list(box.min), list(box.max)], [lo, hi], atol=1e-5)


# The bounds leave 10% or more of the disagreeing share (1 - agree) measured; the interior
# shares are of our own images alone and only keep enough pixels in the test. Measured
# values: benchmarks/README.md, "Quality gates and the export's agreement".
@pytest.mark.parametrize("aov", ["albedo", "normal"])
def test_gbuffer_aovs_match_away_from_edges(builtin, aov):
    name, _, mine, ref = builtin
    inside = interior(mine["albedo"], mine["normal"])
    agree = np.abs(mine[aov] - ref[aov]).max(axis=-1) < AGREE
    assert (
        inside.mean()
        > {
            "cornell": 0.65,
            "sunroom": 0.78,
            "leak": 0.65,
            "atrium": 0.15,
            "lamp": 0.78,
            "glossy": 0.80,
            "lamps": 0.62,
        }[name]
    )
    assert agree[inside].mean() >= {"atrium": 0.97, "lamps": 0.994}.get(name, 0.995), (
        name,
        aov,
        agree[inside].mean(),
    )
    # Over all pixels the edges count too: bounds 0.02 below the lower measured fraction.
    assert (
        agree.mean()
        >= {
            "cornell": 0.85,
            "sunroom": 0.92,
            "leak": 0.86,
            "atrium": 0.75,
            "lamp": 0.92,
            "glossy": 0.92,
            "lamps": 0.85,
        }[name]
    ), (name, aov, agree.mean())


# Our direct AOV against Mitsuba's at 64x64, 16 spp: what limits each scene (edges, thin
# sunlit slivers, lamps' noise) is in benchmarks/README.md, "Quality gates and the export's
# agreement". Measured 2026-12-16 19:50 UTC (edge antialiasing, the footprint's stop at
# creases), NRMSE and mean: cornell 0.196, +0.97% (0.314 with one sample a pixel: its bound
# 0.40 lowered to 0.22); sunroom 0.089, -0.02% (0.12 -> 0.10); leak 0.498, +0.85%; atrium
# 1.56, -2.1% (2.07: 2.3 -> 1.75); lamp 0.063, +0.20% (0.093: 0.12 -> 0.07); glossy 0.070,
# +0.19% (0.129: 0.15 -> 0.08); lamps 2.85, -3.5%.
def test_direct_light_agrees(builtin):
    name, _, mine, ref = builtin
    assert (
        nrmse(mine["direct"], ref["direct"])
        < {
            "cornell": 0.22,
            "sunroom": 0.10,
            "leak": 0.55,
            "atrium": 1.75,
            "lamp": 0.07,
            "glossy": 0.08,
            "lamps": 3.2,
        }[name]
    )
    assert abs(mine["direct"].mean() / ref["direct"].mean() - 1) < {
        "leak": 0.03,
        "atrium": 0.05,
        "lamps": 0.06,
    }.get(name, 0.02)


def test_indirect_is_color_minus_direct_and_non_negative(builtin):
    _, _, _, ref = builtin
    np.testing.assert_allclose(ref["indirect"], ref["color"] - ref["direct"], atol=1e-6)
    assert ref["indirect"].mean() > 0
    # llvm_ad_rgb: with the same seed every sample's first two path vertices repeat, so
    # color - direct is never negative (measured min 0.0). scalar_rgb draws the samples of a
    # pixel from one stream, which a longer path shifts: some pixels come out negative
    # (measured 2.0% with min -0.058 in cornell, 0.6% with min -0.12 in sunroom), noise
    # that averages out; this module's renders are pinned to llvm_ad_rgb (gate_variant).
    assert ref["indirect"].min() >= -1e-6


def _lit_plane(light) -> Scene:
    b = _Builder()
    floor = b.material("floor", (0.7, 0.6, 0.5))
    b.quad(floor, [(-2, 0, -2), (2, 0, -2), (2, 0, 2), (-2, 0, 2)], (0, 1, 0))
    return Scene(
        [b.mesh("plane")],
        b.materials,
        [light],
        Camera(position=(0, 5, 0), target=(0, 0, 0), up=(0, 0, -1), fov=40),
        "plane",
    )


# A plane that fills the view under one light: no edges or shadows, so this checks the
# light units (W/sr, W/m^2) and the spot's falloff. Measured NRMSE at 64x64, 16 spp:
# spot 0.041, sun 0.0004, point 0.0070 (mean -0.03%: a shadowed point light's six cube
# faces add up to the light once). The spot's is antialiasing where the falloff has kinks
# (beam_width and cutoff_angle) plus sampling noise: against the falloff averaged over
# each pixel, Mitsuba's band 38-42 degrees is within 0.3%, ours at pixel centres within 0.5%.
@pytest.mark.parametrize(
    "light, bound",
    [
        (
            SpotLight((0.3, 1, 0), (0, -1, 0.2), (2.0, 1.5, 1.0), cutoff_angle=40, beam_width=25),
            0.05,
        ),
        (DirectionalLight((0.5, -1, 0.3), (0.3, 0.3, 0.4)), 0.002),
        (PointLight((0.3, 1, -0.2), (2.0, 1.5, 1.0)), 0.012),
    ],
    ids=["spot", "sun", "point"],
)
def test_light_units_and_spot_falloff_on_a_plane(small, light, bound):
    scene = _lit_plane(light)
    mine, ref = ours(small, scene, ("direct",)), reference(scene)
    assert nrmse(mine["direct"], ref["direct"]) < bound
    assert abs(mine["direct"].mean() / ref["direct"].mean() - 1) < 0.003


def _textured_quad() -> Scene:
    """A quad filling the view, textured in quadrants: red top-left, green top-right, blue
    bottom-left, grey bottom-right (texture row 0 is the top of the image)."""
    texture = np.full((32, 32, 3), 0.2, np.float32)
    texture[:16, :16] = (1, 0, 0)
    texture[:16, 16:] = (0, 1, 0)
    texture[16:, :16] = (0, 0, 1)
    b = _Builder()
    b.materials.append(Material("quadrants", albedo=(0.9, 0.8, 0.7), texture=texture))
    b.quad(0, [(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)], (0, 0, 1))
    return Scene(
        [b.mesh("quad")],
        b.materials,
        [DirectionalLight((0, 0, -1), (1, 1, 1))],
        Camera(position=(0, 0, 2.5), target=(0, 0, 0), fov=40),
        "textured_quad",
    )


# Both filter the texture bilinearly, but across the quadrant boundaries (one texel, 2.2
# pixels wide) Mitsuba averages the ramp's kinks over each pixel: the comparison is made
# where ours is uniform. Measured: interior 0.821 of the image, all of it agreeing; 0.961 of
# all pixels agree.
def test_texture_orientation_and_albedo_factor_match(small):
    scene = _textured_quad()
    mine, ref = ours(small, scene, ("albedo",))["albedo"], reference(scene)["albedo"]
    corner = SIZE // 8
    np.testing.assert_allclose(ref[corner, corner], (0.9, 0, 0), atol=1e-3)  # top-left: red
    np.testing.assert_allclose(ref[-corner, corner], (0, 0, 0.7), atol=1e-3)  # bottom-left
    np.testing.assert_allclose(ref[corner, -corner], (0, 0.8, 0), atol=1e-3)  # top-right
    np.testing.assert_allclose(ref[-corner, -corner], (0.18, 0.16, 0.14), atol=1e-3)
    inside = interior(mine)
    agree = np.abs(mine - ref).max(axis=-1) < AGREE
    assert inside.mean() > 0.78
    assert agree[inside].mean() >= 0.995, agree[inside].mean()


def test_cache_returns_the_same_arrays_without_rendering(monkeypatch, tmp_path):
    monkeypatch.setenv("LPV_CACHE", str(tmp_path))
    scene = _textured_quad()
    first = lm.reference_aovs(scene, scene.camera, 16, 16, 4, progress=False)
    assert len(list(tmp_path.glob("reference/*/color.npy"))) == 1

    def no_render(*args, **kwargs):
        raise AssertionError("rendered despite a cached reference")

    monkeypatch.setattr(lm, "_render", no_render)
    second = lm.reference_aovs(scene, scene.camera, 16, 16, 4, progress=False)
    assert set(second) == set(lm.REFERENCE_AOVS)
    for name in lm.REFERENCE_AOVS:
        assert second[name].dtype == np.float32 and second[name].shape == (16, 16, 3)
        np.testing.assert_array_equal(second[name], first[name])
    # Anything that changes the picture is part of the key.
    scene.materials[0].albedo = (0.5, 0.5, 0.5)
    with pytest.raises(AssertionError, match="rendered"):
        lm.reference_aovs(scene, scene.camera, 16, 16, 4, progress=False)
    with pytest.raises(AssertionError, match="rendered"):
        lm.reference_aovs(_textured_quad(), scene.camera, 16, 16, 4, seed=1, progress=False)


def test_reference_halves_are_two_cached_references_with_their_own_seeds(monkeypatch, tmp_path):
    """Half a is the spp/2 reference with seed 2 s, b with 2 s + 1, each cached as such:
    independent noise, and the halves of a later call come from the cache."""
    monkeypatch.setenv("LPV_CACHE", str(tmp_path))
    scene = _textured_quad()
    pair = lm.reference_halves(scene, scene.camera, 16, 16, 8, seed=1, progress=False)
    assert len(list(tmp_path.glob("reference/*/color.npy"))) == 2
    monkeypatch.setattr(lm, "_render", lambda *a, **k: pytest.fail("rendered despite the cache"))
    for half, seed in ((pair.a, 2), (pair.b, 3)):
        same = lm.reference_aovs(scene, scene.camera, 16, 16, 4, seed=seed, progress=False)
        for name in lm.REFERENCE_AOVS:
            np.testing.assert_array_equal(half[name], same[name])
    np.testing.assert_allclose(pair.mean["color"], (pair.a["color"] + pair.b["color"]) / 2)
    assert not np.array_equal(pair.a["direct"], pair.b["direct"])  # other samples
    assert pair.spp == 8
    for spp in (1, 7):
        with pytest.raises(lpv.InputError, match="even spp"):
            lm.reference_halves(scene, scene.camera, 16, 16, spp)


@pytest.fixture
def fresh_choice(monkeypatch):
    """choose_variant() as in a new process, with a failing probe and a fake libLLVM 19."""
    monkeypatch.setattr(lm, "_chosen_variant", None)
    monkeypatch.delenv("DRJIT_LIBLLVM_PATH", raising=False)
    monkeypatch.setattr(lm, "_find_libllvm19", lambda: "/opt/libLLVM-19.so")
    monkeypatch.setattr(lm, "_mitsuba", lambda: None)  # no import under the fake path
    probes = []

    def failing_probe(variant):
        probes.append(variant)
        return False

    monkeypatch.setattr(lm, "variant_works", failing_probe)
    return probes


def test_variant_falls_back_when_the_probe_fails(fresh_choice, monkeypatch):
    monkeypatch.delitem(sys.modules, "drjit", raising=False)
    assert lm.choose_variant() == "scalar_rgb" == lm.choose_variant()
    assert fresh_choice == ["llvm_ad_rgb"]  # decided once per process
    assert os.environ["DRJIT_LIBLLVM_PATH"] == "/opt/libLLVM-19.so"


def test_llvm_path_is_left_alone_once_drjit_is_loaded(fresh_choice, monkeypatch):
    monkeypatch.setitem(sys.modules, "drjit", object())
    lm.choose_variant()
    assert "DRJIT_LIBLLVM_PATH" not in os.environ


def test_probe_runs_in_a_subprocess():
    assert lm.variant_works("scalar_rgb")
    assert not lm.variant_works("no_such_variant")


def test_missing_mitsuba_is_a_one_line_input_error(monkeypatch):
    monkeypatch.setitem(sys.modules, "mitsuba", None)  # makes `import mitsuba` fail
    scene = _textured_quad()
    with pytest.raises(lpv.InputError, match=r"^Mitsuba 3 is not installed: pip install mitsuba$"):
        lm.to_mitsuba(scene, scene.camera, 8, 8, 1, 2)
    with pytest.raises(lpv.InputError, match="pip install mitsuba"):
        lm.reference_aovs(scene, scene.camera, 8, 8, 1)
