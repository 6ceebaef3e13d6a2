"""Cascade passes against the numpy reference: inflow from the parent, and the lookup of a
rendered frame, which takes each stretch of the light's path from one cascade."""

import numpy as np

import lpv
from lpv import reference
from lpv.gpu.passes.propagate import FarSplit, Inflow, PropagatePass, Volumes
from lpv.gpu.volume import LightVolume, VolumeTextures
from lpv.grid import Grid
from lpv.scene.model import Camera

N = 8
PARENT = Grid((-2.0, -1.0, 0.5), 0.5, N)
CHILD = Grid((-1.0, -0.5, 1.0), 0.25, N)  # nested: its cells lie in the parent's


def _random_light(rng, n):
    return rng.normal(size=(n, n, n, 3, 4)) * np.array([1.0, 0.3, 0.3, 0.3]) + np.array(
        [1.0, 0, 0, 0]
    )


def test_inflow_from_the_parent_and_far_light_match_oracle(ctx, programs):
    """The nested grid takes in its parent's light of its first far_from(near_steps) steps (its
    accumulated light less its far light) and, asked to, sums its own light beyond its
    first step apart (`far`)."""
    rng = np.random.default_rng(7)
    parent_acc = np.abs(_random_light(rng, N))
    parent_far = 0.3 * np.abs(_random_light(rng, N))
    own = _random_light(rng, N) * 0.1
    textures, fars = VolumeTextures(ctx, N, 2), VolumeTextures(ctx, N, 2)
    textures.write([np.zeros_like(own), parent_acc])
    fars.write([np.zeros_like(own), parent_far])
    first, spare, acc, far = (LightVolume(ctx, N) for _ in range(4))
    first.write(own)
    acc.write(own)
    far.write(np.ones_like(own))  # cleared by the pass
    PropagatePass(ctx, programs).run(
        CHILD,
        3,
        Volumes(first, spare, acc),
        inflow=Inflow(textures, fars, [CHILD, PARENT], 1),
        far=FarSplit(far, 1),
    )
    shell = reference.inflow_shell(parent_acc - parent_far, PARENT, CHILD)
    expected, _ = reference.propagate(own, 3, inflow=shell)
    after_one, _ = reference.propagate(own, 1, inflow=shell)
    without, _ = reference.propagate(own, 3)
    got = acc.read()
    assert np.abs(expected - without).max() > 0.1 * np.abs(without).max()  # inflow matters
    np.testing.assert_allclose(got, expected, rtol=1e-3, atol=2e-3 * np.abs(expected).max())
    np.testing.assert_allclose(
        far.read(), expected - after_one, rtol=1e-3, atol=2e-3 * np.abs(expected).max()
    )
    for v in (first, spare, acc, far, textures, fars):
        v.release()


def test_cascaded_shading_matches_oracle_lookup(ctx):
    """A camera inside sunroom, close to the sofa: 4 cascades by default (3 within the scene
    and one twice its size, lpv/cascades.py BEYOND), the finer two on the sofa and the floor
    near it. The indirect AOV equals albedo/pi times the oracle's
    irradiance from the GPU's own cascade layers: each point's finest cascade, blended at
    its border, and the coarser ones' light beyond their first far_from(near_steps) steps."""
    renderer = lpv.Renderer(
        lpv.Settings(width=96, height=96, grid=16, gi="lpv", edge_aa=False), ctx=ctx
    )
    camera = Camera(position=(-0.6, 1.2, 0.6), target=(-1.6, 0.2, -0.9), fov=60.0)
    frame = renderer.render(
        lpv.load_scene("sunroom"), camera, aovs=("indirect", "albedo", "normal", "position")
    )
    assert len(frame.grids) == 4
    volumes = renderer.volumes().textures.read()
    fars = renderer.volumes().fars.read()
    pos = frame.aovs["position"]
    valid = np.linalg.norm(frame.aovs["normal"], axis=-1) > 0.5
    e = reference.cascaded_irradiance(
        volumes,
        frame.grids,
        pos[valid],
        frame.aovs["normal"][valid],
        damping=renderer.settings.damping,
        fars=fars,
    )
    finest_only = reference.cascaded_irradiance(
        volumes,
        frame.grids,
        pos[valid],
        frame.aovs["normal"][valid],
        damping=renderer.settings.damping,
    )
    # The coarser cascades' farther stretches add light (measured: 0.43 of the total; 0.33
    # with 3 cascades, the coarsest the scene's size).
    assert (e - finest_only).mean() > 0.1 * e.mean()
    expected = frame.aovs["albedo"][valid] / np.pi * e
    got = frame.aovs["indirect"][valid]
    # The finer cascades take part in the picture (measured: 4.1% of the pixels with weight
    # > 0 in the finest, 20% with weight > 1/2 in the next).
    weights = [reference.cascades.weight(g, pos[valid]) for g in frame.grids[:2]]
    assert np.mean(weights[0] > 0) > 0.005 and np.mean(weights[1] > 0.5) > 0.1
    np.testing.assert_allclose(got, expected, rtol=0.03, atol=0.01 * expected.max())
    assert np.abs(got - expected).mean() < 0.01 * expected.mean()
    renderer.release()
