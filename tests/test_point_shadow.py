"""Point lights that cast shadows and bounce light: the cube faces' RSMs and direct light
against the numpy reference (lpv/reference/cube_faces.py) on random boxes, a wall's
shadow, and the lamp scene's indirect light where no direct light arrives."""

import math

import numpy as np
import pytest

import lpv
from lpv.gpu.lights import CUBE_AXES, light_views
from lpv.reference import cube_faces as ref
from lpv.scene.builtin import _Builder

SIZE = 64


@pytest.fixture(scope="module")
def small(ctx):
    r = lpv.Renderer(
        lpv.Settings(
            width=SIZE, height=SIZE, rsm=64, shadow_map=512, grid=16, cascades=0, edge_aa=False
        ),
        ctx=ctx,
    )
    yield r
    r.release()


def _box_room(rng):
    """A closed box of random size with a point light at a random place inside it, and a
    camera near one corner looking at the opposite one, wide enough to see points of all
    six of the light's faces (measured for the seeds used here). Uniform albedo."""
    half = rng.uniform(0.8, 2.5, 3)
    b = _Builder()
    albedo = tuple(rng.uniform(0.2, 0.9, 3))
    b.box(b.material("box", albedo), -half, half)  # surfaces are two-sided: seen from inside
    light = lpv.PointLight(
        position=rng.uniform(-0.8, 0.8, 3) * half, intensity=rng.uniform(0.5, 3.0, 3), shadows=True
    )
    cam = lpv.Camera(position=0.9 * half, target=-half, fov=80)
    return lpv.Scene([b.mesh("box")], b.materials, [light], cam, "box"), np.array(albedo)


def test_cube_faces_cover_the_sphere_once():
    """The reference's face of a direction is the face whose frustum contains it, and the
    faces' texel solid angles add up to 4 pi."""
    rng = np.random.default_rng(1)
    v = rng.normal(size=(20000, 3))
    face = ref.cube_face(v)
    axes = ref.AXES[face]
    # Inside its face's pyramid: the axis component is the largest, and positive.
    along = np.sum(v * axes, axis=1)
    assert np.all(along > 0) and np.all(along[:, None] >= np.abs(v) - 1e-12)
    np.testing.assert_array_equal(CUBE_AXES, ref.AXES)
    assert 6 * ref.exact_texel_solid_angles(64).sum() == pytest.approx(4 * math.pi, rel=1e-12)
    # The RSM's midpoint solid angles: 6e-5 above 4 pi at 64^2 texels per face (measured).
    assert 6 * ref.texel_solid_angles(64).sum() == pytest.approx(4 * math.pi, rel=1e-4)


def test_unshadowed_point_lights_have_no_maps(small):
    """Point lights without shadows are the massive-lighting path's: no views here, and a
    scene with one renders."""
    scene, _ = _box_room(np.random.default_rng(2))
    lo, hi = scene.bounds()
    quiet = lpv.PointLight(position=(0, 0, 0), intensity=(1, 1, 1), shadows=False)
    assert light_views(quiet, lo, hi) == []
    assert len(light_views(scene.lights[0], lo, hi)) == 6
    scene.lights.append(quiet)
    f = small.render(scene, aovs=("direct",), image=False)
    assert np.all(np.isfinite(f.aovs["direct"])) and f.info["lights"] == 6


@pytest.mark.parametrize("seed", [3, 4])
def test_rsm_faces_match_reference_and_capture_the_light(small, seed):
    """In a closed box every texel of the six faces sees a wall: its VPL's flux is
    albedo * I * dw(texel) [W] (reference solid angles), and the VPLs' total
    (Renderer.vpl_flux) is the light's flux 4 pi I times the albedo."""
    scene, albedo = _box_room(np.random.default_rng(seed))
    light = scene.lights[0]
    f = small.render(scene, aovs=(), image=False)
    maps = small.textures()["rsm"][:6]
    expected = ref.texel_solid_angles(64)[..., None] * albedo * light.intensity
    for face, rsm in enumerate(maps):
        flux = np.frombuffer(rsm.flux.read(), np.float32).reshape(64, 64, 4)[..., :3]
        np.testing.assert_allclose(flux, expected, rtol=1e-4, err_msg=f"face {face}")
        # Each face's VPLs lie in its own pyramid.
        pos = np.frombuffer(rsm.position.read(), np.float32).reshape(64, 64, 4)[..., :3]
        assert np.all(ref.cube_face(pos - light.position) == face)
    np.testing.assert_allclose(small.vpl_flux(f), albedo * light.flux, rtol=1e-4)


@pytest.mark.parametrize("seed", [5, 6])
def test_direct_light_in_a_box_matches_reference(small, seed):
    """Inside a convex box nothing casts a shadow: the direct pass, which looks each pixel
    up in its own face's shadow map, must give the reference's unshadowed
    albedo/pi I cos/d^2 at every pixel (a wrong face, or shadow acne, would show)."""
    scene, albedo = _box_room(np.random.default_rng(seed))
    light = scene.lights[0]
    a = small.render(scene, aovs=("direct", "position", "normal", "albedo"), image=False).aovs
    expected = ref.direct_radiance(
        a["position"], a["normal"], a["albedo"], light.position, light.intensity
    )
    err = np.abs(a["direct"] - expected).max(axis=-1) / expected.max(axis=-1)
    # Measured: max relative error 4.2e-7 (seed 5), 3.7e-7 (seed 6), pixels of all six
    # faces in view.
    assert np.all(err < 1e-3), (err.max(), np.mean(err > 1e-3))


