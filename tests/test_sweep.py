"""`lpv sweep`: spec parsing and keys (no Ray), then sweeps on one local Ray runtime with 2
CPUs shared by the module's tests (its start-up takes seconds)."""

import csv
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from lpv import cli, exr
from lpv.errors import InputError
from lpv.sweep import load_spec
from lpv.sweep.jobs import job_key

TWO_BY_TWO = """
size = "32x32"
scenes = ["cornell", "glossy"]
[settings]
grid = 8
rsm = 32
shadow_map = 64
[grid]
occlusion = [false, true]
"""


def _spec(tmp_path, text, name="spec.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_grid_and_variants_make_every_combination(tmp_path):
    jobs = load_spec(
        _spec(
            tmp_path,
            TWO_BY_TWO
            + """
[[variants]]
bounces = 1
[[variants]]
bounces = 2
reference_bounces = 2
[reference]
spp = 4
""",
        )
    )
    assert len(jobs) == 2 * 2 * 2
    assert {j.scene for j in jobs} == {"cornell", "glossy"}
    assert {
        (j.settings["occlusion"], j.settings["bounces"], j.reference.bounces) for j in jobs
    } == {(o, b, b) for o in (False, True) for b in (1, 2)}
    assert all(j.settings["width"] == 32 and j.settings["grid"] == 8 for j in jobs)
    assert jobs[0].label == "bounces=1 occlusion=False ref_bounces=1"


def test_frames_cameras_and_default_values(tmp_path):
    jobs = load_spec(
        _spec(
            tmp_path,
            """
scenes = ["cornell"]
cameras = ["default", {name = "side", eye = [3, 1, 1], target = [0, 1, 0]}]
frames = 3
[grid]
iterations = ["default", 4]
""",
        )
    )
    assert len(jobs) == 2 * 3 * 2
    assert {j.frame for j in jobs} == {0, 1, 2}
    assert {j.camera.name for j in jobs} == {"default", "side"}
    assert sorted(str(j.settings.get("iterations")) for j in jobs[:2]) == ["4", "None"]


@pytest.mark.parametrize(
    "name, count",
    [
        ("ablation", 7 * 6),
        ("variants", 7 * 9 * 3),
        ("scaling", 16),
        ("scaling-frames", 16),
        ("scaling-frames-720p", 16),
    ],
)
def test_the_benchmark_specs_are_valid(name, count):
    jobs = load_spec(Path(__file__).parents[1] / "benchmarks" / "sweeps" / f"{name}.toml")
    assert len(jobs) == count
    for job in jobs:
        job.make_settings()  # raises InputError where Settings refuses a row


@pytest.mark.parametrize(
    "text, message",
    [
        ("scenes = ['cornell']\n[grid]\ngird = [8, 16]\n", "gird is not a Settings field"),
        ("scenes = ['cornell']\n[settings]\nspeed = 2\n", "speed is not a Settings field"),
        ("scenes = ['cornell']\nscene = 'x'\n", "unknown key scene"),
        ("scenes = []\n", "scenes must be a non-empty list"),
        ("scenes = ['cornell']\nframes = 0\n", "frames must be a count"),
        ("scenes = ['cornell']\n[reference]\nbounces = 1\n", "[reference] needs spp"),
        ("scenes = ['cornell'\n", "not valid TOML"),
    ],
)
def test_bad_spec_is_one_line_and_exit_2(tmp_path, capsys, text, message):
    with pytest.raises(InputError, match=message.replace("[", r"\[")):
        load_spec(_spec(tmp_path, text))
    assert cli.main(["sweep", str(tmp_path / "spec.toml"), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("lpv: error: ") and message in err and err.count("\n") == 1
    assert not (tmp_path / "o").exists()  # nothing written for a bad spec


@pytest.mark.parametrize(
    "flags",
    [
        ["--workers", "0"],
        ["--cpus-per-worker", "0"],
        ["--memory", "-1"],
        ["--workers", "two"],
        ["--num-cpus", "0"],
        ["--address", "127.0.0.1:1", "--num-cpus", "2"],
    ],
)
def test_bad_runner_flags_exit_2(tmp_path, capsys, flags):
    spec = _spec(tmp_path, "scenes = ['cornell']\n")
    assert cli.main(["sweep", str(spec), "--out", str(tmp_path / "o"), *flags]) == 2
    assert capsys.readouterr().err.startswith("lpv: error: ")
    assert not (tmp_path / "o").exists()


def test_an_unreachable_cluster_is_one_line_and_exit_2(tmp_path, capsys):
    pytest.importorskip("ray")
    spec = _spec(tmp_path, "size = '32x32'\nscenes = ['cornell']\n")
    assert (
        cli.main(["sweep", str(spec), "--out", str(tmp_path / "o"), "--address", "127.0.0.1:1"])
        == 2
    )
    err = capsys.readouterr().err
    assert err.startswith("lpv: error: cannot reach the Ray head at 127.0.0.1:1")
    assert err.count("\n") == 1 and not (tmp_path / "o").exists()


def test_keys_are_stable_and_follow_what_determines_the_job(tmp_path):
    spec = _spec(
        tmp_path,
        """
size = "32x32"
scenes = ["cornell"]
frames = [0, 12]
[grid]
grid = [8, 16]
""",
    )
    first = [job_key(j) for j in load_spec(spec)]
    assert first == [job_key(j) for j in load_spec(spec)]  # same spec, same keys
    cache = {}  # as the driver keys them: the scene loaded once, reset for each job
    assert first == [job_key(j, cache) for j in load_spec(spec)[::-1]][::-1]
    assert len(set(first)) == 4  # the grid and the frame (cornell's box moves) change it
    moved = _spec(tmp_path, spec.read_text().replace("32x32", "32x16"), "moved.toml")
    assert not set(first) & {job_key(j) for j in load_spec(moved)}  # the size is in it


def test_a_workers_reused_scene_is_reset_for_each_job(tmp_path):
    from lpv.sweep.jobs import load_view

    jobs = load_spec(
        _spec(
            tmp_path,
            """
scenes = ["cornell"]
frames = [0, 6]
cameras = ["default", {eye = [3, 1, 1], target = [0, 1, 0]}]
""",
        )
    )
    still = load_spec(_spec(tmp_path, "scenes = ['cornell']\n", "still.toml"))
    cache = {}
    # Posed and turned (the last at frame 6), then the still scene (its transforms as
    # loaded), then posed again.
    for job in jobs + still + jobs[::-1]:
        reused, fresh = load_view(job, cache), load_view(job)
        assert np.array_equal(reused.camera.position, fresh.camera.position)
        for a, b in zip(reused.meshes, fresh.meshes, strict=True):
            assert np.array_equal(a.transform, b.transform)
    assert len(cache) == 1
    moved = [
        m.name
        for m, s in zip(load_view(jobs[1]).meshes, load_view(still[0]).meshes)
        if not np.array_equal(m.transform, s.transform)
    ]
    assert moved  # frame 6 poses cornell's box elsewhere than the still scene: it can fail


# ---------------------------------------------------------------- sweeps on Ray


@pytest.fixture(scope="module")
def ray_runtime():
    ray = pytest.importorskip("ray")
    ray.init(address="local", num_cpus=2, include_dashboard=False, logging_level="WARNING")
    yield ray
    ray.shutdown()


def _read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


@pytest.mark.slow  # 4-7 s: make test-fast leaves it out
def test_sweep_writes_jobs_summary_and_resumes(tmp_path, ray_runtime):
    from lpv.sweep import run_sweep

    spec = _spec(tmp_path, TWO_BY_TWO + "[reference]\nspp = 4\n")
    out = tmp_path / "out"
    result = run_sweep(spec, out, progress=False)
    assert (result["jobs"], result["ran"], result["skipped"], result["failed"]) == (4, 4, 0, [])
    folders = sorted((out / "jobs").iterdir())
    assert len(folders) == 4
    for folder in folders:
        record = json.loads((folder / "result.json").read_text())
        color = np.load(folder / "color.npy")
        assert color.shape == (32, 32, 3) and color.dtype == np.float32 and color.max() > 0
        assert (folder / "image.png").stat().st_size > 0
        np.testing.assert_array_equal(exr.read(folder / "aovs.exr")["color"], color)
        report = json.loads((folder / "compare.json").read_text())
        assert report["reference_settings"]["spp"] == 4
        assert record["scores"] == report["scores"][report["method"]]
    # The references went to the sweep's own cache, two halves per view (2 scenes), not per
    # job.
    assert len(list((out / "cache" / "reference").iterdir())) == 4
    rows = _read_csv(out / "summary.csv")
    assert sorted((r["scene"], r["occlusion"]) for r in rows) == [
        ("cornell", "False"),
        ("cornell", "True"),
        ("glossy", "False"),
        ("glossy", "True"),
    ]
    assert all(r["status"] == "done" and float(r["nrmse_total"]) > 0 for r in rows)
    assert (out / "summary.md").read_text().count("\n") == 2 + 4
    assert (out / "summary.png").stat().st_size > 0

    again = run_sweep(spec, out, progress=False)
    assert (again["ran"], again["skipped"]) == (0, 4)
    gone = folders[1]
    kept = np.load(gone / "color.npy")
    shutil.rmtree(gone)
    resumed = run_sweep(spec, out, progress=False)
    assert (resumed["ran"], resumed["skipped"], resumed["failed"]) == (1, 3, [])
    np.testing.assert_allclose(np.load(gone / "color.npy"), kept, rtol=1e-4, atol=1e-6)


def test_failing_jobs_are_reported_and_the_others_finish(tmp_path, ray_runtime, ctx):
    from lpv.sweep import run_sweep

    limit = int(ctx.info.get("GL_MAX_SHADER_STORAGE_BLOCK_SIZE") or 0)
    if limit >= 48 * 256**3:
        pytest.skip("this OpenGL holds a 256^3 volume: grid 256 does not fail here")
    (tmp_path / "broken.obj").write_text("v 0 0 0\nf 1 2 3\nthis is not an OBJ file\n")
    spec = _spec(
        tmp_path,
        """
size = "32x32"
scenes = ["cornell", "broken.obj"]
[settings]
rsm = 32
shadow_map = 64
[grid]
grid = [8, 256]
""",
    )
    out = tmp_path / "out"
    result = run_sweep(spec, out, progress=False)
    failed = {(Path(r["scene"]).name, r["settings"]["grid"]): r["error"] for r in result["failed"]}
    # broken.obj fails on the driver (it cannot be loaded), grid 256 in its worker (the
    # renderer refuses a volume larger than the driver's storage buffers).
    assert set(failed) == {("broken.obj", 8), ("broken.obj", 256), ("cornell", 256)}
    assert "broken.obj" in failed[("broken.obj", 8)]
    assert "grid 256" in failed[("cornell", 256)]
    assert all("\n" not in e for e in failed.values())
    assert result["ran"] == 2 and len(list((out / "jobs").iterdir())) == 1
    rows = {(r["scene"], r["grid"]): r for r in _read_csv(out / "summary.csv")}
    assert rows[("cornell", "8")]["status"] == "done"
    assert rows[("cornell", "256")]["status"] == "failed"
    assert "grid 256" in rows[("cornell", "256")]["error"]


def test_more_workers_than_cpus_are_not_left_waiting(tmp_path, ray_runtime):
    from lpv.sweep import run_sweep

    result = run_sweep(_spec(tmp_path, TWO_BY_TWO), tmp_path / "out", workers=5, progress=False)
    assert (result["ran"], result["failed"]) == (4, [])
    workers = {
        r["worker"]
        for r in map(
            json.loads, map(Path.read_text, (tmp_path / "out" / "jobs").glob("*/result.json"))
        )
    }
    assert 1 <= len(workers) <= 2  # the runtime has 2 CPUs: at most 2 actors


def test_interrupt_kills_the_running_jobs_and_keeps_the_finished(
    tmp_path, ray_runtime, monkeypatch
):
    from lpv.sweep import run_sweep, runner

    next_result = runner._Loop.next
    calls = []

    def interrupted_on_the_second_wait(self, status):
        calls.append(status)
        if len(calls) == 2:  # one job finished, the next one running in its actor
            raise KeyboardInterrupt
        return next_result(self, status)

    monkeypatch.setattr(runner._Loop, "next", interrupted_on_the_second_wait)
    spec = _spec(tmp_path, TWO_BY_TWO)
    out = tmp_path / "out"
    result = run_sweep(spec, out, workers=1, progress=False)
    assert result["interrupted"] and result["ran"] == 1
    done = [json.loads(f.read_text()) for f in (out / "jobs").glob("*/result.json")]
    # Only the finished job has a folder (the killed one's half-written one is hidden).
    assert [d.name for d in (out / "jobs").iterdir() if not d.name.startswith(".")] == [
        done[0]["key"]
    ]
    rows = _read_csv(out / "summary.csv")
    assert sorted(r["status"] for r in rows) == ["done", "not run", "not run", "not run"]
    monkeypatch.undo()
    rest = run_sweep(spec, out, progress=False)
    assert (rest["ran"], rest["skipped"], rest["interrupted"]) == (3, 1, False)


@pytest.mark.slow
def test_ctrl_c_keeps_finished_jobs_and_the_next_run_goes_on(tmp_path):
    JOBS = 40
    pytest.importorskip("ray")
    spec = _spec(
        tmp_path,
        """
size = "32x32"
scenes = ["cornell"]
[settings]
rsm = 32
shadow_map = 64
[grid]
grid = [4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22, 23,
        24, 25, 26, 27, 28, 29, 30, 31, 32, 33, 34, 35, 36, 37, 38, 39, 40, 41, 42, 43]
""",
    )
    out = tmp_path / "out"
    command = [
        sys.executable,
        "-m",
        "lpv",
        "sweep",
        str(spec),
        "--out",
        str(out),
        "--num-cpus",
        "1",
    ]
    proc = subprocess.Popen(command, stderr=subprocess.PIPE, text=True, env=os.environ.copy())
    # Ctrl-C once the first job has ended: before that the runtime may still be starting
    # (on a loaded machine for more than the 120 s this test once waited, and a SIGINT
    # during ray.init() did not stop the sweep).
    deadline = time.monotonic() + 600
    while not list((out / "jobs").glob("*/result.json")) and time.monotonic() < deadline:
        assert proc.poll() is None, proc.communicate()[1]
        time.sleep(0.2)
    assert list((out / "jobs").glob("*/result.json")), "no job ended within 600 s"
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "interrupted" in err
    done = [d for d in (out / "jobs").iterdir() if not d.name.startswith(".")]
    assert 1 <= len(done) < JOBS  # 40 jobs: on an idle machine 12 had all ended by then
    assert all((d / "result.json").is_file() for d in done)  # nothing half-written looks done
    rows = _read_csv(out / "summary.csv")
    assert sum(r["status"] == "done" for r in rows) == len(done)
    assert sum(r["status"] == "not run" for r in rows) == JOBS - len(done)
    finish = subprocess.run(command, check=False, capture_output=True, text=True, timeout=300)
    assert finish.returncode == 0, finish.stderr
    assert f"{JOBS - len(done)} run, {len(done)} already done" in finish.stdout


def test_progress_status_leaves_no_tail_of_a_longer_one(capsys):
    from lpv.tooling.progress import Progress

    bar = Progress(4, True, "sweep")
    bar.start -= 2.0
    bar.show("renders running 12, failed 3")
    bar.step("running 1")
    bar.close()
    first, second = capsys.readouterr().err.strip("\n").split("\r")[1:]
    assert second.rstrip().endswith("1/4 running 1") and len(second) == len(first)
