"""Cost of glossy reflections: the `glossy` scene at 640x360 with the glossy term, with
--no-glossy (glossy materials, no march), and as a diffuse-only scene (the same scene with
every material Lambertian: the renderer's path before glossy materials), frames of the
three interleaved in one process so that the machine's drift hits them alike.

    .venv/bin/python benchmarks/run_glossy.py [--frames N] [--size WxH] [--out FILE.json]

Prints a Markdown table of per-pass medians [ms] and writes the JSON.
"""

from __future__ import annotations

import platform
import statistics
from dataclasses import replace

from common import frame_arguments, image_size, write_report

import lpv


def _diffuse_copy(scene: lpv.Scene) -> lpv.Scene:
    materials = [replace(m, roughness=1.0, metallic=0.0) for m in scene.materials]
    return replace(scene, materials=materials)


def main():
    parser = frame_arguments(15)
    args = parser.parse_args()
    width, height = image_size(args)
    base = lpv.Settings(width=width, height=height)
    scene = lpv.load_scene("glossy")
    runs = {
        "glossy": (scene, base),
        "no_glossy": (scene, replace(base, glossy=False)),
        "diffuse_only": (_diffuse_copy(scene), base),
    }
    renderer = lpv.Renderer(base)
    samples = {name: [] for name in runs}
    memory = {}
    for frame in range(args.frames + 1):  # the first round compiles: not counted
        for name, (sc, settings) in runs.items():
            renderer.settings = settings
            f = renderer.render(sc, aovs=(), image=True)
            if frame:
                samples[name].append(f.timings)
            memory[name] = renderer.memory_bytes()
    info = f.info
    passes = list(samples["glossy"][0])
    medians = {
        name: {p: statistics.median(t[p] for t in ts if p in t) for p in passes}
        for name, ts in samples.items()
    }
    print(
        f"{info['renderer']}, {info['timing']}, {width}x{height}, 32^3, median of "
        f"{args.frames} interleaved frames, ms\n"
    )
    print("| run | " + " | ".join(passes) + " |")
    print("|---|" + "---|" * len(passes))
    for name, m in medians.items():
        print(f"| {name} | " + " | ".join(f"{m[p]:.1f}" for p in passes) + " |")
    ratio = medians["glossy"]["frame"] / medians["diffuse_only"]["frame"]
    print(
        f"\nglossy / diffuse-only frame: {ratio:.3f}; no_glossy / diffuse-only: "
        f"{medians['no_glossy']['frame'] / medians['diffuse_only']['frame']:.3f}"
    )
    print(
        "glossy early accumulation: "
        f"{memory['glossy'].get('glossy_early_total', 0) / 2**20:.2f} MiB"
    )
    write_report(
        args.out,
        {
            "scene": "glossy",
            "size": [width, height],
            "frames": args.frames,
            "renderer": info["renderer"],
            "timing_method": info["timing"],
            "host": platform.node(),
            "median_ms": medians,
            "glossy_over_diffuse_only": ratio,
            "memory_bytes": memory["glossy"],
        },
    )


if __name__ == "__main__":
    main()
