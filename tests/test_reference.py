"""The numpy oracle's physics: injection, free-space propagation, lookup."""

import math

import numpy as np
import pytest

from lpv import reference, sh
from lpv.grid import Grid


def test_injected_vpl_intensity_integrates_to_its_flux():
    grid = Grid((0.0, 0.0, 0.0), 1.0, 4)
    n = np.array([[0.0, 0.6, 0.8]])
    vol = reference.inject(grid, [[1.2, 1.1, 1.3]], n, [[2.0, 1.0, 0.5]])
    # Half a cell along n: (1.2, 1.4, 1.7) -> cell (1, 1, 1).
    coeffs = vol[1, 1, 1]
    assert np.count_nonzero(np.abs(vol).sum(axis=(3, 4))) == 1
    # The integral of the SH function over the sphere is sqrt(4 pi) * c0 = flux.
    np.testing.assert_allclose(coeffs[:, 0] * math.sqrt(4 * math.pi), [2.0, 1.0, 0.5])
    # It peaks along the normal.
    w = np.array([[0, 0.6, 0.8], [0, -0.6, -0.8]])
    vals = sh.evaluate(coeffs[0], w)
    assert vals[0] > 0 > vals[1]


def test_one_step_reaches_exactly_the_six_neighbours_and_keeps_band0_energy():
    vol = np.zeros((5, 5, 5, 3, 4))
    vol[2, 2, 2, :, 0] = [1.0, 2.0, 3.0]  # isotropic source
    after = reference.propagate_step(vol)
    lit = np.argwhere(np.abs(after).sum(axis=(3, 4)) > 0)
    expected = {(1, 2, 2), (3, 2, 2), (2, 1, 2), (2, 3, 2), (2, 2, 1), (2, 2, 3)}
    assert {tuple(c) for c in lit} == expected
    np.testing.assert_allclose(after[..., 0].sum(axis=(0, 1, 2)), [1.0, 2.0, 3.0], rtol=1e-12)


def test_a_cosine_lobe_read_through_2band_sh_sends_1138_of_its_flux_and_the_share_undoes_it():
    """A VPL's 2-band lobe Phi/pi (1/4 + 1/2 n.w) is a third of its peak sideways and
    negative behind; a step reads dOmega_f max(0, I(w_f)) at each face. With n = +y,
    a = 2/sqrt(5) and b = 1/sqrt(5) (the side faces' directions, REFERENCE.md), in units
    of Phi/pi:
      towards +y:         front 0.4007 x 3/4, 4 sides 0.4234 x (1/4 + a/2)
      towards -y:         nothing (every value is negative)
      each of 4 sideways: front 0.4007 x 1/4, sides 0.4234 x (1/4 + b/2, 1/4 - b/2, 1/4, 1/4)
    3.5755 in all, 1.138 Phi: read as it is, the step would add 13.8% flux, what the clamp
    removes of the lobe's negative part. carried_share is the inverse, and a step from the
    same cell (not read as injected) carries its flux exactly."""
    grid = Grid((0.0, 0.0, 0.0), 1.0, 5)
    vol = reference.inject(grid, [[2.5, 2.0, 2.5]], [[0.0, 1.0, 0.0]], [[1.0, 1.0, 1.0]])
    front, side = sh.FRONT_SOLID_ANGLE, sh.SIDE_SOLID_ANGLE
    a, b = 2 / math.sqrt(5), 1 / math.sqrt(5)
    up = front * 0.75 + 4 * side * (0.25 + a / 2)
    sideways = 4 * (front * 0.25 + side * ((0.25 + b / 2) + (0.25 - b / 2) + 0.5))
    assert (up + sideways) / math.pi == pytest.approx(1.138, abs=1e-3)
    np.testing.assert_allclose(
        reference.carried_share(vol)[2, 2, 2], math.pi / (up + sideways), rtol=1e-9
    )
    after = reference.propagate_step(vol)
    assert after[..., 0, 0].sum() * math.sqrt(4 * math.pi) == pytest.approx(1.0, rel=1e-9)
    # Isotropic light, or light too weakly directional for any face value to be negative,
    # is read exactly: its share is 1.
    mild = np.zeros((1, 1, 1, 3, 4))
    mild[..., 0], mild[..., 3] = 1.0, -0.3
    np.testing.assert_allclose(reference.carried_share(mild), 1.0, rtol=1e-12)


