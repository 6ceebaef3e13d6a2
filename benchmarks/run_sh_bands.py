"""Cost of the gathered volume's third SH band, side by side.

    python benchmarks/run_sh_bands.py [SCENE ...] [--size 256x256] [--rounds 3] [--frames 5]

Per scene, rounds of `lpv bench` alternating --sh-bands 2 and 3 on one renderer each (so
that the machine's drift hits both alike); prints the median frame and GI-pass times of
each and their ratio, and the volumes' memory. Results: benchmarks/README.md, "Gathered
volume"; JSON with --json FILE.
"""

from __future__ import annotations

import argparse
import json
import statistics

import lpv
from lpv.settings import parse_size
from lpv.tooling.bench import run_bench

GI_PASSES = ("gather_tree", "geometry", "gather_volume", "shade")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("scenes", nargs="*", default=["cornell", "sunroom"])
    parser.add_argument("--size", default="256x256")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--frames", type=int, default=5)
    parser.add_argument("--json")
    args = parser.parse_args()
    width, height = parse_size(args.size)
    out = []
    for name in args.scenes:
        scene = lpv.load_scene(name)
        renderers = {b: lpv.Renderer(lpv.Settings(width=width, height=height, sh_bands=b))
                     for b in (2, 3)}  # fmt: skip
        runs = {2: [], 3: []}
        for _ in range(args.rounds):
            for bands, renderer in renderers.items():
                runs[bands].append(run_bench(scene, renderer.settings, args.frames, renderer))
        row = {"scene": name, "size": args.size}
        for bands, reports in runs.items():
            med = {p: statistics.median(r["median_ms"].get(p, 0.0) for r in reports)
                   for p in ("frame",) + GI_PASSES}  # fmt: skip
            row[f"bands{bands}_ms"] = med
            row[f"bands{bands}_volumes_bytes"] = reports[-1]["memory_bytes"]["volumes_total"]
        for r in renderers.values():
            r.release()
        two, three = row["bands2_ms"], row["bands3_ms"]
        print(
            f"{name} {args.size}: frame {two['frame']:.0f} -> {three['frame']:.0f} ms "
            f"({three['frame'] / two['frame']:.2f}x), gather_volume {two['gather_volume']:.0f}"
            f" -> {three['gather_volume']:.0f} ms, shade {two['shade']:.1f} -> "
            f"{three['shade']:.1f} ms; volumes {row['bands2_volumes_bytes'] / 2**20:.1f} -> "
            f"{row['bands3_volumes_bytes'] / 2**20:.1f} MiB"
        )
        out.append(row)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(out, f, indent=1)


if __name__ == "__main__":
    main()
