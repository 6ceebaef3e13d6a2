"""Equal-quality speed-up: where a path tracer's sweep over samples per pixel reaches a
given error, and what that costs it (benchmarks/run_equal_quality.py)."""

from __future__ import annotations

import math


def equal_error_point(
    spp: list[int], errors: list[float], seconds: list[float], target: float
) -> dict:
    """The path tracer's samples per pixel and time at `target` error, from a sweep with
    increasing spp and its errors and times.

    Between the first sweep point at or below the target and the one before it, log error
    and log time are interpolated linearly in log spp (Monte Carlo error goes as
    spp^-1/2, time as spp: both straight lines there). Returns spp, seconds and
    "bracketed": False where the first point is already at or below the target (then spp
    and seconds are that point's, an upper bound) or none reaches it (both None)."""
    if not (len(spp) == len(errors) == len(seconds)) or not spp:
        raise ValueError("the sweep needs as many errors and times as spp values, at least one")
    hit = next((i for i, e in enumerate(errors) if e <= target), None)
    if hit is None:
        return {"spp": None, "seconds": None, "bracketed": False}
    if hit == 0:
        return {"spp": float(spp[0]), "seconds": float(seconds[0]), "bracketed": False}
    x0, x1 = math.log(spp[hit - 1]), math.log(spp[hit])
    e0, e1 = math.log(errors[hit - 1]), math.log(max(errors[hit], 1e-300))
    f = (e0 - math.log(target)) / (e0 - e1) if e0 > e1 else 1.0
    x = x0 + f * (x1 - x0)
    t0, t1 = math.log(seconds[hit - 1]), math.log(seconds[hit])
    t = math.exp(t0 + f * (t1 - t0))
    return {"spp": math.exp(x), "seconds": t, "bracketed": True}
