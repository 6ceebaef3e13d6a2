"""The command line: outputs, and one-line errors with exit status 2 for bad input."""

import json
import subprocess
import sys

import numpy as np
import pytest
from cli_in_process import run
from PIL import Image

LPV = [sys.executable, "-m", "lpv"]


def run_process(*args):
    """`python -m lpv` itself: the entry point's exit status (elsewhere cli_in_process.run)."""
    return subprocess.run(LPV + list(args), capture_output=True, text=True, timeout=300)


def test_render_writes_png_and_aovs(tmp_path):
    out, aovs = tmp_path / "c.png", tmp_path / "aovs"
    r = run_process("render", "cornell", "--size", "64x48", "--aovs", str(aovs), "-o", str(out))
    assert r.returncode == 0, r.stderr
    assert Image.open(out).size == (64, 48)
    for name in ("color", "direct", "indirect", "albedo", "normal"):
        a = np.load(aovs / f"{name}.npy")
        assert a.shape == (48, 64, 3) and a.dtype == np.float32
    assert not list(tmp_path.rglob(".*"))  # no temporary files left behind


def test_bench_writes_json(tmp_path):
    report = tmp_path / "b.json"
    r = run(
        "bench",
        "cornell",
        "--size",
        "64x64",
        "--frames",
        "2",
        "--iterations",
        "2",
        "--gi",
        "lpv",
        "--json",
        str(report),
    )
    assert r.returncode == 0, r.stderr
    data = json.loads(report.read_text())
    for name in ("gbuffer", "rsm", "inject", "propagate", "shade", "frame"):
        assert data["median_ms"][name] > 0
    assert data["programs_compiled_after_warmup"] == 0 and data["uploads_after_warmup"] == 0


def test_scenes_lists_builtins():
    r = run("scenes")
    assert r.returncode == 0 and "cornell" in r.stdout and "sunroom" in r.stdout


@pytest.mark.parametrize(
    "args",
    [
        ["render", "missing.glb"],
        ["render", "nosuchscene"],
        ["render", "--size", "64"],
        ["render", "--size", "0x10"],
        ["render", "--grid", "1"],
        ["render", "--grid", "100000"],
        ["render", "--iterations", "-1"],
        ["render", "--rsm", "0"],
        ["render", "-o", "picture.jpg"],
        ["bench", "--frames", "0"],
        ["render", "--grid", "abc"],
        ["render", "--bounces", "0"],
        ["render", "--bounces", "2", "--no-occlusion"],
        ["render", "--gi", "magic"],
        ["frobnicate"],
    ],
)
def test_bad_input_exits_2_with_one_line(tmp_path, args):
    r = run(*args, cwd=tmp_path)
    assert r.returncode == 2, (r.returncode, r.stderr)
    assert len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert r.stderr.startswith("lpv: error:")
    assert not list(tmp_path.iterdir())  # nothing written


def test_corrupt_file_exits_2(tmp_path):
    bad = tmp_path / "bad.glb"
    bad.write_bytes(b"\x00garbage")
    r = run_process("render", str(bad), "-o", str(tmp_path / "x.png"))
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "x.png").exists()


def test_no_gl_context_is_one_paragraph(tmp_path):
    # An EGL platform that cannot exist: context creation fails, lpv explains and exits 2.
    env = {
        "PATH": "/usr/bin:/bin",
        "EGL_PLATFORM": "nonexistent",
        "LIBGL_ALWAYS_SOFTWARE": "1",
        "__EGL_VENDOR_LIBRARY_FILENAMES": str(tmp_path / "none.json"),
    }
    r = subprocess.run(
        LPV + ["render", "-o", str(tmp_path / "x.png")],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
    )
    assert r.returncode == 2, r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and "apt-get install" in r.stderr
    assert not (tmp_path / "x.png").exists()


def test_render_refuses_a_directory_as_output(tmp_path):
    (tmp_path / "pic.png").mkdir()
    r = run("render", "--size", "8x8", "-o", str(tmp_path / "pic.png"))
    assert r.returncode == 2 and "directory" in r.stderr


def test_small_rsm_renders_and_benches_with_every_gi_mode(tmp_path):
    from lpv.settings import GI_MODES

    for gi in GI_MODES:
        r = run(
            "bench",
            "--size",
            "16x16",
            "--rsm",
            "16",
            "--grid",
            "8",
            "--frames",
            "1",
            "--gi",
            gi,
            "--json",
            str(tmp_path / f"{gi}.json"),
        )
        assert r.returncode == 0, (gi, r.stderr)
        assert json.loads((tmp_path / f"{gi}.json").read_text())["median_ms"]["frame"] > 0
        r = run(
            "render",
            "--size",
            "16x16",
            "--rsm",
            "16",
            "--grid",
            "8",
            "--gi",
            gi,
            "-o",
            str(tmp_path / f"{gi}.png"),
        )
        assert r.returncode == 0, (gi, r.stderr)


def test_settings_record_gives_nested_steps_only_where_cascades_nest():
    from lpv import Settings
    from lpv.tooling.bench import settings_record

    settings = Settings()
    assert settings_record(settings, 3)["nested_iterations"] == 12
    assert settings_record(settings, 1)["nested_iterations"] is None
