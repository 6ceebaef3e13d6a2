"""The world-matched stability metric of `lpv bench --stability`: light compared at the same
surface points as the camera moves (lpv/tooling/stability.py)."""

import lpv
from lpv.tooling.stability import world_matched


def test_a_still_camera_changes_nothing_and_matches_the_visible_surfaces(ctx):
    scene = lpv.load_scene("cornell")
    with lpv.Renderer(lpv.Settings(width=64, height=64, grid=16), ctx=ctx) as r:
        out = world_matched(r, scene, frames=2, step_m=0.0)
    assert out["change"] < 1e-5  # the same frame, reprojected onto its own pixel centres
    assert out["matched"] > 0.7  # the box fills the view; edges and corners are left out (0.79)


def test_light_fixed_in_the_world_is_matched_as_the_camera_moves(ctx):
    """The per-pixel RSM gather depends on the surface point alone (cornell's spot RSM does
    not move with the camera): what the metric reports for it is its matching error, which
    must be far below the 0.5% a frame the volumes are held to (measured 0.056% at 256^2)."""
    scene = lpv.load_scene("cornell")
    settings = lpv.Settings(width=128, height=128, gi="rsm-gather", gather_vpls=16)
    with lpv.Renderer(settings, ctx=ctx) as r:
        out = world_matched(r, scene, frames=3)
    assert 0.0 < out["change"] < 0.002


def test_the_gathered_volume_is_steady_at_the_same_surface_points(ctx):
    """Issue target: <= 0.5% a frame at 3 cm a frame. Measured at 256^2 (6 frames), with the
    geometry volume from the scene's triangles: gathered 0.033% on cornell, 0.012% on
    sunroom (from the RSMs' and the camera's surfels 0.39% and 0.051%: what the camera sees
    moved with it); the propagation 0.79% and 1.9%. Here (128^2, 4 frames) 0.146% (surfels
    0.448%); the bound is 13% over it. It was 0.106% while the damping read a second lookup
    0.2 cells out (the slope that replaced it jumps on the planes through cell centres:
    0.129%), and cornell had a second cascade (docs/shading.md; 256^2: 0.036%, 0.046%,
    0.049%)."""
    scene = lpv.load_scene("cornell")
    with lpv.Renderer(lpv.Settings(width=128, height=128), ctx=ctx) as r:
        out = world_matched(r, scene, frames=4)
    assert out["change"] < 0.00165
