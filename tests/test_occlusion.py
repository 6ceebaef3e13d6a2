"""Geometry volume, fuzzy occlusion and damping, end to end on scenes built for them."""

import numpy as np
import pytest

import lpv
from lpv.compare import metrics
from lpv.scene.builtin import _Builder


def _region_indirect(make_renderer, scene, **changes):
    renderer = make_renderer(**{"gi": "lpv", **changes})  # the propagation's
    f = renderer.render(scene, aovs=("indirect", "position"), image=False)
    return metrics.region_means(
        f.aovs["indirect"], metrics.region_masks(f.aovs["position"], scene.regions)
    )


def test_occlusion_keeps_light_out_of_the_dark_room(make_renderer):
    """Mean indirect in the dark room over that in the lit room, occlusion off over on.
    Measured at 128^2: 9.5x (the issue asks for 5x); the dark room alone gets 31x less.
    A wall across a face stops all light that crosses it (reference/geometry.py
    face_blocking); weighing the wall by |n.w| alone, as the paper's A |n.w| / h^2 does,
    let a sixteenth of a side face's light through. With the 2-band (direction-free)
    blocking potential alone a wall across a cell stopped at most half of the light: 3.8x.
    What the dark room still gets comes mostly round the front end of the shared wall
    (both rooms are open at the front): its light falls off away from the front as well as
    away from the wall, and a coarser cascade, whose light turns corners within larger
    cells, brings more (47x less than without occlusion with one volume fitted to the
    scene and the propagation of wavefronts, benchmarks/README.md, "Leak"). The path
    tracer's dark room gets no 1-bounce light."""
    scene = lpv.load_scene("leak")
    free = _region_indirect(make_renderer, scene, occlusion=False)
    occluded = _region_indirect(make_renderer, scene, occlusion=True)
    ratio_free = free["dark_room"] / free["lit_room"]
    ratio_occluded = occluded["dark_room"] / occluded["lit_room"]
    assert ratio_occluded < ratio_free / 5.0, (ratio_free, ratio_occluded)
    assert occluded["dark_room"] < free["dark_room"] / 25.0


def _lit_plane():
    b = _Builder()
    m = b.material("plane", (0.5, 0.5, 0.5))
    b.quad(m, [(-1, 0, -1), (1, 0, -1), (1, 0, 1), (-1, 0, 1)], (0, 1, 0))
    # A black speck far away, so that the grid reaches well beyond the plane.
    b.quad(
        b.material("speck", (0, 0, 0)),
        [(-2, 2, -2), (-1.9, 2, -2), (-1.9, 2, -1.9), (-2, 2, -1.9)],
        (0, -1, 0),
    )
    sun = lpv.DirectionalLight(direction=(0, -1, 0), irradiance=(1, 1, 1))
    cam = lpv.Camera(position=(0, 3, 0.01), target=(0, 0, 0), fov=50)
    return lpv.Scene([b.mesh("plane")], b.materials, [sun], cam, "plane")


def test_a_lit_plane_gets_no_light_from_itself(make_renderer):
    """A single lit plane in free space gets no light from itself. Measured at the plane's
    centre, indirect over direct: 0.0002 with occlusion, 0.016 without (32 steps), under
    an 8-bit step of its direct light with occlusion (1/255). The propagation steps the sum
    of the light so far, whose clamp cancels what the light that went up from the plane
    would send back down (reference.propagate); stepping each wavefront from the last, the
    plane got 0.061 of its direct light from itself (0.184 without occlusion): some steps
    on, a wavefront's light beside the plane travels nearly level, which the 2-band basis
    reads as nearly isotropic, so that the clamp sent a part of it down onto the plane."""
    scene = _lit_plane()
    ratios = {}
    for occlusion in (False, True):
        f = make_renderer(occlusion=occlusion).render(
            scene, aovs=("direct", "indirect"), image=False
        )
        c = slice(48, 80)
        ratios[occlusion] = f.aovs["indirect"][c, c].mean() / f.aovs["direct"][c, c].mean()
    assert ratios[True] < 1 / 255 and ratios[False] < 0.03, ratios


def test_damping_attenuates_light_from_behind(ctx):
    """A lit plane seen from below: its underside gets light only from behind (through it).
    Damping must cut it where the plain lookup does not (measured 0.035 -> 0.0028;
    propagating wavefronts, each step from the last, 0.037 -> 0.0036; with cosine-lobe
    re-emission, propagate.glsl, 0.131 -> 0.052)."""
    scene = _lit_plane()
    scene.camera = lpv.Camera(position=(0, -3, 0.01), target=(0, 0, 0), fov=50)
    out = {}
    for damping in (False, True):
        r = lpv.Renderer(
            lpv.Settings(width=64, height=64, occlusion=False, damping=damping, gi="lpv"),
            ctx=ctx,
        )
        f = r.render(scene, aovs=("indirect",), image=False)
        out[damping] = f.aovs["indirect"][24:40, 24:40].mean()
        r.release()
    assert out[False] > 0
    assert out[True] < 0.5 * out[False], out


