"""The gathered volume's visibility-aware lookup (shade.glsl VISIBLE_LOOKUP) against its
oracle (reference/lookup.py visible_sample()), in both of its transmittance models."""

import numpy as np
import pytest

import lpv
from lpv.gpu.passes import shade
from lpv.grid import Grid
from lpv.reference.lookup import irradiance, transmittance


@pytest.mark.parametrize("planes, own", [(0, False), (1, False), (0, True)])
def test_visible_lookup_matches_oracle(gathered_lookup, monkeypatch, planes, own):
    """leak (two rooms, a thin wall between) with one gathered 3-band volume and its
    geometry volume: the indirect AOV is albedo/pi times the oracle's damped irradiance,
    each of the 8 cells weighed by its transmittance to the lookup point and damped by the
    trilinear lookup's factor; own: the surface's own plane's occluders counted too."""
    monkeypatch.setitem(shade.LOOKUP, "LOOKUP_PLANES", planes)
    monkeypatch.setitem(shade.LOOKUP, "LOOKUP_OWN", "true" if own else "false")
    monkeypatch.setattr(lpv.gi.gathering, "VISIBLE_LOOKUP", True)
    frame, cascade, volume, axes, valid, points, n = gathered_lookup("leak")
    grid = cascade["grid"]
    e = irradiance(volume, grid, points, n, True, axes, bool(planes), own)
    expected = frame.aovs["albedo"][valid] / np.pi * e
    got = frame.aovs["indirect"][valid]
    plain = frame.aovs["albedo"][valid] / np.pi * irradiance(volume, grid, points, n, True)

    def near(x, y):
        return np.isclose(x, y, rtol=0.03, atol=0.01 * expected.max()).all(-1)

    # The GPU's lookup is the oracle's, within the 8-bit filter weights (as the trilinear
    # lookup's test) on all but a few pixels whose segment grazes a plane, and so are the
    # pixels where the lookup differs from the trilinear one (else this could not fail).
    changed, close = ~near(plain, expected), near(got, expected)
    assert changed.mean() > 0.005, changed.mean()
    assert close.mean() > 0.99 and close[changed].mean() > 0.95, (
        close.mean(),
        close[changed].mean(),
    )
    assert np.abs(got - expected).mean() < 0.01 * expected.mean()


def test_a_wall_between_a_cell_and_the_point_blocks_it():
    """A wall of full coverage in the geometry plane x = 2 (cells 1.5 and 2.5 either side):
    planes blocks all of the cell across it and none of the cell on the point's side, and
    the samples along the segment block the first more than the second (measured 0.40
    and 0.88 through: the texture's trilinear profile spreads the wall over two cells)."""
    grid = Grid((0.0, 0.0, 0.0), 1.0, 4)
    axes = np.zeros((5, 5, 5, 3))
    axes[2, :, :, 0] = 1.0
    point = np.array([[2.3, 2.0, 2.0]] * 2)
    centres = np.array([[1.5, 2.5, 2.5], [2.5, 2.5, 2.5]])
    np.testing.assert_allclose(transmittance(axes, grid, point, centres, True), [0.0, 1.0])
    across, beside = transmittance(axes, grid, point, centres, False)
    assert across < 0.5 and beside > 2 * across, (across, beside)
