"""The frame plan and the cascade schedule, built and checked in numpy without a GL context:
the schedule's split of the light's path against the numpy oracle (reference/), the plan's
cascades, RSM views and clip planes against the scenes they were planned for."""

import math

import moderngl
import numpy as np
import pytest

import lpv
from lpv import cascades, reference, transforms
from lpv.cascades import CascadeSchedule
from lpv.frame_plan import FramePlan
from lpv.gi import METHODS
from lpv.gpu.lights import follows_focus, light_views
from lpv.grid import Grid
from lpv.scene import BUILTIN
from lpv.scene.model import Camera

SETTINGS = lpv.Settings(width=64, height=48, grid=16)


@pytest.fixture
def no_gl(monkeypatch):
    """Any attempt to make a GL context fails the test."""

    def refuse(*args, **kwargs):
        raise AssertionError("the frame plan made a GL context")

    monkeypatch.setattr(moderngl, "create_context", refuse)
    monkeypatch.setattr(moderngl, "create_standalone_context", refuse)


def _plan(name, camera=None, **overrides):
    from dataclasses import replace

    scene = lpv.load_scene(name)
    settings = replace(SETTINGS, **overrides)
    method = METHODS[settings.gi]
    return scene, FramePlan.build(scene, camera or scene.camera, settings, method, 1.0)


def test_schedule_splits_the_path_between_nested_cascades():
    """The coarsest propagates all the steps, each nested one near_steps and takes its
    inflow from the next coarser; with more than one volume each keeps its light after
    far_from(near) steps apart; one volume nests in nothing and has no far light."""
    schedule = CascadeSchedule(32, 4)
    assert [st.steps for st in schedule.stretches] == [12, 12, 12, 32]
    assert [st.parent for st in schedule.stretches] == [1, 2, 3, None]
    assert {st.far_from for st in schedule.stretches} == {4} and schedule.nested == 12
    alone = CascadeSchedule(32, 1)
    assert alone.stretches[0].steps == 32 and alone.stretches[0].parent is None
    assert alone.far_from is None and alone.nested is None
    few = CascadeSchedule(5, 2)  # fewer steps than NEAR_STEPS: the nested one runs them all
    assert [st.steps for st in few.stretches] == [5, 5] and few.far_from == 1


def test_schedule_against_the_oracle_reaches_farther_without_gap():
    """Two nested 16^3 grids (cells 1 and 2) above a lit 6 x 6-cell patch, each propagated
    in numpy (reference.propagate) as the schedule says: its steps, the parent's light of
    its first far_from steps flowing in (reference.inflow_shell), and its far light; then
    looked up as shade.glsl does (reference.cascaded_irradiance). 8 and 10 cells up, where
    the fine grid's own light falls short (its 12 steps), the split gives 0.9 to 1.3 of the
    exact irradiance sum M/pi cos^2/d^2 dA (a far light after near / 2 steps left a gap
    there, after near / 4 it counted light twice: tests/test_reference.py)."""
    schedule = CascadeSchedule(16, 2)
    grids = [Grid((0.0, 0.0, 0.0), 1.0, 16), Grid((-8.0, -8.0, -8.0), 2.0, 16)]
    xs = np.arange(5, 11) + 0.5
    x, z = np.meshgrid(xs, xs, indexing="ij")
    points = np.stack([x.ravel(), np.full(x.size, 1.0), z.ravel()], 1)
    normals = np.tile([0.0, 1.0, 0.0], (len(points), 1))
    volumes, fars = [None, None], [None, None]
    for c in reversed(range(2)):
        stretch = schedule.stretch(c)
        injected = reference.inject(grids[c], points, normals, np.ones((len(points), 3)))
        inflow = None
        if stretch.parent is not None:
            p = stretch.parent
            inflow = reference.inflow_shell(volumes[p] - fars[p], grids[p], grids[c])
        acc, _ = reference.propagate(injected, stretch.steps, inflow=inflow)
        near, _ = reference.propagate(injected, stretch.far_from, inflow=inflow)
        volumes[c], fars[c] = acc, acc - near
    for height in (8, 10):
        p, n = np.array([[8.0, 1.0 + height, 8.0]]), np.array([[0.0, -1.0, 0.0]])
        d2 = (points[:, 0] - 8) ** 2 + height**2 + (points[:, 2] - 8) ** 2
        exact = (height**2 / d2**2).sum() / math.pi
        fine = reference.cascaded_irradiance(volumes[:1], grids[:1], p, n)[0, 0] / exact
        split = reference.cascaded_irradiance(volumes, grids, p, n, fars=fars)[0, 0] / exact
        assert fine < 0.9 and 0.9 < split < 1.3, (height, fine, split)


