"""Public real-world glTF files (KhronosGroup/glTF-Sample-Assets, licences beside them in
tests/data): a file with cameras (one perspective, one orthographic) and a textured box."""

from pathlib import Path

import numpy as np
import pytest
from cli_in_process import run
from gltf_files import project

import lpv
from lpv import Renderer, Settings

DATA = Path(__file__).parent / "data"
CAMERAS = DATA / "Cameras" / "Cameras.gltf"
BOX = DATA / "BoxTextured" / "BoxTextured.gltf"


def test_cameras_sample_is_seen_through_its_perspective_camera(ctx):
    scene = lpv.load_scene(CAMERAS)
    assert list(scene.cameras) == ["camera0"]  # the orthographic camera is skipped
    c = scene.camera
    np.testing.assert_allclose(c.position, (0.5, 0.5, 3.0))
    np.testing.assert_allclose(c.forward, (0, 0, -1), atol=1e-9)
    assert c.fov == pytest.approx(np.degrees(0.7))
    width, height = 96, 72
    frame = Renderer(Settings(width=width, height=height, grid=16), ctx=ctx).render(scene)
    seen = frame.aovs["albedo"].max(axis=2) > 0
    rows, cols = np.nonzero(seen)
    # The square (0..1 in x, turned 45 degrees about x by its node) where the camera sees it.
    corners = [(0, 0, 0), (1, 0, 0), (0, 0.707, -0.707), (1, 0.707, -0.707)]
    px = np.array([project(c, p, width, height) for p in corners])
    assert abs(cols.min() - px[:, 0].min()) <= 1.5 and abs(cols.max() + 1 - px[:, 0].max()) <= 1.5
    assert abs(rows.min() - px[:, 1].min()) <= 1.5 and abs(rows.max() + 1 - px[:, 1].max()) <= 1.5
    # No light in the file: first_view's sun lights the face the camera sees.
    assert isinstance(scene.lights[0], lpv.DirectionalLight)
    assert frame.image[seen].mean() > 100


def test_textured_box_sample_shows_its_texture(ctx):
    scene = lpv.load_scene(BOX)
    (material,) = scene.materials
    assert material.texture.shape == (256, 256, 3)
    frame = Renderer(Settings(width=96, height=72, grid=16), ctx=ctx).render(
        scene, aovs=("albedo", "color")
    )
    albedo = frame.aovs["albedo"][frame.aovs["albedo"].max(axis=2) > 0]
    # The Cesium logo: green hills and blue sky on white, through the G-buffer.
    r, g, b = albedo.T
    green, blue = (g > 2 * r) & (g > 2 * b), (b > 2 * r) & (b > g)
    assert green.mean() > 0.05 and blue.mean() > 0.05
    assert frame.image.mean() > 10


def test_info_lists_what_the_files_hold():
    out = run("info", BOX)
    assert out.returncode == 0, out.stderr
    assert "triangles: 12" in out.stdout and "base colour 256x256" in out.stdout
    assert "lights: 0" in out.stdout and "lpv adds: directional" in out.stdout
    assert "bounds: (-0.5, -0.5, -0.5) to (0.5, 0.5, 0.5)" in out.stdout
    out = run("info", CAMERAS)
    assert "cameras: 1" in out.stdout and "camera0: at (0.5, 0.5, 3)" in out.stdout
