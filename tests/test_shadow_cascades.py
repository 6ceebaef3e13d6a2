"""Sun shadow cascades fitted to the camera (lpv/shadow_cascades.py, gpu/lights.py)."""

import numpy as np
import pytest

import lpv
from lpv import shadow_cascades as sc
from lpv.errors import InputError
from lpv.gpu.lights import cascade_views, view_groups

SUN = lpv.DirectionalLight(direction=(-1.0, -0.7, 0.25), irradiance=(3.0, 2.85, 2.6))
LO, HI = np.array([-2.1, -0.1, -2.1]), np.array([2.1, 2.9, 2.1])
CAMERA = lpv.Camera(position=(-1.85, 1.6, 1.85), target=(1.0, 0.6, -0.6), fov=60.0)


def _uv(view, points):
    """Map coordinates in [0, 1]^2 of world points (the orthographic view: w = 1)."""
    clip = np.c_[points, np.ones(len(points))] @ view.view_proj.T
    return clip[:, :3] * 0.5 + 0.5


def _slice_points(camera, aspect, d0, d1, lo, hi, n=4000, seed=0):
    """Random points of the frustum slice [d0, d1] that lie inside the box."""
    rng = np.random.default_rng(seed)
    c = sc.slice_corners(camera, aspect, d0, d1)
    # Trilinear blends of the corners fill the slice (a frustum: bilinear across, linear in depth).
    t = rng.random((n, 3))
    w = np.ones((n, 8))
    for bit, axis in ((1, 0), (2, 1), (4, 2)):
        k = (np.arange(8) & bit) > 0
        w *= np.where(k, t[:, axis : axis + 1], 1 - t[:, axis : axis + 1])
    p = w @ c
    return p[np.all((p >= lo) & (p <= hi), axis=1)]


def test_split_distances_blend_log_and_uniform():
    d = sc.split_distances(0.1, 10.0, 4, blend=1.0)
    np.testing.assert_allclose(d, 0.1 * 100 ** (np.arange(5) / 4))
    np.testing.assert_allclose(sc.split_distances(0.1, 10.0, 4, blend=0.0), np.linspace(0.1, 10, 5))
    half = sc.split_distances(0.1, 10.0, 4, blend=0.5)
    assert np.all(np.diff(half) > 0) and half[0] == 0.1 and half[-1] == 10.0


def test_clip_to_box_is_the_intersection():
    """Every random point of the slice that lies in the box is within the clipped
    vertices' bounds, and those vertices are in both solids (their bounds are tight)."""
    aspect, d0, d1 = 1.0, 0.5, 3.0
    corners = sc.slice_corners(CAMERA, aspect, d0, d1)
    hull = sc.clip_to_box(corners, CAMERA, aspect, d0, d1, LO, HI)
    assert len(hull) >= 4
    inside = _slice_points(CAMERA, aspect, d0, d1, LO, HI)
    assert len(inside) > 100
    assert np.all(inside >= hull.min(0) - 1e-9) and np.all(inside <= hull.max(0) + 1e-9)
    assert np.all(hull >= LO - 1e-9) and np.all(hull <= HI + 1e-9)
    depth = (hull - CAMERA.position) @ CAMERA.forward
    assert depth.min() >= d0 - 1e-9 and depth.max() <= d1 + 1e-9
    # Tight: the bounds of many random points come close to the vertices' bounds.
    many = _slice_points(CAMERA, aspect, d0, d1, LO, HI, n=200000, seed=1)
    assert np.max(np.abs(many.min(0) - hull.min(0))) < 0.05
    assert np.max(np.abs(many.max(0) - hull.max(0))) < 0.05


