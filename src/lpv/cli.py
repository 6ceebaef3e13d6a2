"""Command line: parse arguments, call the API, print. No rendering logic here."""

from __future__ import annotations

import argparse
import json
import sys
from contextlib import nullcontext
from pathlib import Path

from .errors import GLContextError, InputError

DEFAULT_SCENE = "cornell"


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit status 2, like every other bad input
        raise InputError(message)


def _require_suffix(path, suffix: str) -> None:
    """Bad output names fail before anything is rendered or written."""
    if path and Path(path).suffix.lower() != suffix:
        raise InputError(f"output {path} must be a {suffix} file")


def _settings(args):
    from .settings_cli import settings_from_args

    return settings_from_args(args)


def _vector(text: str, flag: str):
    parts = str(text).split(",")
    try:
        values = [float(p) for p in parts]
    except ValueError:
        values = []
    if len(values) != 3 or not all(abs(v) < float("inf") for v in values):
        raise InputError(f"{flag} {text!r} is not three numbers x,y,z")
    return values


def _load_view(args):
    """The scene, with its camera replaced by the preset or eye/target asked for, and the
    lights and field of view of the command line (lpv/cli_lights.py)."""
    from . import cli_lights
    from .scene import load_scene
    from .scene.model import Camera
    from .scene.validate import camera as check_camera

    lights = cli_lights.parsed(args)  # bad flags fail before the file is read
    scene = load_scene(args.scene, False, args.lenient, args.allow_outside_paths)
    if args.camera is not None:
        if args.camera not in scene.cameras:
            names = ", ".join(sorted(scene.cameras)) or "none"
            raise InputError(f"scene {scene.name} has no camera {args.camera!r} (presets: {names})")
        scene.camera = scene.cameras[args.camera]
    if args.eye is not None or args.target is not None:
        eye = _vector(args.eye, "--eye") if args.eye is not None else scene.camera.position
        target = (
            _vector(args.target, "--target") if args.target is not None else scene.camera.target
        )
        try:
            scene.camera = Camera(
                position=eye, target=target, up=scene.camera.up, fov=scene.camera.fov
            )
        except ValueError as exc:
            raise InputError(str(exc)) from None
    cli_lights.apply(scene, args, lights)
    check_camera(scene.camera, scene)
    return scene


def _render(args) -> None:
    from . import aov_files
    from .renderer import Renderer

    if args.frames is not None or args.animate:
        return _render_animation(args)
    settings = _settings(args)
    out = Path(args.output or "out.png")
    aov_files.check_picture(out)
    _check_outputs(out, args.aovs, args.aov_format)
    scene = _load_view(args)
    frame = Renderer(settings).render(scene)
    aov_files.save_picture(out, frame.image, frame.aovs["color"], args.exr_precision)
    if args.aovs:
        aov_files.save(args.aovs, frame.aovs, args.aov_format, args.exr_precision)
    gi = (
        f"grid {settings.grid}^3, {_steps_text(settings, len(frame.grids))}"
        if settings.propagates
        else f"gi {settings.gi}"
        + (f", {len(frame.grids)} x {settings.grid}^3" if frame.grids else "")
    )
    print(
        f"{scene.name}: {settings.width}x{settings.height}, {gi}, {_exposure_text(frame)}, "
        f"{frame.timings['frame']:.0f} ms -> {out}"
        + (f" and AOVs in {args.aovs}" if args.aovs else "")
    )


def _exposure_text(frame) -> str:
    auto = " (automatic)" if frame.info.get("exposure_auto") else ""
    return f"exposure {frame.info['exposure']:.3g}{auto}"


def _check_outputs(out, aovs, aov_format: str = "npy") -> None:
    """Outputs that cannot be written fail before anything is rendered (lpv.staging)."""
    from .aov_files import EXR_NAME
    from .renderer import AOVS
    from .staging import check_target

    files = [EXR_NAME] if aov_format == "exr" else [f"{a}.npy" for a in AOVS]
    for path in ([out] if out else []) + ([Path(aovs) / f for f in files] if aovs else []):
        check_target(path)


def _steps_text(settings, cascades: int) -> str:
    """'32 iterations', and with nested cascades how many they run (lpv/cascades.py)."""
    from .cascades import nested_steps

    nested = nested_steps(settings.steps, cascades)
    text = f"{settings.steps} iterations"
    return text if nested is None else f"{text} ({nested} in nested cascades)"


