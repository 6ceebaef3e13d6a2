"""Outputs are all-or-nothing: a run that fails anywhere leaves existing outputs as they were
and writes nothing new; OS errors on output paths are one line and exit status 2."""

import hashlib
import os

import numpy as np
import pytest

from lpv import cli, staging
from lpv.errors import InputError
from lpv.output import save_aovs, save_png

FAST = ["--size", "24x16", "--grid", "4", "--rsm", "16", "--shadow-map", "32"]


def main(capsys, *args):
    """lpv's exit status and its stderr lines, run in this process."""
    status = cli.main(list(args))
    err = capsys.readouterr().err
    return status, err.splitlines()


def _digests(folder):
    return {
        p.relative_to(folder): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


@pytest.fixture
def done(tmp_path, capsys):
    """A folder with a finished run's PNG and AOVs, and a file and a folder in the way."""
    status, err = main(
        capsys,
        "render",
        "cornell",
        *FAST,
        "-o",
        str(tmp_path / "old.png"),
        "--aovs",
        str(tmp_path / "old"),
    )
    assert status == 0, err
    (tmp_path / "file.txt").write_text("not a folder\n")
    (tmp_path / "blocked" / "color.npy").mkdir(parents=True)
    (tmp_path / "blocked" / "d.png").mkdir()
    return tmp_path


BAD = {
    "proc png": lambda d: ["-o", "/proc/lpv-test.png"],
    "png under a file": lambda d: ["-o", str(d / "file.txt" / "x.png")],
    "300-char name": lambda d: ["-o", str(d / ("a" * 300 + ".png"))],
    "png is a folder": lambda d: ["-o", str(d / "blocked" / "d.png")],
    "aovs in proc": lambda d: ["-o", str(d / "old.png"), "--aovs", "/proc/lpv-test"],
    "aovs under a file": lambda d: [
        "-o",
        str(d / "old.png"),
        "--aovs",
        str(d / "file.txt" / "sub"),
    ],
    "aovs is a file": lambda d: ["-o", str(d / "old.png"), "--aovs", str(d / "file.txt")],
    "color.npy is a folder": lambda d: ["-o", str(d / "old.png"), "--aovs", str(d / "blocked")],
    "long aov folder": lambda d: ["-o", str(d / "old.png"), "--aovs", str(d / ("b" * 300))],
    "animation aovs in proc": lambda d: [
        "--frames",
        "2",
        "--animate",
        "-o",
        str(d / "a.gif"),
        "--aovs",
        "/proc/lpv-test",
    ],
    "animation frames under a file": lambda d: [
        "--frames",
        "2",
        "--animate",
        "-o",
        str(d / "file.txt" / "%04d.png"),
    ],
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_unwritable_outputs_are_one_line_and_leave_old_outputs(done, capsys, case):
    before = _digests(done)
    status, err = main(capsys, "render", "cornell", *FAST, *BAD[case](done))
    assert status == 2 and len(err) == 1, err
    assert err[0].startswith(("lpv: error: cannot write", "lpv: error: --aovs")), err
    assert _digests(done) == before
    assert not [p for p in done.rglob(".lpv-*")]


def test_bench_json_onto_a_directory(done, capsys):
    status, err = main(
        capsys, "bench", "cornell", *FAST, "--frames", "1", "--json", str(done / "old")
    )
    assert status == 2 and err == [f"lpv: error: cannot write {done / 'old'}: it is a directory"]


def test_a_failure_after_the_png_keeps_the_old_png(done, capsys, monkeypatch):
    """The AOVs fail after the PNG is written: the old PNG and AOVs stay, nothing new."""
    before = _digests(done)
    real_save = np.save

    calls = []

    def failing_save(file, array, **kw):  # the third AOV finds the disk full
        calls.append(file)
        if len(calls) == 3:
            raise OSError(28, "No space left on device")
        return real_save(file, array, **kw)

    monkeypatch.setattr(np, "save", failing_save)
    status, err = main(
        capsys,
        "render",
        "cornell",
        *FAST,
        "--grid",
        "5",
        "-o",
        str(done / "old.png"),
        "--aovs",
        str(done / "old"),
    )
    assert status == 2 and "no space left on device" in err[0] and len(err) == 1, err
    assert _digests(done) == before
    assert not list(done.rglob(".lpv-*"))


def test_new_folders_of_a_failed_run_are_removed(tmp_path):
    with pytest.raises(InputError), staging.outputs():
        save_png(tmp_path / "new" / "deep" / "x.png", np.zeros((2, 2, 3), np.uint8))
        raise InputError("something later failed")
    assert list(tmp_path.iterdir()) == []


def test_a_rename_that_fails_puts_the_replaced_files_back(tmp_path, monkeypatch):
    aovs = {"color": np.ones((2, 2, 3)), "direct": np.ones((2, 2, 3)), "normal": np.ones((2, 2, 3))}
    save_aovs(tmp_path, {k: np.zeros((2, 2, 3)) for k in aovs})
    before = _digests(tmp_path)
    real_replace, calls = os.replace, []

    def replace(src, dst):
        calls.append(dst)
        if len(calls) == 3 and not str(src).endswith(".old"):
            raise OSError(5, "Input/output error")
        return real_replace(src, dst)

    monkeypatch.setattr(os, "replace", replace)
    with pytest.raises(InputError, match="input/output error"), staging.outputs():
        save_aovs(tmp_path, aovs)
    monkeypatch.undo()
    assert _digests(tmp_path) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["color.npy", "direct.npy", "normal.npy"]


def test_a_successful_run_writes_everything_at_the_end(tmp_path):
    with staging.outputs():
        save_png(tmp_path / "x.png", np.zeros((2, 2, 3), np.uint8))
        assert not (tmp_path / "x.png").exists()  # staged, not yet in place
        save_aovs(tmp_path / "aovs", {"color": np.ones((2, 2, 3))})
    assert (tmp_path / "x.png").stat().st_size > 0
    assert np.load(tmp_path / "aovs" / "color.npy").shape == (2, 2, 3)
    assert sorted(p.name for p in tmp_path.rglob("*")) == ["aovs", "color.npy", "x.png"]


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_a_read_only_folder(done, capsys):
    folder = done / "ro"
    folder.mkdir()
    folder.chmod(0o555)
    try:
        status, err = main(
            capsys, "render", "cornell", *FAST, "-o", str(done / "old.png"), "--aovs", str(folder)
        )
    finally:
        folder.chmod(0o755)
    assert status == 2 and "permission denied" in err[0] and len(err) == 1
