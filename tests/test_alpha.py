"""Alpha masks: a banner with a hole in its opacity, 2 m in front of a wall, under a sun
that slants 45 degrees sideways. The camera looks straight at both.

World layout (metres): the wall is z = 0, x in [-4, 4], y in [-3, 3]; the banner is z = 2,
x, y in [-1, 1], with u = (x + 1) / 2 and v = (y + 1) / 2. Its opacity map is 64 x 64 with
a hole at rows 16-31 and columns 16-31: u in [0.25, 0.5] and, row 0 being v = 1,
v in [0.5, 0.75], so the hole is x in [-0.5, 0], y in [0, 0.5]. The sun travels along
(1, 0, -1): the banner's shadow on the wall is x in [1, 3], y in [-1, 1], and the light
through the hole lands on x in [1.5, 2], y in [0, 0.5], a patch the camera sees beside
the banner. Pixels are classified by rays computed here from the camera, not by the
renderer.
"""

import importlib.util
import math

import numpy as np
import pytest
import trimesh
from PIL import Image

import lpv
from lpv.scene.builtin import _Builder
from lpv.scene.model import Camera, DirectionalLight, Material, Scene

SIZE = 128
EYE_Z, BANNER_Z, FOV = 8.0, 2.0, 45.0
WALL_ALBEDO, BANNER_ALBEDO = (0.6, 0.6, 0.6), (0.8, 0.3, 0.2)
IRRADIANCE = 2.0  # W/m^2 perpendicular to the sun
SUN = (1.0, 0.0, -1.0)
HOLE = (-0.5, 0.0, 0.0, 0.5)  # x0, x1, y0, y1 on the banner
PATCH = (1.5, 2.0, 0.0, 0.5)  # the same, moved 2 m along x by the sun, on the wall
SHADOW = (1.0, 3.0, -1.0, 1.0)
MARGIN = 0.1  # m, about two pixels at the wall, clear of filtered edges
# The wall lit at 45 degrees: L = albedo / pi * E * cos.
LIT = WALL_ALBEDO[0] / math.pi * IRRADIANCE * math.cos(math.radians(45))


def hole_opacity() -> np.ndarray:
    opacity = np.ones((64, 64), np.float32)
    opacity[16:32, 16:32] = 0.0
    return opacity


def camera() -> Camera:
    return Camera((0, 0, EYE_Z), (0, 0, 0), fov=FOV)


def sun() -> DirectionalLight:
    return DirectionalLight(SUN, (IRRADIANCE,) * 3)


def banner_scene(masked: bool = True) -> Scene:
    b = _Builder()
    b.materials.append(Material("wall", WALL_ALBEDO))
    b.materials.append(
        Material("banner", BANNER_ALBEDO, opacity=hole_opacity() if masked else None)
    )
    b.quad(0, [(-4, -3, 0), (4, -3, 0), (4, 3, 0), (-4, 3, 0)], (0, 0, 1))
    b.quad(
        1, [(-1, -1, BANNER_Z), (1, -1, BANNER_Z), (1, 1, BANNER_Z), (-1, 1, BANNER_Z)], (0, 0, 1)
    )
    return Scene([b.mesh("banner")], b.materials, [sun()], camera(), "banner")


def pixel_rays(size: int = SIZE) -> np.ndarray:
    """(size, size, 3) directions through pixel centres, rows top to bottom, z = -1."""
    t = math.tan(math.radians(FOV) / 2)
    c = (np.arange(size) + 0.5) / size * 2 - 1
    x, y = np.meshgrid(c * t, -c * t)
    return np.dstack([x, y, -np.ones_like(x)])


def inside(x, y, box, margin):
    x0, x1, y0, y1 = box
    return (x > x0 + margin) & (x < x1 - margin) & (y > y0 + margin) & (y < y1 - margin)


def banner_hits(size: int = SIZE):
    """Where each pixel's ray meets the banner's plane and the wall's."""
    d = pixel_rays(size)
    at_banner = d * (EYE_Z - BANNER_Z)
    at_wall = d * EYE_Z
    return at_banner[..., 0], at_banner[..., 1], at_wall[..., 0], at_wall[..., 1]


