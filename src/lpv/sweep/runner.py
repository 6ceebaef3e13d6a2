"""Running a sweep on Ray: a local runtime by default, or a cluster (--address / RAY_ADDRESS).

Two phases. First the Mitsuba references the unfinished jobs need, one CPU task per
distinct view (scene, camera, frame, size, spp, bounces, seed), into the reference cache
OUT/cache; then the renders, in actors that each hold one Renderer (one GL context) and take
one job at a time, so a worker's memory is one job's. Everything goes to OUT, which every
worker must see (a shared folder on a cluster). Ctrl-C cancels what is running; finished
jobs stay finished and the next run skips them.
"""

from __future__ import annotations

import logging
import os
import shutil
import socket
import time
from pathlib import Path

from ..errors import InputError
from ..tooling.progress import Progress
from . import jobs as J
from .spec import load_spec
from .summary import collect, write_summary

# How long the driver waits for any result before it redraws the bar.
_POLL_S = 0.5


def _ray():
    try:
        import ray
    except ImportError:
        raise InputError(
            "lpv sweep needs Ray: pip install 'lpv[cluster]' (or pip install ray)"
        ) from None
    return ray


class RenderWorker:
    """A Ray actor: one Renderer, made on its first job and reused for the next ones (its
    shaders compiled, its meshes uploaded once per scene)."""

    def __init__(self, out: str, threads: int):
        os.environ["LPV_CACHE"] = str(Path(out) / "cache")
        # llvmpipe's rasterizer threads: as many as the CPUs the actor claimed, so that
        # workers on one machine do not each spread over all its cores.
        os.environ.setdefault("LP_NUM_THREADS", str(threads))
        self.out, self.renderer, self.scenes = Path(out), None, {}

    def run(self, job, key: str) -> dict:
        from ..errors import GLContextError
        from ..renderer import Renderer

        try:
            if self.renderer is None:
                self.renderer = Renderer(job.make_settings())
            return J.run_job(self.renderer, job, key, self.out, self.scenes)
        except (*J.JOB_ERRORS, GLContextError) as exc:
            return J.record_failure(self.out, job, key, J.one_line(exc))
        except Exception as exc:  # noqa: BLE001 - a GL or driver error: the context may be unusable
            if self.renderer is not None:
                self.renderer.release()
            self.renderer, self.scenes = None, {}
            return J.record_failure(self.out, job, key, J.one_line(exc))


def reference_task(out: str, job) -> str | None:
    """A Ray CPU task: the job's reference into OUT/cache; the error text if it failed."""
    os.environ["LPV_CACHE"] = str(Path(out) / "cache")
    try:
        J.render_reference(job)
    except Exception as exc:  # noqa: BLE001 - the jobs that need it fail with this message
        return J.one_line(exc)
    return None


def _connect(ray, address: str | None, num_cpus: int | None) -> bool:
    """Join the cluster at `address` or start a local runtime; False where the caller had
    already (its own to shut down)."""
    if ray.is_initialized():
        return False
    if address:
        try:
            ray.init(address=address, logging_level=logging.WARNING)
        except (ConnectionError, TimeoutError, RuntimeError) as exc:
            raise InputError(
                f"cannot join the Ray cluster at {address}: {J.one_line(exc)}"
            ) from None
    else:
        # "local": a new runtime of our own, even where `ray start` left one running.
        ray.init(
            address="local",
            num_cpus=num_cpus or os.cpu_count(),
            include_dashboard=False,
            logging_level=logging.WARNING,
        )
    return True


def _check_reachable(address: str) -> None:
    """A HOST:PORT head that refuses connections fails at once (Ray itself retries for
    minutes); "auto" and ray:// addresses are left to Ray."""
    host, _, port = address.rpartition(":")
    if not host or not port.isdigit() or "://" in address:
        return
    try:
        socket.create_connection((host, int(port)), timeout=5).close()
    except OSError as exc:
        raise InputError(
            f"cannot reach the Ray head at {address} ({exc.strerror or exc}): is "
            "`ray start --head` running there?"
        ) from None


