"""A good first picture of a file without camera or lights (scene/first_view.py), on a
closed room and an open scene written by trimesh's OBJ exporter."""

import numpy as np
import trimesh
from gltf_files import objects_obj, room_obj

import lpv
from lpv import Renderer, Settings
from lpv.scene import first_view, occupancy


def test_closed_room_gets_a_camera_inside_and_a_lamp(tmp_path, ctx):
    scene = lpv.load_scene(room_obj(tmp_path / "room.obj"))
    c = scene.camera
    assert np.all(c.position > (-3, 0, -2)) and np.all(c.position < (3, 2.8, 2))
    assert 0.4 * 2.8 < c.position[1] < 0.8 * 2.8  # a sensible eye height
    # Looking across the room along its longest chord (the long side or a diagonal).
    assert abs(c.forward[0]) > 0.8
    (light,) = scene.lights
    assert isinstance(light, lpv.PointLight) and 2.0 < light.position[1] < 2.8
    frame = Renderer(Settings(width=96, height=64, grid=16), ctx=ctx).render(
        scene, aovs=("color", "albedo", "position")
    )
    # The interior fills the picture (walls everywhere, not the outside of the shell)...
    assert np.all(frame.aovs["albedo"].max(axis=2) > 0)
    p = frame.aovs["position"].reshape(-1, 3)
    assert np.all((p > (-3.01, -0.01, -2.01)) & (p < (3.01, 2.81, 2.01)))
    # ...and it is lit: most of the picture is well off black.
    assert frame.info["exposure_auto"]
    assert np.mean(frame.image.max(axis=2) > 30) > 0.9, frame.image.mean()


def test_open_scene_keeps_the_outside_view_and_gets_a_sun(tmp_path, ctx):
    scene = lpv.load_scene(objects_obj(tmp_path / "objects.obj"))
    lo, hi = scene.bounds()
    assert not np.all((scene.camera.position > lo) & (scene.camera.position < hi))
    (sun,) = scene.lights
    assert isinstance(sun, lpv.DirectionalLight)
    # From behind the camera: the light travels the way the camera looks, and downward.
    assert sun.direction @ scene.camera.forward > 0.3 and sun.direction[1] < -0.5
    frame = Renderer(Settings(width=96, height=64, grid=16), ctx=ctx).render(scene)
    seen = frame.aovs["albedo"].max(axis=2) > 0
    lit = frame.aovs["direct"].max(axis=2) > 0
    assert lit[seen].mean() > 0.6  # most of what the camera sees is in the sun


def test_a_hollow_solid_is_not_a_room(tmp_path):
    """Inside a closed mesh whose faces point out (a statue, a ball) the rays see back faces:
    the outside view is kept."""
    ball = trimesh.creation.icosphere(subdivisions=3, radius=1.0)
    path = tmp_path / "ball.obj"
    ball.export(path)
    scene = lpv.load_scene(path)
    grid = occupancy.build(scene)
    assert first_view.enclosure(grid, (0, 0, 0)) < 0.05
    assert np.linalg.norm(scene.camera.position) > 2


def test_occupancy_marks_surfaces_and_rays_stop_at_them(tmp_path):
    scene = lpv.load_scene(room_obj(tmp_path / "room.obj"))
    grid = occupancy.build(scene)
    # From the middle of the room, along +x, the wall at x = 3 is 3 m away (within a cell).
    distance, normals = grid.march(np.array([0.0, 1.4, 0.0]), np.array([[1.0, 0, 0]]))
    assert abs(distance[0] - 3.0) < 1.5 * grid.cell
    assert normals[0] @ (1, 0, 0) < 0  # the wall faces back into the room
    assert first_view.enclosure(grid, (0, 1.4, 0)) > 0.95
