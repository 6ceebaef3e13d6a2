"""The equal-error point of a path tracer's spp sweep (benchmarks/run_equal_quality.py)."""

import math

import pytest

from lpv.compare.equal_quality import equal_error_point


def test_an_ideal_monte_carlo_sweep_is_inverted_exactly():
    """error = 0.8 / sqrt(spp), time = 0.01 s * spp: the target 0.2 is reached at 16 spp,
    0.3 at (0.8 / 0.3)^2 = 7.11 spp, and time follows."""
    spp = [1, 2, 4, 8, 16, 32]
    errors = [0.8 / math.sqrt(n) for n in spp]
    seconds = [0.01 * n for n in spp]
    at = equal_error_point(spp, errors, seconds, 0.3)
    assert at["bracketed"]
    assert at["spp"] == pytest.approx((0.8 / 0.3) ** 2)
    assert at["seconds"] == pytest.approx(0.01 * (0.8 / 0.3) ** 2)
    assert equal_error_point(spp, errors, seconds, 0.2)["spp"] == pytest.approx(16)


def test_targets_outside_the_sweep_are_flagged():
    spp, errors, seconds = [1, 2, 4], [0.5, 0.35, 0.25], [0.1, 0.2, 0.4]
    easy = equal_error_point(spp, errors, seconds, 0.9)  # 1 spp is already better
    assert easy == {"spp": 1.0, "seconds": 0.1, "bracketed": False}
    hard = equal_error_point(spp, errors, seconds, 0.1)  # never reached
    assert hard == {"spp": None, "seconds": None, "bracketed": False}
    with pytest.raises(ValueError):
        equal_error_point([1, 2], [0.5], [0.1, 0.2], 0.3)