def _key_jobs(jobs, out: Path):
    """(job, key) for every distinct job, and the failure records of those that cannot be
    loaded or whose settings are refused (failed here, on the driver, not dispatched)."""
    keyed, failed, seen, scenes = [], {}, set(), {}
    for job in jobs:
        try:
            key = J.job_key(job, scenes)  # each scene loaded once (the jobs are scene-major)
        except J.JOB_ERRORS as exc:
            key = J.fallback_key(job)
            failed[key] = J.record_failure(out, job, key, J.one_line(exc))
        if key not in seen:  # e.g. a preset camera equal to the default one
            seen.add(key)
            keyed.append((job, key))
    return keyed, failed


def _view_of(job) -> tuple:
    ref, s = job.reference, job.settings
    return (
        job.scene,
        job.camera,
        job.frame,
        job.fps,
        s["width"],
        s["height"],
        ref.spp,
        ref.bounces,
        ref.seed,
    )


class _Loop:
    """Waits on Ray results, keeping the bar up to date; Ctrl-C cancels what is pending."""

    def __init__(self, ray, total: int, progress: bool):
        self.ray, self.bar = ray, Progress(total, progress, "sweep")
        self.pending: dict = {}  # ObjectRef -> what it is
        self.actors: list = []  # every render actor made (Ctrl-C kills them)
        self.failed = 0

    def next(self, status: str):
        """The next finished (ref, what, value); the value is the exception it raised."""
        while True:
            ready, _ = self.ray.wait(list(self.pending), num_returns=1, timeout=_POLL_S)
            self.bar.show(status)
            if ready:
                ref = ready[0]
                what = self.pending.pop(ref)
                try:
                    value = self.ray.get(ref)
                except Exception as exc:  # noqa: BLE001 - the actor died (killed, out of memory)
                    value = exc
                return ref, what, value

    def cancel(self):
        """Stop what runs: the actors are killed (Ray cannot force-cancel an actor's task),
        the reference tasks cancelled."""
        for actor in self.actors:
            self.ray.kill(actor)
        if not self.actors:
            for ref in self.pending:
                self.ray.cancel(ref, force=True)
        self.pending.clear()


