"""Direct light against Mitsuba, noise-corrected: how well the shadow maps place the sun's
(and cornell's spot's) shadow edges.

    .venv/bin/python benchmarks/run_direct_light.py [--scenes sunroom cornell]
        [--set shadow_cascades=0 --set shadow_cascades=4 ...] [--ssaa 1 4] [--out FILE.json]

The reference is two independently seeded Mitsuba halves a and b (`--spp` each, cached by
lpv.compare.mitsuba.reference_aovs); the error of a test image t is
    sqrt(max(0, MSE(t, (a+b)/2) - MSE(a, b)/4)) / mean((a+b)/2),
which removes the reference's own noise (MSE(a, b)/4 is that of their mean) from the score.
With `--timing` it also times the default frame of each variant at --timing-size (640x360),
their frames interleaved in one process (the machine's speed varies), per-pass medians.
`--ssaa N` renders at N x N the size and box-filters each N x N block to one pixel (the
reference's film uses a box filter too). Each --set is one variant (comma-separated
settings, e.g. shadow_cascades=4,shadow_map=2048); every variant meets the same references.
Renders use gi none: the direct light does not depend on the indirect.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

import lpv
from lpv.compare.mitsuba import reference_aovs
from lpv.settings import parse_size


def corrected_nrmse(test: np.ndarray, a: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    """(noise-corrected NRMSE of test against the mean of halves a and b, the reference's
    own noise floor sqrt(MSE(a, b)/4) / mean)."""
    test, a, b = (np.asarray(x, np.float64) for x in (test, a, b))
    ref = (a + b) / 2
    noise = np.mean((a - b) ** 2) / 4
    err = np.mean((test - ref) ** 2) - noise
    return float(np.sqrt(max(err, 0.0)) / ref.mean()), float(np.sqrt(noise) / ref.mean())


def box_down(image: np.ndarray, n: int) -> np.ndarray:
    """Mean of each n x n block of an (H n, W n, 3) image."""
    if n == 1:
        return image
    h, w = image.shape[0] // n, image.shape[1] // n
    return image.reshape(h, n, w, n, -1).mean(axis=(1, 3))


def parse_variant(text: str) -> dict:
    out = {}
    for item in filter(None, text.split(",")):
        key, _, value = item.partition("=")
        out[key.strip()] = None if value == "None" else int(value)
    return out


def timing(name: str, variants: list[str], size: str, frames: int) -> list[dict]:
    """Median shadow, direct and frame times [ms] of each variant's default frame (gi lpv),
    the variants' frames interleaved, and the shadow maps' memory."""
    width, height = parse_size(size)
    scene = lpv.load_scene(name)
    renderers = [
        lpv.Renderer(replace(lpv.Settings(width=width, height=height), **parse_variant(v)))
        for v in variants
    ]
    samples = [[] for _ in variants]
    for r in renderers:
        r.render(scene, aovs=(), image=True)  # compile, upload
    for _ in range(frames):
        for r, out in zip(renderers, samples):
            out.append(r.render(scene, aovs=(), image=True).timings)
    rows = []
    for v, r, out in zip(variants, renderers, samples):
        med = {
            p: round(statistics.median(t[p] for t in out), 2) for p in ("shadow", "direct", "frame")
        }
        rows.append(
            {
                "scene": name,
                "variant": v or "defaults",
                "size": size,
                "frames": frames,
                "median_ms": med,
                "shadow_map_bytes": r.memory_bytes()["shadow_maps"],
            }
        )
        print(
            f"{name:8s} {v or 'defaults':40s} {size}: shadow {med['shadow']:.2f} ms, direct "
            f"{med['direct']:.2f} ms, frame {med['frame']:.1f} ms, shadow maps "
            f"{rows[-1]['shadow_map_bytes'] / 2**20:.0f} MiB",
            flush=True,
        )
        r.release()
    return rows


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--scenes", nargs="+", default=["sunroom", "cornell"])
    parser.add_argument("--size", type=int, default=256, help="square image side (256)")
    parser.add_argument("--spp", type=int, default=512, help="spp of each reference half (512)")
    parser.add_argument("--ssaa", type=int, nargs="+", default=[1, 4])
    parser.add_argument(
        "--set",
        action="append",
        default=None,
        metavar="K=V,...",
        help="a variant of the settings (repeatable; default: the defaults)",
    )
    parser.add_argument(
        "--timing", action="store_true", help="also time each variant's default frame (interleaved)"
    )
    parser.add_argument("--timing-size", default="640x360")
    parser.add_argument("--frames", type=int, default=9, help="timed frames per variant (9)")
    parser.add_argument(
        "--tent",
        action="store_true",
        help="shadow lookups through the fixed 2 x 2 tent, not each pixel's "
        "footprint (gpu/passes/direct.py FOOTPRINT)",
    )
    parser.add_argument("--out", default=None)
    args = parser.parse_args()
    if args.tent:
        from lpv.gpu.passes import direct

        direct.FOOTPRINT = False
    variants = args.set or [""]
    rows = []
    for name in args.scenes:
        scene = lpv.load_scene(name)
        a, b = (
            reference_aovs(
                scene, scene.camera, args.size, args.size, args.spp, seed=seed, progress=False
            )["direct"]
            for seed in (1, 2)
        )
        renderer = None
        for variant in variants:
            for n in args.ssaa:
                side = args.size * n
                settings = replace(
                    lpv.Settings(width=side, height=side, gi="none"), **parse_variant(variant)
                )
                if renderer is None:
                    renderer = lpv.Renderer(settings)
                renderer.settings = settings
                renderer.render(scene, aovs=("direct",), image=False)  # compile
                t0 = time.perf_counter()
                frame = renderer.render(scene, aovs=("direct",), image=False)
                ms = (time.perf_counter() - t0) * 1e3
                err, floor = corrected_nrmse(box_down(frame.aovs["direct"], n), a, b)
                row = {
                    "scene": name,
                    "variant": variant or "defaults",
                    "ssaa": n,
                    "direct_nrmse": round(err, 4),
                    "reference_noise": round(floor, 4),
                    "shadow_ms": round(frame.timings.get("shadow", float("nan")), 2),
                    "frame_ms": round(ms, 1),
                }
                rows.append(row)
                print(
                    f"{name:8s} {row['variant']:40s} ssaa {n}x{n}: direct {err:.4f} "
                    f"(reference noise {floor:.4f}), frame {ms:.0f} ms",
                    flush=True,
                )
        renderer.release()
    report = {
        "size": args.size,
        "reference_spp": [args.spp, args.spp],
        "tent": args.tent,
        "rows": rows,
        "renderer": frame.info["renderer"],
    }
    if args.timing:
        report["timing"] = [
            row
            for name in args.scenes
            for row in timing(name, variants, args.timing_size, args.frames)
        ]
    if args.out:
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        Path(args.out).write_text(json.dumps(report, indent=2) + "\n")


if __name__ == "__main__":
    main()
