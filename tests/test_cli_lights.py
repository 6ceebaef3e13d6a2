"""--sun, --light, --no-file-lights and --fov (lpv/cli_lights.py), and their errors."""

import math

import numpy as np
import pytest
from cli_in_process import run
from gltf_files import add_nodes, floor_glb, project, x_rotation
from scipy.ndimage import uniform_filter

import lpv
from lpv.cli_lights import parse_light, parse_sun
from lpv.errors import InputError


def test_sun_azimuth_and_elevation():
    east = parse_sun("90,30,5")  # from +x, 30 degrees up: travels towards -x and down
    np.testing.assert_allclose(east.direction, (-math.cos(math.radians(30)), -0.5, 0), atol=1e-12)
    np.testing.assert_allclose(east.irradiance, 5.0)
    north = parse_sun("0,90")
    np.testing.assert_allclose(north.direction, (0, -1, 0), atol=1e-12)
    np.testing.assert_allclose(north.irradiance, 3.0)


def test_point_and_spot_specs():
    p = parse_light("point:1,2,3:0.5,1,2")
    assert isinstance(p, lpv.PointLight) and p.shadows
    np.testing.assert_allclose(p.position, (1, 2, 3))
    np.testing.assert_allclose(p.intensity, (0.5, 1, 2))
    s = parse_light("spot:0,4,0:0,0,1:20:25,10")
    np.testing.assert_allclose(s.direction, np.array([0, -4, 1]) / math.sqrt(17))
    assert s.cutoff_angle == 25 and s.beam_width == 10
    np.testing.assert_allclose(s.intensity, 20)
    assert parse_light("spot:0,4,0:0,0,0:7").cutoff_angle == 30  # the default cone


@pytest.mark.parametrize(
    "spec",
    [
        "point:1,2:3",
        "point:1,2,3",
        "point:1,2,3:-1",
        "spot:0,1,0:0,1,0:3",
        "spot:0,1,0:0,0,0:3:95",
        "spot:0,1,0:0,0,0:3:20,30",
        "area:1",
        "point:a,b,c:1",
    ],
)
def test_bad_light_specs(spec):
    with pytest.raises(InputError):
        parse_light(spec)


@pytest.mark.parametrize(
    "args",
    [
        ["--sun", "10"],
        ["--sun", "10,0"],
        ["--sun", "10,45,-1"],
        ["--light", "point:1,2:3"],
        ["--fov", "0"],
        ["--fov", "x"],
    ],
)
def test_bad_flags_exit_2_with_one_line(args, tmp_path):
    r = run("render", "cornell", "--size", "16x16", "-o", str(tmp_path / "x.png"), *args)
    assert r.returncode == 2 and r.stderr.startswith("lpv: error:") and r.stderr.count("\n") == 1
    assert not (tmp_path / "x.png").exists()


def test_command_line_point_light_replaces_the_files_spot(tmp_path):
    """--no-file-lights drops the file's spot, --light adds a lamp: the floor is brightest
    under the lamp, seen through the file's camera with --fov."""
    spot = {"type": "spot", "intensity": 2000.0, "spot": {"outerConeAngle": 0.3}}
    path = add_nodes(
        floor_glb(tmp_path / "f.glb"),
        lights=[(spot, (-1, 1.5, -1), x_rotation(-90))],
        cameras=[("view", 0.9, (0, 3.5, 3.5), x_rotation(-45))],
    )
    out = tmp_path / "x.exr"
    r = run(
        "render",
        str(path),
        "--size",
        "96x64",
        "--grid",
        "16",
        "-o",
        str(out),
        "--no-file-lights",
        "--light",
        "point:1.2,0.8,0.6:2",
        "--fov",
        "60",
    )
    assert r.returncode == 0, r.stderr
    assert "(automatic)" in r.stdout
    from lpv import exr

    lum = uniform_filter(exr.read(out)["color"].mean(axis=2), 5)
    row, col = np.unravel_index(np.argmax(lum), lum.shape)
    camera = lpv.load_scene(path).camera
    camera.fov = 60.0
    expected = project(camera, (1.2, 0, 0.6), 96, 64)
    assert np.hypot(col - expected[0], row - expected[1]) < 5, (col, row, expected)


def test_sun_adds_to_the_scenes_lights():
    from argparse import Namespace

    from lpv.cli_lights import apply

    scene = lpv.load_scene("cornell")
    before = list(scene.lights)
    args = Namespace(no_file_lights=False, fov=None)
    apply(scene, args, [parse_sun("45,60")])
    assert scene.lights[: len(before)] == before and len(scene.lights) == len(before) + 1
    apply(scene, Namespace(no_file_lights=True, fov=50.0), [])
    # Nothing left: the first-view light stands in, so the picture is not black.
    assert len(scene.lights) == 1 and scene.camera.fov == 50.0


def test_bad_gltf_light_in_a_file_exits_2_with_one_line(tmp_path):
    bad = {"type": "spot", "spot": {"innerConeAngle": 0.9, "outerConeAngle": 0.4}}
    path = add_nodes(floor_glb(tmp_path / "f.glb"), lights=[(bad, (0, 1, 0), x_rotation(-90))])
    for command in ("render", "info"):
        r = run(
            command,
            str(path),
            *(["--size", "16x16", "-o", str(tmp_path / "x.png")] if command == "render" else []),
        )
        assert r.returncode == 2 and r.stderr.count("\n") == 1, r.stderr
        assert "innerConeAngle" in r.stderr and str(path) in r.stderr
    assert not (tmp_path / "x.png").exists()
