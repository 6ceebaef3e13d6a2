"""The gathered volume (--gi gathered) on the GPU against reference/gather.py, and the
paper's propagation kernel against reference.propagate(kernel="paper")."""

import types

import moderngl
import numpy as np
import pytest

from lpv import reference
from lpv.gpu.passes import gather_volume
from lpv.gpu.passes.gather_volume import EmitterMap, GatheredVolumePass, Occluders
from lpv.gpu.passes.geometry import GV_RANGE
from lpv.gpu.passes.propagate import PropagatePass, Volumes
from lpv.gpu.volume import LightVolume
from lpv.grid import Grid
from lpv.reference import gather as oracle


def _random_map(ctx, rng, height, width, holes=0.2):
    """Map-like textures (flux; normal, area in w; position, 1 in w where valid) and the
    same arrays for the oracle."""
    position = np.zeros((height, width, 4), np.float32)
    position[..., :3] = rng.random((height, width, 3))
    position[..., 3] = rng.random((height, width)) > holes
    normal = np.zeros((height, width, 4), np.float32)
    n = rng.normal(size=(height, width, 3))
    normal[..., :3] = n / np.linalg.norm(n, axis=-1, keepdims=True)
    normal[..., 3] = rng.random((height, width)) * 0.01
    flux = np.zeros((height, width, 3), np.float32)
    flux[...] = rng.random((height, width, 3)) * 0.1
    return _textures(ctx, flux, normal, position), (flux, normal, position)


def _textures(ctx, flux, normal, position):
    height, width = flux.shape[:2]

    def tex(a):
        return ctx.texture(
            (width, height), 4, np.ascontiguousarray(a, np.float32).tobytes(), dtype="f4"
        )

    rgba = np.concatenate([flux, np.zeros((height, width, 1), np.float32)], -1)
    return types.SimpleNamespace(flux=tex(rgba), normal=tex(normal), position=tex(position))


def _tree(monkeypatch, fan, levels):
    """Another shape of the record tree, in the oracle and the GPU passes alike."""
    monkeypatch.setattr(oracle, "FAN", fan)
    monkeypatch.setattr(oracle, "LEVELS", levels)
    monkeypatch.setattr(oracle, "SPAN", oracle.LEAF * fan ** (levels - 1))
    monkeypatch.setitem(gather_volume.DEFINES, "FAN", fan)
    monkeypatch.setitem(gather_volume.DEFINES, "LEVELS", levels)


@pytest.mark.parametrize("fan, levels", [(oracle.FAN, oracle.LEVELS), (2, 5), (2, 2)])
def test_gathered_volume_matches_oracle(ctx, programs, monkeypatch, fan, levels):
    """Two maps, one not a multiple of the tree's blocks, with holes: the tree and every
    cell's gather as the oracle has them, for the default tree and for a quadtree 5 and 2
    levels deep (the walk nests up to 5 levels)."""
    _tree(monkeypatch, fan, levels)
    rng = np.random.default_rng(2)
    maps = [_random_map(ctx, rng, 70, 50), _random_map(ctx, rng, 64, 64)]
    gather = GatheredVolumePass(ctx, programs)
    gather.build([m for m, _ in maps])
    grid = Grid((-0.2, -0.1, -0.3), 0.2, 7)
    out = LightVolume(ctx, grid.n)
    gather.gather(grid, out)
    expected = oracle.gather(grid, [oracle.build_levels(*arrays) for _, arrays in maps])
    np.testing.assert_allclose(out.read(), expected, rtol=1e-4, atol=1e-5 * np.abs(expected).max())
    gather.release()
    out.release()