def pixel_classes(size: int = SIZE, margin: float = MARGIN) -> dict:
    bx, by, wx, wy = banner_hits(size)
    on_banner = inside(bx, by, (-1, 1, -1, 1), 0.0)
    # The margin at the banner's plane, so that it is as many pixels as at the wall.
    through_hole = inside(bx, by, HOLE, margin * (EYE_Z - BANNER_Z) / EYE_Z)
    sees_wall = ~on_banner | through_hole
    near_patch = ~inside(wx, wy, PATCH, -margin)
    return {
        "banner": inside(bx, by, (-1, 1, -1, 1), margin) & ~inside(bx, by, HOLE, -margin),
        "hole": through_hole,
        "patch": sees_wall & inside(wx, wy, PATCH, margin),
        "shadow": sees_wall & inside(wx, wy, SHADOW, margin) & near_patch,
        "lit": sees_wall & (wx > SHADOW[1] + margin) & (np.abs(wy) < 2),
    }


def assert_colours(pixels, rgb, atol=2e-3):
    np.testing.assert_allclose(pixels, np.broadcast_to(rgb, pixels.shape), atol=atol)


def assert_hole_in_gbuffer(aovs, wall_albedo, banner_albedo):
    cls = pixel_classes()
    z, albedo = aovs["position"][..., 2], aovs["albedo"]
    assert cls["hole"].sum() >= 20 and cls["banner"].sum() >= 500
    # Through the hole the camera sees the wall, elsewhere the banner.
    np.testing.assert_allclose(z[cls["hole"]], 0.0, atol=1e-3)
    assert_colours(albedo[cls["hole"]], wall_albedo)
    np.testing.assert_allclose(z[cls["banner"]], BANNER_Z, atol=1e-3)
    if banner_albedo is not None:
        assert_colours(albedo[cls["banner"]], banner_albedo)


def assert_light_through_hole(direct):
    cls = pixel_classes()
    assert cls["patch"].sum() >= 20 and cls["shadow"].sum() >= 200 and cls["lit"].sum() >= 200
    np.testing.assert_allclose(direct[cls["lit"]], LIT, rtol=0.01)
    np.testing.assert_allclose(direct[cls["patch"]], LIT, rtol=0.01)  # the sun through the hole
    assert direct[cls["shadow"]].max() < 0.01 * LIT  # and beside it, the banner's shadow


AOVS = ("direct", "albedo", "position")


def test_camera_sees_the_wall_through_the_hole(renderer):
    aovs = renderer.render(banner_scene(), aovs=AOVS, image=False).aovs
    assert_hole_in_gbuffer(aovs, WALL_ALBEDO, BANNER_ALBEDO)
    # Without the mask the banner is whole: the same pixels see it.
    solid = renderer.render(banner_scene(masked=False), aovs=AOVS, image=False).aovs
    hole = pixel_classes()["hole"]
    np.testing.assert_allclose(solid["position"][..., 2][hole], BANNER_Z, atol=1e-3)


def test_sun_reaches_the_wall_through_the_hole_only(renderer):
    direct = renderer.render(banner_scene(), aovs=AOVS, image=False).aovs["direct"]
    assert_light_through_hole(direct)
    solid = renderer.render(banner_scene(masked=False), aovs=AOVS, image=False).aovs["direct"]
    assert solid[pixel_classes()["patch"]].max() < 0.01 * LIT


