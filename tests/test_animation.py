"""Animated objects: per-mesh transforms on the GPU against their numpy placement, light and
shadow following a moved object in the same frame, no uploads for moves, the sequence
writer behind `lpv render --frames N --animate`, and the Mitsuba export of a moved mesh."""

import importlib.util
import sys

import numpy as np
import pytest
from cli_in_process import run

import lpv
from lpv import transforms
from lpv.reference import world_vertices
from lpv.scene.model import Material, Mesh
from lpv.tooling.progress import Progress

SMALL = dict(width=64, height=64, grid=16, rsm=64, shadow_map=512)
LPV = [sys.executable, "-m", "lpv"]
# The boxes of Mitsuba's cornell_box() as scene/builtin.py places them: 3x4 rows taking
# [-1, 1]^3 to the box (REFERENCE.md); the tall one moves with the cornell animation.
TALL_BOX = np.array(
    [[0.28491, 0, 0.0939491, -0.33], [0, 0.61, 0, -0.4], [-0.0939491, 0, 0.28491, -0.28]]
)
SHORT_BOX = np.array(
    [[0.286891, 0, -0.0877115, 0.335], [0, 0.3, 0, -0.7], [0.0877115, 0, 0.286891, 0.38]]
)


@pytest.fixture(scope="module")
def small(ctx):
    r = lpv.Renderer(lpv.Settings(**SMALL), ctx=ctx)
    yield r
    r.release()


def _tall_box(scene):
    return next(m for m in scene.meshes if m.name == "tall box")


def _random_placement(rng, mirror: bool) -> np.ndarray:
    """A rotation about a random axis, a non-uniform scale (mirrored in x if `mirror`) and a
    shift that takes the tall box's centre near the room's, small enough that even the
    box's loose bounds (Mesh.bounds) stay inside the room: the volume is then placed alike."""
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    angle = rng.uniform(0, 2 * np.pi)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    rotation = np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k
    scale = rng.uniform(0.3, 0.45, 3) * ([-1, 1, 1] if mirror else [1, 1, 1])
    centre = TALL_BOX[:, 3]
    m = np.eye(4)
    m[:3, :3] = rotation @ np.diag(scale)
    m[:3, 3] = -m[:3, :3] @ centre + rng.uniform(-0.2, 0.2, 3)
    return m


# Measured: every pixel of position, normal, albedo and direct agrees (1e-3), the mean
# indirect light within 3e-7, mirrored or not.
@pytest.mark.parametrize("seed, mirror", [(1, False), (2, True)])
def test_transformed_mesh_renders_as_its_numpy_placed_copy(small, seed, mirror):
    """The vertex stage (model and normal matrix per draw) against reference.world_vertices:
    the same mesh moved by its transform, and baked in numpy with the identity, give the
    same G-buffer, shadows and indirect light (one frame feeds every pass)."""
    moved = lpv.load_scene("cornell")
    box = _tall_box(moved)
    box.transform = _random_placement(np.random.default_rng(seed), mirror)
    baked = lpv.load_scene("cornell")
    positions, normals = world_vertices(box)
    baked.meshes[baked.meshes.index(_tall_box(baked))] = Mesh(
        positions, normals, box.indices, box.uvs, box.ranges, "tall box"
    )
    np.testing.assert_array_equal(moved.bounds(), baked.bounds())  # the same volume
    aovs = ("position", "normal", "albedo", "direct", "indirect")
    a = small.render(moved, aovs=aovs, image=False).aovs
    b = small.render(baked, aovs=aovs, image=False).aovs
    for name in ("position", "normal", "albedo", "direct"):
        # float32 on the GPU against float64 here: a pixel centre exactly on an edge may
        # fall on the other side, nothing else differs.
        same = np.abs(a[name] - b[name]).max(axis=-1) < 1e-3 * max(1.0, float(b[name].max()))
        assert same.mean() > 0.99, (name, same.mean())
    np.testing.assert_allclose(a["indirect"].mean((0, 1)), b["indirect"].mean((0, 1)), rtol=2e-3)


def _blue_tall_box_cornell():
    """cornell with the tall box saturated blue, so that its bounce light has a colour."""
    scene = lpv.load_scene("cornell")
    scene.materials.append(Material("blue", (0.1, 0.25, 0.85)))
    box = _tall_box(scene)
    box.ranges = [(a, b, len(scene.materials) - 1) for a, b, _ in box.ranges]
    return scene