def test_sparse_gather_fills_the_cells_the_lookup_reads(ctx, programs):
    """With marks from G-buffer-like points, the marked cells hold what the dense gather
    gives and the others nothing; every cell a point's trilinear lookup reads (and its
    damping: the same cells) is marked, in each cascade that takes a share."""
    rng = np.random.default_rng(5)
    map_, _ = _random_map(ctx, rng, 32, 32)
    gather = GatheredVolumePass(ctx, programs)
    gather.build([map_])
    grids = [Grid((0.2, 0.2, 0.2), 0.075, 8), Grid((-0.1, -0.1, -0.1), 0.15, 8)]
    side = 16
    points = np.zeros((side, side, 4), np.float32)
    points[..., :3] = 0.3 + 0.4 * rng.random((side, side, 3))
    points[..., 3] = 1.0
    normals = np.zeros((side, side, 4), np.float32)
    normals[..., 1] = 1.0
    gbuffer = types.SimpleNamespace(
        position=ctx.texture((side, side), 4, points.tobytes(), dtype="f4"),
        normal=ctx.texture((side, side), 4, normals.tobytes(), dtype="f4"),
    )
    gather.mark(gbuffer, grids, 0.5)
    marks = np.frombuffer(gather.marks.read(), np.uint32).reshape(2, 8, 8, 8)  # [c, z, y, x]
    shares = reference.cascades.shares(grids, points[..., :3].reshape(-1, 3))
    for c, grid in enumerate(grids):
        dense, sparse = LightVolume(ctx, 8), LightVolume(ctx, 8)
        gather.gather(grid, dense)
        gather.gather(grid, sparse, layer=c)
        marked = marks[c].transpose(2, 1, 0) > 0  # [x, y, z]
        np.testing.assert_array_equal(sparse.read()[marked], dense.read()[marked])
        assert np.all(sparse.read()[~marked] == 0.0) and marked.sum() < marked.size
        taken = shares[c][0] > 0
        p = points[..., :3].reshape(-1, 3)[taken] + 0.5 * grid.cell_size * np.array([0, 1, 0])
        t = grid.to_texture(p) * grid.n - 0.5
        for corner in np.ndindex(2, 2, 2):
            cells = np.clip(np.floor(t).astype(int) + corner, 0, grid.n - 1)
            assert marked[cells[:, 0], cells[:, 1], cells[:, 2]].all()
        dense.release(), sparse.release()
    gather.release()


@pytest.mark.parametrize("open_from, bound", [(oracle.OPEN_FROM, 0.055), (0.25, 0.012)])
def test_tree_keeps_the_flux_and_opening_matches_a_gather_of_every_texel(
    monkeypatch, open_from, bound
):
    """Every level holds the map's flux; the tree's gather is close to reading every texel
    as its own VPL (a lit floor, cells above it): mean |error| of band 0 measured 0.044 at
    the default opening (0.5 to 1), 0.008 opening from 0.25 to 0.5 (0.096 and 0.019 when a
    record's beam took the sum of its texels' areas rather than their mean)."""
    monkeypatch.setattr(oracle, "OPEN_FROM", open_from)
    monkeypatch.setattr(oracle, "OPEN_TO", 2 * open_from)
    rng = np.random.default_rng(1)
    side = 40
    ys, xs = np.mgrid[0:side, 0:side]
    position = np.zeros((side, side, 4))
    position[..., 0], position[..., 2], position[..., 3] = (xs + 0.5) / side, (ys + 0.5) / side, 1
    normal = np.zeros((side, side, 4))
    normal[..., 1], normal[..., 3] = 1.0, 1.0 / side**2
    flux = rng.random((side, side, 3)) * 0.01
    levels = oracle.build_levels(flux, normal, position)
    for level in levels:
        np.testing.assert_allclose(level["flux"].sum(0), flux.reshape(-1, 3).sum(0), rtol=1e-12)
    grid = Grid((-0.25, 0.05, -0.25), 0.15, 6)
    got = oracle.gather(grid, [levels])
    texels = {
        "position": position[..., :3].reshape(-1, 3),
        "normal": normal[..., :3].reshape(-1, 3),
        "flux": flux.reshape(-1, 3),
        "area": normal[..., 3].reshape(-1),
    }
    idx = np.stack(np.meshgrid(*(np.arange(6),) * 3, indexing="ij"), -1).reshape(-1, 3)
    cells = np.asarray(grid.origin) + (idx + 0.5) * grid.cell_size
    every = np.broadcast_to(np.arange(side * side), (len(cells), side * side))
    e, w, _ = oracle._beam(texels, every, cells, grid.cell_size)
    want = grid.cell_size**2 * np.einsum("crk,crs->cks", e, reference.lookup.sh.basis(w))
    error = np.abs(got - want.reshape(got.shape))[..., 0].mean() / np.abs(want[..., 0]).mean()
    assert error < bound


