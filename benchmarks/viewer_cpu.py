"""Python-side CPU time per viewer frame: everything except the time spent inside the GL
driver. Runs the viewer on moderngl-window's headless EGL window for N frames under
cProfile and splits each function's own time into GL calls (moderngl's C methods, which
wait for llvmpipe) and the rest (our Python, numpy, imgui). cProfile's own overhead is
counted on the Python side, so the number is an upper bound.

    .venv/bin/python benchmarks/viewer_cpu.py [SCENE] [--frames N] [--size WxH] [--view MODE]
"""
import argparse
import cProfile
import pstats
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
    for key, label in (("lpv/viewer", "viewer"), ("lpv/", "renderer"), ("moderngl", "moderngl (Python)"),
                       ("numpy", "numpy")):
        if key in filename:
            return label
    return "imgui" if filename == "~" and "imgui" in name else "other"


def profiler_cost_per_call() -> float:
    """Seconds cProfile adds per call event, measured on an empty function."""
    def f():
        pass
    n = 200_000
    t0 = time.perf_counter()
    for _ in range(n):
        f()
    bare = time.perf_counter() - t0
    profile = cProfile.Profile()
    t0 = time.perf_counter()
    profile.enable()
    for _ in range(n):
        f()
    profile.disable()
    return max((time.perf_counter() - t0 - bare) / n, 0.0)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("scene", nargs="?", default="cornell")
    p.add_argument("--frames", type=int, default=20)
    p.add_argument("--size", default="640x360")
    p.add_argument("--view", default="final")
    p.add_argument("--animate", action="store_true")
    args = p.parse_args()
    w, h = parse_size(args.size)
    settings = Settings(width=w, height=h)
    window = open_window("headless", settings.size)
    viewer = Viewer(window, load_scene(args.scene), settings, view=args.view,
                    animate=args.animate, script=Script(frames=10 ** 9, orbit_light=1.0))
    for _ in range(3):  # compile programs, allocate, build the font atlas
        viewer.step()
    # Without the profiler: the main thread's CPU time (Python plus whatever the driver does
    # in the calling thread; llvmpipe rasterises and runs shaders in its own threads, and
    # waiting costs no CPU time). An upper bound on the Python side with no profiler cost.
    c0, t0 = time.thread_time(), time.perf_counter()
    for _ in range(args.frames):
        viewer.step()
    thread_ms = (time.thread_time() - c0) / args.frames * 1e3
    plain_wall = (time.perf_counter() - t0) / args.frames * 1e3
    profile = cProfile.Profile()
    t0 = time.perf_counter()
    profile.enable()
    for _ in range(args.frames):
        viewer.step()
    profile.disable()
    wall = (time.perf_counter() - t0) / args.frames * 1e3
    stats = pstats.Stats(profile).stats
    gl = sum(tt for f, (_, _, tt, _, _) in stats.items() if is_gl(f)) / args.frames * 1e3
    rest = sum(tt for f, (_, _, tt, _, _) in stats.items() if not is_gl(f)) / args.frames * 1e3
    calls = sum(nc for nc, _, _, _, _ in stats.values()) / args.frames
    cost = profiler_cost_per_call() * 1e3
    groups = {}
    for f, (_, _, tt, _, _) in stats.items():
        groups[group(f)] = groups.get(group(f), 0.0) + tt / args.frames * 1e3
    print(f"{calls:.0f} calls per frame; the profiler adds about {cost * 1e3:.2f} us each, "
          f"{calls * cost:.2f} ms/frame: Python side without it about {rest - calls * cost:.2f} ms")
    print("own time per frame by module: " + ", ".join(f"{k} {v:.2f} ms" for k, v in
                                                       sorted(groups.items(), key=lambda kv: -kv[1])))
    print(f"main-thread CPU {thread_ms:.2f} ms/frame of {plain_wall:.1f} ms wall "
          f"({1e3 / plain_wall:.2f} fps), no profiler")
    top = sorted(((tt, f) for f, (_, _, tt, _, _) in stats.items() if not is_gl(f)), reverse=True)[:15]
    print(f"{args.scene} {w}x{h} view {args.view}: {args.frames} frames, wall {wall:.1f} ms/frame "
          f"({1e3 / wall:.2f} fps), in GL calls {gl:.1f} ms, Python side {rest:.2f} ms/frame")
    for tt, f in top:
        print(f"  {tt / args.frames * 1e3:7.3f} ms  {f[2]} ({f[0].split('/')[-1]}:{f[1]})")
    viewer.close()
    window.destroy()


if __name__ == "__main__":
    main()