def _shadowed_by(points, light, rows, transform) -> np.ndarray:
    """Whether the segment from each point to the light crosses the box `rows` ([-1, 1]^3
    under a 3x4 affine) moved by `transform`: a slab test in the box's own coordinates."""
    to_cube = np.linalg.inv(transform @ np.vstack([rows, [0, 0, 0, 1]]))
    a = points @ to_cube[:3, :3].T + to_cube[:3, 3]
    d = to_cube[:3, :3] @ light + to_cube[:3, 3] - a
    with np.errstate(divide="ignore", invalid="ignore"):
        t1, t2 = (-1 - a) / d, (1 - a) / d
    enter = np.max(np.where(np.isnan(t1), -np.inf, np.minimum(t1, t2)), axis=-1)
    leave = np.min(np.where(np.isnan(t1), np.inf, np.maximum(t1, t2)), axis=-1)
    on_box = np.abs(a).max(axis=-1) < 1.02  # the box's own faces: not its shadow
    return (leave > np.maximum(enter, 1e-3)) & (enter < 1.0) & ~on_box


# Measured at 64x64, grid 16: blue share of the ceiling's indirect light, left half 0.284 at
# rest and 0.124 moved, right half 0.153 and 0.203. Shadow regions the ray casts find: 162
# pixels at rest (beside the red wall), 24 moved (the box hides most of its new shadow from
# this camera); direct light there below 0.2 x the other frame's in 99.4% and 95.8% of them.
def test_moved_box_moves_its_colour_bleeding_and_its_shadow(ctx):
    # The default RSM (256^2): at 64^2 the box's lit top is a few texels inside records it
    # shares with the floor, and the right half of the ceiling's blue share moved by under
    # 0.3% either way (0.1601 -> 0.1630 with visibility by samples, 0.1613 -> 0.1609 by planes).
    scene, r = (
        _blue_tall_box_cornell(),
        lpv.Renderer(lpv.Settings(**{**SMALL, "rsm": 256}), ctx=ctx),
    )
    frames = {}
    for t in (0.0, 1.0):  # at rest beside the red wall; half a period on, beside the green
        scene.pose(t)
        frames[t] = r.render(
            scene, aovs=("direct", "indirect", "position", "normal"), image=False
        ).aovs
    r.release()
    shift = scene.animation(1.0)["tall box"][:3, 3]
    assert shift[0] > 0.8  # the box went right
    # Colour bleeding: the spot lights the box's top, which throws blue light up onto the
    # ceiling (lit indirectly only). The blue share follows the box from left to right.
    ceiling = np.ones(frames[0.0]["normal"].shape[:2], bool)
    for a in frames.values():
        ceiling &= (a["normal"][..., 1] < -0.9) & (np.abs(a["position"][..., 1] - 1) < 0.01)
    x = frames[0.0]["position"][..., 0]

    def blue_share(t, where):
        ind = frames[t]["indirect"][where]
        return ind[:, 2].sum() / ind.sum()

    left, right = ceiling & (x < 0), ceiling & (x > 0)
    assert blue_share(0.0, left) > blue_share(1.0, left)
    assert blue_share(1.0, right) > blue_share(0.0, right)
    assert blue_share(0.0, left) > blue_share(0.0, right)
    assert blue_share(1.0, right) > blue_share(1.0, left)
    # Shadow: where the box's shadow is at one time and nothing shadows the point at the
    # other (numpy ray casts against both boxes), direct light is near zero at the first.
    spot = scene.lights[0]
    cos_beam = np.cos(np.radians(spot.beam_width))
    rest = np.eye(4)
    for shadow_t, lit_t in ((0.0, 1.0), (1.0, 0.0)):
        p_shadow, p_lit = frames[shadow_t]["position"], frames[lit_t]["position"]
        same_point = np.abs(p_shadow - p_lit).max(axis=-1) < 1e-4
        points = p_shadow.reshape(-1, 3).astype(np.float64)
        to_point = points - spot.position
        in_beam = (to_point @ spot.direction) > cos_beam * np.linalg.norm(to_point, axis=1)
        move = {t: scene.animation(t)["tall box"] for t in frames}
        shadowed = _shadowed_by(points, spot.position, TALL_BOX, move[shadow_t])
        free = ~_shadowed_by(points, spot.position, TALL_BOX, move[lit_t]) & ~_shadowed_by(
            points, spot.position, SHORT_BOX, rest
        )
        region = (shadowed & free & in_beam).reshape(same_point.shape) & same_point
        assert region.sum() >= 10, (shadow_t, region.sum())
        # The shadow is filtered over each pixel's footprint (direct.glsl): a pixel whose
        # centre is in it is at most half lit where one straight edge crosses its footprint.
        ratio = frames[shadow_t]["direct"][region].sum(-1) / frames[lit_t]["direct"][region].sum(-1)
        assert np.mean(ratio < 0.2) > 0.75 and np.mean(ratio <= 0.5) > 0.9, (shadow_t, ratio)


