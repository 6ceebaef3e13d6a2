"""One sweep job: its stable key, its render (AOVs, PNG, compare JSON) and its reference.

A job's folder OUT/jobs/<key>/ is written under a temporary name and renamed into place
with result.json in it, so a folder that exists is a finished job (resuming skips it) and
an interrupted job leaves nothing that looks done. A failed job leaves OUT/failed/<key>.json
with its one-line error, and is tried again by the next run.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import shutil
import socket
import tempfile
import time
from pathlib import Path

from .. import __version__, exr, output
from ..aov_files import EXR_NAME
from ..compare.mitsuba import _cache_key
from ..errors import InputError
from .spec import DEFAULT, Job

# What a bad scene, camera or setting raises: the job fails with the message, the sweep
# goes on. (InputError is a ValueError; TypeError: a TOML table where a number belongs.)
JOB_ERRORS = (ValueError, TypeError, OSError)
RESULT = "result.json"


def _scene(name: str, cache: dict | None):
    """The scene `name`; with `cache` (a worker's), its last scene reused where it is the
    same, reset to its camera and transforms as loaded, so that consecutive jobs of one
    scene (its frames, its settings) load and upload it once."""
    from ..scene import load_scene

    if cache is None:
        return load_scene(name)
    if name not in cache:
        cache.clear()  # one scene at a time: a worker holds one job's worth
        scene = load_scene(name)
        cache[name] = (scene, scene.camera, [m.transform for m in scene.meshes])
    scene, camera, placed = cache[name]
    scene.camera = camera
    for mesh, transform in zip(scene.meshes, placed):
        mesh.transform = transform
    return scene


def load_view(job: Job, cache: dict | None = None):
    """The job's scene, posed at its frame, with its camera as scene.camera."""
    from ..scene.model import Camera

    scene = _scene(job.scene, cache)
    cam = job.camera
    if cam.eye is not None:
        scene.camera = Camera(
            position=cam.eye,
            target=cam.target,
            up=scene.camera.up,
            fov=cam.fov if cam.fov is not None else scene.camera.fov,
        )
    elif cam.name != DEFAULT:
        if cam.name not in scene.cameras:
            names = ", ".join(sorted(scene.cameras)) or "none"
            raise InputError(f"scene {scene.name} has no camera {cam.name!r} (presets: {names})")
        scene.camera = scene.cameras[cam.name]
    if job.frame is not None:
        if scene.animation is None:
            raise InputError(f"scene {scene.name} has no animation to take frame {job.frame} of")
        scene.pose(job.frame / job.fps)
    return scene


def job_key(job: Job, scenes: dict | None = None) -> str:
    """A hash of what determines the job's output, as the reference cache keys its entries:
    the posed scene's geometry, materials and lights, the camera, every Settings field
    (the size among them), the reference asked for and lpv's version. Raises what a bad
    scene or setting raises (JOB_ERRORS). `scenes`: a scene cache (load_view)."""
    scene = load_view(job, scenes)
    settings = dataclasses.asdict(job.make_settings())
    reference = dataclasses.astuple(job.reference) if job.reference is not None else None
    record = ("lpv-sweep", __version__, sorted(settings.items()), reference)
    return _cache_key(scene, scene.camera, record)[:20]


def fallback_key(job: Job) -> str:
    """The key of a job that cannot be loaded: a hash of its description."""
    return hashlib.sha256(repr(job).encode()).hexdigest()[:20]


def describe(job: Job, key: str) -> dict:
    """The job as result.json and failed/<key>.json record it."""
    return {
        "key": key,
        "scene": job.scene,
        "camera": job.camera.name,
        "frame": job.frame,
        "label": job.label,
        "settings": job.settings,
        "reference": dataclasses.asdict(job.reference) if job.reference else None,
    }


def is_done(out: Path, key: str) -> bool:
    return (out / "jobs" / key / RESULT).is_file()


def record_failure(out: Path, job: Job, key: str, error: str) -> dict:
    record = {**describe(job, key), "status": "failed", "error": error}
    _write_json(out / "failed" / f"{key}.json", record)
    return record


def one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split()) or type(exc).__name__
    return text if isinstance(exc, InputError) else f"{type(exc).__name__}: {text}"


def render_reference(job: Job) -> None:
    """Path-trace the job's reference, as the two halves that compare reads, into the cache
    ($LPV_CACHE, the sweep's OUT/cache)."""
    from ..compare.mitsuba import reference_halves

    scene = load_view(job)
    s = job.make_settings()
    reference_halves(
        scene,
        scene.camera,
        s.width,
        s.height,
        job.reference.spp,
        bounces=job.reference.bounces,
        seed=job.reference.seed,
        progress=False,
    )


def run_job(renderer, job: Job, key: str, out: Path, scenes: dict | None = None) -> dict:
    """Render `job` with `renderer` (reused across jobs: its settings are replaced) into
    OUT/jobs/<key>/; with a reference also compare.json (lpv.compare.report). `scenes`: the
    worker's scene cache (load_view). Returns the result record."""
    from ..compare.report import run_compare
    from ..renderer import AOVS

    scene = load_view(job, scenes)
    settings = job.make_settings()
    renderer.settings = settings
    t0 = time.perf_counter()
    frame = renderer.render(scene, aovs=AOVS)
    record = {
        **describe(job, key),
        "status": "done",
        "scene_name": scene.name,
        "frame_ms": frame.timings["frame"],
        "render_s": time.perf_counter() - t0,
        "worker": f"{socket.gethostname()}:{os.getpid()}",
        "renderer": frame.info["renderer"],
    }
    report = None
    if job.reference is not None:
        ref = job.reference
        report, _ = run_compare(
            scene,
            settings,
            ref.spp,
            bounces=ref.bounces,
            seed=ref.seed,
            renderer=renderer,
            progress=False,
        )
        method = report["method"]  # the job's own GI method
        record.update(
            scores=report["scores"][method],
            timed_frame_ms=report["times"][f"{method}_frame_ms"],
            regions={k: v["ratio"] for k, v in report["regions"].items()},
        )
    jobs = out / "jobs"
    jobs.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{key}-", dir=jobs))
    try:
        output.save_aovs(staging, frame.aovs)
        exr.write_layers(staging / EXR_NAME, frame.aovs)  # the same AOVs, for image tools
        output.save_png(staging / "image.png", frame.image)
        if report is not None:
            _write_json(staging / "compare.json", report)
        _write_json(staging / RESULT, record)
        target = jobs / key
        if target.exists():  # one whose result.json was removed by hand: replaced whole
            shutil.rmtree(target)
        staging.rename(target)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    (out / "failed" / f"{key}.json").unlink(missing_ok=True)
    return record


def _write_json(path: Path, data) -> None:
    text = json.dumps(data, indent=2, default=float)
    output.write_atomically(path, lambda tmp: Path(tmp).write_text(text + "\n"))