def test_rsm_sees_the_wall_through_the_hole(renderer):
    """The VPLs behind the hole: the hole's cross-section to the sun now reflects the wall's
    albedo instead of the banner's, so the RSM's total flux changes by
    (wall - banner albedo) * E * A_hole * cos 45."""
    masked = renderer.render(banner_scene(), aovs=(), image=False)
    with_hole = renderer.vpl_flux(masked)
    solid = renderer.render(banner_scene(masked=False), aovs=(), image=False)
    without = renderer.vpl_flux(solid)
    x0, x1, y0, y1 = HOLE
    cross_section = (x1 - x0) * (y1 - y0) * math.cos(math.radians(45))
    expected = (np.subtract(WALL_ALBEDO, BANNER_ALBEDO)) * IRRADIANCE * cross_section
    # Rasterised at texel centres, the hole's footprint may gain or lose one texel row along
    # its perimeter: the bound is that texel's share of the footprint.
    lo, hi = banner_scene().bounds()
    texel = np.linalg.norm(hi - lo) / renderer.settings.rsm
    bound = texel * ((x1 - x0) * math.cos(math.radians(45)) + (y1 - y0)) / cross_section
    np.testing.assert_allclose(with_hole - without, expected, rtol=bound)


def test_masked_material_uploads_once(renderer):
    scene = banner_scene()
    renderer.render(scene, aovs=(), image=False)
    first = renderer.buffers.uploads
    renderer.render(scene, aovs=(), image=False)
    assert renderer.buffers.uploads == first


@pytest.mark.parametrize(
    "opacity, cutoff, message",
    [
        (np.full((2, 2, 1), 0.5), 0.5, "opacity must be"),
        (np.full((2, 2), 1.5), 0.5, "opacity must lie"),
        (np.full((2, 2), np.nan), 0.5, "opacity must lie"),
        (np.ones((2, 2)), 1.2, "alpha_cutoff"),
        (None, float("nan"), "alpha_cutoff"),
    ],
)
def test_material_validates_opacity(opacity, cutoff, message):
    with pytest.raises(ValueError, match=message):
        Material("m", opacity=opacity, alpha_cutoff=cutoff)


# ----------------------------------------------------------------------------- files


def srgb_decode(c):
    """IEC 61966-2-1, written out here so that the test does not use the loader's own."""
    c = np.asarray(c, np.float64) / 255.0
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


LEFT, RIGHT = (200, 80, 50), (60, 140, 220)  # sRGB halves of the banner's texture


def _quad(corners, uv, material):
    return trimesh.Trimesh(
        np.asarray(corners, float),
        [[0, 1, 2], [0, 2, 3]],
        visual=trimesh.visual.TextureVisuals(uv=np.asarray(uv, float), material=material),
        process=False,
    )


def _banner_rgba() -> Image.Image:
    rgba = np.zeros((64, 64, 4), np.uint8)
    rgba[:, :32, :3], rgba[:, 32:, :3] = LEFT, RIGHT
    rgba[..., 3] = (hole_opacity() * 255).astype(np.uint8)
    return Image.fromarray(rgba, "RGBA")


UV = [(0, 0), (1, 0), (1, 1), (0, 1)]
WALL = [(-4, -3, 0), (4, -3, 0), (4, 3, 0), (-4, 3, 0)]
BANNER = [(-1, -1, BANNER_Z), (1, -1, BANNER_Z), (1, 1, BANNER_Z), (-1, 1, BANNER_Z)]


def write_banner_gltf(path, alpha_mode="MASK", cutoff=0.5):
    PBR = trimesh.visual.material.PBRMaterial
    wall = _quad(WALL, UV, PBR(name="wall", baseColorFactor=WALL_ALBEDO + (1.0,)))
    banner = _quad(
        BANNER,
        UV,
        PBR(
            name="banner", baseColorTexture=_banner_rgba(), alphaMode=alpha_mode, alphaCutoff=cutoff
        ),
    )
    trimesh.Scene({"wall": wall, "banner": banner}).export(path)


def with_test_view(scene: Scene) -> Scene:
    return Scene(scene.meshes, scene.materials, [sun()], camera(), scene.name)