@pytest.mark.parametrize("aspect", [1.0, 16 / 9])
def test_every_slice_is_inside_its_cascade_map(aspect):
    """Points of each frustum slice (within the scene's bounds) land in that cascade's map
    with the margin the direct pass needs, and in its depth range; the maps get finer
    towards the camera."""
    count, texels = 4, 1024
    views = cascade_views(SUN, LO, HI, CAMERA, aspect, count, texels)
    depth = (lpv.transforms.box_corners(LO, HI) - CAMERA.position) @ CAMERA.forward
    far = depth.max()
    near = max(depth.min(), far * sc.NEAR_FRACTION)
    splits = sc.split_distances(near, far, count)
    margin = 2 / texels  # the direct pass's test (direct.glsl: reach)
    for c, view in enumerate(views):
        points = _slice_points(CAMERA, aspect, splits[c], splits[c + 1], LO, HI, seed=c)
        assert len(points) > 50
        uvz = _uv(view, points)
        assert np.all(uvz[:, :2] >= margin) and np.all(uvz[:, :2] <= 1 - margin), c
        assert np.all(uvz[:, 2] > 0) and np.all(uvz[:, 2] < 1)
        # Its slice's exact corners too, where they lie in the box.
        corners = sc.slice_corners(CAMERA, aspect, splits[c], splits[c + 1])
        corners = corners[np.all((corners >= LO) & (corners <= HI), axis=1)]
        uv = _uv(view, corners)[:, :2] if len(corners) else np.full((1, 2), 0.5)
        assert np.all((uv >= margin) & (uv <= 1 - margin))
    halves = [v.uniforms["light_half_extent"] for v in views]
    assert halves[0] < halves[-1]
    # ... and the nearest over 3x finer than one map over the whole scene (its sphere).
    assert halves[0] < np.linalg.norm(HI - LO) / 2 / 3
    assert [len(g) for g in view_groups(views)] == [count]


def test_casters_towards_the_sun_are_in_the_maps_depth_range():
    """The map reaches back to the scene's bounds towards the sun: every box corner is in
    its depth range (an occluder anywhere in the scene casts into every cascade)."""
    for view in cascade_views(SUN, LO, HI, CAMERA, 1.0, 3, 512):
        z = _uv(view, lpv.transforms.box_corners(LO, HI))[:, 2]
        assert np.all((z > 0) & (z < 1))


def _lattice(view, texels, points):
    """Each point's position on the map's texel grid: (texel index, offset within it)."""
    uv = _uv(view, points)[:, :2] * texels
    return np.floor(uv), uv - np.floor(uv)


def test_texel_grid_is_stable_under_sub_texel_camera_moves():
    """Moving the camera by a hundredth of a texel leaves every cascade's texel grid where it
    was in the world: the same side, and world points at the same place within their texel
    (the grid may at most shift by whole texels)."""
    texels = 1024
    rng = np.random.default_rng(3)
    points = LO + rng.random((500, 3)) * (HI - LO)
    base = cascade_views(SUN, LO, HI, CAMERA, 1.0, 4, texels)
    texel = min(v.uniforms["light_half_extent"] for v in base) * 2 / texels
    moved_any = False
    for _k in range(20):
        step = rng.normal(size=3)
        step *= 0.01 * texel / np.linalg.norm(step)
        camera = lpv.Camera(
            position=CAMERA.position + step, target=CAMERA.target + step, fov=CAMERA.fov
        )
        moved = cascade_views(SUN, LO, HI, camera, 1.0, 4, texels)
        for a, b in zip(base, moved):
            assert a.uniforms["light_half_extent"] == b.uniforms["light_half_extent"]
            (ia, fa), (ib, fb) = _lattice(a, texels, points), _lattice(b, texels, points)
            np.testing.assert_allclose(fa, fb, atol=1e-4)
            moved_any |= not np.array_equal(ia, ib)
    # Without snapping, the same moves shift the grid: the check above can fail.
    fits = sc.cascade_fits(CAMERA, 1.0, LO, HI, SUN.direction, 4, texels)
    raw = sc.clip_to_box(sc.slice_corners(CAMERA, 1.0, 0.1, 1.0), CAMERA, 1.0, 0.1, 1.0, LO, HI)
    centre = (raw @ sc.light_basis(SUN.direction).T).mean(0)
    assert np.any(np.abs(centre / (2 * fits[0][1] / texels) % 1) > 1e-3)