def _render_animation(args) -> None:
    from .renderer import Renderer
    from .sequence import render_sequence
    from .tooling.video import check_target

    if args.frames is None or not args.animate:
        raise InputError("an animation needs both --frames N and --animate")
    if args.aov_format != "npy":
        raise InputError("an animation's per-frame AOVs are .npy: leave out --aov-format")
    out = args.output or "anim.mp4"
    check_target(out)  # before anything is rendered
    _check_outputs(out if "%" not in out else None, args.aovs and Path(args.aovs) / "0000")
    settings = _settings(args)
    scene = _load_view(args)
    report = render_sequence(Renderer(settings), scene, args.frames, args.fps, out, args.aovs)
    print(
        f"{scene.name}: {report['frames']} frames at {settings.width}x{settings.height}, "
        f"{args.fps:g} fps, median {report['median_ms']:.0f} ms a frame -> {out}"
        + (f" and per-frame AOVs in {args.aovs}/NNNN" if args.aovs else "")
    )


def _bench(args) -> None:
    from .tooling.bench import run_bench

    if args.frames < 1:
        raise InputError(f"--frames must be at least 1, got {args.frames}")
    settings = _settings(args)
    scene = _load_view(args)
    if args.stability:
        from .tooling.stability import run_stability

        report = run_stability(scene, settings, frames=max(args.frames, 2))
        print(
            f"{scene.name} {settings.width}x{settings.height}: mean |change| / mean of the "
            f"indirect image per frame, camera moving {report['direction']} {report['step_cells']} "
            f"finest cell a frame:"
        )
        for key in ("snapped", "unsnapped", "snapped_rsm_surfels", "unsnapped_rsm_surfels"):
            print(f"  {key:<22} {report[key]:.4f}")
        matched = report["world_matched"]
        print(
            f"  at the same surface points, moving {matched['step_m'] * 100:g} cm a frame: "
            f"{matched['change']:.4f} ({matched['matched']:.0%} of the pixels matched)"
        )
        if args.json:
            _write_json(args.json, report)
        return
    report = run_bench(scene, settings, args.frames)
    width = max(len(k) for k in report["median_ms"])
    print(
        f"{scene.name} {settings.width}x{settings.height} grid {settings.grid}^3 "
        f"{_steps_text(settings, report['settings']['cascades'])}, rsm {settings.rsm}^2, "
        f"{args.frames} frames, "
        f"{report['renderer']} ({report['timing_method']}); median ms:"
    )
    for name, ms in report["median_ms"].items():
        print(f"  {name:<{width}}  {ms:8.2f}")
    if args.json:
        _write_json(args.json, report)


def _write_json(path, data) -> None:
    from .output import write_atomically

    text = json.dumps(data, indent=2)
    write_atomically(Path(path), lambda tmp: Path(tmp).write_text(text + "\n"))


def _reference(args) -> None:
    from . import aov_files
    from .compare.mitsuba import reference_halves
    from .exposure import auto_exposure
    from .reference import tonemap
    from .settings import parse_size

    width, height = parse_size(args.size)
    if args.spp < 2 or args.spp % 2 or args.bounces < 0:
        raise InputError(
            "--spp must be even and at least 2 (two halves of spp/2) and --bounces at least 0"
        )
    aov_files.check_picture(args.output)
    scene = _load_view(args)
    pair = reference_halves(
        scene, scene.camera, width, height, args.spp, bounces=args.bounces, seed=args.seed
    )
    # The mean under the AOV names `lpv render` writes; the independent halves in a/ and b/.
    aov_files.save(args.aovs, pair.mean, args.aov_format, args.exr_precision)
    for half, aovs in (("a", pair.a), ("b", pair.b)):
        aov_files.save(Path(args.aovs) / half, aovs, args.aov_format, args.exr_precision)
    if args.output:
        color = pair.mean["color"]
        exposure = scene.exposure if scene.exposure is not None else auto_exposure(color)
        aov_files.save_picture(args.output, tonemap(color, exposure), color, args.exr_precision)
    print(
        f"{scene.name}: Mitsuba {width}x{height}, {args.spp} spp (two halves), "
        f"{args.bounces} bounce(s) -> AOVs in {args.aovs} (halves in {args.aovs}/a, /b)"
    )