def test_a_cell_on_a_vpl_reads_it_at_the_cells_mean_distance():
    """No spike: a VPL at a cell's centre gives E = Phi / (pi (K h^2 + A / pi)), the mean of
    1 / d^2 over the cell (K = 0.1303) in place of 1 / 0. In polar coordinates that mean is
    the integral over directions of the distance R(w) = 1 / (2 max|w_i|) to the unit
    cube's face: quadrature on a Fibonacci sphere."""
    i = np.arange(200000) + 0.5
    z = 1.0 - 2.0 * i / len(i)
    phi = np.pi * (1.0 + 5.0**0.5) * i
    w = np.stack([np.sqrt(1 - z * z) * np.cos(phi), np.sqrt(1 - z * z) * np.sin(phi), z], 1)
    mean = 4.0 * np.pi * np.mean(0.5 / np.abs(w).max(1))
    assert abs(1.0 / mean - oracle.K_CELL) < 2e-4
    level = {
        "position": np.zeros((1, 3)),
        "normal": np.array([[0.0, 0.0, 1.0]]),
        "flux": np.ones((1, 3)),
        "area": np.zeros(1),
        "radius": np.zeros(1),
    }
    e, _, _ = oracle._beam(level, np.zeros((1, 1), int), np.array([[0.0, 0.0, 1e-9]]), 0.1)
    np.testing.assert_allclose(e[0, 0], 1.0 / (np.pi * oracle.K_CELL * 0.01), rtol=1e-6)


def test_paper_kernel_keeps_0_3686_of_a_uniform_fields_direction():
    """REFERENCE.md: re-emitted as cosine lobes about the face normals, the band-1 part of a
    spatially uniform field keeps 0.3686 a step, band 0 all of it (the beam keeps both)."""
    vol = np.zeros((9, 9, 9, 3, 4))
    vol[..., 0] = 1.0
    vol[..., 3] = 0.3
    after = reference.propagate_step(vol, kernel="paper")[4, 4, 4]
    np.testing.assert_allclose(after[:, 0], 1.0, rtol=1e-9)
    np.testing.assert_allclose(after[:, 3] / 0.3, 0.3686, atol=5e-4)


@pytest.mark.parametrize("iterations", [1, 4])
def test_paper_kernel_matches_oracle(ctx, programs, iterations):
    rng = np.random.default_rng(7)
    n = 8
    grid = Grid((0.0, 0.0, 0.0), 1.0, n)
    vol = np.zeros((n, n, n, 3, 4))
    vol[..., 0] = rng.uniform(0.0, 1.0, (n, n, n, 3))
    vol[..., 1:] = rng.uniform(-0.3, 0.3, (n, n, n, 3, 3)) * vol[..., :1]
    first, spare, acc = (LightVolume(ctx, n) for _ in range(3))
    first.write(vol)
    acc.write(vol)
    PropagatePass(ctx, programs).run(grid, iterations, Volumes(first, spare, acc), kernel="paper")
    expected, _ = reference.propagate(vol, iterations, kernel="paper")
    beam, _ = reference.propagate(vol, iterations)
    np.testing.assert_allclose(acc.read(), expected, rtol=1e-4, atol=1e-5 * np.abs(expected).max())
    assert np.abs(expected - beam).max() > 1e-2 * np.abs(expected).max()  # a different kernel
    for v in (first, spare, acc):
        v.release()


