"""Python-side CPU time per viewer frame: everything except the time spent inside the GL
driver. Runs the viewer on moderngl-window's headless EGL window.

Method (all clocks are the main thread's CPU time, time.thread_time, so that the other
processes on a busy machine and the time spent waiting for llvmpipe's worker threads do
not count):
1. `cpu`: the main thread's CPU per frame, no profiler. This is Python plus the driver work
   that llvmpipe does in the calling thread (command setup, copies, part of the
   rasterisation).
2. `gl`: the CPU per frame inside GL calls (moderngl's C methods and glfw), from cProfile
   run on the same clock, less the profiler's own cost for those calls.
3. Python side = cpu - gl.
The same is measured with tiny GPU work (64x36 pixels, 8^3 grid, 8^2 maps, the same 32
propagation steps, so the same calls): there the driver does almost nothing, and cpu
itself bounds the Python side from above.

    .venv/bin/python benchmarks/viewer_cpu.py [SCENE] [--frames N] [--size WxH] [--view MODE]
                                              [--orbit-light DEG]
"""

import argparse
import cProfile
import pstats
import statistics
import time

from lpv import Settings, load_scene
from lpv.settings import parse_size
from lpv.viewer.app import Script, Viewer
from lpv.viewer.window import open_window


def is_gl(func) -> bool:
    filename, _, name = func
    return filename == "~" and ("mgl." in name or "glfw" in name)


def group(func) -> str:
    filename, _, name = func
    if is_gl(func):
        return "GL"
    for key, label in (
        ("lpv/viewer", "viewer"),
        ("lpv/", "renderer"),
        ("moderngl", "moderngl (Python)"),
        ("numpy", "numpy"),
    ):
        if key in filename:
            return label
    return "imgui" if filename == "~" and "imgui" in name else "other"


def profiler_cost_per_call() -> float:
    """Main-thread CPU seconds that cProfile on the thread clock adds per call event,
    measured on an empty function."""

    def f():
        pass

    n = 200_000
    c0 = time.thread_time()
    for _ in range(n):
        f()
    bare = time.thread_time() - c0
    profile = cProfile.Profile(time.thread_time)
    c0 = time.thread_time()
    profile.enable()
    for _ in range(n):
        f()
    profile.disable()
    return max((time.thread_time() - c0 - bare) / n, 0.0)


def measure(
    scene, settings: Settings, frames: int, view: str, animate: bool, orbit_light: float
) -> dict:
    window = open_window("headless", settings.size)
    viewer = Viewer(
        window,
        scene,
        settings,
        view=view,
        animate=animate,
        script=Script(frames=10**9, orbit_light=orbit_light),
    )
    for _ in range(3):  # compile programs, allocate, build the font atlas
        viewer.step()
    cpu, wall = [], []
    for _ in range(frames):
        c0, t0 = time.thread_time(), time.perf_counter()
        viewer.step()
        cpu.append((time.thread_time() - c0) * 1e3)
        wall.append((time.perf_counter() - t0) * 1e3)
    profile = cProfile.Profile(time.thread_time)
    profile.enable()
    for _ in range(frames):
        viewer.step()
    profile.disable()
    viewer.close()
    window.destroy()
    stats = pstats.Stats(profile).stats
    cost = profiler_cost_per_call() * 1e3
    gl_calls = sum(nc for f, (nc, _, _, _, _) in stats.items() if is_gl(f)) / frames
    gl = (
        sum(tt for f, (_, _, tt, _, _) in stats.items() if is_gl(f)) / frames * 1e3
        - gl_calls * cost
    )
    groups = {}
    for f, (_, _, tt, _, _) in stats.items():
        groups[group(f)] = groups.get(group(f), 0.0) + tt / frames * 1e3
    calls = sum(nc for nc, _, _, _, _ in stats.values()) / frames
    top = sorted(((tt, f) for f, (_, _, tt, _, _) in stats.items() if not is_gl(f)), reverse=True)
    cpu_ms = statistics.median(cpu)
    return {
        "cpu": cpu_ms,
        "wall": statistics.median(wall),
        "gl": max(gl, 0.0),
        "python": cpu_ms - max(gl, 0.0),
        "calls": calls,
        "gl_calls": gl_calls,
        "groups": groups,
        "top": [(tt / frames * 1e3, f) for tt, f in top[:12]],
    }


def main():
    p = argparse.ArgumentParser()
    p.add_argument("scene", nargs="?", default="cornell")
    p.add_argument("--frames", type=int, default=20)
    p.add_argument("--size", default="640x360")
    p.add_argument("--view", default="final")
    p.add_argument("--animate", action="store_true")
    p.add_argument(
        "--orbit-light",
        type=float,
        default=1.0,
        help="degrees the light turns per frame (0: a still light, whose views the renderer keeps)",
    )
    args = p.parse_args()
    w, h = parse_size(args.size)
    scene = load_scene(args.scene)
    runs = {
        f"{w}x{h}": Settings(width=w, height=h),
        "tiny GPU work": Settings(width=64, height=36, grid=8, iterations=32, rsm=8, shadow_map=8),
    }
    for label, settings in runs.items():
        r = measure(scene, settings, args.frames, args.view, args.animate, args.orbit_light)
        print(
            f"{args.scene} {label}, view {args.view}, light turning {args.orbit_light} deg a "
            f"frame, median of {args.frames} frames: "
            f"wall {r['wall']:.1f} ms ({1e3 / r['wall']:.1f} fps); main-thread CPU "
            f"{r['cpu']:.2f} ms, of it in GL calls {r['gl']:.2f} ms "
            f"({r['gl_calls']:.0f} calls): Python side {r['python']:.2f} ms"
        )
        print(
            f"  {r['calls']:.0f} calls per frame; own CPU by module with the profiler on: "
            + ", ".join(
                f"{k} {v:.2f} ms" for k, v in sorted(r["groups"].items(), key=lambda kv: -kv[1])
            )
        )
        for tt, f in r["top"]:
            print(f"    {tt:7.3f} ms  {f[2]} ({f[0].split('/')[-1]}:{f[1]})")


if __name__ == "__main__":
    main()
