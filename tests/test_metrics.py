"""Metrics on synthetic images with known answers."""

import math

import numpy as np
import pytest

from lpv.compare import metrics


def test_nrmse_known_values():
    ref = np.full((4, 4, 3), 2.0)
    assert metrics.nrmse(ref, ref) == 0.0
    assert metrics.nrmse(ref * 1.1, ref) == pytest.approx(0.1)
    test = ref.copy()
    test[0, 0, 0] += 4.0  # one value of 48 off by 4: rmse = 4/sqrt(48)
    assert metrics.nrmse(test, ref) == pytest.approx(4 / math.sqrt(48) / 2.0)


def test_nrmse_rejects_bad_input():
    with pytest.raises(ValueError):
        metrics.nrmse(np.zeros((2, 2, 3)), np.zeros((2, 2, 3)))
    with pytest.raises(ValueError):
        metrics.nrmse(np.ones((2, 2, 3)), np.ones((3, 2, 3)))


def test_flip_is_zero_for_identical_and_grows_with_error():
    rng = np.random.default_rng(0)
    ref = rng.uniform(0.1, 1.0, size=(32, 32, 3)).astype(np.float32)
    same, _ = metrics.flip(ref, ref)
    small, _ = metrics.flip(ref * 1.05, ref)
    large, error_map = metrics.flip(ref * 2.0, ref)
    assert same == pytest.approx(0.0, abs=1e-6)
    assert 0 < small < large
    assert error_map.shape[:2] == (32, 32)


def test_region_means():
    pos = np.zeros((2, 3, 3))
    pos[:, :, 0] = [0.0, 1.0, 2.0]
    img = np.arange(18, dtype=float).reshape(2, 3, 3)
    masks = metrics.region_masks(
        pos, {"left": ((-0.5, -1, -1), (0.5, 1, 1)), "none": ((5, 5, 5), (6, 6, 6))}
    )
    means = metrics.region_means(img, masks)
    assert means["left"] == pytest.approx(np.mean([0, 1, 2, 9, 10, 11]))
    assert math.isnan(means["none"])


def _noisy_halves(rng, truth, sigma):
    return (truth + rng.normal(0, sigma, truth.shape), truth + rng.normal(0, sigma, truth.shape))


def test_corrected_nrmse_removes_the_references_noise():
    """test = truth + a known bias; a, b = truth + independent noise (sigma 0.5, mean 1):
    the corrected score is the bias's NRMSE, the plain one against (a + b) / 2 adds the
    reference's noise, sqrt(0.1^2 + 0.5^2 / 2) = 0.361."""
    rng = np.random.default_rng(1)
    truth = rng.uniform(0.5, 1.5, (512, 512, 3))
    truth /= truth.mean()
    bias = np.where(rng.random(truth.shape) < 0.5, 0.1, -0.1)  # RMS 0.1 exactly
    test = truth + bias
    a, b = _noisy_halves(rng, truth, 0.5)
    ref = (a + b) / 2
    corrected = metrics.nrmse_corrected(test, a, b)
    assert corrected == pytest.approx(0.1 / ref.mean(), rel=0.03)
    assert metrics.nrmse(test, ref) == pytest.approx(math.sqrt(0.1**2 + 0.5**2 / 2), rel=0.02)
    assert metrics.noise_floor(a, b) == pytest.approx(0.5 / math.sqrt(2), rel=0.02)
    # The truth itself scores ~0 (clamped at 0 where the noise estimate overshoots).
    assert metrics.nrmse_corrected(truth, a, b) < 0.01
    # Independent of the reference's noise level: twice the noise, the same corrected score
    # (within the estimate's own scatter, +-0.006 here), the plain one near 0.72.
    a2, b2 = _noisy_halves(rng, truth, 1.0)
    assert metrics.nrmse_corrected(test, a2, b2) == pytest.approx(0.1, abs=0.02)
    assert metrics.nrmse(test, (a2 + b2) / 2) > 0.7


def test_corrected_nrmse_of_noiseless_halves_is_plain_nrmse():
    ref = np.full((4, 4, 3), 2.0)
    assert metrics.nrmse_corrected(ref * 1.1, ref, ref) == pytest.approx(0.1)
    assert metrics.noise_floor(ref, ref) == 0.0
    with pytest.raises(ValueError):
        metrics.nrmse_corrected(np.ones((2, 2, 3)), np.zeros((2, 2, 3)), np.zeros((2, 2, 3)))
    with pytest.raises(ValueError):
        metrics.nrmse_corrected(np.ones((2, 2, 3)), np.ones((3, 2, 3)), np.ones((3, 2, 3)))
