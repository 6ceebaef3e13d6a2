"""Core pipeline benchmark: per-pass medians for cornell and sunroom at 640x360, with the
default GI method (the gathered volume) and with the propagation (`gi="lpv"`) at
CryEngine's 8 propagation steps and at the default (grid-size) steps.

    .venv/bin/python benchmarks/run_core.py [--frames N] [--out FILE.json]

Writes a JSON list of `lpv bench` reports and prints a Markdown table of the medians.
"""

from __future__ import annotations

from common import frame_arguments, image_size, write_report

import lpv
from lpv.tooling.bench import run_bench


def main():
    parser = frame_arguments(10)
    args = parser.parse_args()
    width, height = image_size(args)
    renderer = lpv.Renderer(lpv.Settings(width=width, height=height))
    reports = []
    variants = (("gathered", None), ("lpv", 8), ("lpv", None))
    for scene_name in ("cornell", "sunroom"):
        scene = lpv.load_scene(scene_name)
        for gi, iterations in variants:
            settings = lpv.Settings(width=width, height=height, gi=gi, iterations=iterations)
            reports.append(run_bench(scene, settings, args.frames, renderer))
    passes = list(dict.fromkeys(p for r in reports for p in r["median_ms"] if p != "frame"))
    passes.append("frame")
    print(
        f"{reports[0]['renderer']}, {reports[0]['timing_method']}, "
        f"median of {args.frames} frames, ms\n"
    )
    print("| scene | gi | steps | " + " | ".join(passes) + " |")
    print("|---|---|---|" + "---|" * len(passes))
    for r in reports:
        cells = " | ".join(
            f"{r['median_ms'][p]:.1f}" if p in r["median_ms"] else "" for p in passes
        )
        s = r["settings"]
        steps = s["iterations"] if s["gi"] == "lpv" else ""
        print(f"| {r['scene']} | {s['gi']} | {steps} | {cells} |")
    mem = reports[0]["memory_bytes"]
    # memory_bytes holds byte counts and one count of cascades.
    print(
        "\nmemory at 32^3 (cornell, gathered): "
        + ", ".join(
            f"{k} {v}" if k == "cascades" else f"{k} {v / 1024:.0f} KiB" for k, v in mem.items()
        )
    )
    write_report(args.out, reports)


if __name__ == "__main__":
    main()