def test_animated_frames_upload_nothing_and_compile_nothing(small):
    scene = lpv.load_scene("cornell")
    infos, boxes = [], []
    for i in range(4):
        scene.pose(i / 4)
        frame = small.render(scene, aovs=(), image=False)
        infos.append((frame.info["uploads"], frame.info["programs_compiled"]))
        boxes.append(_tall_box(scene).bounds()[0])
    assert len(set(infos)) == 1, infos
    assert np.ptp(np.array(boxes)[:, 0]) > 0.5  # and the box did move


def test_bounds_follow_transforms_without_touching_vertices():
    scene = lpv.load_scene("cornell")
    box = _tall_box(scene)
    rest_lo, _ = box.bounds()
    scene.set_transform("tall box", transforms.translation((0.0, 2.0, 0.0)) @ np.diag([1, 2, 1, 1]))
    positions, _ = world_vertices(box)
    np.testing.assert_allclose(box.bounds(), (positions.min(0), positions.max(0)), atol=1e-6)
    lo, hi = scene.bounds()
    # The top at y = -0.4 + 0.61 (TALL_BOX) is scaled by 2 and lifted by 2, above the ceiling.
    np.testing.assert_allclose(hi[1], 2 * 0.21 + 2, atol=1e-6)
    np.testing.assert_allclose(lo, (-1, -1, -1))
    np.testing.assert_array_equal(box.bounds()[0][[0, 2]], rest_lo[[0, 2]])
    # Rotated, the box of the corners still holds every vertex.
    turn = np.eye(4)
    turn[:3, :3] = [[0.6, 0, 0.8], [0, 1, 0], [-0.8, 0, 0.6]]
    box.transform = turn
    positions, _ = world_vertices(box)
    lo, hi = box.bounds()
    assert np.all(positions >= lo - 1e-9) and np.all(positions <= hi + 1e-9)


def test_bad_transforms_and_names_are_refused():
    scene = lpv.load_scene("cornell")
    with pytest.raises(ValueError, match="no mesh 'nope'"):
        scene.set_transform("nope", np.eye(4))
    for bad in (
        np.eye(3),
        np.diag([1, 1, 0, 1]),
        np.full((4, 4), np.nan),
        np.vstack([np.eye(4)[:3], [1, 0, 0, 1]]),
    ):
        with pytest.raises(ValueError, match="tall box"):
            scene.set_transform("tall box", bad)
    still = lpv.load_scene("sunroom")
    with pytest.raises(ValueError, match="no animation"):
        still.pose(0.0)


def test_progress_bar_only_after_a_second(capsys):
    quick = Progress(2, True, "frames")
    quick.step(), quick.step(), quick.close()
    assert capsys.readouterr().err == ""
    slow = Progress(2, True, "frames")
    slow.start -= 2.0
    slow.step(), slow.step(), slow.close()
    assert capsys.readouterr().err.endswith("2/2\n")


QUICK = ["--size", "64x64", "--grid", "16", "--rsm", "64", "--shadow-map", "256"]


@pytest.mark.parametrize("suffix", [".gif", ".mp4"])
def test_render_frames_writes_a_movie_of_the_moving_box(tmp_path, suffix):
    import imageio.v3 as iio

    out = tmp_path / f"x{suffix}"
    r = run("render", "cornell", "--frames", "3", "--animate", "-o", str(out), "--fps", "3", *QUICK)
    assert r.returncode == 0, r.stderr
    assert "3 frames" in r.stdout
    frames = iio.imread(out, index=None)
    assert frames.shape == (3, 64, 64, 3)
    # t = 0, 1/3, 2/3 s of a 2 s slide: each frame differs from the one before (by more
    # than H.264's loss).
    assert all(np.abs(frames[i + 1].astype(int) - frames[i]).mean() > 1 for i in range(2))
    assert not list(tmp_path.rglob(".*"))  # no temporary file left behind