@pytest.mark.parametrize("name", sorted(BUILTIN))
@pytest.mark.parametrize("gi", ["lpv", "gathered", "none"])
def test_plans_of_the_builtin_scenes(no_gl, name, gi):
    """Without a GL context: the default cascades for the scene's camera, nested and
    scheduled; one RSM view per light view and cascade, laid out cascade by cascade, the
    coarsest's seeing the whole scene; clip planes around the scene."""
    scene, plan = _plan(name, gi=gi)
    lo, hi = plan.bounds
    beyond = METHODS[gi].beyond(lo, hi, scene.camera)
    count = cascades.default_count(lo, hi, scene.camera, beyond) if gi != "none" else 0
    assert len(plan.cascades) == count
    assert plan.schedule == CascadeSchedule(SETTINGS.steps, count)
    lights = len(plan.light_views)
    assert lights == sum(len(light_views(light, lo, hi)) for light in plan.scene.lights)
    for c, cascade in enumerate(plan.cascades):
        assert cascade.stretch == plan.schedule.stretch(c)
        assert cascade.grid.n == SETTINGS.grid
        if c > 0:  # nested: half the parent's cells, inside its parent
            child, parent = plan.cascades[c - 1].grid, cascade.grid
            assert child.cell_size == pytest.approx(parent.cell_size / 2)
            assert np.all(np.asarray(child.origin) >= np.asarray(parent.origin) - 1e-9)
        assert list(cascade.rsms) == list(range(c * lights, (c + 1) * lights))
        assert tuple(plan.rsm_views[i] for i in cascade.rsms) == cascade.rsm_views
        sizes = [plan.rsm_min_sizes[i] for i in cascade.rsms]
        assert sizes == [cascade.grid.cell_size if c > 0 else 0.0] * lights
    if count:
        assert plan.scene_rsms == plan.cascades[-1].rsms
    else:
        assert plan.rsm_views == plan.light_views and plan.rsm_min_sizes is None
    near, far = plan.clip
    distances = np.linalg.norm(transforms.box_corners(lo, hi) - scene.camera.position, axis=1)
    assert near > 0 and distances.max() < far < 1.1 * distances.max() and near < far * 1e-2


@pytest.mark.parametrize("name", ["atrium", "sunroom", "cornell", "lamp"])
def test_cascade_rsm_views_cover_their_cascades(no_gl, name):
    """A sun's RSM of a cascade covers the part of the cascade inside the scene (its box's
    corners project inside the view); a spot's or point light's views are the light's own
    objects in every cascade, so that the RSM pass draws them once."""
    _, plan = _plan(name, gi="lpv")
    lo, hi = plan.bounds
    assert len(plan.cascades) > 1
    own = {id(v) for v in plan.light_views}
    for cascade in plan.cascades:
        grid = cascade.grid
        g_lo = np.maximum(np.asarray(grid.origin), lo)
        g_hi = np.minimum(np.asarray(grid.origin) + grid.cell_size * grid.n, hi)
        corners = np.c_[transforms.box_corners(g_lo, g_hi), np.ones(8)]
        views = iter(cascade.rsm_views)
        for light in plan.scene.lights:
            if follows_focus(light):
                view = next(views)
                clip = corners @ np.asarray(view.view_proj, np.float64).T
                assert np.all(np.abs(clip[:, :2] / clip[:, 3:]) <= 1.0 + 1e-6)
                assert id(view) not in own
            else:
                for _ in light_views(light, lo, hi):
                    assert id(next(views)) in own


def test_one_fitted_volume_takes_the_light_views(no_gl):
    """cascades 0: one grid fitted to the scene, not the camera; its RSMs are the light
    views (whole scene), and it nests in nothing."""
    scene, plan = _plan("sunroom", gi="lpv", cascades=0)
    lo, hi = plan.bounds
    assert plan.grids == [Grid.fit(lo, hi, SETTINGS.grid)]
    assert plan.cascades[0].rsm_views == plan.light_views == plan.rsm_views
    assert plan.cascades[0].stretch.parent is None and plan.cascades[0].stretch.far_from is None
    moved = Camera(position=(0.5, 1.0, 0.5), target=(0.0, 0.5, -1.0))
    assert FramePlan.build(scene, moved, plan.settings, METHODS["lpv"], 1.0).grids == plan.grids


def test_lamps_follow_the_metered_exposure_when_it_is_automatic(no_gl):
    """sunroom's exposure is automatic: the lamps' culling radius (lamp_set.cutoff_range,
    proportional to sqrt(exposure)) is set by the last metered exposure passed in; a fixed
    exposure ignores it. The lamps leave the plan's scene (no shadow maps, no RSMs)."""
    from dataclasses import replace

    from lpv.scene.model import PointLight

    scene = lpv.load_scene("sunroom")
    lamps = [
        PointLight(position=(0.1 * i - 1.0, 1.5, 0.0), intensity=(10.0**-i,) * 3, shadows=False)
        for i in range(6)
    ]
    scene = replace(scene, lights=list(scene.lights) + lamps)
    method, s = METHODS["lpv"], SETTINGS

    def ranges(settings, metered):
        plan = FramePlan.build(scene, scene.camera, settings, method, metered)
        assert len(plan.lamps) == len(lamps) and len(plan.scene.lights) == 1
        return plan.exposure, plan.lamps.ranges

    auto, dim = ranges(s, 1e-2)
    _, bright = ranges(s, 1e2)
    assert auto is None
    np.testing.assert_allclose(bright / dim, 100.0)
    fixed = replace(s, exposure=1.0)
    assert ranges(fixed, 1e-2)[0] == 1.0
    np.testing.assert_array_equal(ranges(fixed, 1e-2)[1], ranges(fixed, 1e2)[1])