@pytest.mark.parametrize(
    "planes, middle, surfaces, coarsest",
    [
        (False, 0, True, False),
        (True, 0, True, False),
        (True, 1, True, False),
        (False, 2, True, False),
        (True, 1, False, False),
        (True, 1, True, True),
        (False, 2, True, True),
    ],
)
def test_gathered_volume_through_the_geometry_volumes_matches_oracle(
    ctx, programs, monkeypatch, planes, middle, surfaces, coarsest
):
    """Random occluders in the cascade's geometry volume and the coarsest's: every top
    record's light (and its descendants') through both, as the oracle's transmittance(),
    by samples and by planes (VIS_PLANES), with MIDDLE_SAMPLES the middle records' own,
    and for a tree of emitter cells (`surfaces` False: by samples, the tops' alone).
    `coarsest`: the cascade is the coarsest, one texture for both (ONE_VOLUME)."""
    monkeypatch.setattr(oracle, "VIS_PLANES", planes)
    monkeypatch.setattr(oracle, "MIDDLE_SAMPLES", middle)
    rng = np.random.default_rng(4)
    _, arrays = _random_map(ctx, rng, 48, 40, holes=0.0)
    ys, xs = np.mgrid[0:48, 0:40]
    arrays[2][..., :3] = np.stack([xs / 80.0, 0.02 * rng.random((48, 40)), ys / 96.0], -1)
    arrays[1][..., :3] = (0.0, 1.0, 0.0)  # a floor patch 0.5 m across, facing the grid
    maps = [(_textures(ctx, *arrays), arrays)]
    gather = GatheredVolumePass(ctx, programs)
    gather.build([m for m, _ in maps])
    # cells 0.1-0.85 m over the patch: its tops (radius about 0.3 m) open for the nearer ones
    grid, coarse_grid = Grid((-0.2, 0.05, -0.2), 0.1, 8), Grid((-0.8, -0.2, -0.8), 0.25, 8)
    textures, axes = [], []
    for _ in range(2):
        texels = (rng.random((9, 9, 9, 4)) * 80 * (rng.random((9, 9, 9, 1)) < 0.3)).astype(np.uint8)
        # Float texels of the 8-bit values, so that the GPU filters them as the oracle
        # does (llvmpipe filters 8-bit textures with 8-bit weights: a few 1e-3 of a value).
        texture = ctx.texture3d((9, 9, 9), 4, (texels / 255.0).astype("f4").tobytes(), dtype="f4")
        texture.filter = (moderngl.LINEAR, moderngl.LINEAR)
        texture.repeat_x = texture.repeat_y = texture.repeat_z = False
        textures.append(texture)
        axes.append(GV_RANGE * texels[..., :3].transpose(2, 1, 0, 3) / 255.0)  # [x, y, z]
    if coarsest:
        textures[1].release()
        textures[1], axes[1], coarse_grid = textures[0], axes[0], grid
    out, free = LightVolume(ctx, grid.n), LightVolume(ctx, grid.n)
    occluders = Occluders(textures[0], textures[1], coarse_grid)
    gather.gather(grid, out, occluders=occluders, surfaces=surfaces)
    gather.gather(grid, free)
    levels = [oracle.build_levels(*arrays) for _, arrays in maps]
    expected = oracle.gather(grid, levels, (axes[0], axes[1], coarse_grid), surfaces=surfaces)
    scale = np.abs(expected).max()
    np.testing.assert_allclose(out.read(), expected, rtol=1e-4, atol=1e-5 * scale)
    blocked = oracle.gather(grid, levels)[..., 0].sum() - expected[..., 0].sum()
    assert blocked > 0.05 * oracle.gather(grid, levels)[..., 0].sum()  # the occluders bite
    np.testing.assert_allclose(
        free.read(), oracle.gather(grid, levels), rtol=1e-4, atol=1e-5 * scale
    )
    for t in set(textures):
        t.release()
    gather.release(), out.release(), free.release()


def test_three_band_gather_matches_oracle_and_keeps_the_two_band_coefficients(ctx, programs):
    """--sh-bands 3: every cell's 9 coefficients per colour as the oracle has them, through
    the geometry volume; its first 4 are the 2-band gather's (the bands are orthogonal)."""
    rng = np.random.default_rng(5)
    maps = [_random_map(ctx, rng, 40, 48)]
    gather = GatheredVolumePass(ctx, programs)
    gather.build([m for m, _ in maps])
    grid = Grid((-0.2, -0.1, -0.3), 0.2, 7)
    three, two = LightVolume(ctx, grid.n, bands=3), LightVolume(ctx, grid.n)
    gather.gather(grid, three)
    gather.gather(grid, two)
    levels = [oracle.build_levels(*arrays) for _, arrays in maps]
    expected = oracle.gather(grid, levels, bands=3)
    assert expected.shape == (7, 7, 7, 3, 9)
    scale = np.abs(expected).max()
    np.testing.assert_allclose(three.read(), expected, rtol=1e-4, atol=1e-5 * scale)
    np.testing.assert_allclose(three.read()[..., :4], two.read(), rtol=1e-5, atol=1e-6 * scale)
    assert np.abs(expected[..., 4:]).max() > 0.1 * scale  # band 2 carries light
    total = LightVolume(ctx, grid.n, bands=3)  # bounces > 1 add each bounce to a total
    total.write(np.zeros_like(expected))
    for _ in range(2):
        gather.gather(grid, three, total=total)
    np.testing.assert_allclose(total.read(), 2 * expected, rtol=1e-4, atol=2e-5 * scale)
    for obj in (gather, three, two, total):
        obj.release()


def test_three_band_planes_round_trip(ctx):
    """LightVolume and VolumeTextures keep 9 coefficients per colour in 7 vec4 planes."""
    from lpv.gpu.volume import VolumeTextures

    rng = np.random.default_rng(6)
    volume = rng.normal(size=(5, 5, 5, 3, 9)).astype(np.float32)
    light = LightVolume(ctx, 5, bands=3)
    light.write(volume)
    np.testing.assert_array_equal(light.read(), volume)
    textures = VolumeTextures(ctx, 5, layers=2, bands=3)
    textures.upload(light, layer=1)
    np.testing.assert_array_equal(textures.read()[1], volume)
    textures.write([volume[::-1], volume])
    np.testing.assert_array_equal(textures.read()[0], volume[::-1])
    light.release()
    textures.release()