def test_switches_reach_the_renderer(make_renderer):
    scene = lpv.load_scene("cornell")
    frames = {}
    for occlusion, damping in ((True, True), (False, True), (True, False)):
        renderer = make_renderer(occlusion=occlusion, damping=damping)
        frames[(occlusion, damping)] = renderer.render(scene, aovs=("indirect",), image=False)
    assert "geometry" in frames[(True, True)].timings
    assert "geometry" not in frames[(False, True)].timings
    a, b, c = (frames[k].aovs["indirect"] for k in ((True, True), (False, True), (True, False)))
    assert np.abs(a - b).max() > 0 and np.abs(a - c).max() > 0


def test_each_bounce_adds_light(make_renderer):
    """The reflected light only adds to the volume; the lookup's damping (a ratio of two
    lookups) is the one step that is not monotonic in it, so the pixel-wise check is without
    damping. Measured at 128^2: the mean indirect radiance grows 1.39x from 1 to 2 bounces
    (1.40x without damping) and 1.14x from 2 to 3, and without damping it nowhere shrinks
    (with it 2 pixels of 16384 are up to 0.7% darker at 2 bounces). When the reflected light
    went into the same volume, every order of reflection was in at 2 bounces: 1.9x, and 3
    rendered as 2."""
    scene = lpv.load_scene("cornell")
    images = {}
    for damping in (True, False):
        for bounces in (1, 2, 3):
            renderer = make_renderer(bounces=bounces, damping=damping, gi="lpv")
            frame = renderer.render(scene, aovs=("indirect",), image=False)
            images[damping, bounces] = frame.aovs["indirect"]
    assert all(np.all(np.isfinite(i)) for i in images.values())
    # (At 64^2 the 2-bounce path tracer's mean is 4.9x the 1-bounce LPV's.)
    assert images[True, 2].mean() > 1.25 * images[True, 1].mean()
    assert images[True, 3].mean() > 1.05 * images[True, 2].mean()
    assert np.all(images[False, 2] >= images[False, 1] - 1e-6)
    assert np.all(images[False, 3] >= images[False, 2] - 1e-6)


def test_bounces_need_occlusion():
    with pytest.raises(lpv.InputError, match="occlusion"):
        lpv.Settings(bounces=2, occlusion=False)
    with pytest.raises(lpv.InputError):
        lpv.Settings(bounces=0)


def _leak_rooms(renderer, camera: str | None = None) -> dict:
    """The mean indirect light of each of `leak`'s regions (dark_room, lit_room), seen from
    its camera `camera` (None: the scene's)."""
    scene = lpv.load_scene("leak")
    view = scene.cameras[camera] if camera else None
    f = renderer.render(scene, view, aovs=("indirect", "position"), image=False)
    return metrics.region_means(
        f.aovs["indirect"], metrics.region_masks(f.aovs["position"], scene.regions)
    )


def test_gathered_volume_keeps_most_light_out_of_the_dark_room(make_renderer):
    """--gi gathered (the default): mean indirect in the dark room over that in the lit
    room, measured at 128^2: 0.144 with 3 SH bands, 0.154 with 2 (0.204 before the gather's
    visibility reached into its records' spheres and left out their own planes; the
    propagation 0.032). The path
    tracer's dark room gets no 1-bounce light; the issue's target, 0.01, is not met: what
    is left comes mostly through records whose sphere holds the wall, and exact visibility
    from the cell centres, which meets it, is no good elsewhere (docs/gathered_volume.md,
    "The leak through thin walls")."""
    means = _leak_rooms(make_renderer(gi="gathered"))
    assert means["dark_room"] / means["lit_room"] < 0.18, means


@pytest.mark.parametrize("camera, bound", [(None, 0.15), ("dark_room", 0.18)])
def test_visible_lookup_keeps_the_dark_room_as_dark(make_renderer, monkeypatch, camera, bound):
    """--gi gathered with the visibility-aware lookup (gi/gathering.py VISIBLE_LOOKUP, off
    by default): the dark room's mean indirect light over the lit room's, measured at
    128^2: 0.143 from the scene's camera, 0.174 from dark_room (trilinear: 0.144, 0.177).
    The lookup cannot take out what the gather left in the dark room's own cells, which is
    most of it (docs/gathered_volume.md, "The leak through thin walls")."""
    monkeypatch.setattr(lpv.gi.gathering, "VISIBLE_LOOKUP", True)
    means = _leak_rooms(make_renderer(gi="gathered"), camera)
    assert means["dark_room"] / means["lit_room"] < bound, means


@pytest.mark.parametrize("camera, bound", [(None, 0.012), ("dark_room", 0.016)])
def test_visibility_by_planes_keeps_the_light_out_of_the_dark_room(
    make_renderer, monkeypatch, camera, bound
):
    """--gi gathered with the gather's visibility by planes (reference/gather.py VIS_PLANES,
    off by default): the dark room's mean indirect light over the lit room's, measured at
    128^2: 0.0085 from the scene's camera, 0.0120 from dark_room (by samples: 0.144, 0.177;
    the issue's target 0.01). What is left is mostly the lookup of dark-room pixels beside
    the wall reading cells across it (with VISIBLE_LOOKUP too: 0.0081, 0.0089)."""
    monkeypatch.setattr(lpv.reference.gather, "VIS_PLANES", True)
    means = _leak_rooms(make_renderer(gi="gathered"), camera)
    assert means["dark_room"] / means["lit_room"] < bound, means