@pytest.mark.parametrize("suffix", [".glb", ".gltf"])
def test_gltf_alpha_mask_and_texture(tmp_path, renderer, suffix):
    path = tmp_path / f"banner{suffix}"
    write_banner_gltf(path)
    scene = with_test_view(lpv.load_scene(path))
    masked = [m for m in scene.materials if m.opacity is not None]
    assert len(masked) == 1 and masked[0].alpha_cutoff == 0.5
    np.testing.assert_array_equal(masked[0].opacity, hole_opacity())
    aovs = renderer.render(scene, aovs=AOVS, image=False).aovs
    assert_hole_in_gbuffer(aovs, WALL_ALBEDO, None)
    assert_light_through_hole(aovs["direct"])
    # The texture's halves in linear RGB, left (u < 0.5) and right.
    bx, _, _, _ = banner_hits()
    banner = pixel_classes()["banner"]
    for half, colour in ((bx < -MARGIN, LEFT), (bx > MARGIN, RIGHT)):
        pixels = aovs["albedo"][banner & half]
        assert len(pixels) > 200
        assert_colours(pixels, srgb_decode(colour))


@pytest.mark.parametrize(
    "mode, cutoff, factor_alpha, expect",
    [
        ("OPAQUE", 0.5, 1.0, "opaque"),  # alpha ignored
        ("BLEND", 0.9, 1.0, "mask 0.5"),  # BLEND is MASK at 0.5, whatever cutoff is stored
        ("MASK", 0.25, 1.0, "mask 0.25"),
        ("MASK", 0.5, 0.4, "all holes"),  # factor alpha times texture alpha
    ],
)
def test_gltf_alpha_modes(tmp_path, mode, cutoff, factor_alpha, expect):
    PBR = trimesh.visual.material.PBRMaterial
    mat = PBR(
        baseColorFactor=(1.0, 1.0, 1.0, factor_alpha),
        baseColorTexture=_banner_rgba(),
        alphaMode=mode,
        alphaCutoff=cutoff,
    )
    path = tmp_path / "q.glb"
    trimesh.Scene({"q": _quad(BANNER, UV, mat)}).export(path)
    material = lpv.load_scene(path).materials[0]
    if expect == "opaque":
        assert material.opacity is None
        return
    # trimesh keeps colour factors as bytes: alpha 0.4 arrives as 102/255.
    stored_alpha = round(factor_alpha * 255) / 255
    np.testing.assert_allclose(material.opacity, stored_alpha * hole_opacity(), atol=1e-6)
    assert material.alpha_cutoff == {"mask 0.5": 0.5, "mask 0.25": 0.25, "all holes": 0.5}[expect]
    if expect == "all holes":
        assert material.opacity.max() < material.alpha_cutoff


def test_opaque_enough_mask_draws_as_opaque(tmp_path):
    """A MASK material whose alpha is nowhere under the cutoff has no hole to draw."""
    PBR = trimesh.visual.material.PBRMaterial
    mat = PBR(baseColorTexture=_banner_rgba(), alphaMode="MASK", alphaCutoff=0.0)
    path = tmp_path / "q.glb"
    trimesh.Scene({"q": _quad(BANNER, UV, mat)}).export(path)
    assert lpv.load_scene(path).materials[0].opacity is None


def write_banner_obj(folder, map_d="mask.png", extra=""):
    Image.fromarray(np.uint8(hole_opacity() * 255), "L").save(folder / "mask.png")
    Image.fromarray(np.tile(np.uint8(LEFT), (8, 8, 1)), "RGB").save(folder / "colour.png")
    (folder / "banner.mtl").write_text(
        f"newmtl wall\nKd {WALL_ALBEDO[0]} {WALL_ALBEDO[1]} {WALL_ALBEDO[2]}\n"
        f"newmtl banner\nKd 1 1 1\nmap_Kd colour.png\nmap_d {map_d}\n{extra}"
    )
    lines = ["mtllib banner.mtl"]
    lines += [f"v {x} {y} {z}" for x, y, z in WALL + BANNER]
    lines += [f"vt {u} {v}" for u, v in UV]
    lines += [
        "vn 0 0 1",
        "usemtl wall",
        "f 1/1/1 2/2/1 3/3/1",
        "f 1/1/1 3/3/1 4/4/1",
        "usemtl banner",
        "f 5/1/1 6/2/1 7/3/1",
        "f 5/1/1 7/3/1 8/4/1",
    ]
    (folder / "banner.obj").write_text("\n".join(lines) + "\n")
    return folder / "banner.obj"


