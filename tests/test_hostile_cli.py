"""Bad command lines, run in this process through lpv.cli.main: each ends with exit status 2
and one `lpv: error:` line on stderr, no traceback, nothing written."""

import pytest

from lpv import cli

FAST = ["--size", "16x16", "--grid", "4", "--rsm", "16", "--shadow-map", "16"]
BAD_VALUES = {
    "--size": ["0x10", "10x0", "-5x5", "abc", "100", "1e3x10", "16385x16", "99999999x1", "x", ""],
    "--grid": ["0", "1", "-3", "257", "abc", "1.5", "99999999999999999999"],
    "--iterations": ["-1", "17", "1000000000", "nan", "x"],
    "--rsm": ["0", "-1", "8193", "x", "1e9"],
    "--shadow-map": ["0", "99999", "two"],
    "--exposure": ["inf", "-inf", "nan", "0", "-1", "x", "1e999"],
    "--gi": ["", "LPV", "path", "none;rm"],
    "--bounces": ["0", "-1", "x"],
    "--cascades": ["-1", "9", "x", "1e2"],
    "--cascade-extent": ["0", "-1", "inf", "nan", "1e-30", "1e30", "x"],
    "--max-lights": ["-1", "99999999999", "x"],
    "--light-cutoff": ["-1", "inf", "nan", "x"],
    "--eye": ["1e308,0,0", "inf,0,0", "nan,0,0", "1,2", "1,2,3,4", "a,b,c", "", "0,0.5,0"],
    "--target": ["1,2", "nan,0,0", "1e300,1,1", ""],
    "--camera": ["nope", ""],
}
CASES = [
    ["render", "cornell", *FAST, flag, value]
    for flag, values in BAD_VALUES.items()
    for value in values
]
CASES += [
    ["render", "nope"],
    ["render", "missing.obj"],
    ["render", "x.fbx"],
    ["render", "/etc/passwd"],
    ["render", "/"],
    ["render", "cornell", "--bogus"],
    ["bogus"],
    [],
    ["render", "cornell", "--size"],
    ["render", "cornell", *FAST, "-o", "x.jpg"],
    ["render", "cornell", *FAST, "-o", "/proc/x.png"],
    ["render", "cornell", *FAST, "-o", "/etc/passwd/x.png"],
    ["render", "cornell", *FAST, "-o", "a" * 300 + ".png"],
    ["render", "cornell", *FAST, "--aovs", "/proc/x"],
    ["render", "cornell", *FAST, "--frames", "2"],
    ["render", "cornell", *FAST, "--animate"],
    ["render", "cornell", *FAST, "--frames", "0", "--animate"],
    ["render", "cornell", *FAST, "--frames", "-3", "--animate"],
    ["render", "cornell", *FAST, "--frames", "2", "--animate", "--fps", "0"],
    ["render", "cornell", *FAST, "--frames", "2", "--animate", "--fps", "inf"],
    ["render", "cornell", *FAST, "--frames", "2", "--animate", "-o", "x.avi"],
    ["render", "sunroom", *FAST, "--frames", "2", "--animate"],  # no animation
    ["render", "cornell", *FAST, "--frames", "2", "--animate", "--aovs", "/proc/x"],
    ["render", "cornell", *FAST, "--bounces", "2", "--no-occlusion"],
    ["render", "cornell", *FAST, "--eye", "0,0,0", "--target", "0,0,0"],
    ["render", "cornell", *FAST, "--eye", "0.5,30,0.5", "--target", "0.5,0,0.5"],
    ["render", "cornell", *FAST, "--eye", "100000,0,0"],
    ["bench", "cornell", *FAST, "--frames", "0"],
    ["bench", "cornell", *FAST, "--frames", "-1"],
    ["bench", "cornell", *FAST, "--frames", "1", "--json", "/"],
    ["bench", "cornell", *FAST, "--frames", "1", "--json", "/proc/x.json"],
    ["reference", "cornell"],
    ["reference", "cornell", "--aovs", "/tmp/x", "--spp", "0"],
    ["reference", "cornell", "--aovs", "/tmp/x", "--bounces", "-1"],
    ["reference", "cornell", "--aovs", "/tmp/x", "--size", "0x0"],
    ["reference", "cornell", "--aovs", "/tmp/x", "-o", "x.txt"],
    ["compare", "cornell", *FAST, "--spp", "0"],
    ["compare", "cornell", *FAST, "--json", "x.txt"],
    ["compare", "cornell", *FAST, "--figure", "x.jpg"],
    ["view", "cornell", "--backend", "headless"],
    ["view", "cornell", "--frames", "0"],
    ["view", "cornell", "--view", "nope", "--frames", "1"],
    ["view", "cornell", "--screenshot", "x.png"],
    ["view", "cornell", "--frames", "1", "--aovs", "x"],
    ["scenes", "extra"],
]


def test_there_are_enough_cases():
    assert len(CASES) >= 80


@pytest.mark.parametrize("argv", CASES, ids=lambda a: " ".join(a)[:60] or "nothing")
def test_bad_command_lines_end_in_one_line_and_status_2(argv, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    status = cli.main(argv)
    out, err = capsys.readouterr()
    lines = err.splitlines()
    assert status == 2, (argv, out, err)
    assert len(lines) == 1 and lines[0].startswith("lpv: error: "), lines
    assert "Traceback" not in err
    assert list(tmp_path.iterdir()) == []  # nothing written
