"""Glossy materials and reflections: the BRDF and its table against independent
quadrature and Mitsuba's BSDFs, the GPU's glossy march against the numpy reference, the
glossy term in a scene, and the improvement over diffuse-only against the path tracer."""

import importlib.util
import json
import subprocess
import sys

import numpy as np
import pytest
import trimesh

import lpv
from lpv import brdf, reference
from lpv.cli import _settings, build_parser
from lpv.compare.metrics import nrmse, region_masks
from lpv.gi import VolumeLight
from lpv.gpu.passes.shade import Materials
from lpv.renderer import _read_rgb
from lpv.scene.builtin import _Builder, cornell
from lpv.scene.model import Camera, DirectionalLight, Material, Scene, SpotLight

needs_mitsuba = pytest.mark.skipif(
    importlib.util.find_spec("mitsuba") is None, reason="Mitsuba 3 is not installed"
)


@pytest.fixture(scope="module", autouse=True)
def cache(reference_cache):
    """References from the session's cache (tests/conftest.py)."""
    return reference_cache


def test_material_fields_are_validated():
    assert Material().diffuse and not Material(roughness=0.5).diffuse
    assert not Material(metallic=0.1).diffuse
    for bad in (dict(roughness=1.5), dict(metallic=-0.1), dict(roughness=float("nan"))):
        with pytest.raises(ValueError, match="roughness|metallic"):
            Material(**bad)


def _hemisphere(n_theta=400, n_phi=200):
    """Midpoint quadrature of the hemisphere about +z: directions (N, 3), weights dw."""
    mu = (np.arange(n_theta) + 0.5) / n_theta  # uniform in cos theta: dw = dmu dphi
    phi = (np.arange(n_phi) + 0.5) / n_phi * 2 * np.pi
    m, p = (x.ravel() for x in np.meshgrid(mu, phi, indexing="ij"))
    s = np.sqrt(1 - m * m)
    return np.stack([s * np.cos(p), s * np.sin(p), m], -1), np.full(m.size, 2 * np.pi / m.size)


@pytest.mark.parametrize("mu, roughness", [(0.9, 0.4), (0.5, 0.5), (0.25, 0.7), (0.7, 1.0)])
def test_split_sum_table_matches_plain_quadrature(mu, roughness):
    """The table's A and B come from importance-sampled half vectors; integrate the specular
    lobe f_s(F0) cos_l over plain directions instead (rough enough lobes for that grid):
    int = F0 A + B for every F0."""
    l, dw = _hemisphere()
    _n, v = np.array([0, 0, 1.0]), np.array([np.sqrt(1 - mu * mu), 0, mu])
    h = (v + l) / np.linalg.norm(v + l, axis=1, keepdims=True)
    a = brdf.alpha(roughness)
    spec = brdf.ggx_d(h[:, 2], a) * brdf.smith_g1(mu, a) * brdf.smith_g1(l[:, 2], a) / (4 * mu)
    entry = brdf.table_lookup(mu, roughness)
    for f0 in (0.04, 0.5, 1.0):
        direct = np.sum(brdf.schlick(f0, h @ v) * spec * dw)
        assert abs(brdf.directional_albedo(entry, f0)[0] - direct) < 0.01 * direct + 1e-4, f0


def test_internal_reflectance_of_a_smooth_coat():
    """At roughness 0 R_int is the smooth interface's: 2 int F(mu, 1/1.5) mu dmu by dense
    quadrature of the exact Fresnel (0.596, the textbook internal diffuse reflectance of
    n = 1.5); Mitsuba's 64-point sum, which ours copies, is within 0.01 of it."""
    mu = (np.arange(100000) + 0.5) / 100000
    exact = 2 * np.mean(brdf.fresnel_dielectric(mu, 1 / brdf.IOR) * mu)
    assert abs(exact - 0.596) < 0.001
    assert abs(brdf.split_sum_table()[0, 0, 2] - exact) < 0.01


def test_schlick_is_close_to_the_exact_dielectric_fresnel():
    """The difference from Mitsuba's exact Fresnel that lpv/brdf.py documents (0.036)."""
    c = np.linspace(0, 1, 10001)
    err = np.abs(brdf.schlick(brdf.F0_DIELECTRIC, c) - brdf.fresnel_dielectric(c, brdf.IOR))
    assert abs(brdf.fresnel_dielectric(1.0, brdf.IOR) - 0.04) < 1e-12
    assert 0.03 < err.max() < 0.04