def _compare(args) -> None:
    from . import aov_files
    from .compare.figure import save_figure
    from .compare.report import run_compare, score_lines
    from .output import write_atomically

    if args.spp < 2 or args.spp % 2:
        raise InputError(f"--spp must be even and at least 2 (two halves of spp/2), got {args.spp}")
    _require_suffix(args.json, ".json")
    _require_suffix(args.figure, ".png")
    settings = _settings(args)
    scene = _load_view(args)
    reference = _saved_reference(args.reference, settings) if args.reference else None
    report, images = run_compare(
        scene, settings, args.spp, bounces=settings.bounces, seed=args.seed, reference=reference
    )
    if args.aovs:
        for name, aovs in images.items():
            aov_files.save(Path(args.aovs) / name, aovs, args.aov_format, args.exr_precision)
    if args.json:
        _write_json(args.json, report)
    if args.figure:
        write_atomically(Path(args.figure), lambda tmp: save_figure(tmp, report, images))
    for line in score_lines(report):
        print(line)


def _saved_reference(path, settings):
    """The reference pair that `lpv reference` wrote in folder `path` (the halves in a/
    and b/, .npy or aovs.exr), checked against --size."""
    from . import aov_files
    from .compare.mitsuba import REFERENCE_AOVS, ReferencePair

    halves = []
    for half in ("a", "b"):
        folder = Path(path) / half
        if not folder.is_dir():
            raise InputError(
                f"--reference {path} has no {half}/: give a folder that "
                f"`lpv reference` wrote (its two halves measure its noise)"
            )
        aovs = aov_files.load(folder)
        missing = [n for n in REFERENCE_AOVS if n not in aovs]
        if missing:
            raise InputError(f"--reference {folder} lacks the AOVs {', '.join(missing)}")
        if {a.shape for a in aovs.values()} != {(settings.height, settings.width, 3)}:
            raise InputError(
                f"--reference {path} is not {settings.width}x{settings.height} "
                f"(give the --size it was rendered at)"
            )
        halves.append({n: aovs[n] for n in REFERENCE_AOVS})
    return ReferencePair(*halves, spp=0)


def _sweep(args) -> None:
    from .sweep import run_sweep

    try:
        result = run_sweep(
            args.spec,
            args.out,
            address=args.address,
            num_cpus=args.num_cpus,
            workers=args.workers,
            cpus_per_worker=args.cpus_per_worker,
            memory_gb=args.memory,
        )
    except KeyboardInterrupt:  # before any job ran (while the jobs were keyed)
        print("interrupted: no job was started", file=sys.stderr)
        raise SystemExit(130) from None
    for record in result["failed"]:
        view = " ".join(
            [Path(record["scene"]).name]
            + ([record["camera"]] if record["camera"] != "default" else [])
            + ([f"frame {record['frame']}"] if record["frame"] is not None else [])
        )
        print(f"failed: {view} ({record['label']}): {record['error']}", file=sys.stderr)
    print(
        f"{result['jobs']} jobs: {result['ran']} run, {result['skipped']} already done, "
        f"{len(result['failed'])} failed, {result['wall_s']:.1f} s -> {args.out}/summary.md"
    )
    if result["interrupted"]:
        print("interrupted: what finished is kept; run again to go on", file=sys.stderr)
        raise SystemExit(130)


def _view(args) -> None:
    from .viewer import run_view
    from .viewer.app import Script
    from .viewer.display import VIEWS

    if args.frames is not None and args.frames < 1:
        raise InputError(f"--frames must be at least 1, got {args.frames}")
    if args.backend == "headless" and args.frames is None:
        raise InputError("the headless backend has no window to close: give --frames N")
    if args.view not in VIEWS:
        raise InputError(f"view {args.view!r} is not one of {', '.join(VIEWS)}")
    if (args.screenshot or args.aovs) and args.frames is None:
        raise InputError("--screenshot and --aovs save the last of --frames N: give --frames")
    if args.aovs and not args.screenshot:
        raise InputError("--aovs goes with --screenshot FILE")
    _require_suffix(args.screenshot, ".png")
    if args.ssaa != 1:
        raise InputError("lpv view does not supersample: --ssaa is for render, bench and compare")
    settings = _settings(args)
    scene = _load_view(args)
    script = Script(
        args.frames,
        args.orbit_light,
        args.orbit_camera,
        args.light_elevation,
        args.screenshot,
        args.aovs,
    )
    viewer = run_view(
        scene, settings, args.backend, not args.no_vsync, args.view, args.animate, script
    )
    if args.frames is not None:
        print(
            f"{scene.name}: {viewer.frames} frames at {settings.width}x{settings.height}, "
            f"{viewer.mean_fps:.1f} fps" + (f" -> {args.screenshot}" if args.screenshot else "")
        )