def test_three_band_shading_matches_oracle_lookup(gathered_lookup):
    """cornell with one gathered 3-band volume: the indirect AOV is albedo/pi times the
    oracle's damped 9-coefficient irradiance from the GPU's own volume, read half a cell out
    along the normal (gi/gathering.py LOOKUP_OFFSET)."""
    frame, cascade, volume, _, valid, points, n = gathered_lookup("cornell")
    assert volume.shape[-1] == 9
    e = reference.irradiance(volume, cascade["grid"], points, n, damping=True)
    expected = frame.aovs["albedo"][valid] / np.pi * e
    got = frame.aovs["indirect"][valid]
    # GPU trilinear filtering uses 8-bit weights: 2% of the local value plus a floor.
    np.testing.assert_allclose(got, expected, rtol=0.02, atol=0.01 * expected.max())
    assert np.abs(got - expected).mean() < 0.01 * expected.mean()


def _geometry_textures(ctx, rng, m, held=0.3):
    """A random geometry volume (m^3): occluder (8-bit) and albedo textures, and the
    arrays GeometryPass.read() gives for them [x, y, z]."""
    texels = (rng.random((m, m, m, 4)) * 120 * (rng.random((m, m, m, 1)) < held)).astype(np.uint8)
    coverage = GV_RANGE * texels[..., :3].astype(np.float32).sum(-1, keepdims=True) / 255.0
    albedo = np.concatenate([coverage * rng.random((m, m, m, 3)), coverage], -1).astype(np.float32)
    occluders = ctx.texture3d((m, m, m), 4, texels.tobytes(), dtype="f1")
    albedo_texture = ctx.texture3d((m, m, m), 4, albedo.tobytes(), dtype="f4")
    for t in (occluders, albedo_texture):
        t.repeat_x = t.repeat_y = t.repeat_z = False
    axes = GV_RANGE * texels[..., :3].transpose(2, 1, 0, 3) / 255.0
    return (occluders, albedo_texture), (axes, albedo.transpose(2, 1, 0, 3))


def _light(rng, n):
    """A random bounce-1 volume: positive band 0, band 1 within it."""
    vol = np.zeros((n, n, n, 3, 4))
    vol[..., 0] = rng.uniform(0.0, 1.0, (n, n, n, 3))
    vol[..., 1:] = rng.uniform(-0.5, 0.5, (n, n, n, 3, 3)) * vol[..., :1]
    return vol


@pytest.mark.parametrize("with_camera, damping", [(False, True), (True, True), (False, False)])
def test_next_bounce_emitters_and_their_gather_match_oracle(ctx, programs, with_camera, damping):
    """The emitter map of a random geometry volume lit by a random volume (normals turned
    to the light, irradiance half a cell out, damped or not, rho E A; with a camera's
    geometry volume its cells where it holds any), then every cell's gather from its tree,
    as the oracle has them."""
    rng = np.random.default_rng(11)
    n = 7
    grid = Grid((-0.3, 0.1, -0.2), 0.15, n)
    (occ, alb), (axes, albedo) = _geometry_textures(ctx, rng, n + 1)
    (cam_occ, cam_alb), camera = _geometry_textures(ctx, rng, n + 1)
    light_array = _light(rng, n)
    light = LightVolume(ctx, n)
    light.write(light_array)
    emitters = EmitterMap(ctx, programs, n)
    emitters.run(grid, light, occ, alb, (cam_occ, cam_alb) if with_camera else None, damping)
    expected = oracle.emitters(
        grid, axes, albedo, light_array, camera if with_camera else None, damping
    )
    if with_camera:  # the camera's cells replace the others'
        alone = oracle.emitters(grid, axes, albedo, light_array)
        assert np.abs(alone[0] - expected[0]).max() > 0.1 * np.abs(expected[0]).max()
    got = emitters.read()
    assert expected[2][..., 3].sum() > 50  # held cells
    for g, e in zip(got, expected):
        np.testing.assert_allclose(g, e, rtol=1e-4, atol=1e-5 * np.abs(e).max())
    gather = GatheredVolumePass(ctx, programs)
    gather.build([emitters])
    out = LightVolume(ctx, n)
    gather.gather(grid, out)
    want = oracle.gather(grid, [oracle.build_levels(*expected)])
    np.testing.assert_allclose(out.read(), want, rtol=1e-3, atol=1e-5 * np.abs(want).max())
    for obj in (occ, alb, cam_occ, cam_alb, light, emitters, gather, out):
        obj.release()