# Measured against Mitsuba 3.9 (llvm_ad_rgb), 64 random direction pairs each, the largest
# relative error over RGB: median plastic (roughness 0.3) 5.2%, conductor (0.4) 1.0%,
# blend (0.5) 4.8%; the worst pair: plastic 19.6% (Schlick's Fresnel 0.070 against the
# exact 0.089 at a half-vector angle of 60 degrees, where the lobe dominates), conductor
# 6.3% (the fitted (eta, k) of F0 0.3 in blue, lpv/brdf.conductor_ior), blend 16.8% (its
# diffuse part at grazing light: the coat's transmission from Schlick's E, and R_int).
@needs_mitsuba
@pytest.mark.parametrize(
    "material, median, worst",
    [
        (Material("plastic", (0.8, 0.2, 0.1), roughness=0.3), 0.06, 0.21),
        (Material("conductor", (0.9, 0.6, 0.3), roughness=0.4, metallic=1.0), 0.015, 0.07),
        (Material("blend", (0.5, 0.5, 0.5), roughness=0.5, metallic=0.5), 0.055, 0.18),
    ],
    ids=lambda m: getattr(m, "name", None),
)
def test_brdf_matches_mitsubas_bsdf(material, median, worst):
    from lpv.compare import mitsuba as lm

    mi = lm.mitsuba_with_variant()
    bsdf = mi.load_dict(lm.glossy_bsdf(material))
    rng = np.random.default_rng(3)

    def direction():
        w = rng.normal(size=3)
        w[2] = abs(w[2]) + 0.2
        return w / np.linalg.norm(w)

    errors = []
    for _ in range(64):
        wi, wo = direction(), direction()
        si = mi.SurfaceInteraction3f()
        si.wi = mi.Vector3f(*map(float, wi))
        si.sh_frame = mi.Frame3f(mi.Normal3f(0, 0, 1))
        theirs = np.array(bsdf.eval(mi.BSDFContext(), si, mi.Vector3f(*map(float, wo)))).ravel()
        mine = brdf.eval_brdf_cos(
            np.array(material.albedo),
            np.array(material.roughness),
            np.array(material.metallic),
            np.array([0, 0, 1.0]),
            wi,
            wo,
        )
        errors.append(np.max(np.abs(mine - theirs) / np.maximum(theirs, 1e-6)))
    assert np.median(errors) < median and np.max(errors) < worst, (
        np.median(errors),
        np.max(errors),
    )


def _glossy_plane(material, light=None) -> Scene:
    b = _Builder()
    b.materials.append(material)
    b.quad(0, [(-2, 0, -2), (2, 0, -2), (2, 0, 2), (-2, 0, 2)], (0, 1, 0))
    light = light or SpotLight(
        (0.6, 1, 0), (-0.3, -1, 0.2), (2.0, 1.5, 1.0), cutoff_angle=50, beam_width=35
    )
    return Scene(
        [b.mesh("plane")],
        b.materials,
        [light],
        Camera(position=(-1.2, 2.5, 1.0), target=(0.3, 0, -0.3), fov=50),
        "plane",
    )


def test_gpu_direct_light_matches_the_numpy_brdf(ctx):
    """Random glossy materials on a plane under a sun (nothing shadows it): the direct AOV
    is brdf.eval_brdf_cos(v, l) times the irradiance at every pixel."""
    rng = np.random.default_rng(5)
    renderer = lpv.Renderer(lpv.Settings(width=48, height=48, gi="none", edge_aa=False), ctx=ctx)
    sun = DirectionalLight((0.4, -1.0, 0.3), (1.5, 1.2, 1.0))
    for _ in range(4):
        material = Material(
            "random",
            tuple(rng.uniform(0.05, 0.95, 3)),
            roughness=float(rng.uniform(0.1, 0.9)),
            metallic=float(rng.choice([0.0, 1.0, rng.uniform()])),
        )
        scene = _glossy_plane(material, sun)
        aovs = renderer.render(scene, aovs=("direct", "position", "normal"), image=False).aovs
        valid = np.linalg.norm(aovs["normal"], axis=-1) > 0.5
        p, n = aovs["position"][valid], aovs["normal"][valid]
        v = scene.camera.position - p
        v /= np.linalg.norm(v, axis=1, keepdims=True)
        # The G-buffer holds roughness and metallic in 8 bits.
        rough, metal = (
            np.round(np.full(len(p), x) * 255) / 255
            for x in (material.roughness, material.metallic)
        )
        expected = (
            brdf.eval_brdf_cos(
                np.array(material.albedo),
                rough,
                metal,
                n,
                v,
                np.broadcast_to(-sun.direction, p.shape),
            )
            * sun.irradiance
        )
        np.testing.assert_allclose(
            aovs["direct"][valid], expected, rtol=2e-3, atol=1e-3 * expected.max()
        )
    renderer.release()


