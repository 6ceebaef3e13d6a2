"""Soak: one long-lived renderer over many frames, with the camera and the light moving
every frame, RSS and the renderer's live GL objects sampled every 50 frames. Two runs:
`fixed` keeps the settings, `changing` switches them every 50 frames (grid, size, gi,
occlusion, bounces, cascades, RSM and shadow map sides, in a cycle).

    .venv/bin/python benchmarks/run_soak.py [--frames 10000] [--size 64x64] [--out FILE.json]

The issue's targets: RSS growth from frame 1000 to the last frame at most 1% with fixed
settings and 5% with settings changes; GL objects flat (the same count at the same point of
every settings cycle once the first cycle has compiled every program variant)."""

from __future__ import annotations

import dataclasses
import gc
import math
import platform
import time

from common import frame_arguments, image_size, write_report

import lpv
from lpv.scene.model import Camera, SpotLight

EVERY = 50  # frames between samples, and between settings changes
EDITS = [
    {},
    {"grid": 12},
    {"width": 48, "height": 40},
    {"gi": "none"},
    {"occlusion": False},
    {"rsm": 32},
    {"gi": "rsm-gather"},
    {"bounces": 2},
    {"cascades": 0},
    {"cascades": 3},
    {"iterations": 4},
    {"shadow_map": 64},
    {"glossy": False},
]


def _rss_mb() -> float:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * 4096 / 2**20


def _moved(scene, base_camera, base_light, frame: int) -> None:
    """The camera orbits the target; the spot swings round the vertical."""
    angle = 2 * math.pi * frame / 400
    offset = base_camera.position - base_camera.target
    r = math.hypot(offset[0], offset[2])
    eye = base_camera.target + (r * math.sin(angle), offset[1], r * math.cos(angle))
    scene.camera = Camera(
        position=eye, target=base_camera.target, up=base_camera.up, fov=base_camera.fov
    )
    tilt = 0.4 * math.sin(angle * 3)
    scene.lights[0] = SpotLight(
        position=base_light.position,
        direction=(tilt * math.cos(angle), -1.0, tilt * math.sin(angle)),
        intensity=base_light.intensity,
        cutoff_angle=base_light.cutoff_angle,
        beam_width=base_light.beam_width,
    )


def soak(frames: int, base: lpv.Settings, changing: bool) -> dict:
    scene = lpv.load_scene("cornell")
    camera, light = scene.camera, scene.lights[0]
    samples = []
    t0 = time.perf_counter()
    with lpv.Renderer(base) as renderer:
        for frame in range(frames):
            if changing and frame % EVERY == 0:
                edit = EDITS[(frame // EVERY) % len(EDITS)]
                renderer.settings = dataclasses.replace(base, **edit)
            _moved(scene, camera, light, frame)
            renderer.render(scene, aovs=(), image=True)
            if frame % EVERY == EVERY - 1:
                gc.collect()
                samples.append(
                    {
                        "frame": frame + 1,
                        "rss_mb": round(_rss_mb(), 2),
                        "gl_objects": sum(renderer.live_objects().values()),
                    }
                )
    seconds = time.perf_counter() - t0
    rss = {s["frame"]: s["rss_mb"] for s in samples}
    start = min((f for f in rss if f >= 1000), default=min(rss))
    cycle = len(EDITS)
    objects = [s["gl_objects"] for s in samples]
    later = objects[cycle:] if changing else objects[1:]
    return {
        "frames": frames,
        "seconds": round(seconds, 1),
        "ms_per_frame": round(1e3 * seconds / frames, 2),
        "rss_mb_first_sample": samples[0]["rss_mb"],
        "rss_mb_at_1000": rss[start],
        "rss_mb_last": samples[-1]["rss_mb"],
        "rss_growth_from_1000": round(samples[-1]["rss_mb"] / rss[start] - 1, 4),
        "gl_objects_range_after_first_cycle": [min(later), max(later)] if later else None,
        "gl_objects_first_sample": objects[0],
        "samples": samples,
    }


def main():
    parser = frame_arguments(10000, size="64x64")
    parser.add_argument("--runs", default="fixed,changing")
    args = parser.parse_args()
    width, height = image_size(args)
    base = lpv.Settings(width=width, height=height, grid=8, rsm=64, shadow_map=128)
    report = {
        "machine": platform.machine(),
        "python": platform.python_version(),
        "settings": {"size": f"{width}x{height}", "grid": 8, "rsm": 64, "shadow_map": 128},
        "every": EVERY,
    }
    for run in args.runs.split(","):
        report[run] = soak(args.frames, base, changing=(run == "changing"))
        r = report[run]
        print(
            f"{run}: {r['frames']} frames, {r['ms_per_frame']} ms/frame, RSS "
            f"{r['rss_mb_at_1000']} MB at frame 1000 -> {r['rss_mb_last']} MB "
            f"({100 * r['rss_growth_from_1000']:+.2f}%), GL objects "
            f"{r['gl_objects_first_sample']} first, {r['gl_objects_range_after_first_cycle']} after"
        )
    write_report(args.out, report)


if __name__ == "__main__":
    main()