def test_obj_map_d_mask(tmp_path, renderer):
    scene = with_test_view(lpv.load_scene(write_banner_obj(tmp_path)))
    masked = [m for m in scene.materials if m.opacity is not None]
    assert len(masked) == 1 and masked[0].alpha_cutoff == 0.5
    np.testing.assert_array_equal(masked[0].opacity, hole_opacity())
    aovs = renderer.render(scene, aovs=AOVS, image=False).aovs
    assert_hole_in_gbuffer(aovs, WALL_ALBEDO, srgb_decode(LEFT))


@pytest.mark.parametrize(
    "map_d, extra, expect",
    [
        ("-clamp on mask.png", "d 0.5\n", "half"),  # options skipped, d scales the map
        ("-imfchan r rgba.png", "", "red"),
        ("rgba.png", "", "alpha"),  # an image with alpha: its alpha
    ],
)
def test_obj_map_d_options_and_channels(tmp_path, map_d, extra, expect):
    rgba = np.zeros((4, 4, 4), np.uint8)
    rgba[..., 0], rgba[..., 3] = 51, 102  # red 0.2, alpha 0.4: both under the cutoff
    Image.fromarray(rgba, "RGBA").save(tmp_path / "rgba.png")
    path = write_banner_obj(tmp_path, map_d, extra)
    opacity = [m.opacity for m in lpv.load_scene(path).materials if m.opacity is not None][0]
    want = {
        "half": 0.5 * hole_opacity(),
        "red": np.full((4, 4), 0.2),
        "alpha": np.full((4, 4), 0.4),
    }
    np.testing.assert_allclose(opacity, want[expect], atol=1e-6)


def test_obj_dissolve_without_map_stays_opaque(tmp_path):
    (tmp_path / "m.mtl").write_text("newmtl glass\nKd 0.5 0.5 0.5\nd 0.3\n")
    (tmp_path / "q.obj").write_text(
        "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nusemtl glass\nf 1 2 3\n"
    )
    assert lpv.load_scene(tmp_path / "q.obj").materials[0].opacity is None


# ----------------------------------------------------------------------------- Mitsuba


@pytest.mark.skipif(
    importlib.util.find_spec("mitsuba") is None, reason="Mitsuba 3 is not installed"
)
def test_mitsuba_export_has_the_same_hole(reference_cache, renderer):
    """The export's `mask` lets Mitsuba's camera rays and shadow rays through the hole: its
    direct light at the wall through the hole, in the patch and in the shadow is ours."""
    from lpv.compare import mitsuba as lm

    scene = banner_scene()
    mi = lm.mitsuba_with_variant()
    loaded = mi.load_dict(lm.to_mitsuba(scene, scene.camera, 16, 16, 1, 2))
    bsdfs = sorted(str(shape.bsdf()).split("[")[0] for shape in loaded.shapes())
    assert bsdfs == ["Mask", "TwoSided"]
    ref = lm.reference_aovs(scene, scene.camera, SIZE, SIZE, 4, progress=False)["direct"]
    mine = renderer.render(scene, aovs=("direct",), image=False).aovs["direct"]
    cls = pixel_classes()
    # Mitsuba averages each pixel's area: the margin keeps the classes clear of edges.
    np.testing.assert_allclose(ref[cls["hole"] | cls["patch"] | cls["lit"]], LIT, rtol=1e-3)
    assert ref[cls["shadow"]].max() == 0.0
    for name in ("hole", "patch", "shadow", "lit", "banner"):
        np.testing.assert_allclose(mine[cls[name]], ref[cls[name]], rtol=0.01, atol=1e-3 * LIT)


def test_obj_map_d_without_holes_draws_as_opaque(tmp_path):
    Image.fromarray(np.full((4, 4), 200, np.uint8), "L").save(tmp_path / "solid.png")
    path = write_banner_obj(tmp_path, "solid.png")
    assert all(m.opacity is None for m in lpv.load_scene(path).materials)