# A plane filling the view under a spot, its highlight in view: our direct light through
# brdf.glsl against Mitsuba's BSDFs at 64x64, 16 spp. Measured NRMSE / mean ratio:
# plastic 0.063 / 1.002, conductor 0.079 / 0.998, blend 0.032 / 1.010 (most of the NRMSE
# is Mitsuba's sampling noise in the highlight).
@needs_mitsuba
@pytest.mark.parametrize(
    "material, bound",
    [
        (Material("plastic", (0.3, 0.2, 0.1), roughness=0.3), 0.075),
        (Material("conductor", (0.9, 0.6, 0.3), roughness=0.4, metallic=1.0), 0.09),
        (Material("blend", (0.5, 0.5, 0.5), roughness=0.5, metallic=0.5), 0.04),
    ],
    ids=lambda m: getattr(m, "name", None),
)
def test_direct_specular_light_agrees_with_mitsuba(ctx, material, bound):
    from lpv.compare.mitsuba import reference_aovs

    scene = _glossy_plane(material)
    renderer = lpv.Renderer(lpv.Settings(width=64, height=64, gi="none"), ctx=ctx)
    mine = renderer.render(scene, aovs=("direct",), image=False).aovs["direct"]
    renderer.release()
    ref = reference_aovs(scene, scene.camera, 64, 64, 16, progress=False)["direct"]
    assert mine.max() > 2 * np.percentile(mine, 50)  # a highlight, not a flat diffuse plane
    assert nrmse(mine, ref) < bound
    assert abs(mine.mean() / ref.mean() - 1) < 0.02


def _write_random(textures, rng, n, layers):
    k = textures.bands**2  # SH coefficients per colour
    scale = np.r_[0.3, [0.5] * 3, [0.3] * (k - 4)]
    textures.write([rng.normal(size=(n, n, n, 3, k)) * scale + np.eye(k)[0] for _ in range(layers)])


@pytest.mark.parametrize("cascades, gi", [(0, "lpv"), (3, "lpv"), (0, "gathered")])
def test_gpu_glossy_term_matches_reference_on_random_volumes(ctx, cascades, gi):
    """The glossy scene's G-buffer, random final and earlier accumulations (and with
    cascades, random light beyond their first far_from(near_steps) steps): the shading
    pass's glossy AOV equals the numpy march (reference.glossy_radiance) times the lobe's
    directional albedo from the table, at every glossy pixel. The gathered volume's 3 SH
    bands are marched with all 9 coefficients (its earlier light is its final light)."""
    settings = lpv.Settings(width=64, height=64, grid=16, cascades=cascades, gi=gi)
    renderer = lpv.Renderer(settings, ctx=ctx)
    scene = lpv.load_scene("glossy")
    camera = Camera(position=(0.8, 1.0, 1.2), target=(-1.2, 0.3, -0.6), fov=60.0)  # inside
    frame = renderer.render(scene, camera, aovs=("position", "normal", "albedo"), image=False)
    assert len(frame.grids) == max(cascades, 1)
    made = renderer.resources
    final = renderer.volumes().textures
    early = made.glossy_early if gi == "lpv" else final
    assert final.bands == (2 if gi == "lpv" else 3)
    rng = np.random.default_rng(11 + cascades)
    layers, n = len(frame.grids), settings.grid
    _write_random(final, rng, n, layers)
    if early is not final:
        _write_random(early, rng, n, layers)
    fars = getattr(renderer.volumes(), "fars", None)  # None with one volume, or gathered
    if fars is not None:
        _write_random(fars, rng, n, layers)
    far_volumes = None if fars is None else fars.read()
    shade = made.shade
    shade.run(
        made.gbuffer,
        made.direct.radiance,
        VolumeLight(final, fars, early),
        frame.grids,
        settings.damping,
        Materials(made.brdf_table, camera.position),
    )
    got = _read_rgb(shade.glossy, settings.size)
    material = (
        np.frombuffer(made.gbuffer.material.read(), np.uint8).reshape(64, 64, 2)[::-1] / 255.0
    )
    pos, nrm, albedo = (frame.aovs[k] for k in ("position", "normal", "albedo"))
    glossy = (np.linalg.norm(nrm, axis=-1) > 0.5) & (material[..., 0] < 1.0)
    assert glossy.mean() > 0.2  # the floor
    p, nn = pos[glossy], nrm[glossy]
    v = camera.position - p
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    cos_v = np.sum(nn * v, axis=1)
    r = 2 * cos_v[:, None] * nn - v
    radiance = reference.glossy_radiance(
        final.read(), early.read(), frame.grids, p, r, fars=far_volumes
    )
    diffuse, specular = brdf.indirect_factors(
        albedo[glossy], material[glossy, 0], material[glossy, 1], cos_v
    )
    expected = specular * radiance
    assert np.all(got[~glossy] == 0)
    np.testing.assert_allclose(got[glossy], expected, rtol=0.02, atol=0.01 * expected.max())
    assert np.abs(got[glossy] - expected).mean() < 0.005 * expected.mean()
    # The rest of their indirect light: the coat-dimmed diffuse part of the irradiance.
    indirect = _read_rgb(shade.indirect, settings.size)[glossy] - got[glossy]
    e = reference.cascaded_irradiance(
        final.read(), frame.grids, p, nn, damping=settings.damping, fars=far_volumes
    )
    np.testing.assert_allclose(indirect, diffuse * e, rtol=0.03, atol=0.01 * (diffuse * e).max())
    renderer.release()


