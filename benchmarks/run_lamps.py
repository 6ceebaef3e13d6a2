"""Massive lighting benchmark: the `lamps` hall with 1000 unshadowed point lights at 640x360,
default settings (32^3, 3 cascades, 32 steps). Per-pass medians (Renderer timings) for:
the default range cut-off, no cut-off (every lamp in every tile: the tiled pass without
culling), and no lamps at all (max_lights 0); and the injection alone for 1000 to 64k
lamps in one 32^3 grid.

    .venv/bin/python benchmarks/run_lamps.py [--frames N] [--out FILE.json]
"""
from __future__ import annotations

import argparse
import json
import math
import statistics
import time
from pathlib import Path

import numpy as np

import lpv
from lpv.bench import run_bench
from lpv.gpu.lamp_buffer import LampBuffer
from lpv.gpu.passes.inject import InjectPass, fixed_point_scale
from lpv.gpu.passes.point_lights import PointLightPass, max_coefficient_sum
from lpv.grid import Grid
from lpv.lamps import LampSet
from lpv.scene.lamps import lamps


def injection_only(renderer, counts, frames):
    """Median ms of PointLightPass.run (with finish) for `counts` lamps in a 32^3 grid."""
    ctx = renderer.ctx
    grid = Grid((0.0, 0.0, 0.0), 1.0, 32)
    inject = InjectPass(ctx, renderer.programs, 32)
    point = PointLightPass(ctx, renderer.programs)
    buffer = LampBuffer(ctx)
    rng = np.random.default_rng(0)
    out = {}
    for count in counts:
        lamp_set = LampSet(rng.uniform(0, 32, (count, 3)), rng.uniform(0, 1, (count, 3)),
                           np.full(count, np.inf))
        buffer.upload(lamp_set)
        scale = fixed_point_scale(0.0, max_coefficient_sum(lamp_set.intensities))
        times = []
        for _ in range(frames + 1):
            ctx.finish()
            t0 = time.perf_counter()
            point.run(buffer, grid, scale, inject.sums)
            ctx.finish()
            times.append((time.perf_counter() - t0) * 1e3)
            inject.sums.clear()
        out[count] = statistics.median(times[1:])
    for obj in (inject, buffer):
        obj.release()
    return out


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--frames", type=int, default=7)
    parser.add_argument("--size", default="640x360")
    parser.add_argument("--out", default=None, help="JSON file (default: print only)")
    args = parser.parse_args()
    width, height = lpv.settings.parse_size(args.size)
    scene = lamps(lanterns=616)
    assert len(scene.lights) == 1000
    renderer = lpv.Renderer(lpv.Settings(width=width, height=height))
    runs = {}
    for name, extra in (("default_cutoff", {}), ("no_cutoff", {"light_cutoff": 0.0}),
                        ("no_lamps", {"max_lights": 0})):
        settings = lpv.Settings(width=width, height=height, **extra)
        runs[name] = run_bench(scene, settings, args.frames, renderer)
    alone = injection_only(renderer, (1000, 4096, 16384, 65536), args.frames)
    print(f"{runs['default_cutoff']['renderer']}, {width}x{height}, 1000 lamps, median of "
          f"{args.frames} frames, ms")
    keys = ("inject_lamps", "direct_lamps", "inject", "propagate", "shade", "frame")
    print("| run | " + " | ".join(keys) + " |\n|---|" + "---|" * len(keys))
    for name, r in runs.items():
        print(f"| {name} | " + " | ".join(f"{r['median_ms'].get(k, 0.0):.1f}" for k in keys) + " |")
    print("injection alone, one 32^3 grid: " + ", ".join(f"{n} lamps {ms:.2f} ms" for n, ms in alone.items()))
    if args.out:
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        Path(args.out).write_text(json.dumps({"frames": runs, "injection_only_ms": alone},
                                             indent=2) + "\n")


if __name__ == "__main__":
    main()
