"""Unshadowed point lights on the GPU against the numpy reference: their injection into the
volume and their tiled direct light, on random inputs."""

import math

import numpy as np
import pytest

from lpv import reference
from lpv.gpu.lamp_buffer import LampBuffer
from lpv.gpu.passes.inject import InjectPass, fixed_point_scale
from lpv.gpu.passes.point_lights import PointLightPass, max_coefficient_sum
from lpv.gpu.passes.tiled_direct import TiledDirectPass
from lpv.gpu.volume import LightVolume
from lpv.grid import Grid
from lpv.lamp_set import LampSet
from lpv.reference.point_lights import direct_radiance, inject_point_lights


class _FakeRSM:
    """RSM textures (flux, normal, position) holding given VPLs, side x side texels."""

    def __init__(self, ctx, pos, normal, flux, side):
        def tex(values):
            data = np.zeros((side * side, 4), np.float32)
            data[:, :3], data[:, 3] = values, 1.0
            return ctx.texture((side, side), 4, data.tobytes(), dtype="f4")

        self.flux, self.normal, self.position = tex(flux), tex(normal), tex(pos)

    def release(self):
        for t in (self.flux, self.normal, self.position):
            t.release()


@pytest.fixture(scope="module")
def lamp_buffer(ctx):
    buf = LampBuffer(ctx)
    yield buf
    buf.release()


def _inject(ctx, programs, grid, lamp_buffer, intensities, rsms=(), vpl_flux=0.0):
    inject = InjectPass(ctx, programs, grid.n)
    out, acc = LightVolume(ctx, grid.n), LightVolume(ctx, grid.n)
    scale = fixed_point_scale(vpl_flux, max_coefficient_sum(intensities))
    inject.add(list(rsms), grid, scale)
    PointLightPass(ctx, programs).run(lamp_buffer, grid, scale, inject.sums)
    inject.resolve(grid, scale, out, acc)
    got, accumulated = out.read(), acc.read()
    for obj in (inject, out, acc):
        obj.release()
    return got, accumulated


def test_thousand_lamps_in_free_space_inject_their_flux_over_4pi_in_band_0(
    ctx, programs, lamp_buffer
):
    rng = np.random.default_rng(3)
    grid = Grid((-2.0, -1.0, 0.5), 0.25, 16)
    extent = grid.n * grid.cell_size
    # 1000 lamps, a quarter of them (1 - 1/1.1^3) outside the grid: dropped.
    positions = np.asarray(grid.origin) + rng.uniform(-0.05, 1.05, (1000, 3)) * extent
    intensities = rng.uniform(0.0, 3.0, (1000, 3))
    lamp_buffer.upload(LampSet(positions, intensities, np.full(1000, np.inf)))
    got, acc = _inject(ctx, programs, grid, lamp_buffer, intensities)
    expected = inject_point_lights(grid, positions, intensities)
    np.testing.assert_allclose(got, expected, rtol=1e-5, atol=1e-6 * np.abs(expected).max())
    np.testing.assert_array_equal(acc, got)
    # Band 0 summed over the volume: the flux of the lamps inside, 4 pi I, over 4 pi, times
    # the projection of a constant, 4 pi Y00 = 2 sqrt(pi) (point_lights.glsl); band 1 is 0.
    cells = grid.cell_of(positions)
    inside = np.all((cells >= 0) & (cells < grid.n), axis=1)
    assert 150 < np.sum(~inside) < 350
    flux = 4 * math.pi * intensities[inside].sum(axis=0)
    np.testing.assert_allclose(
        got[..., 0].sum(axis=(0, 1, 2)), flux / (4 * math.pi) * 2 * math.sqrt(math.pi), rtol=1e-5
    )
    assert np.abs(got[..., 1:]).max() == 0.0


