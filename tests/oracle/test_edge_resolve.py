"""Edge antialiasing (gpu/passes/edge_resolve.py) against its numpy oracle
(reference/edge_resolve.py), and against supersampling, the pixel mean it approximates."""

import numpy as np
import pytest

from lpv.compare import metrics
from lpv.reference import edge_resolve as oracle
from lpv.scene import load_scene


def _texels(texture) -> np.ndarray:
    """A float texture's texels (H, W, 4), row 0 at the bottom as GL has them."""
    w, h = texture.size
    dtype = {"f4": np.float32, "f2": np.float16}[texture.dtype]
    return np.frombuffer(texture.read(), dtype).reshape(h, w, 4).astype(np.float64)


@pytest.fixture(scope="module")
def cornell():
    return load_scene("cornell")


def test_on_surface_cases():
    """A sample on the pixel's plane lies on it; one off the plane by more than half a
    patch side, one across a crease (normals 90 degrees apart) and a surface sample on a
    background pixel do not; background lies on background."""
    pq, nq = np.array([0.0, 0.0, 0.0, 1.0]), np.array([0.0, 1.0, 0.0, 0.01])  # side 0.1
    cases = [
        (np.array([0.05, 0.0, 0.02, 1.0]), nq, pq, nq, True),
        (np.array([0.0, 0.06, 0.0, 1.0]), nq, pq, nq, False),
        (np.array([0.0, 0.01, 0.0, 1.0]), np.array([1.0, 0.0, 0.0, 0.01]), pq, nq, False),
        (np.array([0.0, 0.0, 0.0, 1.0]), nq, np.zeros(4), np.zeros(4), False),
        (np.zeros(4), np.zeros(4), np.zeros(4), np.zeros(4), True),
    ]
    for ps, ns, p, n, expected in cases:
        assert bool(oracle.on_surface(ps, ns, p, n)) == expected


def test_gpu_resolve_equals_the_oracle(make_renderer, cornell):
    """The pass's output, texel by texel, is the oracle's resolve of the same inputs (the
    frame's G-buffer, the samples' G-buffer and the unresolved AOVs read back); pixels
    whose samples all lie on their own surface keep their values exactly."""
    r = make_renderer()
    r.render(cornell, aovs=("color",), image=False)
    edges, shade = r.resources.find("edges"), r.resources.find("shade")
    g = r.resources.gbuffer
    w = oracle.weights(
        _texels(g.position),
        _texels(g.normal),
        _texels(edges.samples.position),
        _texels(edges.samples.normal),
    )
    interior = w[..., 4] == 1.0
    assert 0.01 < 1.0 - interior.mean() < 0.2  # cornell's edges, not every pixel
    for name, before in (("color", shade.color), ("indirect", shade.indirect)):
        got = _texels(edges.outputs[name])
        want = oracle.resolve(_texels(before), w)
        scale = np.abs(want).max()
        assert np.max(np.abs(got - want)) <= 1e-5 * scale, name
        assert np.array_equal(got[interior], _texels(before)[interior])
    assert np.array_equal(r.textures()["color"].read(), edges.outputs["color"].read())


def test_close_to_supersampling(make_renderer, cornell):
    """Against 4 x 4 supersampling of the same renderer (each pixel the mean of 16 samples
    on a grid), the resolved direct and total light are a quarter closer than one sample
    per pixel at least, and within a quarter of 2 x 2 supersampling's distance, whose
    samples it reconstructs (measured at 128^2: total 0.148 -> 0.098, 2 x 2 0.094; direct
    0.256 -> 0.167, 2 x 2 0.160)."""
    aovs = ("color", "direct")

    def render(**overrides):
        return make_renderer(**overrides).render(cornell, aovs=aovs, image=False).aovs

    truth = render(ssaa=4, edge_aa=False)
    one, resolved = render(edge_aa=False), render()
    supersampled = render(ssaa=2, edge_aa=False)
    for name in aovs:
        before = metrics.nrmse(one[name], truth[name])
        after = metrics.nrmse(resolved[name], truth[name])
        ssaa2 = metrics.nrmse(supersampled[name], truth[name])
        assert after < 0.75 * before, (name, before, after)
        assert after <= 1.25 * ssaa2, (name, ssaa2, after)
