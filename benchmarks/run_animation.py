"""Animated objects: frame time of the animated cornell sequence (the tall box sliding, every
pass recomputed) against the still frame, in one process, frames interleaved so that the
machine's drift hits both alike. Target: within 10% (only transforms change: no uploads).

    .venv/bin/python benchmarks/run_animation.py [--frames N] [--size WxH] [--out FILE.json]
"""

from __future__ import annotations

import platform
import statistics

from common import frame_arguments, image_size, write_report

import lpv


def main():
    parser = frame_arguments(24, frames_help="timed frames of each kind")
    parser.add_argument("--fps", type=float, default=24.0)
    args = parser.parse_args()
    width, height = image_size(args)
    settings = lpv.Settings(width=width, height=height)
    renderer = lpv.Renderer(settings)
    still, moving = lpv.load_scene("cornell"), lpv.load_scene("cornell")
    for scene in (still, moving):  # warm-up: shaders compiled, meshes uploaded
        renderer.render(scene, aovs=(), image=True)
    uploads = renderer.buffers.uploads
    times = {"still": [], "animated": []}
    passes = {"still": [], "animated": []}
    for i in range(args.frames):
        moving.pose(i / args.fps)
        for kind, scene in (("still", still), ("animated", moving)):
            frame = renderer.render(scene, aovs=(), image=True)  # what `lpv render --frames` does
            times[kind].append(frame.timings["frame"])
            passes[kind].append(frame.timings)
    median = {k: statistics.median(v) for k, v in times.items()}
    report = {
        "scene": "cornell",
        "size": [width, height],
        "grid": settings.grid,
        "iterations": settings.steps,
        "frames_each": args.frames,
        "fps": args.fps,
        "renderer": frame.info["renderer"],
        "timing_method": frame.info["timing"],
        "host": platform.node(),
        "median_frame_ms": median,
        "animated_over_still": median["animated"] / median["still"],
        "median_pass_ms": {
            k: {p: statistics.median(t[p] for t in v) for p in v[0]} for k, v in passes.items()
        },
        "uploads_during_timed_frames": renderer.buffers.uploads - uploads,
        "frame_ms": times,
    }
    print(
        f"{report['renderer']}, {width}x{height}, {args.frames} frames each, interleaved: "
        f"still {median['still']:.1f} ms, animated {median['animated']:.1f} ms, ratio "
        f"{report['animated_over_still']:.3f}, uploads during the timed frames "
        f"{report['uploads_during_timed_frames']}"
    )
    write_report(args.out, report)


if __name__ == "__main__":
    main()