def _mirror_beside_red_wall() -> Scene:
    """A near-mirror plane (grey dielectric, roughness 0.05) and a red wall standing on its
    edge, lit by a spot aimed at the wall; the camera looks down at the plane."""
    b = _Builder()
    mirror = b.material("mirror", (0.2, 0.2, 0.2), roughness=0.05)
    red = b.material("red", (0.8, 0.05, 0.05))
    b.quad(mirror, [(-1, 0, -1), (1, 0, -1), (1, 0, 1), (-1, 0, 1)], (0, 1, 0))
    b.quad(red, [(-1, 0, -1), (-1, 1.5, -1), (-1, 1.5, 1), (-1, 0, 1)], (1, 0, 0))
    spot = SpotLight((0.6, 1.2, 0.0), (-1.6, -0.5, 0.0), (4.0, 4.0, 4.0), cutoff_angle=35)
    return Scene(
        [b.mesh("mirror")],
        b.materials,
        [spot],
        Camera(position=(1.6, 1.0, 0.0), target=(-0.2, 0.0, 0.0), fov=50),
        "mirror",
        regions={"plane": ((-1, -0.01, -1), (1, 0.01, 1))},
    )


@pytest.fixture(scope="module")
def glossy_frames(make_renderer):
    """A near-mirror beside a red wall at 64x64, grid 16, with the glossy term and without."""
    scene = _mirror_beside_red_wall()
    names = ("color", "indirect", "glossy", "position")
    on, off = (
        make_renderer(width=64, height=64, grid=16, glossy=glossy)
        .render(scene, aovs=names, image=False)
        .aovs
        for glossy in (True, False)
    )
    return scene, on, off


def test_mirror_beside_a_red_wall_reflects_red(glossy_frames):
    """The plane's glossy term is red (the wall's light, marched for along the mirror
    direction) and a large share of its indirect light; there is none with glossy off,
    where the plane's indirect light is its diffuse part alone. Measured: glossy red 13x
    its green and blue, 0.51 of the plane's indirect red (2.1x its indirect without)."""
    scene, on, off = glossy_frames
    floor = region_masks(on["position"], scene.regions)["plane"]
    assert floor.mean() > 0.3
    g = on["glossy"][floor].mean(axis=0)
    assert g[0] > 5 * g[1] and g[0] > 5 * g[2] and g[0] > 0.2 * on["indirect"][floor].mean(0)[0]
    assert np.all(off["glossy"] == 0)
    np.testing.assert_allclose(on["indirect"] - off["indirect"], on["glossy"], atol=1e-6)
    # Off the floor every surface is Lambertian: nothing changes there.
    assert np.array_equal(on["color"][~floor], off["color"][~floor])