def test_every_step_carries_a_vpls_flux_exactly():
    """Steps after the first read their source as_sent; in free space, before any light
    leaves the grid, the flux after each of 6 steps is the VPL's. (Read as it is, the
    2-band clamp added 3.9% in the second step of the paper's kernel, and with the light
    re-emitted along its travel direction it stays directional: +46% after 16 steps.)"""
    grid = Grid((0.0, 0.0, 0.0), 1.0, 15)
    n = np.array([[0.48, -0.6, 0.64]])
    current = reference.inject(grid, [[7.5, 7.5, 7.5] - 0.5 * n[0]], n, [[1.0, 2.0, 3.0]])
    for k in range(6):
        current = reference.propagate_step(current, injected=k == 0)
        np.testing.assert_allclose(
            current[..., 0].sum(axis=(0, 1, 2)) * math.sqrt(4 * math.pi), [1.0, 2.0, 3.0], rtol=1e-9
        )


@pytest.mark.parametrize("normal", [(0.0, 1.0, 0.0), (0.6, 0.0, -0.8), (0.48, -0.6, 0.64)])
def test_first_step_of_injected_vpls_carries_their_flux_along_their_lobes(normal):
    """Read as the lobes injection put there (reference.propagate's first step), a VPL's
    light crosses the 30 faces as max(0, n.w_f), scaled so that they carry its flux: 1.0,
    not 1.138, and nothing goes out through the faces behind it. Two VPLs with different
    normals in one cell keep their total flux too (the spread part is read as isotropic)."""
    grid = Grid((0.0, 0.0, 0.0), 1.0, 5)
    n = np.array([normal])
    vol = reference.inject(grid, [[2.5, 2.5, 2.5] - 0.5 * n[0]], n, [[1.0, 2.0, 3.0]])
    after = reference.propagate_step(vol, injected=True)
    np.testing.assert_allclose(
        after[..., 0].sum(axis=(0, 1, 2)) * math.sqrt(4 * math.pi), [1.0, 2.0, 3.0], rtol=1e-9
    )
    for m, faces in sh.propagation_faces():
        neighbour = after[tuple(np.array([2, 2, 2]) + m.astype(int))]
        if all(n[0] @ w <= 0 for _, w in faces):  # every face of that neighbour behind n
            assert np.abs(neighbour).max() < 1e-12  # rounding of iso = a - |b| / 2
    both = reference.inject(
        grid,
        [[2.5, 2.0, 2.5], [2.5, 2.5, 2.0]],
        [[0, 1.0, 0], [0, 0, 1.0]],
        [[1.0, 1.0, 1.0], [0.5, 0.5, 0.5]],
    )
    after = reference.propagate_step(both, injected=True)
    assert after[..., 0, 0].sum() * math.sqrt(4 * math.pi) == pytest.approx(1.5, rel=1e-9)


def test_a_uniform_field_is_left_as_it_is_by_a_step():
    """A uniform field a + b.w, too weak in b for the clamp to act: in free space it stays
    as it is. Each face passes on dOmega_f (a + b.w_f) as a beam along w_f, coefficients
    times Y(w_f), so the band-1 part of the result is (3 / 4 pi) sum_f dOmega_f (b.w_f)
    w_f.u. The 30 directions' solid angles give sum_f dOmega_f w_f w_f^T = (4 pi / 3) I
    (an isotropic tensor of trace 4 pi), hence b.u: all of the direction survives a step,
    as does band 0. (Re-emitted as cosine lobes along w_f, two thirds survived; about the
    face normals, as the paper has it, 0.3686, REFERENCE.md.) Tested on every colour and
    on a tilt along each axis."""
    for axis in range(3):
        vol = np.zeros((9, 9, 9, 3, 4))
        vol[..., 0] = (1.0, 2.0, 0.5)
        vol[..., 1 + axis] = (-0.5, 0.7, 0.2)
        after = reference.propagate_step(vol)
        np.testing.assert_allclose(after[4, 4, 4], vol[4, 4, 4], rtol=1e-9, atol=1e-12)