def test_settings_and_flag_validate_the_cascade_count(capsys):
    assert lpv.Settings(shadow_cascades=0).shadow_cascades == 0
    for bad in (-1, 9, 2.5, True):
        with pytest.raises(InputError, match="shadow cascades|shadow_cascades"):
            lpv.Settings(shadow_cascades=bad)
    from lpv.cli import main

    assert main(["render", "cornell", "--shadow-cascades", "12", "-o", "/tmp/never.png"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "shadow cascades" in err[0]


def _pole_scene():
    """A 100 m square field under the sun with a pole 4 cm thick from 0.5 to 1 m above it,
    whose shadow falls on x = 0.2 .. 0.4 m (|z| < 2 cm); the camera looks down at it from
    1.5 m."""
    from lpv.scene.builtin import _Builder

    b = _Builder()
    m = b.material("field", (0.5, 0.5, 0.5))
    h = 50.0
    b.quad(m, [(-h, 0, -h), (h, 0, -h), (h, 0, h), (-h, 0, h)], (0, 1, 0))
    b.box(m, (-0.02, 0.5, -0.02), (0.02, 1.0, 0.02))
    sun = lpv.DirectionalLight(direction=(0.4, -1.0, 0.0), irradiance=(2.0, 2.0, 2.0))
    camera = lpv.Camera(position=(0.3, 1.5, 0.3), target=(0.3, 0.0, 0.0), fov=40.0)
    return lpv.Scene([b.mesh("field")], b.materials, [sun], camera, "pole")


@pytest.mark.parametrize("size", [128])
def test_cascades_resolve_a_small_occluder_one_map_loses(ctx, size):
    """One 1024^2 map over the 100 m field has 14 cm texels: the 4 cm pole's shadow is
    lost in the filter (the floor under it stays over half lit). With cascades fitted to
    the view its texels are millimetres: the shadow is black in the middle, its edge
    within a pixel, and the lit field is as bright as without the pole."""
    scene = _pole_scene()
    lit = 0.5 / np.pi * 2.0 / np.hypot(0.4, 1.0)  # albedo / pi * E cos
    shadows = {}
    for cascades in (0, 4):
        r = lpv.Renderer(
            lpv.Settings(
                width=size, height=size, gi="none", shadow_cascades=cascades, edge_aa=False
            ),
            ctx=ctx,
        )
        f = r.render(scene, aovs=("direct", "position"), image=False)
        pos, direct = f.aovs["position"], f.aovs["direct"][..., 0]
        on_floor = np.abs(pos[..., 1]) < 1e-3
        shade = on_floor & (np.abs(pos[..., 0] - 0.3) < 0.05) & (np.abs(pos[..., 2]) < 0.01)
        far = on_floor & (np.abs(pos[..., 2]) > 0.3)
        assert shade.sum() >= 8 and far.sum() > 1000
        np.testing.assert_allclose(direct[far], lit, rtol=1e-4)
        # Across the shadow along z at x = 0.3: pixels on the floor within 10 cm.
        row = on_floor & (np.abs(pos[..., 0] - 0.3) < 0.006) & (np.abs(pos[..., 2]) < 0.1)
        shadows[cascades] = (direct[shade].max() / lit, pos[row][:, 2], direct[row] / lit)
        r.release()
    assert shadows[0][0] > 0.5, "one map over the field should lose the pole's shadow"
    assert shadows[4][0] < 0.05
    # Across the shadow (its edges at z = +-2 cm; a pixel is about 9 mm of floor here): dark
    # within 1.5 cm of its middle, lit from 3 cm out.
    z, v = shadows[4][1], shadows[4][2]
    assert len(z) >= 20
    assert np.all(v[np.abs(z) < 0.015] < 0.05) and np.all(v[np.abs(z) > 0.03] > 0.95)
    assert shadows[0][2].min() > 0.5


@pytest.mark.parametrize("name", ["sunroom", "atrium"])
def test_every_visible_point_is_in_a_cascade(ctx, name):
    """Every surface point the camera sees (the G-buffer's positions) lies in some cascade's
    map with the direct pass's margin, and the nearest cascade holds a share of them: none
    falls through to the "outside every map: lit" case."""
    scene = lpv.load_scene(name)
    settings = lpv.Settings(width=96, height=54, gi="none")
    r = lpv.Renderer(settings, ctx=ctx)
    pos = r.render(scene, aovs=("position",), image=False).aovs["position"]
    r.release()
    points = pos[np.any(pos != 0, axis=-1)]
    assert len(points) > 0.5 * 96 * 54
    lo, hi = scene.bounds()
    views = cascade_views(
        scene.lights[0],
        lo,
        hi,
        scene.camera,
        96 / 54,
        settings.shadow_cascades,
        settings.shadow_map,
    )
    margin = 2 / settings.shadow_map
    held = np.array(
        [
            np.all(
                (_uv(v, points)[:, :2] >= margin) & (_uv(v, points)[:, :2] <= 1 - margin), axis=1
            )
            for v in views
        ]
    )
    assert np.all(held.any(axis=0))
    assert held[0].mean() > 0.05


def test_cascade_atlas_tiles_fit_the_largest_texture():
    from lpv.gpu.passes.shadow import cascade_tiles

    assert cascade_tiles(2, 1024, 16384) == (2, 1)
    assert cascade_tiles(4, 8192, 16384) == (2, 2)
    assert cascade_tiles(3, 8192, 16384) == (2, 2)
    with pytest.raises(InputError, match="do not fit"):
        cascade_tiles(8, 8192, 16384)


def _ledge_scene(edge_x: float):
    """A floor under a sun travelling along (0.5, -1, 0) and a slab 1 to 1.1 m above it whose
    shadow ends at x = edge_x; the camera looks straight down at that edge from 3 m."""
    from lpv.scene.builtin import _Builder

    b = _Builder()
    m = b.material("floor", (0.5, 0.5, 0.5))
    b.quad(m, [(-4, 0, -4), (4, 0, -4), (4, 0, 4), (-4, 0, 4)], (0, 1, 0))
    b.box(m, (-3.0, 1.0, -3.0), (edge_x - 0.55, 1.1, 3.0))
    sun = lpv.DirectionalLight(direction=(0.5, -1.0, 0.0), irradiance=(2.0, 2.0, 2.0))
    camera = lpv.Camera(position=(0.0, 3.0, 0.0), target=(0.0, 0.0, 0.0), up=(0, 0, -1), fov=15.0)
    return lpv.Scene([b.mesh("ledge")], b.materials, [sun], camera, "ledge")


def test_footprint_filter_integrates_the_shadow_over_each_pixel(ctx, monkeypatch):
    """With the shadow filtered over each pixel's footprint, a row of pixels across a
    straight shadow edge carries the lit length of that row (as the reference's box-filtered
    pixels do) wherever the edge falls within a pixel, to a tenth of a pixel; one point
    sample a pixel (the tent, whose texels here are 2.5x smaller than a pixel) misses it
    by up to the edge's offset from the pixel's centre. Measured: footprint within 0.06
    of a pixel, tent up to 0.30."""
    from lpv.gpu.passes import direct

    size = 64
    settings = lpv.Settings(width=size, height=size, gi="none", shadow_map=512)
    probe = lpv.Renderer(settings, ctx=ctx)
    pos = probe.render(_ledge_scene(-10.0), aovs=("position",), image=False).aovs["position"]
    probe.release()
    row = size // 2
    x = pos[row, :, 0].astype(np.float64)
    w = float(np.median(np.diff(x)))
    assert w > 0.005  # pixels run along +x
    lit = 0.5 / np.pi * 2.0 / np.hypot(0.5, 1.0)
    errors = {True: [], False: []}
    for frac in (0.1, 0.3, 0.7, 0.9):  # where the edge falls within pixel size / 2
        edge = x[size // 2] - 0.5 * w + frac * w
        expected = (x[-1] + w / 2 - edge) / w  # lit pixels' worth along the row
        for footprint in (True, False):
            monkeypatch.setattr(direct, "FOOTPRINT", footprint)
            r = lpv.Renderer(settings, ctx=ctx)
            f = r.render(_ledge_scene(edge), aovs=("direct",), image=False)
            errors[footprint].append(float(f.aovs["direct"][row, :, 0].sum() / lit) - expected)
            r.release()
    fp, tent = np.abs(errors[True]), np.abs(errors[False])
    assert fp.max() < 0.1 and tent.max() > 0.25, errors
    assert fp.mean() < 0.5 * tent.mean(), errors


def _grazing_scene(edge_x: float, wall_x: float | None = None):
    """The ledge's floor and slab (shadow edge at x = edge_x, slab over x < edge_x - 0.55),
    seen at a grazing angle from (0, 0.5, 0) looking along +x, down at (10, 0, 0); with
    `wall_x`, a wall 3 m high across the floor there, facing the camera."""
    from lpv.scene.builtin import _Builder

    b = _Builder()
    m = b.material("floor", (0.5, 0.5, 0.5))
    b.quad(m, [(-4, 0, -4), (40, 0, -4), (40, 0, 4), (-4, 0, 4)], (0, 1, 0))
    b.box(m, (-3.0, 1.0, -3.0), (edge_x - 0.55, 1.1, 3.0))
    if wall_x is not None:
        w = wall_x
        b.quad(m, [(w, 0, 4), (w, 0, -4), (w, 3, -4), (w, 3, 4)], (-1, 0, 0))
    sun = lpv.DirectionalLight(direction=(0.5, -1.0, 0.0), irradiance=(2.0, 2.0, 2.0))
    camera = lpv.Camera(position=(0.0, 0.5, 0.0), target=(10.0, 0.0, 0.0), fov=20.0)
    return lpv.Scene([b.mesh("grazing")], b.materials, [sun], camera, "grazing")


def _floor_x(camera, size: int, window_y: float) -> float:
    """Where the camera's ray through window row coordinate `window_y` (0 at the bottom)
    of the centre column meets the floor y = 0 (the column sees no z: it is along x)."""
    f = camera.forward
    right = np.cross(f, camera.up)
    up = np.cross(right / np.linalg.norm(right), f)
    d = f + (window_y / size * 2 - 1) * np.tan(np.radians(camera.fov) / 2) * up
    e = np.asarray(camera.position, np.float64)
    return float(e[0] - d[0] * e[1] / d[1])


def _grazing_row_errors(ctx, shares, wall_x=None) -> list[float]:
    """For each share, the centre pixels of window row 14 (the floor from 6.9 to 8.2 m away)
    with the shadow edge at that share of the row's height from its top: their direct
    light over the lit floor's, less the share (the reference's box-filtered pixel)."""
    size = 32
    settings = lpv.Settings(width=size, height=size, gi="none", shadow_map=2048)
    camera = _grazing_scene(0.0).camera
    row_y = 14
    x_lo, x_hi = _floor_x(camera, size, row_y), _floor_x(camera, size, row_y + 1)
    assert 6.0 < x_lo < x_hi < 10.0 and x_hi - x_lo > 1.0
    lit = 0.5 / np.pi * 2.0 / np.hypot(0.5, 1.0)
    row = size - 1 - row_y  # AOV rows run top to bottom
    column = slice(size // 2 - 2, size // 2 + 2)
    errors = []
    for share in shares:
        edge = _floor_x(camera, size, row_y + 1 - share)
        r = lpv.Renderer(settings, ctx=ctx)
        f = r.render(_grazing_scene(edge, wall_x), aovs=("direct", "position"), image=False)
        r.release()
        assert np.all(np.abs(f.aovs["position"][row, column, 1]) < 1e-4)  # on the floor
        if wall_x is not None:  # the row above sees the wall
            assert np.allclose(f.aovs["position"][row - 1, column, 0], wall_x, atol=1e-3)
        errors.append(float(f.aovs["direct"][row, column, 0].mean() / lit) - share)
    return errors


def test_footprint_filter_covers_grazing_pixels(ctx):
    """Seen at a grazing angle, a floor pixel's footprint (here some 85 texels) is far longer
    than the 12 texels the filter may take where the surface may end within the pixel
    (FOOTPRINT_TEXELS); on a floor that goes on past the pixel on both sides the filter
    covers all of it (direct.glsl `continues`), so the pixel that a straight shadow edge
    crosses is lit by the share of its height beyond the edge, as the reference's
    box-filtered pixel is. Measured: clamped (before) 0.1 to 0.3 off (mean 0.2), now 0.03
    to 0.1 (mean 0.06)."""
    errors = _grazing_row_errors(ctx, (0.1, 0.3, 0.7, 0.9))
    # Its 6 taps along the pixel step by 1/6, and the footprint is the tangent plane's
    # linear image of the pixel, not its projective one: within 0.12, mean 0.08.
    assert np.max(np.abs(errors)) < 0.12 and np.mean(np.abs(errors)) < 0.08, errors


def test_footprint_cut_short_at_a_wall_weighs_half_the_pixel(ctx):
    """The same row with a wall just beyond it (the row above sees the wall): its footprint
    reaches the whole half pixel towards the floor below but only 6 texels towards the wall,
    and that half still weighs half, so a shadow edge through the pixel's centre leaves it
    half lit (the floor reaches the pixel's top). Measured: 0.0 off; with the taps spread
    evenly over the uneven footprint 0.5 off (all of them on the shadowed half)."""
    (error,) = _grazing_row_errors(ctx, (0.5,), wall_x=8.4)
    assert abs(error) < 0.1, error


def test_random_cameras_see_nothing_outside_the_cascades():
    """For cameras inside and outside the box, looking anywhere, every point of the view
    frustum (up to the box's far side) that lies in the box is in some cascade's map with
    the direct pass's margin, for several cascade counts and suns."""
    rng = np.random.default_rng(11)
    for trial in range(12):
        eye = LO + (HI - LO) * rng.uniform(-1.0, 2.0, 3)
        target = LO + (HI - LO) * rng.uniform(0.0, 1.0, 3)
        camera = lpv.Camera(position=eye, target=target, fov=float(rng.uniform(20, 100)))
        sun = lpv.DirectionalLight(direction=rng.normal(size=3), irradiance=(1.0, 1.0, 1.0))
        count, aspect = int(rng.integers(1, 6)), float(rng.uniform(0.5, 2.5))
        views = cascade_views(sun, LO, HI, camera, aspect, count, 512)
        far = float(np.max((lpv.transforms.box_corners(LO, HI) - eye) @ camera.forward))
        if far <= 0:
            continue
        points = _slice_points(camera, aspect, far * 1e-3, far, LO, HI, n=20000, seed=trial)
        if len(points) == 0:
            continue
        margin = 2 / 512
        held = np.zeros(len(points), bool)
        for v in views:
            uv = _uv(v, points)
            held |= np.all((uv[:, :2] >= margin) & (uv[:, :2] <= 1 - margin), axis=1)
        assert held.all(), (trial, count, (~held).sum())


def test_footprint_stops_where_the_floor_meets_a_wall(ctx):
    """The floor in front of a wall is in the wall's shadow (the sun behind it) while the
    floor beyond it is lit. A floor pixel at the wall's foot (its centre 0.19 m before the
    wall) covers floor up to the wall only, so it is dark; its footprint's taps must stop
    where the floor's plane meets the wall's (direct.glsl `meets`), not run 6 texels on
    under the wall into the lit floor beyond. Measured at 32^2, the map 256^2: 0.009 of the
    lit floor's light (0.167 before the stop; atrium's gallery floor along its outer wall
    was lit so)."""
    wall_x = 7.7
    scene = _grazing_scene(-10.0, wall_x)
    scene.lights[0] = lpv.DirectionalLight(direction=(-1.0, -1.0, 0.0), irradiance=(2.0,) * 3)
    settings = lpv.Settings(width=32, height=32, gi="none", shadow_map=256, edge_aa=False)
    with lpv.Renderer(settings, ctx=ctx) as r:
        f = r.render(scene, aovs=("direct", "position"), image=False).aovs
    pos, direct = f["position"], f["direct"][..., 0]
    floor = np.abs(pos[..., 1]) < 1e-4
    wall = np.abs(pos[..., 0] - wall_x) < 1e-3
    foot = floor[1:] & wall[:-1]  # floor pixels whose upper neighbour sees the wall
    assert foot.sum() >= 8
    lit = 0.5 / np.pi * 2.0 / np.sqrt(2.0)  # the floor beyond the wall, cos 45 degrees
    assert np.max(direct[1:][foot]) < 0.05 * lit, direct[1:][foot] / lit