def test_occluder_marks_and_accumulated_gather(ctx, programs):
    """mark_occluders marks the cells around the held geometry cells (oracle's
    occluder_marks), and a gather with `total` adds its light to it."""
    rng = np.random.default_rng(12)
    n = 6
    grid = Grid((0.0, 0.0, 0.0), 0.2, n)
    (occ, alb), (_, albedo) = _geometry_textures(ctx, rng, n + 1, held=0.05)
    map_, _ = _random_map(ctx, rng, 16, 16)
    gather = GatheredVolumePass(ctx, programs)
    gather.build([map_])
    points = np.zeros((4, 4, 4), np.float32)
    gbuffer = types.SimpleNamespace(
        position=ctx.texture((4, 4), 4, points.tobytes(), dtype="f4"),  # no surfaces
        normal=ctx.texture((4, 4), 4, points.tobytes(), dtype="f4"),
    )
    gather.mark(gbuffer, [grid], 0.5)
    gather.mark_occluders(alb, grid, 0)
    marks = np.frombuffer(gather.marks.read(), np.uint32).reshape(n, n, n).transpose(2, 1, 0)
    want = oracle.occluder_marks(n, albedo)
    assert 0 < want.sum() < want.size
    np.testing.assert_array_equal(marks > 0, want)
    out, total = LightVolume(ctx, n), LightVolume(ctx, n)
    before = _light(rng, n)
    total.write(before)
    gather.gather(grid, out, total=total)
    np.testing.assert_allclose(total.read(), before + out.read(), rtol=1e-5, atol=1e-6)
    for obj in (occ, alb, gather, out, total, gbuffer.position, gbuffer.normal):
        obj.release()


def _one_record(position, normal, radius):
    """A level of one record, as build_levels() gives it."""
    return {
        "position": np.array([position], float),
        "normal": np.array([normal], float),
        "flux": np.ones((1, 3)),
        "area": np.array([np.pi * radius**2]),
        "radius": np.array([radius]),
    }


def test_visibility_reaches_into_a_records_sphere_and_skips_its_own_plane(monkeypatch):
    """A floor record of radius 0.8 m, its centre 0.5 m from a wall of coverage 1 (the
    x = 0 plane of geometry cells), lights a cell 1.125 m beyond the wall: stopping a whole
    radius (and a cell) short of the record, the segment never reached the wall and all
    the light passed (`leak`'s largest record lit the dark room so); stopping VIS_REACH =
    a quarter of it short, 0.163 passes. A floor record (radius 0.25 m) lights a cell 18
    degrees above its floor: 0.975 passes, 0.843 if the floor were not its own plane. (By
    samples: VIS_PLANES off.)"""
    monkeypatch.setattr(oracle, "VIS_PLANES", False)
    reach = oracle.VIS_REACH
    grid = Grid((-2.0, -2.0, -2.0), 0.25, 16)  # geometry cell 8 of each axis lies at 0
    wall = np.zeros((17, 17, 17, 3))
    wall[8, ..., 0] = 1.0
    floor = np.zeros((17, 17, 17, 3))
    floor[:, 8, :, 1] = 1.0
    first = np.zeros((1, 1), int)
    beyond, record = (
        np.array([[1.125, 0.625, 0.125]]),
        _one_record((-0.5, 0.125, 0.125), (0, 1, 0), 0.8),
    )
    assert oracle.transmittance(grid, beyond, record, first, (wall, wall, grid)) < 0.25
    assert oracle.transmittance(grid, beyond, record, first, (0 * wall, 0 * wall, grid)) == 1
    monkeypatch.setattr(oracle, "VIS_REACH", 1.0)
    assert oracle.transmittance(grid, beyond, record, first, (wall, wall, grid)) == 1
    monkeypatch.setattr(oracle, "VIS_REACH", reach)
    above, seen = np.array([[1.125, 0.375, 0.125]]), {}
    for normal in ((0, 1, 0), (1, 0, 0)):
        record = _one_record((0.0, 0.0, 0.0), normal, 0.25)
        seen[normal] = oracle.transmittance(grid, above, record, first, (floor, floor, grid))
    assert seen[(0, 1, 0)] > 0.95 and seen[(1, 0, 0)] < 0.9, seen