def run_sweep(
    spec_path,
    out,
    address: str | None = None,
    num_cpus: int | None = None,
    workers: int | None = None,
    cpus_per_worker: int = 1,
    memory_gb: float | None = None,
    progress: bool = True,
) -> dict:
    """Run the spec's unfinished jobs into `out`; write the summary. Returns counts and the
    failures: {"jobs", "skipped", "ran", "failed": [records], "interrupted", "wall_s", and
    "jobs_s": from the runtime being up to the last job's end, the actors' start included;
    None if no job ran}."""
    if workers is not None and workers < 1 or cpus_per_worker < 1:
        raise InputError("--workers and --cpus-per-worker must be at least 1")
    if memory_gb is not None and not memory_gb > 0:
        raise InputError(f"--memory must be a positive number of GiB, got {memory_gb}")
    if num_cpus is not None and (num_cpus < 1 or address or os.environ.get("RAY_ADDRESS")):
        raise InputError(
            "--num-cpus sizes a local runtime, at least 1; a cluster's nodes "
            "have theirs (ray start --num-cpus N)"
        )
    address = address or os.environ.get("RAY_ADDRESS") or None
    jobs = load_spec(spec_path)
    if address:
        _check_reachable(address)  # before anything is written
    out = Path(out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    for stale in (out / "jobs").glob(".*-*"):  # the half-written jobs of an interrupted run
        shutil.rmtree(stale, ignore_errors=True)
    t0 = time.perf_counter()
    keyed, failed = _key_jobs(jobs, out)
    todo = [(job, key) for job, key in keyed if key not in failed and not J.is_done(out, key)]
    skipped = sum(1 for _, key in keyed if key not in failed) - len(todo)
    counts, interrupted, t_jobs = {"ran": 0}, False, None
    if todo:
        ray = _ray()
        started = _connect(ray, address, num_cpus)
        try:
            t_jobs = time.perf_counter()
            _run(ray, todo, out, workers, cpus_per_worker, memory_gb, progress, len(failed), counts)
        except KeyboardInterrupt:
            interrupted = True
        finally:
            t_jobs = time.perf_counter() - t_jobs
            if started:
                ray.shutdown()
    records = collect(out, keyed)
    write_summary(out, records)
    failures = [r for r in records if r["status"] == "failed"]
    return {
        "jobs": len(keyed),
        "skipped": skipped,
        "ran": counts["ran"],
        "failed": failures,
        "interrupted": interrupted,
        "wall_s": time.perf_counter() - t0,
        "jobs_s": t_jobs,
    }


def _run(
    ray,
    todo,
    out: Path,
    workers,
    cpus_per_worker,
    memory_gb,
    progress,
    failed_before: int,
    counts: dict,
) -> None:
    """Both phases; counts["ran"]: how many jobs were rendered (done or failed) so far."""
    resources = ray.cluster_resources()
    gpus = int(resources.get("GPU", 0))
    slots = max(1, int(resources.get("CPU", 1)) // cpus_per_worker)
    # No more actors than the cluster can place now: one that waits for a GPU or CPUs
    # would hold its jobs forever.
    workers = min(workers or (gpus or slots), gpus or slots, len(todo))
    memory = {"memory": int(memory_gb * 2**30)} if memory_gb else {}
    views = {}
    for job, _key in todo:
        if job.reference is not None:
            views.setdefault(_view_of(job), job)
    loop = _Loop(ray, len(views) + len(todo), progress)
    loop.failed = failed_before
    try:
        ref_errors = _references(ray, loop, views, out, memory, slots)
        actor = ray.remote(RenderWorker).options(
            num_cpus=cpus_per_worker, num_gpus=1 if gpus else 0, max_restarts=0, **memory
        )
        queue = []
        for job, key in todo:
            error = ref_errors.get(_view_of(job)) if job.reference is not None else None
            if error:
                J.record_failure(out, job, key, f"reference: {error}")
                loop.failed += 1
                loop.bar.step()
            else:
                queue.append((job, key))
        idle = [actor.remote(str(out), cpus_per_worker) for _ in range(min(workers, len(queue)))]
        loop.actors += idle
        while queue or loop.pending:
            while idle and queue:
                worker, (job, key) = idle.pop(), queue.pop(0)
                loop.pending[worker.run.remote(job, key)] = (worker, job, key)
            _, (worker, job, key), record = loop.next(
                f"renders running {len(loop.pending)}, failed {loop.failed}"
            )
            if isinstance(record, Exception):
                record = J.record_failure(out, job, key, f"worker died: {J.one_line(record)}")
                ray.kill(worker)
                worker = actor.remote(str(out), cpus_per_worker)
                loop.actors.append(worker)
            idle.append(worker)
            counts["ran"] += 1
            loop.failed += record["status"] == "failed"
            loop.bar.step(f"renders running {len(loop.pending)}, failed {loop.failed}")
    except KeyboardInterrupt:
        loop.cancel()
        raise
    finally:
        loop.bar.close()


def _references(ray, loop: _Loop, views: dict, out: Path, memory: dict, slots: int) -> dict:
    """Render the references (Ray schedules as many at once as there are CPUs); returns
    {view: error} for those that failed."""
    task = ray.remote(reference_task).options(num_cpus=1, **memory)
    for view, job in views.items():
        loop.pending[task.remote(str(out), job)] = view
    errors = {}
    while loop.pending:
        _, view, error = loop.next(f"references running {min(slots, len(loop.pending))}")
        if error is not None:
            errors[view] = error if isinstance(error, str) else J.one_line(error)
        loop.bar.step(f"references running {min(slots, len(loop.pending))}")
    return errors
