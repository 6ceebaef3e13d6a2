"""--gi gathered with more than one bounce: the emitters' units, the light each bounce
adds (bounded by the albedo), and the command line."""

import subprocess
import sys
from dataclasses import replace

import numpy as np

import lpv
from lpv import sh
from lpv.grid import Grid
from lpv.reference import gather as oracle
from lpv.scene import builtin


def test_emitter_in_a_uniform_field_reflects_rho_pi_l_times_its_area():
    """Isotropic radiance L in every cell (intensity L h^2 a cell): a surface receives
    E = pi L on either side and reflects Phi = rho pi L A, A = coverage h^2, to the side
    the light comes from (a tie: +)."""
    n, h, radiance = 4, 0.25, 2.0
    grid = Grid((0.0, 0.0, 0.0), h, n)
    volume = np.zeros((n, n, n, 3, 4))
    volume[..., 0] = radiance * h * h * 4 * np.pi * sh.Y00  # <L h^2, Y00>
    m = n + 1
    axes, albedo = np.zeros((m, m, m, 3)), np.zeros((m, m, m, 4))
    axes[2, 2, 2] = (0.0, 0.6, 0.0)  # a floor covering 0.6 of the cell
    albedo[2, 2, 2] = (0.6 * 0.5, 0.6 * 0.25, 0.0, 0.6)
    flux, normal, position = oracle.emitters(grid, axes, albedo, volume)
    held = position[..., 3] > 0
    assert held.sum() == 1
    area = 0.6 * h * h
    np.testing.assert_allclose(normal[held][0], (0.0, 1.0, 0.0, area))
    np.testing.assert_allclose(position[held][0, :3], (0.5, 0.5, 0.5))
    np.testing.assert_allclose(
        flux[held][0], np.array([0.5, 0.25, 0.0]) * np.pi * radiance * area, rtol=1e-9
    )


def test_each_gathered_bounce_adds_light_bounded_by_the_albedo(renderer):
    """Cornell: the mean indirect radiance grows with each bounce, bounce 2 by at most the
    largest albedo times bounce 1, bounce 3 by at most that times bounce 2's increase.
    Measured at 128^2 (R, G, B): bounce 2 adds 0.49, 0.38, 0.32 of bounce 1, bounce 3 0.47,
    0.37, 0.31 of that; the albedos reach 0.886, 0.699, 0.666."""
    scene = lpv.load_scene("cornell")
    base = renderer.settings
    means = []
    try:
        for bounces in (1, 2, 3):
            renderer.settings = replace(base, gi="gathered", bounces=bounces)
            frame = renderer.render(scene, aovs=("indirect",), image=False)
            indirect = frame.aovs["indirect"]
            assert np.all(np.isfinite(indirect))
            means.append(indirect.reshape(-1, 3).mean(0))
    finally:
        renderer.settings = base
    assert "gather_bounces" in frame.timings
    rho = np.max([m.albedo for m in builtin.cornell().materials], axis=0)
    one, two, three = means
    assert np.all(two - one > 0.2 * one) and np.all(two - one <= rho * one)
    assert np.all(three - two > 0) and np.all(three - two <= rho * (two - one))


def test_cli_renders_gathered_with_two_bounces(tmp_path):
    out = tmp_path / "c.png"
    r = subprocess.run(
        [sys.executable, "-m", "lpv", "render", "cornell", "--gi", "gathered"]
        + ["--bounces", "2", "--size", "48x48", "-o", str(out)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr
    assert out.exists()