def test_lambertian_pixels_shade_as_before(ctx):
    """A scene with a glossy material compiles the material variants of the direct and
    shading passes; their Lambertian pixels must come out as the plain variants' do."""
    renderer = lpv.Renderer(lpv.Settings(width=48, height=48, grid=12), ctx=ctx)
    plain = cornell()
    before = renderer.render(plain, aovs=("color", "indirect"), image=False).aovs
    with_unused = cornell()
    with_unused.materials.append(Material("unused glossy", roughness=0.2))
    after = renderer.render(with_unused, aovs=("color", "indirect"), image=False).aovs
    assert renderer.resources.brdf_table is not None  # the material variants ran
    for name in ("color", "indirect"):
        np.testing.assert_allclose(after[name], before[name], rtol=1e-6, atol=1e-9)
    renderer.release()


def test_gltf_metallic_roughness_factors(tmp_path):
    def load(**factors):
        mesh = trimesh.creation.box()
        mesh.visual = trimesh.visual.TextureVisuals(
            material=trimesh.visual.material.PBRMaterial(
                baseColorFactor=[200, 50, 50, 255], **factors
            )
        )
        trimesh.Scene(mesh).export(tmp_path / "m.glb")
        m = lpv.load_scene(tmp_path / "m.glb").materials[0]
        return m.roughness, m.metallic

    assert load(roughnessFactor=0.25, metallicFactor=0.0) == (0.25, 0.0)
    assert load(roughnessFactor=0.5, metallicFactor=1.0) == (0.5, 1.0)
    assert load(roughnessFactor=0.3) == (0.3, 1.0)  # glTF's default metallicFactor
    assert load() == (1.0, 0.0)  # neither factor: the Lambertian material


def test_no_glossy_flag():
    parser = build_parser()
    assert _settings(parser.parse_args(["render", "glossy", "--no-glossy"])).glossy is False
    assert _settings(parser.parse_args(["render", "glossy"])).glossy is True
    with pytest.raises(lpv.InputError, match="glossy"):
        lpv.Settings(glossy="yes")


# NRMSE of the whole image against Mitsuba's 1-bounce path tracer (roughplastic floor),
# 96x96, 64 spp, default settings (32^3, 32 steps; the camera is outside the room's bounds:
# one cascade covers the room, one twice its size): measured 0.307 with the glossy term,
# 0.338 without (direct only 0.440, RSM gather 0.220; with one volume fitted to the room,
# propagating wavefronts, each step from the last, 0.313 and 0.340; with each face's light
# re-emitted as a cosine lobe, propagate.glsl, 0.359 and 0.378; 0.370 and 0.386 with the
# 2-band blocking potential alone). Most of the rest: the volume brings the floor 0.49 of
# the reference's indirect light (0.14 without the glossy term) and the red wall, which the
# spot lights, 0.09 (0.62 propagating wavefronts: most of that was the wall's own light).
# The default GI is the gathered volume now, and the report's method with it: measured
# 2026-12-16 0.159 with the glossy term, 0.213 without; with 3 SH bands marched by the
# glossy term too, 0.136 and 0.206. The gate, 0.32 when it was set for the LPV's 0.307,
# is lowered to 0.15 (10% over). Lower it as the methods improve; never raise it without
# the measured number beside it.
GLOSSY_GATE = 0.15


@needs_mitsuba
def test_glossy_improves_on_diffuse_only_against_mitsuba(ctx, gate_variant):
    from lpv.compare.report import run_compare

    renderer = lpv.Renderer(lpv.Settings(width=96, height=96), ctx=ctx)
    report, _ = run_compare(
        lpv.load_scene("glossy"), renderer.settings, spp=64, renderer=renderer, progress=False
    )
    renderer.release()
    s, m = report["scores"], report["method"]  # the default GI method's
    assert report["lpv_settings"]["glossy"] is True
    assert s[m]["nrmse_total"] < s[f"{m}_no_glossy"]["nrmse_total"]
    assert s[m]["nrmse_total"] < GLOSSY_GATE
    json.dumps(report)


@needs_mitsuba
@pytest.mark.mitsuba  # path-traces the reference (4 spp) in the CLI's process
def test_compare_cli_reports_glossy_on_and_off(tmp_path, gate_variant):
    out = tmp_path / "r.json"
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "lpv",
            "compare",
            "glossy",
            "--size",
            "24x24",
            "--spp",
            "4",
            "--grid",
            "8",
            "--json",
            str(out),
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr
    data = json.loads(out.read_text())
    m = data["method"]
    assert data["lpv_settings"]["glossy"] is True
    assert {m, f"{m}_no_glossy"} <= set(data["scores"])
    assert f"{m}_no_glossy" in r.stdout