def _wall_scene(wall: bool):
    """A floor 6 x 4 m, a point light 1 m above it at x = -1, and (optionally) a wall from
    x = -0.05 to 0.05, 1.5 m high, across the whole floor. The wall is taller than the
    light, so every ray over it rises: all the floor beyond it is in its shadow."""
    b = _Builder()
    m = b.material("grey", (0.5, 0.5, 0.5))
    b.quad(m, [(-3, 0, -2), (3, 0, -2), (3, 0, 2), (-3, 0, 2)], (0, 1, 0))
    if wall:
        b.box(m, (-0.05, 0.0, -2.0), (0.05, 1.5, 2.0))
    light = lpv.PointLight(position=(-1.0, 1.0, 0.0), intensity=(2.0, 2.0, 2.0))
    cam = lpv.Camera(position=(0, 6, 0.001), target=(0, 0, 0), fov=60)
    return lpv.Scene([b.mesh("floor")], b.materials, [light], cam, "wall")


def test_wall_casts_the_point_lights_shadow(small):
    """Behind the wall the floor gets no direct light at all; without the wall it gets the
    reference's, and on the lamp's side the wall changes nothing."""
    light = _wall_scene(False).lights[0]
    aovs = ("direct", "position", "normal", "albedo")
    open_floor = small.render(_wall_scene(False), aovs=aovs, image=False).aovs
    walled = small.render(_wall_scene(True), aovs=aovs, image=False).aovs
    pos = walled["position"]
    on_floor = np.abs(pos[..., 1]) < 1e-3
    behind = on_floor & (pos[..., 0] > 0.2)
    before = on_floor & (pos[..., 0] < -0.2)
    assert behind.sum() > 500 and before.sum() > 500
    assert walled["direct"][behind].max() == 0.0
    expected = ref.direct_radiance(
        open_floor["position"],
        open_floor["normal"],
        open_floor["albedo"],
        light.position,
        light.intensity,
    )
    np.testing.assert_allclose(open_floor["direct"][behind], expected[behind], rtol=1e-3)
    np.testing.assert_allclose(walled["direct"][before], open_floor["direct"][before], rtol=1e-3)


def _region(position, box):
    lo, hi = (np.asarray(c) for c in box)
    return np.all((position >= lo) & (position <= hi), axis=-1)


def test_lamp_lights_the_dark_room_indirectly(ctx):
    """The lamp scene from its dark-room camera: the floor in the partition's shadow gets
    no direct light but does get bounce light through the door (the LPV of the lamp's
    cube-face RSMs)."""
    scene = lpv.load_scene("lamp")
    r = lpv.Renderer(
        lpv.Settings(width=SIZE, height=SIZE, rsm=64, shadow_map=512, grid=16, edge_aa=False),
        ctx=ctx,
    )
    try:
        a = r.render(
            scene, scene.cameras["dark_room"], aovs=("direct", "indirect", "position"), image=False
        ).aovs
    finally:
        r.release()
    shadowed = _region(a["position"], scene.regions["shadowed_floor"])
    lit = _region(a["position"], scene.regions["lit_floor"])
    assert shadowed.sum() > 100 and lit.sum() > 20
    assert a["direct"][shadowed].max() == 0.0
    bounce = a["indirect"][shadowed].mean()
    # Measured at these settings: bounce 0.106 of the lit patch's direct radiance (0.060
    # at grid 32, rsm 256). Mitsuba's is 0.051 there (64x64, 16 spp). Before each face's
    # light went on as a beam (propagate.glsl) the LPV carried too little light through
    # the door: 0.031 (0.0075 at grid 32); default settings and camera, whole image,
    # indirect 0.41x Mitsuba's with the point light (0.27x then, 0.38x then with a spot
    # pointing down; the RSM gather, 1.02x with either, shows that the VPLs' flux is right).
    assert bounce > 0.01 * a["direct"][lit].mean()


def test_cascades_share_the_lamps_rsms_unless_they_draw_different_meshes(ctx):
    """Three camera-centred cascades take the lamp's six RSM faces once (6 x rsm^2 texels).
    A mesh larger than the middle cascade's cell but smaller than the coarsest's is left
    out of the coarsest cascade's RSMs only: that cascade gets six of its own."""
    scene = lpv.load_scene("lamp")
    r = lpv.Renderer(
        lpv.Settings(width=32, height=32, rsm=32, shadow_map=128, grid=16, cascades=3), ctx=ctx
    )
    try:
        frame = r.render(scene, aovs=(), image=False)
        assert len(frame.grids) == 3 and frame.info["lights"] == 6
        assert frame.info["rsm_maps"] == 6 and len(r.textures()["rsm"]) == 6
        middle, coarsest = frame.grids[1].cell_size, frame.grids[2].cell_size
        side = (middle + coarsest) / 2 / math.sqrt(3)  # its diagonal lies between the two
        b = _Builder()
        b.box(b.material("small", (0.5, 0.5, 0.5)), (-1.0, 0.0, 0.0), (-1.0 + side, side, side))
        small = b.mesh("small")
        small.ranges = [(0, small.triangle_count, len(scene.materials))]
        scene.meshes.append(small)
        scene.materials.extend(b.materials)
        frame = r.render(scene, aovs=(), image=False)
        assert frame.info["rsm_maps"] == 12
    finally:
        r.release()