def test_propagation_steps_the_sum_of_the_light_so_far():
    """z_1 = s (the first step, which reads the VPLs' lobes), z_(k+1) = s + P(z_k): where
    the clamp does not act this is the sum of the wavefront s, P s, P^2 s, ...; a uniform
    field, which each step leaves as it is, so gathers k times its light in k steps."""
    rng = np.random.default_rng(0)
    vol = rng.normal(size=(6, 6, 6, 3, 4))
    acc, propagated = reference.propagate(vol, 3)
    s = reference.propagate_step(vol, injected=True)
    z2 = s + reference.propagate_step(s)
    z3 = s + reference.propagate_step(z2)
    np.testing.assert_allclose(acc, vol + z3)
    np.testing.assert_allclose(propagated, z3)
    uniform = np.zeros((9, 9, 9, 3, 4))
    uniform[..., 0] = (1.0, 2.0, 0.5)  # isotropic: its lobes are isotropic light alone
    acc, _ = reference.propagate(uniform, 3)
    np.testing.assert_allclose(
        acc[3:6, 3:6, 3:6], 4 * uniform[3:6, 3:6, 3:6], rtol=1e-9, atol=1e-12
    )


@pytest.mark.slow  # 4-7 s: make test-fast leaves it out
def test_point_source_irradiance_without_gain():
    """An isotropic point source of flux Phi in free space: on a surface facing it at
    r = 2, 4 and 8 cells, along an axis, a face diagonal, a body diagonal and (2, 1, 0),
    the LPV's irradiance over Phi/(4 pi r^2), with no gain constant. Measured after 32
    steps: 2.81/2.80/1.53, 1.05/1.23/1.16, 0.53/0.83/1.05, 1.25/1.35/1.19. After 8 steps
    light has gone no farther than 8 cells along the grid's axes: at 8 cells it is 0.39
    along the axis (the light that crossed 8 front faces in a row) and 0 elsewhere. Along
    the axes light runs ahead, a beam through a front face going on through the next one,
    5x the body diagonal at 2 cells; re-emitted as cosine lobes along w_f it was 3x
    (2.19 against 0.69), and about the face normals, as the paper has it, 1.4x (1.85
    against 1.33), but that light reached 8 cells with 0.34-0.43 after 32 steps."""
    n = 33
    grid = Grid((-n / 2, -n / 2, -n / 2), 1.0, n)
    vol = np.zeros((n, n, n, 3, 4))
    flux = 100.0
    vol[16, 16, 16, :, 0] = flux / math.sqrt(4 * math.pi)  # intensity Phi/(4 pi) everywhere
    r = np.array([2.0, 4.0, 8.0])
    exact = flux / (4 * math.pi * r**2)
    ratios = {}
    for steps in (8, 32):
        acc, _ = reference.propagate(vol, steps)
        for d in ((1, 0, 0), (1, 1, 0), (1, 1, 1), (2, 1, 0)):
            d = np.array(d, float) / np.linalg.norm(d)
            pts, normals = r[:, None] * d, np.tile(-d, (len(r), 1))
            ratios[steps, tuple(d)] = reference.irradiance(acc, grid, pts, normals)[:, 0] / exact
    for (steps, d), ratio in ratios.items():
        if steps == 32:
            assert np.all(ratio > 0.5) and np.all(ratio < 3.0), ratios
        elif d == (1.0, 0.0, 0.0):
            assert 0.0 < ratio[2] < 0.5, ratios
        else:
            assert ratio[2] == 0.0, ratios


def test_sample_is_exact_at_cell_centres_and_linear_between():
    grid = Grid((0.0, 0.0, 0.0), 2.0, 3)
    vol = np.zeros((3, 3, 3, 3, 4))
    vol[1, 1, 1, 0, 0] = 1.0
    vol[2, 1, 1, 0, 0] = 3.0
    at = reference.sample(vol, grid, [[3.0, 3.0, 3.0], [4.0, 3.0, 3.0], [5.0, 3.0, 3.0]])
    np.testing.assert_allclose(at[:, 0, 0], [1.0, 2.0, 3.0])