def test_visibility_stops_at_walls_on_planes_but_not_at_a_records_own_surface(monkeypatch):
    """With VIS_PLANES, transmittance() reads the occluders on the planes of geometry cells
    the segment crosses. A floor record of radius 0.8 m, its centre 0.5 m from a wall of coverage 1
    (the x = 0 plane of geometry cells), lights cells beyond the wall: none of its light
    passes, head-on or at 45 degrees (through the wall's two-cell trilinear profile, samples
    along the segment let 0.163 by, and all of it when the segment stopped a radius short:
    `leak`'s largest record lit the dark room so). A record in the corner of that wall and a
    floor, its normal between theirs, lights nothing behind the wall and all of its own side
    (its own plane is left out in front of it alone). A floor between two planes (0.6 and
    0.4 of it on either) does not block its own record's light, but a record facing along x
    there loses the 0.4 in front of it."""
    monkeypatch.setattr(oracle, "VIS_PLANES", True)
    grid = Grid((-2.0, -2.0, -2.0), 0.25, 16)  # geometry cell 8 of each axis lies at 0
    first = np.zeros((1, 1), int)
    wall = np.zeros((17, 17, 17, 3))
    wall[8, ..., 0] = 1.0
    floor = np.zeros((17, 17, 17, 3))
    floor[:, 8, :, 1] = 1.0
    record = _one_record((-0.5, 0.125, 0.125), (0, 1, 0), 0.8)
    beyond = np.array([[1.125, 0.625, 0.125], [1.125, 1.625, 0.125]])
    seen = oracle.transmittance(grid, beyond, record, np.zeros((2, 1), int), (wall, wall, grid))
    assert np.all(seen == 0), seen
    assert np.all(
        oracle.transmittance(grid, beyond, record, np.zeros((2, 1), int), (0 * wall,) * 2 + (grid,))
        == 1
    )
    monkeypatch.setattr(oracle, "VIS_END", 4.0)  # stopping 1 m short: it never reaches the wall
    assert oracle.transmittance(grid, beyond[:1], record, first, (wall, wall, grid)) == 1
    monkeypatch.setattr(oracle, "VIS_END", 0.5)
    corner = _one_record((-0.2, 0.1, 0.125), (-0.6, 0.8, 0.0), 0.8)
    room = (wall + floor, wall + floor, grid)
    behind = oracle.transmittance(grid, beyond[:1], corner, first, room)
    ahead = oracle.transmittance(grid, np.array([[-1.125, 0.625, 0.125]]), corner, first, room)
    assert behind == 0 and ahead == 1, (behind, ahead)
    split = np.zeros((17, 17, 17, 3))
    split[:, 8, :, 1], split[:, 9, :, 1] = 0.6, 0.4  # a floor at y = 0.1
    above, seen = np.array([[1.125, 0.625, 0.125]]), {}
    for normal in ((0, 1, 0), (1, 0, 0)):
        record = _one_record((0.0, 0.1, 0.125), normal, 0.25)
        seen[normal] = oracle.transmittance(grid, above, record, first, (split, split, grid))
    assert seen[(0, 1, 0)] == 1 and abs(seen[(1, 0, 0)] - 0.6) < 1e-9, seen


def test_planes_count_one_surface_per_axis_and_see_a_record_over_an_edge(monkeypatch):
    """With VIS_PLANES. A face tilted across three planes of x (0.5 of it on each) lets 0.5
    through, the share of the one it meets, where planes taken as layers let 0.125; two
    axes' walls multiply. A record over a box's edge (a 1 m box at -1 <= x, y <= 0, its top
    and its side x = 0 lit: centroid (-0.25, -0.25), normal between theirs, radius 0.79 m)
    lights a cell above and beside the box fully: its centroid, inside the box, is moved
    VIS_LIFT r = 0.40 m out along its normal; from the centroid itself 0.25 would pass. A
    cell beyond the box's far side still gets none of it."""
    monkeypatch.setattr(oracle, "VIS_PLANES", True)
    grid = Grid((-2.0, -2.0, -2.0), 0.25, 16)  # geometry cell 8 of each axis lies at 0
    first = np.zeros((1, 1), int)
    tilted = np.zeros((17, 17, 17, 3))
    tilted[9:12, ..., 0] = 0.5
    record = _one_record((-0.5, 0.125, 0.125), (1, 0, 0), 0.1)
    beyond = np.array([[1.625, 0.125, 0.125]])
    seen = oracle.transmittance(grid, beyond, record, first, (tilted, tilted, grid))
    assert seen == pytest.approx(0.5)
    both = tilted.copy()
    both[:, 8, :, 1] = 0.4  # a floor crossed too, at y = 0
    record = _one_record((-0.5, -0.375, 0.125), (1, 0, 0), 0.1)
    seen = oracle.transmittance(
        grid, np.array([[1.625, 0.375, 0.125]]), record, first, (both,) * 2 + (grid,)
    )
    assert seen == pytest.approx(0.5 * 0.6)
    box = np.zeros((17, 17, 17, 3))
    box[[4, 8], 4:9, :, 0] = 1.0  # its sides, x = -1 and 0, -1 <= y <= 0
    box[4:9, [4, 8], :, 1] = 1.0  # its bottom and top, y = -1 and 0
    edge = _one_record((-0.25, -0.25, 0.125), (np.sqrt(0.5), np.sqrt(0.5), 0.0), 0.79)
    cells = np.array([[1.125, 1.125, 0.125], [-1.625, -0.625, 0.125]])  # above, beyond it
    lifted = oracle.transmittance(grid, cells[:1], edge, first, (box, box, grid))
    shadowed = oracle.transmittance(grid, cells[1:], edge, first, (box, box, grid))
    monkeypatch.setattr(oracle, "VIS_LIFT", 0.0)
    centroid = oracle.transmittance(grid, cells[:1], edge, first, (box, box, grid))
    assert lifted == 1 and shadowed == 0 and centroid == pytest.approx(0.25), (lifted, centroid)