def _axes(rng, count):
    """Unit axes for every other lamp (emissive triangles), zero (isotropic) for the rest."""
    axes = rng.normal(size=(count, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    axes[::2] = 0.0
    return axes


def test_lamps_and_vpls_share_one_injection(ctx, programs, lamp_buffer):
    rng = np.random.default_rng(4)
    grid = Grid((0.0, 0.0, 0.0), 0.5, 12)
    side = 32
    pos = rng.uniform(0.5, 5.5, (side * side, 3))
    n = rng.normal(size=(side * side, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    flux = rng.uniform(0.0, 2.0, (side * side, 3))
    rsm = _FakeRSM(ctx, pos, n, flux, side)
    positions = rng.uniform(0.5, 5.5, (300, 3))
    intensities = rng.uniform(0.0, 0.5, (300, 3))
    axes = _axes(rng, 300)
    lamp_buffer.upload(LampSet(positions, intensities, np.full(300, np.inf), axes))
    got, _ = _inject(ctx, programs, grid, lamp_buffer, intensities, [rsm], float(flux.sum()))
    rsm.release()
    expected = reference.inject(grid, pos, n, flux) + inject_point_lights(
        grid, positions, intensities, axes
    )
    np.testing.assert_allclose(got, expected, rtol=1e-3, atol=1e-5 * np.abs(expected).max())


class _FakeGBuffer:
    """G-buffer textures of given surface points (H, W, 3), their patches' areas (H, W) in
    the normal's w; `valid` False: no surface."""

    def __init__(self, ctx, points, normals, albedo, valid, area):
        def tex(values, w):
            data = np.concatenate([values, w[..., None]], axis=-1).astype(np.float32)
            return ctx.texture(points.shape[1::-1], 4, data.tobytes(), dtype="f4")

        ones = valid.astype(np.float32)
        self.position = tex(points * valid[..., None], ones)
        self.normal, self.albedo = tex(normals, area * ones), tex(albedo, ones)

    def release(self):
        for t in (self.position, self.normal, self.albedo):
            t.release()


def test_tiled_direct_light_equals_the_brute_force_sum(ctx, programs, lamp_buffer):
    rng = np.random.default_rng(5)
    h, w = 45, 70  # not whole tiles: the edge tiles are partly outside the image
    v, u = np.mgrid[0:h, 0:w] / 10.0
    # A bumpy floor (y up) seen from above, so that tiles cover separate patches of it.
    points = np.stack([u, 0.3 * np.sin(u) * np.cos(v), v], axis=-1)
    normals = rng.normal(size=(h, w, 3)) * 0.3 + (0, 1, 0)
    normals /= np.linalg.norm(normals, axis=-1, keepdims=True)
    albedo = rng.uniform(0.1, 0.9, (h, w, 3))
    valid = rng.uniform(size=(h, w)) > 0.1
    valid[:16, :16] = False  # an empty tile
    count = 700  # more than two batches of 256
    positions = np.column_stack(
        [rng.uniform(-1, 8, count), rng.uniform(0.05, 1.5, count), rng.uniform(-1, 5.5, count)]
    )
    intensities = rng.uniform(0.0, 1.0, (count, 3))
    ranges = rng.uniform(0.2, 2.5, count)  # most lamps reach a few tiles only
    axes, soft = _axes(rng, count), rng.uniform(0.0, 0.01, count) * (np.arange(count) % 2)
    lamp_buffer.upload(LampSet(positions, intensities, ranges, axes, soft))
    area = rng.uniform(1e-4, 1e-2, (h, w))
    gbuffer = _FakeGBuffer(ctx, points, normals, albedo, valid, area)
    base = rng.uniform(0.0, 0.2, (h, w, 4)).astype(np.float32)  # what the direct pass wrote
    radiance = ctx.texture((w, h), 4, base.tobytes(), dtype="f4")
    bounce = ctx.texture((w, h), 4, np.full((h, w, 4), 7.0, np.float32).tobytes(), dtype="f4")
    TiledDirectPass(ctx, programs).run(gbuffer, radiance, lamp_buffer, bounce)
    got = np.frombuffer(radiance.read(), np.float32).reshape(h, w, 4)
    flux = np.frombuffer(bounce.read(), np.float32).reshape(h, w, 4)[..., :3]
    radiance.release(), bounce.release(), gbuffer.release()
    expected = base.astype(np.float64)
    expected[..., :3][valid] += direct_radiance(
        points[valid], normals[valid], albedo[valid], positions, intensities, ranges, axes, soft
    )
    np.testing.assert_allclose(got, expected, rtol=1e-4, atol=1e-6)
    # The patches' reflected flux, albedo E A = pi L A; 0 (not the old 7) where no surface.
    lit = expected[..., :3] - base[..., :3]
    np.testing.assert_allclose(flux, np.pi * lit * (area * valid)[..., None], rtol=1e-4, atol=1e-9)
    # The ranges matter here: the sum over every lamp is a different picture.
    unbounded = direct_radiance(
        points[valid],
        normals[valid],
        albedo[valid],
        positions,
        intensities,
        np.full(count, np.inf),
        axes,
        soft,
    )
    assert unbounded.mean() > 1.2 * (expected[..., :3][valid] - base[..., :3][valid]).mean()
