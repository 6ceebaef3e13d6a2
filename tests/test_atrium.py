"""The large scene: cascades reach what the finest grid does not, blend without a seam,
and stay steady under a sub-cell camera path (with the geometry volume from the RSMs)."""

from dataclasses import replace

import numpy as np
import pytest

import lpv
from lpv import reference
from lpv.tooling.stability import camera_path, flicker


@pytest.fixture(scope="module")
def atrium():
    return lpv.load_scene("atrium")


@pytest.fixture(scope="module")
def frame(ctx, atrium):
    r = lpv.Renderer(lpv.Settings(width=320, height=180), ctx=ctx)
    yield r.render(atrium, aovs=("indirect", "direct", "position", "normal"))
    r.release()


def test_atrium_is_a_large_textured_scene(atrium):
    lo, hi = atrium.bounds()
    np.testing.assert_allclose(hi - lo, [40.0, 16.0, 25.0], atol=0.01)
    assert sum(m.triangle_count for m in atrium.meshes) > 2000
    assert any(m.texture is not None for m in atrium.materials)
    banner = next(m for m in atrium.materials if m.name == "banner")
    assert banner.opacity is not None and 0.05 < float(np.mean(banner.opacity < 0.5)) < 0.5
    assert {"gallery", "courtyard", "upper"} <= set(atrium.cameras)


def test_distant_parts_outside_the_finest_grid_receive_indirect_light(frame, atrium):
    assert len(frame.grids) == 4  # the camera is inside the courtyard's bounds: 3 + 1 beyond
    pos, ind = frame.aovs["position"], frame.aovs["indirect"].mean(axis=-1)
    seen = np.linalg.norm(frame.aovs["normal"], axis=-1) > 0.5
    weight = reference.cascades.weight(frame.grids[0], pos.reshape(-1, 3)).reshape(seen.shape)
    outside = seen & (weight == 0)
    assert outside.mean() > 0.2  # a good part of the view lies beyond the finest grid
    assert ind[outside].mean() > 0.0
    # The gallery the camera stands in is in the shade: what lights it there is indirect.
    lit = seen & (frame.aovs["direct"].mean(axis=-1) == 0)
    assert ind[outside & lit].mean() > 0.002  # measured 0.0181 at 320x180 (47% of pixels outside)


def test_no_seam_where_the_finest_cascade_ends_on_a_straight_wall(frame):
    """Indirect light on the gallery's back wall (z = -12.5, 0.5 to 3 m high) in 0.5 m
    bins along x: the two bins on either side of the finest cascade's border differ by
    6% (measured), as neighbouring bins elsewhere on the wall do (up to 7% within 6 m of
    it; 12% and 11% propagating wavefronts, each step from the last, 6% before each face's
    light went on as a beam); a seam would show as a step."""
    pos, ind = frame.aovs["position"].reshape(-1, 3), frame.aovs["indirect"].mean(-1).reshape(-1)
    wall = (np.abs(pos[:, 2] + 12.5) < 0.01) & (pos[:, 1] > 0.5) & (pos[:, 1] < 3.0)
    fine = frame.grids[0]
    border = fine.origin[0] + fine.cell_size * fine.n
    x, v = pos[wall, 0], ind[wall]
    assert x.min() < border - 1.0 < border + 1.0 < x.max()  # the wall crosses the border
    inside = v[(x >= border - 0.5) & (x < border)].mean()
    beyond = v[(x >= border) & (x < border + 0.5)].mean()
    assert abs(beyond / inside - 1) < 0.25


@pytest.mark.slow  # 4-7 s: make test-fast leaves it out
def test_snapped_cascades_are_steadier_than_unsnapped_ones(ctx, atrium):
    """The sub-cell camera path of `lpv bench --stability` from the courtyard, sideways (the
    grids follow it there; from the gallery they are held at the scene's side), with the
    default geometry volume: RSM and camera surfels. Before camera surfels were splatted
    trilinearly the snapped path flickered more than the unsnapped one (0.135 vs 0.036 at
    320x180): each surfel jumped between cells as the camera moved."""
    settings = lpv.Settings(width=160, height=90, iterations=16, gi="lpv")
    path, direction = camera_path(atrium, settings, 8, 0.1, atrium.cameras["courtyard"])
    assert direction == "sideways"
    r = lpv.Renderer(settings, ctx=ctx)
    snapped = flicker(r, atrium, path)
    r.settings = replace(settings, snap=False)
    unsnapped = flicker(r, atrium, path)
    r.release()
    assert snapped < 0.045  # measured 0.032
    assert snapped < 0.9 * unsnapped  # measured 0.032 vs 0.039