def test_damping_is_the_relative_loss_per_cell_from_the_lookups_eight_cells():
    """The damping exp(min(0, dE/dn / E)) is the limit of the ratio of two reads a step
    d apart along n, min(E1 / E0, 1)^(1/d), as d -> 0, also on the planes through cell
    centres (where the slope jumps: the one ahead); it reads the lookup's 8 cells alone
    (the light in every other cell changes nothing), and it damps somewhere."""
    rng = np.random.default_rng(4)
    n, h = 6, 0.5
    grid = Grid((0.0, 0.0, 0.0), h, n)
    vol = rng.uniform(0.2, 1.0, (n, n, n, 3, 4)) * [1.0, 0.3, 0.3, 0.3]
    points = (2.5 + rng.uniform(0.05, 0.9, (40, 3))) * h  # among cells 2-3 on every axis
    normals = rng.normal(size=(40, 3))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    points[:10, 2] = 3.5 * h  # on the centre plane of cells z = 3,
    normals[:10, 2] = -np.abs(normals[:10, 2])  # facing the cells z = 2
    damped = reference.irradiance(vol, grid, points, normals, damping=True)
    d = 1e-5
    e = reference.irradiance(vol, grid, points, normals)
    ahead = reference.irradiance(vol, grid, points + d * h * normals, normals)
    np.testing.assert_allclose(damped, e * np.minimum(ahead / e, 1.0) ** (1 / d), rtol=1e-3)
    others = rng.uniform(0.0, 5.0, vol.shape)
    others[2:4, 2:4, 2:4] = vol[2:4, 2:4, 2:4]
    np.testing.assert_allclose(reference.irradiance(others, grid, points, normals, True), damped)
    assert np.any(damped < 0.9 * e) and np.any(damped == e)


def test_reflection_returns_at_most_albedo_times_the_light_sent():
    """One step's reflected flux is the occluders' albedo times the blocked part of what
    each cell sends towards its neighbours: never more than albedo times all it sends."""
    import math

    from lpv.reference.propagate import _reflected

    rng = np.random.default_rng(7)
    n = 6
    vol = np.zeros((n, n, n, 3, 4))
    vol[..., 0] = rng.uniform(0, 1, (n, n, n, 3))
    vol[..., 1:] = rng.uniform(-0.5, 0.5, (n, n, n, 3, 3)) * vol[..., :1]
    axes = rng.uniform(0, 1.5, (n + 1,) * 3 + (3,))  # blocking up to (and past) 1
    a_max = 0.8
    albedo = np.concatenate([np.full((n + 1,) * 3 + (3,), a_max), np.ones((n + 1,) * 3 + (1,))], -1)
    sent = sum(
        sa * np.maximum(0, vol @ sh.basis(w)).sum()
        for _, faces in sh.propagation_faces()
        for sa, w in faces
    )
    reflected = _reflected(vol, axes, albedo)
    flux_reflected = reflected[..., 0].sum() * math.sqrt(4 * math.pi)  # integral of the SH
    assert 0 < flux_reflected <= a_max * sent * (1 + 1e-12)
    albedo[..., :3] = 0.0
    assert not np.any(_reflected(vol, axes, albedo))