def _info(args) -> None:
    from .info import describe
    from .scene import first_view, load_scene

    scene = load_scene(args.scene, auto_light=False)
    added = first_view.first_light(scene, scene.camera) if not scene.lights else None
    print("\n".join(describe(scene, added)))


def _scenes(args) -> None:
    from .scene import BUILTIN

    for name, make in sorted(BUILTIN.items()):
        line = (make.__doc__ or "").strip().splitlines()[0]
        presets = sorted(make().cameras)
        print(f"{name:10s} {line}" + (f" Cameras: {', '.join(presets)}." if presets else ""))


def _common(p, size_default=None):
    """The scene, every renderer setting (lpv/settings_cli.py) and the view's flags."""
    from . import settings_cli

    p.add_argument(
        "scene",
        nargs="?",
        default=DEFAULT_SCENE,
        help="built-in scene name (see `lpv scenes`) or .obj/.gltf/.glb file",
    )
    settings_cli.add_arguments(p, size_default)
    _view_arguments(p)


def _view_arguments(p) -> None:
    """--camera, --eye, --target, and cli_lights' flags (read by _load_view)."""
    from . import cli_lights

    cli_lights.add_arguments(p)
    p.add_argument("--camera", default=None, help="a camera preset of the scene (see `lpv scenes`)")
    p.add_argument("--eye", default=None, help="camera position x,y,z (overrides the preset's)")
    p.add_argument("--target", default=None, help="point the camera looks at, x,y,z")
    _file_arguments(p)


def _file_arguments(p) -> None:
    """--lenient, --allow-outside-paths (how scene files are read)."""
    p.add_argument(
        "--lenient",
        action="store_true",
        help="a scene's texture that cannot be decoded is left out with a warning "
        "(default: an error)",
    )
    p.add_argument(
        "--allow-outside-paths",
        action="store_true",
        help="let a scene file refer to files outside its folder (default: refused)",
    )