def test_gather_through_walls_on_planes_matches_oracle(ctx, programs, monkeypatch):
    """With VIS_PLANES, a grid of 36 cells (37 planes a side, two words of plane bits per
    axis), a wall on each of its last planes and some sparse occluders, inside and beyond it
    in the coarsest cascade's volume, and records beyond the grid: gather_planes.glsl finds
    the planes that occupied_planes() finds, and the gather through them matches the
    oracle's (the top records' alone: MIDDLE_SAMPLES 0)."""
    monkeypatch.setattr(oracle, "VIS_PLANES", True)
    monkeypatch.setattr(oracle, "MIDDLE_SAMPLES", 0)
    rng = np.random.default_rng(7)
    _, arrays = _random_map(ctx, rng, 16, 16, holes=0.1)
    arrays[2][..., :3] = (-0.6, -0.6, -0.6) + 2.4 * rng.random((16, 16, 3))
    maps = [(_textures(ctx, *arrays), arrays)]
    gather = GatheredVolumePass(ctx, programs)
    gather.build([m for m, _ in maps])
    n = 36
    grid, coarse_grid = Grid((0.1, 0.1, 0.1), 1.0 / n, n), Grid((-0.8, -0.8, -0.8), 3.0 / n, n)
    textures, axes = [], []
    for k in range(2):
        texels = rng.random((n + 1,) * 3 + (4,)) * 60 * (rng.random((n + 1,) * 3 + (1,)) < 0.02)
        texels = texels.astype(np.uint8)
        texels[:, :, 35 - 10 * k, 0] = 200  # a wall across x (texels are [z, y, x])
        texels[:, 34, :, 1] = 150  # and one across y
        texture = ctx.texture3d(
            (n + 1,) * 3, 4, (texels / 255.0).astype("f4").tobytes(), dtype="f4"
        )
        texture.filter = (moderngl.LINEAR, moderngl.LINEAR)
        texture.repeat_x = texture.repeat_y = texture.repeat_z = False
        textures.append(texture)
        axes.append(GV_RANGE * texels[..., :3].transpose(2, 1, 0, 3) / 255.0)
    out = LightVolume(ctx, grid.n)
    gather.gather(grid, out, occluders=Occluders(textures[0], textures[1], coarse_grid))
    for buffer, volume in zip(gather.planes, axes):
        words = np.frombuffer(buffer.read(), np.uint32).reshape(3, 2)
        bits = (words[:, :, None] >> np.arange(32, dtype=np.uint32)) & 1
        np.testing.assert_array_equal(
            bits.reshape(3, 64)[:, : n + 1], oracle.occupied_planes(volume)
        )
    levels = [oracle.build_levels(*arrays) for _, arrays in maps]
    cells = rng.integers(0, n, (400, 3))  # the oracle's gather of every cell takes 15 s
    expected = oracle.gather_cells(grid, cells, levels, (axes[0], axes[1], coarse_grid))
    got = out.read()[cells[:, 0], cells[:, 1], cells[:, 2]]
    np.testing.assert_allclose(got, expected, rtol=1e-4, atol=1e-5 * np.abs(expected).max())
    free = oracle.gather_cells(grid, cells, levels)
    assert expected[..., 0].sum() < 0.95 * free[..., 0].sum()  # the walls bite
    for t in textures:
        t.release()
    gather.release(), out.release()
