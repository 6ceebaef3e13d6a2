"""Cost of the geometry volume and occluded propagation against free-space propagation,
frames of both kinds interleaved in one process so that machine noise hits both alike.

    .venv/bin/python benchmarks/run_occlusion.py [--frames N] [--iterations K] [--out FILE]
"""

from __future__ import annotations

import argparse
import json
import statistics
from dataclasses import replace

from common import write_report

import lpv


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--frames", type=int, default=15)
    parser.add_argument("--iterations", type=int, default=8)
    parser.add_argument("--scene", default="cornell")
    parser.add_argument("--out", default=None)
    args = parser.parse_args()
    scene = lpv.load_scene(args.scene)
    # One 32^3 volume, as the budget is stated (the default cascades would add a coarser one).
    on = lpv.Settings(iterations=args.iterations, cascades=0, gi="lpv")
    off = replace(on, occlusion=False)
    renderer = lpv.Renderer(on)
    samples = {"on": [], "off": []}
    for i in range(args.frames + 1):
        for name, settings in (("on", on), ("off", off)):
            renderer.settings = settings
            frame = renderer.render(scene, aovs=())
            if i:  # the first round compiles shaders
                samples[name].append(frame.timings)
    med = {k: {p: statistics.median(t[p] for t in v) for p in v[0]} for k, v in samples.items()}
    occluded = med["on"]["geometry"] + med["on"]["propagate"]
    report = {
        "scene": args.scene,
        "iterations": args.iterations,
        "cascades": 0,
        "frames": args.frames,
        "renderer": frame.info["renderer"],
        "median_ms": med,
        "geometry_plus_occluded_propagation_ms": occluded,
        "free_propagation_ms": med["off"]["propagate"],
        "ratio": occluded / med["off"]["propagate"],
        "geometry_volume_bytes": renderer.resources.geometry[0].nbytes,
    }
    print(json.dumps({k: v for k, v in report.items() if k != "median_ms"}, indent=2))
    write_report(args.out, report)


if __name__ == "__main__":
    main()
