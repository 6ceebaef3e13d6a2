"""glTF lights (KHR_lights_punctual) and cameras through pygltflib: placed by their nodes,
photometric intensities at 683 lm/W, the file's camera as the default view."""

import math

import numpy as np
import pytest
from gltf_files import add_nodes, floor_glb, project, x_rotation
from scipy.ndimage import uniform_filter

import lpv
from lpv import Renderer, Settings
from lpv.errors import InputError
from lpv.scene.gltf_extras import LUMENS_PER_WATT

DOWN = x_rotation(-90)  # the node's -z points along -y


def _spot(intensity_cd=683.0 * 4, outer=0.35, inner=0.2):
    return {
        "type": "spot",
        "name": "spot",
        "color": [1.0, 0.5, 0.25],
        "intensity": intensity_cd,
        "spot": {"innerConeAngle": inner, "outerConeAngle": outer},
        "range": 10.0,
    }


def test_lights_are_placed_by_their_nodes_in_radiometric_units(tmp_path):
    sun = {"type": "directional", "name": "sun", "intensity": 683.0 * 2}
    lamp = {"type": "point", "name": "lamp", "color": [0.5, 1.0, 1.0], "intensity": 68.3}
    path = add_nodes(
        floor_glb(tmp_path / "f.glb"),
        lights=[
            (_spot(), (1, 2, -1), DOWN),
            (sun, (0, 5, 0), x_rotation(-60)),
            (lamp, (0.5, 1.5, 0.25), [0, 0, 0, 1]),
        ],
    )
    scene = lpv.load_scene(path)
    spot, directional, point = scene.lights
    assert isinstance(spot, lpv.SpotLight) and isinstance(point, lpv.PointLight)
    np.testing.assert_allclose(spot.position, (1, 2, -1), atol=1e-6)
    np.testing.assert_allclose(spot.direction, (0, -1, 0), atol=1e-6)
    np.testing.assert_allclose(spot.intensity, np.array([1, 0.5, 0.25]) * 4, rtol=1e-6)
    assert spot.cutoff_angle == pytest.approx(math.degrees(0.35))
    assert spot.beam_width == pytest.approx(math.degrees(0.2))
    # Travelling along the node's -z turned 60 degrees down about +x.
    np.testing.assert_allclose(
        directional.direction,
        (0, -math.sin(math.radians(60)), -math.cos(math.radians(60))),
        atol=1e-6,
    )
    np.testing.assert_allclose(directional.irradiance, 2.0, rtol=1e-6)  # 1366 lux = 2 W/m^2
    np.testing.assert_allclose(point.intensity, np.array([0.5, 1, 1]) * 68.3 / LUMENS_PER_WATT)
    np.testing.assert_allclose(point.position, (0.5, 1.5, 0.25), atol=1e-6)


def test_parent_transforms_apply_to_lights(tmp_path):
    from pygltflib import GLTF2

    path = add_nodes(floor_glb(tmp_path / "f.glb"), lights=[(_spot(), (0, 1, 0), DOWN)])
    gltf = GLTF2().load(str(path))
    child = len(gltf.nodes) - 1
    gltf.scenes[0].nodes.remove(child)
    gltf.nodes.append(
        type(gltf.nodes[0])(name="parent", translation=[2, 1, 0], scale=[2, 2, 2], children=[child])
    )
    gltf.scenes[0].nodes.append(len(gltf.nodes) - 1)
    gltf.save(str(path))
    (spot,) = lpv.load_scene(path).lights
    np.testing.assert_allclose(spot.position, (2, 3, 0), atol=1e-6)  # (2,1,0) + 2 * (0,1,0)
    np.testing.assert_allclose(spot.direction, (0, -1, 0), atol=1e-6)


def test_cameras_are_presets_and_the_first_is_the_default(tmp_path):
    path = add_nodes(
        floor_glb(tmp_path / "f.glb"),
        cameras=[("overview", 0.9, (0, 3, 3), x_rotation(-45)), ("top", 0.5, (0, 6, 0), DOWN)],
    )
    scene = lpv.load_scene(path)
    assert list(scene.cameras) == ["overview", "top"]
    assert scene.camera is scene.cameras["overview"]
    np.testing.assert_allclose(scene.camera.position, (0, 3, 3), atol=1e-6)
    np.testing.assert_allclose(
        scene.camera.forward, (0, -math.sqrt(0.5), -math.sqrt(0.5)), atol=1e-6
    )
    assert scene.camera.fov == pytest.approx(math.degrees(0.9))
    np.testing.assert_allclose(scene.cameras["top"].forward, (0, -1, 0), atol=1e-6)


@pytest.mark.parametrize("spot_at", [(1.0, -1.0), (-1.2, 0.8)])
def test_spot_lights_the_floor_where_it_stands_seen_through_the_file_camera(tmp_path, ctx, spot_at):
    """The check of issue 18: the brightest region of the picture is under the spot, as the
    file's camera sees it (and the picture is not metered black)."""
    x, z = spot_at
    path = add_nodes(
        floor_glb(tmp_path / "f.glb"),
        lights=[(_spot(), (x, 1.5, z), DOWN)],
        cameras=[("view", 0.9, (0, 3.5, 3.5), x_rotation(-45))],
    )
    scene = lpv.load_scene(path)
    width, height = 96, 64
    # The propagation, whose light reaches the whole floor: the picture is metered on it.
    settings = Settings(width=width, height=height, grid=16, gi="lpv")
    frame = Renderer(settings, ctx=ctx).render(scene)
    lum = uniform_filter(frame.aovs["color"].mean(axis=2), 5)
    row, col = np.unravel_index(np.argmax(lum), lum.shape)
    expected = project(scene.camera, (x, 0.0, z), width, height)
    assert np.hypot(col - expected[0], row - expected[1]) < 5, (col, row, expected)
    assert frame.info["exposure_auto"] and frame.image.mean() > 10


def test_bad_lights_are_one_line_errors(tmp_path):
    path = add_nodes(
        floor_glb(tmp_path / "f.glb"),
        lights=[
            (
                {"type": "spot", "spot": {"innerConeAngle": 0.5, "outerConeAngle": 0.3}},
                (0, 1, 0),
                DOWN,
            )
        ],
    )
    with pytest.raises(InputError, match="innerConeAngle") as err:
        lpv.load_scene(path)
    assert "\n" not in str(err.value)
    path = add_nodes(
        floor_glb(tmp_path / "g.glb"), lights=[({"type": "area", "intensity": 1}, (0, 1, 0), DOWN)]
    )
    with pytest.raises(InputError, match="unknown type"):
        lpv.load_scene(path)
    path = add_nodes(
        floor_glb(tmp_path / "h.glb"),
        lights=[({"type": "point", "intensity": -1}, (0, 1, 0), DOWN)],
    )
    with pytest.raises(InputError, match="intensity"):
        lpv.load_scene(path)