def test_render_frames_to_numbered_pngs_with_per_frame_aovs(tmp_path):
    pattern, aovs = tmp_path / "f" / "%03d.png", tmp_path / "aovs"
    r = run(
        "render",
        "cornell",
        "--frames",
        "2",
        "--animate",
        "-o",
        str(pattern),
        "--aovs",
        str(aovs),
        "--fps",
        "2",
        *QUICK,
    )
    assert r.returncode == 0, r.stderr
    assert sorted(p.name for p in (tmp_path / "f").iterdir()) == ["000.png", "001.png"]
    first, second = (np.load(aovs / f"{i:04d}" / "direct.npy") for i in (0, 1))
    assert first.shape == (64, 64, 3) and np.abs(first - second).mean() > 0.1 * first.mean()


@pytest.mark.parametrize(
    "args",
    [
        ["cornell", "--frames", "0", "--animate", "-o", "x.gif"],
        ["sunroom", "--frames", "2", "--animate", "-o", "x.gif"],  # no animation
        ["cornell", "--frames", "2", "-o", "x.gif"],  # --frames without --animate
        ["cornell", "--animate", "-o", "x.gif"],  # --animate without --frames
        ["cornell", "--frames", "2", "--animate", "-o", "x.png"],  # a still's name, no %d
        ["cornell", "--frames", "2", "--animate", "-o", "x.avi"],
        ["cornell", "--frames", "2", "--animate", "--fps", "0", "-o", "x.gif"],
    ],
)
def test_bad_animation_arguments_are_one_line_errors(tmp_path, args):
    r = run("render", *args, cwd=tmp_path)
    assert r.returncode == 2, (args, r.stderr)
    assert r.stderr.count("\n") == 1 and r.stderr.startswith("lpv: error:"), r.stderr
    assert not list(tmp_path.iterdir())  # nothing written


@pytest.mark.skipif(
    importlib.util.find_spec("mitsuba") is None, reason="Mitsuba 3 is not installed"
)
def test_moved_box_exports_to_mitsuba_where_our_gbuffer_has_it(small):
    """Mitsuba's aov integrator on the exported scene, the tall box moved: the same albedo,
    normal and hit position as our G-buffer on pixels away from edges."""
    from lpv.compare import mitsuba as lm

    scene = lpv.load_scene("cornell")
    scene.pose(0.7)
    ours = small.render(scene, aovs=("albedo", "normal", "position"), image=False).aovs
    mi = lm.mitsuba_with_variant()
    loaded = mi.load_dict(lm.to_mitsuba(scene, scene.camera, 64, 64, 4, 2, integrator="aov"))
    box = next(
        s
        for s in loaded.shapes()  # to_mitsuba's key: mesh{index}_{range}
        if s.id() == f"mesh{scene.meshes.index(_tall_box(scene))}_0"
    )
    np.testing.assert_allclose(
        [list(box.bbox().min), list(box.bbox().max)], _tall_box(scene).bounds(), atol=1e-5
    )
    image = np.asarray(mi.render(loaded, spp=4), np.float64)
    albedo, normal, position = np.split(image[..., -9:], 3, axis=-1)
    normal = np.where(
        np.sum(normal * (scene.camera.position - position), -1, keepdims=True) < 0, -normal, normal
    )
    # Interior: the 3x3 neighbourhood shows one surface in our albedo and normal.
    inner = np.zeros((64, 64), bool)
    inner[1:-1, 1:-1] = True
    for img in (ours["albedo"], ours["normal"]):
        for dy in (-1, 0, 1):
            for dx in (-1, 0, 1):
                shifted = np.roll(np.roll(img, dy, 0), dx, 1)
                inner &= np.abs(shifted - img).max(-1) < 1e-3
    lo, hi = _tall_box(scene).bounds()
    on_box = inner & np.all((ours["position"] > lo - 0.01) & (ours["position"] < hi + 0.01), -1)
    box_pixels = on_box & (ours["position"][..., 1] > -0.99)  # not the floor under it
    assert inner.mean() > 0.6 and box_pixels.sum() > 30
    # Mitsuba averages 4 random positions per pixel (a pixel is 5 cm across the back wall,
    # more on the floor seen at a slant): measured median 0.011 m, 99th percentile 0.058 m.
    for mine, theirs, tol in (
        (ours["albedo"], albedo, 0.02),
        (ours["normal"], normal, 0.02),
        (ours["position"], position, 0.1),
    ):
        agree = np.abs(mine - theirs).max(-1) < tol
        assert agree[inner].mean() > 0.99 and agree[box_pixels].mean() > 0.99, (
            tol,
            agree[inner].mean(),
            agree[box_pixels].mean(),
        )
