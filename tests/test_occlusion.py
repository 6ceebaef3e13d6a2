"""Geometry volume, fuzzy occlusion and damping, end to end on scenes built for them."""
from dataclasses import replace

import numpy as np
import pytest

import lpv
from lpv.compare import metrics
from lpv.scene.builtin import _Builder


def _region_indirect(renderer, scene, **changes):
    base = renderer.settings
    renderer.settings = replace(base, **changes)
    try:
        f = renderer.render(scene, aovs=("indirect", "position"), image=False)
    finally:
        renderer.settings = base
    return metrics.region_means(f.aovs["indirect"], metrics.region_masks(f.aovs["position"], scene.regions))


def test_occlusion_keeps_light_out_of_the_dark_room(renderer):
    """Mean indirect in the dark room over that in the lit room, occlusion off over on.
    Measured at 128^2: 13.6x (the issue asks for 5x); the dark room alone gets 47x less.
    A wall across a face stops all light that crosses it (reference/geometry.py
    face_blocking); weighing the wall by |n.w| alone, as the paper's A |n.w| / h^2 does,
    let a sixteenth of a side face's light through: 10.2x and 34x (10.2x and 39x with each
    face's light re-emitted as a cosine lobe, 13.6x and 77x about the face normals,
    propagate.glsl: light that keeps its direction meets the walls more often). With the
    2-band (direction-free) blocking potential alone a wall across a cell stopped at most
    half of the light: 3.8x. The path tracer's dark room gets no 1-bounce light."""
    scene = lpv.load_scene("leak")
    free = _region_indirect(renderer, scene, occlusion=False)
    occluded = _region_indirect(renderer, scene, occlusion=True)
    ratio_free = free["dark_room"] / free["lit_room"]
    ratio_occluded = occluded["dark_room"] / occluded["lit_room"]
    assert ratio_occluded < ratio_free / 5.0, (ratio_free, ratio_occluded)
    assert occluded["dark_room"] < free["dark_room"] / 40.0


def _lit_plane():
    b = _Builder()
    m = b.material("plane", (0.5, 0.5, 0.5))
    b.quad(m, [(-1, 0, -1), (1, 0, -1), (1, 0, 1), (-1, 0, 1)], (0, 1, 0))
    # A black speck far away, so that the grid reaches well beyond the plane.
    b.quad(b.material("speck", (0, 0, 0)), [(-2, 2, -2), (-1.9, 2, -2), (-1.9, 2, -1.9), (-2, 2, -1.9)],
           (0, -1, 0))
    sun = lpv.DirectionalLight(direction=(0, -1, 0), irradiance=(1, 1, 1))
    cam = lpv.Camera(position=(0, 3, 0.01), target=(0, 0, 0), fov=50)
    return lpv.Scene([b.mesh("plane")], b.materials, [sun], cam, "plane")


def test_a_lit_plane_lights_itself_less_with_occlusion(renderer):
    """A single lit plane in free space gets no light from itself in reality. The LPV's
    sideways-travelling light above it still reaches it through band 0; measured at the
    plane's centre, indirect over direct: 0.184 without occlusion, 0.061 with it (32 steps).
    With each face's light re-emitted as a cosine lobe (propagate.glsl) 0.337 and 0.095;
    with the paper's lobes about the face normals 0.494 and 0.091; before the first step
    read the VPLs' lobes (FIRST) 0.645 and 0.110 (0.129 with the 2-band blocking potential
    alone, 0.162 with bands 0 and 2 alone, see geometry_volume.glsl). Not zero: through the
    2-band basis the light above the plane, which travels up and sideways, reads as some
    light travelling down-and-sideways too (for the exact field there a + b.w is positive
    to 132 degrees from b), which a few steps later reaches the plane from the front
    (README, known limits)."""
    scene = _lit_plane()
    base, ratios = renderer.settings, {}
    for occlusion in (False, True):
        renderer.settings = replace(base, occlusion=occlusion)
        f = renderer.render(scene, aovs=("direct", "indirect"), image=False)
        c = slice(48, 80)
        ratios[occlusion] = f.aovs["indirect"][c, c].mean() / f.aovs["direct"][c, c].mean()
    renderer.settings = base
    assert ratios[True] < 0.08 and ratios[True] < ratios[False] / 2.5, ratios


def test_damping_attenuates_light_from_behind(ctx):
    """A lit plane seen from below: its underside gets light only from behind (through it).
    Damping must cut it where the plain lookup does not (measured 0.037 -> 0.0036; with
    cosine-lobe re-emission, propagate.glsl, 0.131 -> 0.052)."""
    scene = _lit_plane()
    scene.camera = lpv.Camera(position=(0, -3, 0.01), target=(0, 0, 0), fov=50)
    out = {}
    for damping in (False, True):
        r = lpv.Renderer(lpv.Settings(width=64, height=64, occlusion=False, damping=damping), ctx=ctx)
        f = r.render(scene, aovs=("indirect",), image=False)
        out[damping] = f.aovs["indirect"][24:40, 24:40].mean()
        r.release()
    assert out[False] > 0
    assert out[True] < 0.5 * out[False], out


def test_switches_reach_the_renderer(renderer):
    scene = lpv.load_scene("cornell")
    base = renderer.settings
    frames = {}
    for occlusion, damping in ((True, True), (False, True), (True, False)):
        renderer.settings = replace(base, occlusion=occlusion, damping=damping)
        frames[(occlusion, damping)] = renderer.render(scene, aovs=("indirect",), image=False)
    renderer.settings = base
    assert "geometry" in frames[(True, True)].timings
    assert "geometry" not in frames[(False, True)].timings
    a, b, c = (frames[k].aovs["indirect"] for k in ((True, True), (False, True), (True, False)))
    assert np.abs(a - b).max() > 0 and np.abs(a - c).max() > 0


def test_second_bounce_adds_light(renderer):
    """The reflected light only adds to the volume; the lookup's damping (a ratio of two
    lookups) is the one step that is not monotonic in it, so the pixel-wise check is without
    damping. Measured at 128^2: the mean indirect radiance grows 1.9x with damping and
    without (2.8x with cosine-lobe re-emission, which piled more light by the lit floor),
    and without damping it nowhere shrinks; with it one pixel of 16384 is 9% darker."""
    scene = lpv.load_scene("cornell")
    base = renderer.settings
    images = {}
    for damping in (True, False):
        for bounces in (1, 2):
            renderer.settings = replace(base, bounces=bounces, damping=damping)
            images[damping, bounces] = renderer.render(scene, aovs=("indirect",), image=False).aovs["indirect"]
    renderer.settings = base
    assert all(np.all(np.isfinite(i)) for i in images.values())
    # (At 64^2 the 2-bounce path tracer's mean is 4.9x the 1-bounce LPV's.)
    assert images[True, 2].mean() > 1.5 * images[True, 1].mean()
    assert np.all(images[False, 2] >= images[False, 1] - 1e-6)


def test_bounces_need_occlusion():
    with pytest.raises(lpv.InputError, match="occlusion"):
        lpv.Settings(bounces=2, occlusion=False)
    with pytest.raises(lpv.InputError):
        lpv.Settings(bounces=0)