def test_a_bounce_carries_at_most_albedo_times_the_previous_ones_flux():
    """Summed over a bounce's steps, the reflected light (the next bounce's) has at most the
    occluders' albedo times the flux the bounce started with: light the occluders block is
    stopped, so none is blocked (and reflected) twice. The next bounce then propagates it
    as injected light. Here, among random occluders, 32 steps reflect 0.8 x 0.94 of
    the flux (measured), and a bounce adds light everywhere (no damping in the sum)."""
    from lpv.reference.propagate import propagate_step, reflected_step

    rng = np.random.default_rng(11)
    n, steps, a_max = 8, 32, 0.8
    vol = np.zeros((n, n, n, 3, 4))
    vol[2:6, 1, 2:6, :, :] = sh.cosine_lobe(np.array([0.0, 1.0, 0.0]))  # a lit floor patch
    axes = rng.uniform(0, 0.6, (n + 1,) * 3 + (3,))
    albedo = np.concatenate([np.full((n + 1,) * 3 + (3,), a_max), np.ones((n + 1,) * 3 + (1,))], -1)
    reflected, current = np.zeros_like(vol), vol
    for k in range(steps):
        reflected += reflected_step(current, axes, albedo, injected=k == 0)
        current = propagate_step(current, axes, injected=k == 0)
    flux = lambda v: v[..., 0, 0].sum() * math.sqrt(4 * math.pi)  # integral of the SH
    assert 0.5 * a_max * flux(vol) < flux(reflected) <= a_max * flux(vol)
    one, _ = reference.propagate(vol, steps, axes)
    two, _ = reference.propagate(vol, steps, axes, albedo, bounces=2)
    three, _ = reference.propagate(vol, steps, axes, albedo, bounces=3)
    assert np.all(two[..., 0] >= one[..., 0] - 1e-12) and np.all(
        three[..., 0] >= two[..., 0] - 1e-12
    )
    assert flux(two) > flux(one)
    with pytest.raises(ValueError):
        reference.propagate(vol, steps, axes, bounces=2)


def test_light_split_by_distance_between_cascades_reaches_farther():
    """lpv/cascades.py: a point's finest cascade gives the light of its first near_steps
    steps, the coarser one (cells twice as large) its light after far_from(near_steps) of
    its own steps. Above a lit 6 x 6-cell patch (16^3 grids), irradiance over the exact value
    sum M/pi cos^2/d^2 dA, measured at 6, 8, 10 and 12 cells up (the test takes 8 and 10,
    where the fine grid is not yet blended with the coarse one): the fine grid alone with
    all 16 steps 0.962, 0.827, 0.539, 0.195; split 0.963, 0.960, 1.244, 1.402 (the coarse
    grid's light, which spreads further in its larger cells, counts some twice beyond 10
    cells). With the coarser light taken after near_steps / 2 of its steps instead, the split
    left a gap where neither grid's stretch has the light: 0.963, 0.612, 0.296, 0.894;
    after near_steps / 4 it counted more twice: 1.142, 1.599, 1.714, 1.402. (Stepping each
    wavefront from the last, before the propagated light was summed first, reference.propagate:
    alone 0.807, 0.654, 0.442 at 6, 8, 10, split 0.829, 0.849, 1.108.)"""
    from lpv.cascades import far_from, near_steps

    fine, coarse = Grid((0.0, 0.0, 0.0), 1.0, 16), Grid((-8.0, -8.0, -8.0), 2.0, 16)
    xs = np.arange(5, 11) + 0.5
    x, z = np.meshgrid(xs, xs, indexing="ij")
    points = np.stack([x.ravel(), np.full(x.size, 1.0), z.ravel()], 1)
    normals = np.tile([0.0, 1.0, 0.0], (len(points), 1))

    def accumulate(grid, steps):
        """(all steps' light, light after the first far_from(near_steps(16)) steps)."""
        injected = reference.inject(grid, points, normals, np.ones((len(points), 3)))
        acc, _ = reference.propagate(injected, steps)
        near, _ = reference.propagate(injected, far_from(near_steps(16)))
        return acc, acc - near

    full, _ = accumulate(fine, 16)
    fine_acc, fine_far = accumulate(fine, near_steps(16))
    coarse_acc, coarse_far = accumulate(coarse, 16)
    for height, alone_below, split_above in ((8, 0.9, 0.9), (10, 0.6, 0.9)):
        p, n = np.array([[8.0, 1.0 + height, 8.0]]), np.array([[0.0, -1.0, 0.0]])
        d2 = (points[:, 0] - 8) ** 2 + height**2 + (points[:, 2] - 8) ** 2
        exact = (height**2 / d2**2).sum() / math.pi
        assert reference.cascades.weight(fine, p)[0] == 1.0  # deep inside the fine grid
        alone = reference.cascaded_irradiance([full], [fine], p, n)[0, 0] / exact
        split = (
            reference.cascaded_irradiance(
                [fine_acc, coarse_acc], [fine, coarse], p, n, fars=[fine_far, coarse_far]
            )[0, 0]
            / exact
        )
        assert alone < alone_below and split_above < split < 1.3, (height, alone, split)