def _aov_arguments(p) -> None:
    from .aov_files import add_arguments

    add_arguments(p)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="lpv", description="Global illumination by light propagation volumes.")
    parser.set_defaults(staged=True)
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    r = sub.add_parser("render", help="render a scene to PNG (and linear AOVs)")
    _common(r)
    r.add_argument(
        "-o",
        "--output",
        default=None,
        help="PNG file (default out.png) or EXR (linear colour); with --frames: "
        ".mp4, .gif or numbered PNGs "
        "such as frames/%%04d.png (default anim.mp4)",
    )
    r.add_argument(
        "--aovs",
        default=None,
        help="directory for color/direct/indirect/albedo/normal "
        ".npy (or aovs.exr); with --frames, one folder "
        "per frame in it",
    )
    _aov_arguments(r)
    r.add_argument(
        "--frames",
        type=int,
        default=None,
        help="with --animate: render N frames of the scene's animation",
    )
    r.add_argument(
        "--animate",
        action="store_true",
        help="play the scene's animation (cornell: the tall box slides)",
    )
    r.add_argument(
        "--fps",
        type=float,
        default=24.0,
        help="animation frames per second of scene time and of the movie (24)",
    )
    r.set_defaults(run=_render)
    b = sub.add_parser("bench", help="median per-pass and frame times")
    _common(b)
    b.add_argument("--frames", type=int, default=10, help="timed frames (default %(default)s)")
    b.add_argument("--json", default=None, help="write the report as JSON")
    b.add_argument(
        "--stability",
        action="store_true",
        help="frame-to-frame change of the indirect light on a sub-cell camera "
        "path, snapped vs unsnapped cascades (lpv.tooling.stability)",
    )
    b.set_defaults(run=_bench)
    ref = sub.add_parser("reference", help="path-trace the scene with Mitsuba 3 (same AOVs)")
    ref.add_argument("scene", nargs="?", default=DEFAULT_SCENE)
    ref.add_argument("--size", default="256x256", help="WIDTHxHEIGHT (default %(default)s)")
    ref.add_argument(
        "--spp",
        type=int,
        default=256,
        help="samples per pixel, even: two independent halves (%(default)s)",
    )
    ref.add_argument("--bounces", type=int, default=1, help="indirect bounces (%(default)s)")
    ref.add_argument("--seed", type=int, default=0)
    ref.add_argument(
        "--aovs",
        required=True,
        help="directory for the AOVs (.npy or aovs.exr: the mean; the halves in a/ and b/)",
    )
    ref.add_argument(
        "-o",
        "--output",
        default=None,
        help="also a tone-mapped PNG, or an EXR of the linear colour",
    )
    _aov_arguments(ref)
    _view_arguments(ref)
    ref.set_defaults(run=_reference)
    c = sub.add_parser("compare", help="LPV against the Mitsuba reference, with metrics")
    _common(c, size_default="256x256")
    c.add_argument(
        "--spp",
        type=int,
        default=256,
        help="reference samples per pixel, even: two halves (%(default)s)",
    )
    c.add_argument("--seed", type=int, default=0)
    c.add_argument("--json", default=None, help="write the report as JSON")
    c.add_argument("--figure", default=None, help="write the comparison figure (PNG)")
    c.add_argument(
        "--reference",
        default=None,
        help="compare with the reference `lpv reference --aovs DIR` saved (DIR, with "
        "its halves in a/ and b/) instead of rendering it (the scene, view and "
        "--size must be the same)",
    )
    c.add_argument(
        "--aovs", default=None, help="directory: each method's AOVs in a folder of its own"
    )
    _aov_arguments(c)
    c.set_defaults(run=_compare)
    v = sub.add_parser("view", help="interactive window (F1: keys); scripted with --frames")
    _common(v, size_default="960x540")
    v.add_argument("--backend", default="glfw", help="glfw (default), pyglet or headless (EGL)")
    v.add_argument("--no-vsync", action="store_true", help="do not wait for the display")
    v.add_argument(
        "--view",
        default="final",
        help="view mode to start in (final, direct, "
        "indirect, albedo, normal, rsm-*, *-slice, vpls)",
    )
    v.add_argument(
        "--animate",
        action="store_true",
        help="start animated: the scene's own animation where it has one (cornell's "
        "sliding box), else a box circling through it",
    )
    v.add_argument("--frames", type=int, default=None, help="exit after N frames")
    v.add_argument("--screenshot", default=None, help="PNG of the last frame's view")
    v.add_argument("--aovs", default=None, help="with --screenshot: the last frame's AOVs (.npy)")
    v.add_argument(
        "--orbit-light",
        type=float,
        default=0.0,
        metavar="DEG",
        help="turn the light's azimuth by DEG per frame",
    )
    v.add_argument(
        "--light-elevation",
        type=float,
        default=None,
        metavar="DEG",
        help="start with the light's direction DEG above the horizon (the cornell "
        "spot points straight down, -90: try -55 with --orbit-light)",
    )
    v.add_argument(
        "--orbit-camera",
        type=float,
        default=0.0,
        metavar="DEG",
        help="orbit the camera about the scene's vertical axis by DEG per frame",
    )
    v.set_defaults(run=_view)
    i = sub.add_parser("info", help="list a scene's meshes, materials, lights, cameras, bounds")
    i.add_argument("scene", help="built-in scene name or .obj/.gltf/.glb file")
    i.set_defaults(run=_info)
    w = sub.add_parser("sweep", help="render a TOML spec's scenes x settings on Ray, resumable")
    w.add_argument("spec", help="sweep spec (.toml, see lpv/sweep/spec.py)")
    w.add_argument(
        "--out",
        default="out/sweep",
        help="results folder, seen by every worker (default %(default)s)",
    )
    w.add_argument(
        "--address",
        default=None,
        help="Ray cluster to join (default: $RAY_ADDRESS, else a local runtime)",
    )
    w.add_argument(
        "--num-cpus", type=int, default=None, help="CPUs of the local runtime (default: all)"
    )
    w.add_argument(
        "--workers",
        type=int,
        default=None,
        help="render actors, at most what the cluster can place (default: one "
        "per GPU, else per --cpus-per-worker CPUs)",
    )
    w.add_argument("--cpus-per-worker", type=int, default=1, help="CPUs each actor claims (1)")
    w.add_argument(
        "--memory",
        type=float,
        default=None,
        metavar="GIB",
        help="memory each actor and reference task claims from Ray",
    )
    w.set_defaults(run=_sweep, staged=False)
    s = sub.add_parser("scenes", help="list the built-in scenes")
    s.set_defaults(run=_scenes)
    return parser


def main(argv=None) -> int:
    from .notices import one_line_warnings
    from .staging import outputs

    try:
        args = build_parser().parse_args(argv)
        # All of a run's files renamed into place when all are written (but a sweep's: each
        # job's folder is renamed into place by itself, and an interrupted sweep keeps them);
        # warnings one line each.
        with outputs() if args.staged else nullcontext(), one_line_warnings():
            args.run(args)
    except (InputError, GLContextError) as exc:
        print(f"lpv: error: {exc}", file=sys.stderr)
        return 2
    return 0
