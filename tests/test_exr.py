"""EXR output through OpenEXR: linear colour, multi-layer AOV files in half or float, read
back by the OpenEXR bindings; `lpv compare --reference` reads what was saved."""

import json
import shutil

import numpy as np
import OpenEXR
import pytest
from cli_in_process import run

from lpv import aov_files, exr


def test_rgb_and_layers_round_trip_in_float_and_half(tmp_path):
    rng = np.random.default_rng(1)
    rgb = rng.uniform(0, 50, size=(7, 9, 3)).astype(np.float32)
    exr.write_rgb(tmp_path / "c.exr", rgb)
    with OpenEXR.File(str(tmp_path / "c.exr"), separate_channels=True) as f:
        assert sorted(f.channels()) == ["B", "G", "R"]
        np.testing.assert_array_equal(f.channels()["G"].pixels, rgb[..., 1])
    np.testing.assert_array_equal(exr.read(tmp_path / "c.exr")["color"], rgb)
    layers = {"color": rgb, "normal": rng.uniform(-1, 1, size=(7, 9, 3))}
    exr.write_layers(tmp_path / "h.exr", layers, precision="half")
    with OpenEXR.File(str(tmp_path / "h.exr"), separate_channels=True) as f:
        names = f.channels()
        assert sorted(names) == sorted(f"{a}.{c}" for a in layers for c in "RGB")
        assert names["normal.R"].pixels.dtype == np.float16
    back = exr.read(tmp_path / "h.exr")
    for name, a in layers.items():
        np.testing.assert_allclose(back[name], a, rtol=1e-3, atol=1e-3)  # half: 11-bit mantissa


def test_aov_files_load_what_save_wrote(tmp_path):
    aovs = {"color": np.full((2, 3, 3), 0.5, np.float32), "albedo": np.ones((2, 3, 3), np.float32)}
    for fmt in aov_files.FORMATS:
        aov_files.save(tmp_path / fmt, aovs, fmt)
        back = aov_files.load(tmp_path / fmt)
        assert sorted(back) == sorted(aovs)
        np.testing.assert_array_equal(back["color"], aovs["color"])


def test_render_writes_linear_exr_and_exr_aovs(tmp_path):
    r = run(
        "render",
        "cornell",
        "--size",
        "48x32",
        "--grid",
        "8",
        "-o",
        str(tmp_path / "c.exr"),
        "--aovs",
        str(tmp_path / "npy"),
    )
    assert r.returncode == 0, r.stderr
    colour = exr.read(tmp_path / "c.exr")["color"]
    np.testing.assert_array_equal(colour, np.load(tmp_path / "npy" / "color.npy"))
    r = run(
        "render",
        "cornell",
        "--size",
        "48x32",
        "--grid",
        "8",
        "-o",
        str(tmp_path / "c.png"),
        "--aovs",
        str(tmp_path / "x"),
        "--aov-format",
        "exr",
        "--exr-precision",
        "half",
    )
    assert r.returncode == 0, r.stderr
    with OpenEXR.File(str(tmp_path / "x" / "aovs.exr"), separate_channels=True) as f:
        channels = f.channels()
        assert {n.split(".")[0] for n in channels} == {
            "color",
            "direct",
            "indirect",
            "albedo",
            "normal",
        }
        assert channels["indirect.G"].pixels.dtype == np.float16
    assert not list(tmp_path.rglob(".*"))  # no temporary files left behind


def test_compare_reads_a_saved_reference(tmp_path):
    """Our own AOVs given as both halves of the reference: the LPV then scores a zero error
    against it, so the saved files (not a Mitsuba render) are what was compared."""
    aovs = tmp_path / "ref"
    r = run(
        "render",
        "cornell",
        "--size",
        "32x32",
        "--grid",
        "8",
        "-o",
        str(tmp_path / "c.png"),
        "--aovs",
        str(aovs / "a"),
        "--aov-format",
        "exr",
    )
    assert r.returncode == 0, r.stderr
    shutil.copytree(aovs / "a", aovs / "b")
    report = tmp_path / "r.json"
    r = run(
        "compare",
        "cornell",
        "--size",
        "32x32",
        "--grid",
        "8",
        "--reference",
        str(aovs),
        "--json",
        str(report),
    )
    assert r.returncode == 0, r.stderr
    data = json.loads(report.read_text())
    scores = data["scores"]
    assert scores[data["method"]]["nrmse_total"] == pytest.approx(0.0, abs=1e-6)
    assert scores["direct_only"]["nrmse_total"] > 0.05
    r = run("compare", "cornell", "--size", "64x32", "--grid", "8", "--reference", str(aovs))
    assert r.returncode == 2 and "--size" in r.stderr and r.stderr.count("\n") == 1


@pytest.mark.parametrize(
    "args",
    [
        ["render", "cornell", "-o", "x.tif"],
        ["render", "cornell", "--aov-format", "tiff"],
        ["compare", "cornell", "--reference", "missing"],
    ],
)
def test_bad_outputs_and_references_are_one_line_errors(tmp_path, args):
    r = run(*args)
    assert r.returncode == 2 and r.stderr.startswith("lpv: error:") and r.stderr.count("\n") == 1
