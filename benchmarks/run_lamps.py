"""Massive lighting benchmark: the `lamps` hall with 1000 unshadowed point lights at 640x360,
default settings (32^3, 3 cascades, 32 steps). Per-pass medians (Renderer timings) for:
the default range cut-off (1e-3), a 10x coarser one (1e-2), no cut-off (every lamp in
every tile: the tiled pass without culling), and no lamps at all (max_lights 0); the mean
direct light each cut-off loses against the unbounded 1/d^2 (numpy, on a 160x90
G-buffer); and the injection alone for 1000 to 64k lamps in one 32^3 grid.

    .venv/bin/python benchmarks/run_lamps.py [--frames N] [--out FILE.json]
"""

from __future__ import annotations

import statistics
import time

import numpy as np
from common import frame_arguments, image_size, write_report

import lpv
from lpv import lamp_set as lamp_lights
from lpv.gpu.lamp_buffer import LampBuffer
from lpv.gpu.passes.inject import InjectPass, fixed_point_scale
from lpv.gpu.passes.point_lights import PointLightPass, max_coefficient_sum
from lpv.grid import Grid
from lpv.lamp_set import LampSet
from lpv.reference.point_lights import direct_radiance
from lpv.scene.lamps_scene import lamps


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
        lamp_set = LampSet(
            rng.uniform(0, 32, (count, 3)), rng.uniform(0, 1, (count, 3)), np.full(count, np.inf)
        )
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


def direct_alone(scene, width, height, frames, cutoffs):
    """Median direct_lamps [ms] per cut-off with --gi none (no volume work around it),
    the cut-offs interleaved frame by frame."""
    renderer = lpv.Renderer(lpv.Settings(width=width, height=height, gi="none"))
    settings = {
        c: lpv.Settings(width=width, height=height, gi="none", light_cutoff=c) for c in cutoffs
    }
    samples = {c: [] for c in cutoffs}
    for frame in range(frames + 1):
        for c, s in settings.items():
            renderer.settings = s
            ms = renderer.render(scene, aovs=(), image=False).timings["direct_lamps"]
            if frame > 0:
                samples[c].append(ms)
    renderer.release()
    return {c: statistics.median(v) for c, v in samples.items()}


def cutoff_loss(scene, cutoffs):
    """Mean direct light with each cut-off over the unbounded sum, minus 1 (numpy)."""
    renderer = lpv.Renderer(lpv.Settings(width=160, height=90, gi="none"))
    a = renderer.render(scene, aovs=("albedo", "normal", "position"), image=False).aovs
    renderer.release()
    valid = a["position"].any(axis=-1)
    points, normals, albedo = a["position"][valid], a["normal"][valid], a["albedo"][valid]
    used = lamp_lights.select(scene.lights, 4096, scene.exposure, 0.0)
    unbounded = direct_radiance(
        points, normals, albedo, used.positions, used.intensities, used.ranges
    ).mean()
    return {
        c: float(
            direct_radiance(
                points,
                normals,
                albedo,
                used.positions,
                used.intensities,
                lamp_lights.cutoff_range(used.intensities, scene.exposure, c),
            ).mean()
            / unbounded
            - 1
        )
        for c in cutoffs
    }


def main():
    parser = frame_arguments(7)
    args = parser.parse_args()
    width, height = image_size(args)
    scene = lamps(lanterns=616)
    assert len(scene.lights) == 1000
    renderer = lpv.Renderer(lpv.Settings(width=width, height=height))
    configs = {
        "cutoff_1e-3": {},
        "cutoff_1e-2": {"light_cutoff": 1e-2},
        "no_cutoff": {"light_cutoff": 0.0},
        "no_lamps": {"max_lights": 0},
    }
    settings = {
        name: lpv.Settings(width=width, height=height, **extra) for name, extra in configs.items()
    }
    # Frames of the four settings interleaved, so that a change in the machine's load (it
    # is shared) falls on all of them alike.
    samples = {name: [] for name in configs}
    for frame in range(args.frames + 1):
        for name, s in settings.items():
            renderer.settings = s
            timings = renderer.render(scene, aovs=()).timings
            if frame > 0:  # the first is the warm-up (compilation)
                samples[name].append(timings)
    runs = {
        name: {
            "settings": {**configs[name], "width": width, "height": height},
            "median_ms": {
                k: statistics.median(t.get(k, 0.0) for t in samples[name]) for k in samples[name][0]
            },
        }
        for name in configs
    }
    renderer_name = renderer.render(scene, aovs=(), image=False).info["renderer"]
    alone = injection_only(renderer, (1000, 4096, 16384, 65536), args.frames)
    loss = cutoff_loss(scene, (1e-3, 1e-2))
    alone_direct = direct_alone(scene, width, height, args.frames, (1e-3, 1e-2, 0.0))
    print(f"{renderer_name}, {width}x{height}, 1000 lamps, median of {args.frames} frames, ms")
    keys = ("inject_lamps", "direct_lamps", "inject", "propagate", "shade", "frame")
    print("| run | " + " | ".join(keys) + " |\n|---|" + "---|" * len(keys))
    for name, r in runs.items():
        print(f"| {name} | " + " | ".join(f"{r['median_ms'].get(k, 0.0):.1f}" for k in keys) + " |")
    print(
        "direct_lamps with --gi none: "
        + ", ".join(f"cutoff {c:g}: {ms:.0f} ms" for c, ms in alone_direct.items())
    )
    print(
        "mean direct light lost to the cut-off: "
        + ", ".join(f"{c:g}: {100 * v:+.1f}%" for c, v in loss.items())
    )
    print(
        "injection alone, one 32^3 grid: "
        + ", ".join(f"{n} lamps {ms:.2f} ms" for n, ms in alone.items())
    )
    write_report(
        args.out,
        {
            "renderer": renderer_name,
            "frames": runs,
            "injection_only_ms": alone,
            "cutoff_mean_loss": loss,
            "direct_lamps_gi_none_ms": alone_direct,
        },
    )


if __name__ == "__main__":
    main()
