"""Placement of the cascades: nesting, snapping, the default count."""

import numpy as np
import pytest

from lpv import cascades
from lpv.scene.model import Camera

LO, HI = np.array([-20.0, 0.0, -12.5]), np.array([20.0, 16.0, 12.5])  # a courtyard
N = 32


def _camera(offset=(0.0, 0.0, 0.0)):
    eye = np.array([1.0, 2.0, 3.0]) + np.asarray(offset)
    return Camera(position=eye, target=eye + np.array([1.0, -0.2, 0.4]))


def _origins(camera, snap=True):
    return np.array([g.origin for g in cascades.place(LO, HI, camera, N, 3, snap=snap)])


def _fraction_at_half_cell():
    """A camera shift that puts the finest cascade's unsnapped origin half-way in a cell."""
    fine = cascades.place(LO, HI, _camera(), N, 3, snap=False)[0]
    h = fine.cell_size
    frac = np.asarray(fine.origin) / h - np.floor(np.asarray(fine.origin) / h)
    return (0.5 - frac) * h


def test_cascades_halve_and_nest():
    grids = cascades.place(LO, HI, _camera(), N, 3)
    sizes = [g.cell_size * g.n for g in grids]
    assert sizes[1] == pytest.approx(2 * sizes[0]) and sizes[2] == pytest.approx(2 * sizes[1])
    for child, parent in zip(grids, grids[1:]):
        # Snapped origins are whole multiples of the cell, so nested cells lie in parent cells.
        lo_child = np.asarray(child.origin) / parent.cell_size
        assert np.allclose(lo_child * 2, np.round(lo_child * 2), atol=1e-9)
        assert np.all(np.asarray(child.origin) >= np.asarray(parent.origin) - 1e-9)
    # The coarsest covers the whole scene.
    assert np.all(np.asarray(grids[2].origin) <= LO) and np.all(
        np.asarray(grids[2].origin) + sizes[2] >= HI
    )


def test_snapping_keeps_grids_still_under_sub_cell_moves():
    base = _fraction_at_half_cell()
    h_fine = cascades.place(LO, HI, _camera(), N, 3)[0].cell_size
    start = _origins(_camera(base))
    direction = np.array([1.0, 0.0, 0.0])
    still = _origins(_camera(base + 0.3 * h_fine * direction))
    np.testing.assert_array_equal(still[0], start[0])  # 0.3 of a fine cell: no move
    moved = _origins(_camera(base + 1.2 * h_fine * direction))
    grids = cascades.place(LO, HI, _camera(), N, 3)
    # The finest moves by exactly one of its cells; the coarser ones (cells 2x and 4x as
    # large) by whole cells of their own.
    assert np.allclose(moved[0] - start[0], [h_fine, 0.0, 0.0])
    for c in (1, 2):
        shift = (moved[c] - start[c]) / grids[c].cell_size
        assert np.allclose(shift, np.round(shift))


def test_unsnapped_grids_follow_the_camera_by_fractions():
    base = _fraction_at_half_cell()
    h_fine = cascades.place(LO, HI, _camera(), N, 3)[0].cell_size
    a = _origins(_camera(base), snap=False)
    b = _origins(_camera(base + 0.3 * h_fine * np.array([1.0, 0.0, 0.0])), snap=False)
    assert b[0][0] - a[0][0] == pytest.approx(0.3 * h_fine)


def test_cascades_stay_within_a_cell_of_the_scene():
    """Along each axis a cascade either lies within a cell (plus one of snapping) of the
    scene or, larger than the scene there, is centred on it."""
    outside = Camera(position=(60.0, 8.0, 0.0), target=(70.0, 8.0, 0.0))  # looking away
    for g in cascades.place(LO, HI, outside, N, 3):
        lo, size = np.asarray(g.origin), g.cell_size * g.n
        hi = lo + size
        larger = size >= HI - LO
        within = (lo >= LO - 2 * g.cell_size - 1e-9) & (hi <= HI + 2 * g.cell_size + 1e-9)
        centred = np.abs((lo + hi) / 2 - (LO + HI) / 2) <= g.cell_size + 1e-9
        assert np.all(np.where(larger, centred, within))


def test_gathered_volume_needs_no_cascade_beyond_a_scene_seen_from_outside():
    """The gathered volume has no reach to extend: a camera outside the scene gets the one
    grid that covers it (the propagation's second, twice the scene's size, is left out);
    inside, the cascades are the propagation's."""
    from lpv.gi import METHODS
    from lpv.settings import Settings

    outside = Camera(position=(0, 8, 40), target=(0, 8, 0))
    settings = Settings()
    for camera, count, propagated in ((outside, 1, 2), (_camera(), 4, 4)):
        lpv_grids = METHODS["lpv"].place(LO, HI, camera, settings)
        gathered = METHODS["gathered"].place(LO, HI, camera, settings)
        assert (len(gathered), len(lpv_grids)) == (count, propagated)
        assert gathered == lpv_grids[:count]  # the same grids, less the one beyond


def test_default_count_follows_the_camera():
    """Inside the scene three cascades nest around the camera, outside one covers the scene;
    then one more, twice the scene's size, for reach (cascades.BEYOND)."""
    outside = Camera(position=(0, 8, 40), target=(0, 8, 0))
    assert cascades.default_count(LO, HI, _camera()) == 4
    assert cascades.default_count(LO, HI, outside) == 2
    assert len(cascades.place(LO, HI, _camera(), N, 0)) == 1
    scene = float(np.max(np.asarray(HI) - np.asarray(LO)))
    for camera in (_camera(), outside):
        grids = cascades.place(LO, HI, camera, N, cascades.default_count(LO, HI, camera))
        sides = [g.cell_size * g.n for g in grids]
        # The coarsest spans twice the scene and its spare cells, centred on the scene;
        # the next one the scene itself.
        assert sides[-1] == pytest.approx(2 * scene * N / (N - 2 * cascades.SPARE_CELLS))
        assert sides[-2] == pytest.approx(sides[-1] / 2)
        centre = np.asarray(grids[-1].origin) + sides[-1] / 2
        assert np.all(np.abs(centre - (np.asarray(LO) + np.asarray(HI)) / 2) <= grids[-1].cell_size)
