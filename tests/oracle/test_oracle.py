"""GPU passes against the numpy reference on random inputs."""

import moderngl
import numpy as np
import pytest

from lpv import reference
from lpv.gpu.passes.geometry import GV_RANGE, FaceBlocking
from lpv.gpu.passes.inject import InjectPass, fixed_point_scale
from lpv.gpu.passes.propagate import Occlusion, PropagatePass, Reflection, Volumes
from lpv.gpu.volume import LightVolume
from lpv.grid import Grid


def _random_vpls(rng, count, grid):
    lo = np.asarray(grid.origin)
    pos = lo + rng.uniform(0.5, grid.n - 0.5, size=(count, 3)) * grid.cell_size
    n = rng.normal(size=(count, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    flux = rng.uniform(0.0, 2.0, size=(count, 3))
    return pos, n, flux


class _FakeRSM:
    """RSM-like textures filled with given VPLs (side x side texels)."""

    def __init__(self, ctx, pos, normal, flux, side):
        def tex(values, w):
            data = np.zeros((side * side, 4), np.float32)
            data[: len(values), :3] = values
            data[: len(values), 3] = w
            return ctx.texture((side, side), 4, data.tobytes(), dtype="f4")

        self.flux, self.normal, self.position = tex(flux, 1.0), tex(normal, 0.0), tex(pos, 1.0)

    def release(self):
        for t in (self.flux, self.normal, self.position):
            t.release()


def test_injection_matches_oracle(ctx, programs):
    rng = np.random.default_rng(1)
    grid = Grid((-1.3, 0.2, 2.0), 0.25, 12)
    side = 64
    pos, n, flux = _random_vpls(rng, side * side - 100, grid)  # the last texels are empty
    rsm = _FakeRSM(ctx, pos, n, flux, side)
    inject = InjectPass(ctx, programs, grid.n)
    out, acc = LightVolume(ctx, grid.n), LightVolume(ctx, grid.n)
    inject.run([rsm], grid, fixed_point_scale(float(flux.sum())), out, acc)
    expected = reference.inject(grid, pos, n, flux)
    got = out.read()
    scale = np.abs(expected).max()
    np.testing.assert_allclose(got, expected, rtol=1e-3, atol=1e-5 * scale)
    np.testing.assert_array_equal(acc.read(), got)
    # The sums were cleared for the next frame: injecting nothing gives an empty volume.
    empty = _FakeRSM(ctx, pos[:0], n[:0], flux[:0], side)
    inject.run([empty], grid, 1.0, out, acc)
    assert not np.any(out.read())
    for obj in (rsm, empty, inject, out, acc):
        obj.release()


def test_injection_of_two_lights_adds(ctx, programs):
    rng = np.random.default_rng(2)
    grid = Grid((0.0, 0.0, 0.0), 1.0, 6)
    a = _random_vpls(rng, 50, grid)
    b = _random_vpls(rng, 50, grid)
    rsms = [_FakeRSM(ctx, *a, 8), _FakeRSM(ctx, *b, 8)]
    inject = InjectPass(ctx, programs, grid.n)
    out, acc = LightVolume(ctx, grid.n), LightVolume(ctx, grid.n)
    inject.run(rsms, grid, fixed_point_scale(200.0), out, acc)
    expected = reference.inject(grid, *a) + reference.inject(grid, *b)
    np.testing.assert_allclose(out.read(), expected, rtol=1e-3, atol=1e-5 * np.abs(expected).max())
    for obj in rsms + [inject, out, acc]:
        obj.release()


def _random_light(rng, n):
    """A light volume with random positive band 0 and directional band 1, as injected
    light looks."""
    vol = np.zeros((n, n, n, 3, 4))
    vol[..., 0] = rng.uniform(0.0, 1.0, size=(n, n, n, 3))
    vol[..., 1:] = rng.uniform(-0.5, 0.5, size=(n, n, n, 3, 3)) * vol[..., :1]
    return vol


@pytest.mark.parametrize("iterations, keep", [(1, None), (4, None), (4, ((1, 0, 2), (7, 9, 5)))])
def test_propagation_matches_oracle(ctx, programs, iterations, keep):
    """Free propagation, and with `keep` light only in a box of cells (Grid.cells_around)."""
    rng = np.random.default_rng(3)
    n = 10
    grid = Grid((0.0, 0.0, 0.0), 1.0, n)
    vol = _random_light(rng, n)
    first, spare, acc = (LightVolume(ctx, n) for _ in range(3))
    first.write(vol)
    acc.write(vol)
    last = PropagatePass(ctx, programs).run(grid, iterations, Volumes(first, spare, acc), keep=keep)
    expected_acc, expected_last = reference.propagate(vol, iterations, keep=keep)
    if keep is not None:  # the cells beyond get no light: acc keeps what was injected there
        (x0, y0, z0), (x1, y1, z1) = keep
        assert np.array_equal(expected_acc[x1 + 1 :], vol[x1 + 1 :]) and np.array_equal(
            expected_acc[:, :, :z0], vol[:, :, :z0]
        )
        assert not np.array_equal(
            expected_acc[x0 : x1 + 1, y0 : y1 + 1, z0 : z1 + 1],
            vol[x0 : x1 + 1, y0 : y1 + 1, z0 : z1 + 1],
        )
    # The ping-pong volumes hold each iteration as it is sent on (propagate.glsl).
    expected_last = reference.as_sent(expected_last)
    for got, want in ((last.read(), expected_last), (acc.read(), expected_acc)):
        np.testing.assert_allclose(got, want, rtol=1e-4, atol=1e-5 * np.abs(want).max())
    for v in (first, spare, acc):
        v.release()


def test_shading_matches_oracle_lookup(make_renderer):
    """The indirect AOV equals albedo/pi times the oracle's irradiance from the GPU's own
    accumulated volume at the G-buffer's positions and normals."""
    import lpv

    renderer = make_renderer(cascades=0, gi="lpv", edge_aa=False)  # one propagated volume
    frame = renderer.render(lpv.load_scene("cornell"), aovs=("indirect", "albedo", "normal"))
    gbuffer = renderer.resources.gbuffer
    acc = renderer.volumes().acc.read()
    w, h = gbuffer.size
    pos = np.frombuffer(gbuffer.position.read(), np.float32).reshape(h, w, 4)[::-1]
    valid = pos[..., 3] > 0
    e = reference.irradiance(
        acc,
        frame.grids[0],
        pos[valid][:, :3],
        frame.aovs["normal"][valid],
        damping=renderer.settings.damping,
    )
    expected = frame.aovs["albedo"][valid] / np.pi * e
    got = frame.aovs["indirect"][valid]
    # GPU trilinear filtering uses 8-bit weights: allow 1% of the local value plus a floor.
    np.testing.assert_allclose(got, expected, rtol=0.02, atol=0.01 * expected.max())
    assert np.abs(got - expected).mean() < 0.01 * expected.mean()


def _random_surfels(rng, count, grid):
    pos, n, _ = _random_vpls(rng, count, grid)
    area = rng.uniform(0.0, 1.5, size=count) * grid.cell_size**2  # some above the cap
    albedo = rng.uniform(0.0, 1.0, size=(count, 3))
    return pos, n, area, albedo


def _surfel_textures(ctx, pos, normal, area, albedo, side):
    data = np.zeros((3, side * side, 4), np.float32)
    data[0, : len(pos), :3], data[0, : len(pos), 3] = pos, 1.0
    data[1, : len(pos), :3], data[1, : len(pos), 3] = normal, area
    data[2, : len(pos), :3] = albedo
    return tuple(ctx.texture((side, side), 4, d.tobytes(), dtype="f4") for d in data)


def test_geometry_volume_matches_oracle(ctx, programs):
    from lpv.gpu.passes.geometry import GeometryPass

    rng = np.random.default_rng(4)
    grid = Grid((0.5, -1.0, 0.0), 0.5, 8)
    a, b = _random_surfels(rng, 900, grid), _random_surfels(rng, 600, grid)
    textures = [_surfel_textures(ctx, *a, 32), _surfel_textures(ctx, *b, 32)]
    gv = GeometryPass(ctx, programs, grid.n)
    gv.run(grid, [textures[0]], [textures[1]])
    expected = reference.inject_geometry(
        grid, [(p, n, area, albedo) for p, n, area, albedo in (a, b)]
    )
    axes, albedo = gv.read()
    # The occluders are 8-bit in units of GV_RANGE, clamped there: within half a step.
    step = GV_RANGE / 255
    np.testing.assert_allclose(
        axes, np.minimum(expected[0], GV_RANGE), rtol=0, atol=0.5 * step + 1e-6
    )
    np.testing.assert_allclose(albedo, expected[1], rtol=1e-5, atol=1e-5)
    assert np.any(expected[0] > 5 * step) and np.any(
        np.abs(np.diff(expected[0], axis=-1)) > 5 * step
    )
    # Without reflections the albedo sums are skipped: same occluders, no albedo.
    gv.run(grid, [textures[0]], [textures[1]], albedo=False)
    axes_only, albedo = gv.read()
    np.testing.assert_array_equal(axes_only, axes)
    assert not np.any(albedo[..., :3])
    # Sums are cleared: a frame without surfels gives empty volumes.
    gv.run(grid, [], [])
    assert not any(np.any(v) for v in gv.read())
    for pair in textures:
        for t in pair:
            t.release()
    gv.release()


@pytest.mark.parametrize("iterations, bounces", [(1, 1), (3, 1), (1, 2), (3, 2), (2, 3)])
def test_occluded_propagation_matches_oracle(ctx, programs, iterations, bounces):
    """Occluded propagation, and with bounces > 1 the reflected light's own propagation
    after each bounce (PropagatePass.run with a Reflection), on random light and occluders."""
    reflect = bounces > 1
    rng = np.random.default_rng(5)
    n = 8
    grid = Grid((0.0, 0.0, 0.0), 1.0, n)
    vol = _random_light(rng, n)
    # Axis shares in the occluder texture's 8-bit steps; some cells block completely.
    levels = rng.integers(0, 256, size=(n + 1,) * 3 + (3,)) * rng.integers(
        0, 2, size=(n + 1,) * 3 + (1,)
    )
    axes = levels * (GV_RANGE / 255)
    coverage = axes.sum(-1)
    occluders = np.concatenate(
        [levels, np.minimum(np.round(coverage / GV_RANGE * 255), 255)[..., None]], -1
    )
    albedo = np.concatenate(
        [coverage[..., None] * rng.uniform(0, 1, size=(n + 1,) * 3 + (3,)), coverage[..., None]], -1
    )

    def texture3d(v, dtype):  # [x, y, z, 4] -> a GL 3D texture
        t = ctx.texture3d(
            (n + 1,) * 3,
            4,
            np.ascontiguousarray(v.transpose(2, 1, 0, 3), dtype).tobytes(),
            dtype={np.uint8: "f1", np.float32: "f4"}[dtype],
        )
        t.filter = (moderngl.LINEAR, moderngl.LINEAR)
        t.repeat_x = t.repeat_y = t.repeat_z = False
        return t

    geometry_tex, albedo_tex = texture3d(occluders, np.uint8), texture3d(albedo, np.float32)
    first, spare, acc, reflected = (LightVolume(ctx, n) for _ in range(4))
    first.write(vol)
    acc.write(vol)
    faces = FaceBlocking(ctx, programs, n)
    faces.run(geometry_tex)
    reflection = Reflection(bounces, albedo_tex, reflected) if reflect else None
    PropagatePass(ctx, programs).run(
        grid,
        iterations,
        Volumes(first, spare, acc),
        Occlusion(geometry_tex, faces.buffer, reflection),
    )
    expected_acc, _ = reference.propagate(
        vol, iterations, axes, albedo if reflect else None, bounces=bounces
    )
    free_acc, _ = reference.propagate(vol, iterations)
    assert np.abs(expected_acc - free_acc).max() > 0.05 * np.abs(free_acc).max()  # it blocks
    if reflect:  # and the bounces add light
        one_acc, _ = reference.propagate(vol, iterations, axes)
        assert (expected_acc - one_acc)[..., 0].sum() > 0.01 * one_acc[..., 0].sum()
    # The faces' blocking is averaged in float from the texture's 8-bit values, as the
    # oracle does (exact but for float32). The reflection samples the 8-bit texture with
    # filtering in 8 bits (llvmpipe): its blocking may be off by about 1/255 of GV_RANGE x
    # (3 x 3/16 + 15/16) = 0.012, each reflected face's light by that fraction. A direction
    # evaluated wrongly would be off by ~B.
    got, scale = acc.read(), np.abs(expected_acc).max()
    if reflect:
        # Measured: the bounces change the sum by 0.37-0.57 x scale at most, the GPU is
        # within 0.005 x scale of the oracle.
        assert np.abs(got - one_acc).max() > 0.1 * scale
        np.testing.assert_allclose(got, expected_acc, rtol=0, atol=0.012 * scale)
        assert np.abs(got - expected_acc).mean() < 1e-3 * scale
    else:
        np.testing.assert_allclose(got, expected_acc, rtol=1e-4, atol=1e-5 * scale)
    for v in (first, spare, acc, reflected, geometry_tex, albedo_tex, faces):
        v.release()
