"""Equal-quality speed-up over the path tracer: per scene and image size, each GI method's
default frame (median time of --frames after a warm-up) and its noise-corrected error of the
whole image against a two-half Mitsuba reference; then Mitsuba's path integrator alone
(max_depth 3, one bounce, as our default) at 1, 2, 4, ... spp in the same run, until its
error (corrected against the same reference) is at or below every method's; the speed-up is
Mitsuba's time at our error (interpolated in log spp, lpv.compare.equal_quality) over ours.

    .venv/bin/python benchmarks/run_equal_quality.py [--scenes cornell,sunroom]
        [--sizes 256x256,640x360] [--ref-spp 1024] [--frames 5] [--max-spp 4096]
        [--mitsuba-repeats 3]
        [--out benchmarks/results/equal-quality-llvmpipe.json]

Times are wall clock (ours: the frame's own timing) and, beside them, the process's CPU
time (every thread: llvmpipe's and Dr.Jit's), which other tenants of a shared machine
disturb less. Only Mitsuba's render call is timed (its `path` integrator at that spp, the
image converted to numpy), the median of --mitsuba-repeats renders after an untimed one of
the same spp and seed that compiles its kernels; not the scene's loading nor the
reference's AOV passes. References come from the cache (.lpv-cache or $LPV_CACHE):
640x360 at 1024 spp takes minutes on a shared 2-core machine.
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
import statistics
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

import lpv
from lpv.compare import metrics
from lpv.compare.equal_quality import equal_error_point
from lpv.compare.mitsuba import choose_variant, mitsuba_with_variant, reference_halves, to_mitsuba
from lpv.compare.report import gi_methods, method_key

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import write_report  # noqa: E402

BOUNCES = 1
SEED = 1000  # Mitsuba's test renders: far from the reference halves' seeds (0 to 7)


def ours(renderer, scene, settings, frames: int, pair) -> dict:
    renderer.settings = settings
    renderer.render(scene, aovs=("color",), image=False)  # compiles, uploads
    samples, cpu = [], []
    for _ in range(frames):
        c0 = time.process_time()
        samples.append(renderer.render(scene, aovs=("color",), image=False))
        cpu.append(time.process_time() - c0)
    color = samples[-1].aovs["color"]
    return {
        "frame_ms": statistics.median(f.timings["frame"] for f in samples),
        "frames_ms": [f.timings["frame"] for f in samples],
        "cpu_ms": statistics.median(cpu) * 1e3,
        "nrmse_total": metrics.nrmse_corrected(color, pair.a["color"], pair.b["color"]),
    }


def mitsuba_sweep(scene, size, pair, target: float, max_spp: int, repeats: int) -> list[dict]:
    """Mitsuba's path tracer at 1, 2, 4, ... spp until its error is at most `target`; the
    median time of `repeats` renders of each (the same seed: the same image)."""
    mi = mitsuba_with_variant()
    mi_scene = mi.load_dict(to_mitsuba(scene, scene.camera, *size, 1, 2 + BOUNCES))
    sweep, spp = [], 1
    while spp <= max_spp:
        np.asarray(mi.render(mi_scene, spp=spp, seed=SEED + spp))  # compiles the kernels
        times, cpu = [], []
        for _ in range(repeats):
            t0, c0 = time.perf_counter(), time.process_time()
            image = np.asarray(mi.render(mi_scene, spp=spp, seed=SEED + spp))
            times.append(time.perf_counter() - t0)
            cpu.append(time.process_time() - c0)
        seconds = statistics.median(times)
        error = metrics.nrmse_corrected(image[..., :3], pair.a["color"], pair.b["color"])
        sweep.append(
            {
                "spp": spp,
                "seconds": seconds,
                "all_seconds": times,
                "cpu_seconds": statistics.median(cpu),
                "nrmse_total": error,
            }
        )
        print(
            f"    mitsuba {spp:5d} spp  {seconds * 1e3:9.1f} ms  (cpu "
            f"{statistics.median(cpu) * 1e3:9.1f} ms)  error {error:.4f}",
            flush=True,
        )
        if error <= target:
            break
        spp *= 2
    return sweep


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--scenes", default="cornell,sunroom")
    parser.add_argument("--sizes", default="256x256,640x360")
    parser.add_argument("--ref-spp", type=int, default=1024, help="both halves together")
    parser.add_argument("--frames", type=int, default=5, help="our timed frames (median)")
    parser.add_argument("--max-spp", type=int, default=4096, help="Mitsuba's sweep stops here")
    parser.add_argument(
        "--mitsuba-repeats", type=int, default=3, help="Mitsuba's timed renders per spp (median)"
    )
    parser.add_argument("--out", default="benchmarks/results/equal-quality-llvmpipe.json")
    args = parser.parse_args()
    sizes = [lpv.settings.parse_size(s) for s in args.sizes.split(",")]
    methods = gi_methods()
    load_at_start = os.getloadavg()  # the machine is shared: timings depend on its load
    rows, runs = [], []
    renderer = lpv.Renderer(lpv.Settings())
    for name in args.scenes.split(","):
        scene = lpv.load_scene(name)
        for size in sizes:
            t0 = time.perf_counter()
            pair = reference_halves(scene, scene.camera, *size, args.ref_spp, bounces=BOUNCES)
            ref_s = time.perf_counter() - t0
            floor = metrics.noise_floor(pair.a["color"], pair.b["color"])
            print(
                f"{name} {size[0]}x{size[1]}: reference {args.ref_spp} spp (noise floor "
                f"{floor:.4f}, {ref_s:.0f} s incl. cache)",
                flush=True,
            )
            base = replace(renderer.settings, width=size[0], height=size[1])
            results = {}
            for gi in methods:
                results[gi] = ours(renderer, scene, replace(base, gi=gi), args.frames, pair)
                print(
                    f"    {gi:12s} {results[gi]['frame_ms']:9.1f} ms  (cpu "
                    f"{results[gi]['cpu_ms']:9.1f} ms)  error {results[gi]['nrmse_total']:.4f}",
                    flush=True,
                )
            sweep = mitsuba_sweep(
                scene,
                size,
                pair,
                min(r["nrmse_total"] for r in results.values()),
                args.max_spp,
                args.mitsuba_repeats,
            )
            spp, errors = [p["spp"] for p in sweep], [p["nrmse_total"] for p in sweep]
            for gi, r in results.items():
                at = equal_error_point(spp, errors, [p["seconds"] for p in sweep], r["nrmse_total"])
                cpu = equal_error_point(
                    spp, errors, [p["cpu_seconds"] for p in sweep], r["nrmse_total"]
                )
                rows.append(
                    {
                        "scene": name,
                        "size": list(size),
                        "method": method_key(gi),
                        "frame_ms": r["frame_ms"],
                        "cpu_ms": r["cpu_ms"],
                        "nrmse_total": r["nrmse_total"],
                        "mitsuba_spp": at["spp"],
                        "mitsuba_ms": at["seconds"] * 1e3 if at["seconds"] else None,
                        "bracketed": at["bracketed"],
                        "speedup": at["seconds"] * 1e3 / r["frame_ms"] if at["seconds"] else None,
                        "speedup_cpu": cpu["seconds"] * 1e3 / r["cpu_ms"]
                        if cpu["seconds"]
                        else None,
                    }
                )
            runs.append(
                {
                    "scene": name,
                    "size": list(size),
                    "noise_floor_total": floor,
                    "ours": results,
                    "mitsuba": sweep,
                }
            )
    renderer.release()
    table = format_table(rows)
    print("\n".join(table))
    report = {
        "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="minutes"),
        "host": platform.node(),
        "cpus": os.cpu_count(),
        "load_average": {"start": load_at_start, "end": os.getloadavg()},
        "renderer": renderer_name(),
        "mitsuba_variant": choose_variant(),
        "reference": {"spp": args.ref_spp, "halves": 2, "bounces": BOUNCES},
        "frames": args.frames,
        "max_spp": args.max_spp,
        "mitsuba_repeats": args.mitsuba_repeats,
        "metric": "noise-corrected NRMSE of the whole image (lpv.compare.metrics)",
        "rows": rows,
        "runs": runs,
        "table": table,
    }
    write_report(args.out, report)


def renderer_name() -> str:
    from lpv.gpu import context

    ctx = context.create_context()
    name = context.renderer_name(ctx)
    ctx.release()
    return name


def format_table(rows: list[dict]) -> list[str]:
    """Markdown: per scene, size and method, our time and error, Mitsuba's spp and time at
    that error, and the speed-up (">=" / "<=" where the sweep did not bracket it)."""
    out = [
        "| scene | size | method | ours ms | error | Mitsuba spp at that error | "
        "Mitsuba ms | speed-up | speed-up in CPU time |",
        "|---" * 9 + "|",
    ]
    for r in rows:
        if r["speedup"] is None:
            spp, ms, speed, cpu = "> max", "-", "> sweep", "> sweep"
        else:
            mark = "" if r["bracketed"] else "<= "
            spp, ms = f"{mark}{r['mitsuba_spp']:.1f}", f"{mark}{r['mitsuba_ms']:.0f}"
            speed, cpu = f"{mark}{r['speedup']:.2f}x", f"{mark}{r['speedup_cpu']:.2f}x"
        out.append(
            f"| {r['scene']} | {r['size'][0]}x{r['size'][1]} | {r['method']} | "
            f"{r['frame_ms']:.0f} | {r['nrmse_total']:.3f} | {spp} | {ms} | {speed} | "
            f"{cpu} |"
        )
    return out


if __name__ == "__main__":
    main()
