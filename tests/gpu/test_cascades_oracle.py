"""Cascade passes against the numpy reference: inflow from the parent, the light handed
back to it, and the blended lookup of a rendered frame."""
import numpy as np
import pytest

import lpv
from lpv import reference
from lpv.grid import Grid
from lpv.gpu.passes.propagate import PropagatePass
from lpv.gpu.passes.transfer import TransferPass
from lpv.gpu.programs import Programs
from lpv.gpu.volume import LightVolume, VolumeTextures
from lpv.scene.model import Camera

N = 8
PARENT = Grid((-2.0, -1.0, 0.5), 0.5, N)
CHILD = Grid((-1.0, -0.5, 1.0), 0.25, N)  # nested: its cells lie in the parent's


@pytest.fixture(scope="module")
def programs(ctx):
    return Programs(ctx)


def _random_light(rng, n):
    return rng.normal(size=(n, n, n, 3, 4)) * np.array([1.0, 0.3, 0.3, 0.3]) + np.array(
        [1.0, 0, 0, 0])


def _layers(volumes):
    """(n, n, n, 3, 4) per cascade -> the z-stacked per-channel texture data."""
    return np.concatenate([v.transpose(2, 1, 0, 3, 4) for v in volumes], axis=0)  # [z, y, x]


def _upload(textures, volumes):
    data = _layers(volumes)
    for ch, tex in enumerate(textures.channels):
        tex.write(np.ascontiguousarray(data[:, :, :, ch, :], np.float32).tobytes())


def _read(textures, layers):
    data = np.stack([np.frombuffer(t.read(), np.float32).reshape(layers * N, N, N, 4)
                     for t in textures.channels], axis=3)  # [z, y, x, ch, k]
    return [data[c * N:(c + 1) * N].transpose(2, 1, 0, 3, 4) for c in range(layers)]


def test_inflow_from_the_parent_matches_oracle(ctx, programs):
    rng = np.random.default_rng(7)
    parent_acc = np.abs(_random_light(rng, N))
    own = _random_light(rng, N) * 0.1
    textures = VolumeTextures(ctx, N, 2)
    _upload(textures, [np.zeros_like(own), parent_acc])
    first, spare, acc = (LightVolume(ctx, N) for _ in range(3))
    first.write(own)
    acc.write(own)
    PropagatePass(ctx, programs).run(CHILD, 3, first, spare, acc,
                                     inflow=(textures, [CHILD, PARENT], 1))
    shell = reference.inflow_shell(parent_acc, PARENT, CHILD)
    expected, _ = reference.propagate(own, 3, inflow=shell)
    without, _ = reference.propagate(own, 3)
    got = acc.read()
    assert np.abs(expected - without).max() > 0.1 * np.abs(without).max()  # inflow matters
    np.testing.assert_allclose(got, expected, rtol=1e-3, atol=2e-3 * np.abs(expected).max())
    for v in (first, spare, acc, textures):
        v.release()


def test_transfer_to_the_parent_matches_oracle(ctx, programs):
    rng = np.random.default_rng(8)
    child, parent = _random_light(rng, N), _random_light(rng, N)
    textures = VolumeTextures(ctx, N, 2)
    _upload(textures, [child, parent])
    TransferPass(ctx, programs).run([CHILD, PARENT], 0, textures)
    got_child, got_parent = _read(textures, 2)
    expected = reference.transfer(child, CHILD, parent, PARENT)
    assert np.any(expected != parent) and np.any(expected == parent)  # some cells, not all
    np.testing.assert_array_equal(got_child, child.astype(np.float32))
    np.testing.assert_allclose(got_parent, expected, rtol=1e-5, atol=1e-6)
    textures.release()


def test_cascaded_shading_matches_oracle_lookup(ctx):
    """A camera inside sunroom, close to the sofa: 3 cascades by default, the finer two on
    the sofa and the floor near it. The indirect AOV equals albedo/pi times the oracle's
    blended irradiance from the GPU's own cascade layers."""
    renderer = lpv.Renderer(lpv.Settings(width=96, height=96, grid=16), ctx=ctx)
    camera = Camera(position=(-0.6, 1.2, 0.6), target=(-1.6, 0.2, -0.9), fov=60.0)
    frame = renderer.render(lpv.load_scene("sunroom"), camera,
                            aovs=("indirect", "albedo", "normal", "position"))
    assert len(frame.grids) == 3
    textures = renderer._sized["volumes"][1].textures
    n = frame.grids[0].n
    data = np.stack([np.frombuffer(t.read(), np.float32).reshape(3 * n, n, n, 4)
                     for t in textures.channels], axis=3)
    volumes = [data[c * n:(c + 1) * n].transpose(2, 1, 0, 3, 4) for c in range(3)]
    pos = frame.aovs["position"]
    valid = np.linalg.norm(frame.aovs["normal"], axis=-1) > 0.5
    e = reference.cascaded_irradiance(volumes, frame.grids, pos[valid], frame.aovs["normal"][valid],
                                      damping=renderer.settings.damping)
    expected = frame.aovs["albedo"][valid] / np.pi * e
    got = frame.aovs["indirect"][valid]
    # The finer cascades take part in the picture (measured: 0.7% and 20% of the pixels
    # with weight > 1/2 in the finest and the middle one).
    weights = [reference.cascades.weight(g, pos[valid]) for g in frame.grids[:2]]
    assert np.mean(weights[0] > 0) > 0.005 and np.mean(weights[1] > 0.5) > 0.1
    np.testing.assert_allclose(got, expected, rtol=0.03, atol=0.01 * expected.max())
    assert np.abs(got - expected).mean() < 0.01 * expected.mean()
    renderer.release()
