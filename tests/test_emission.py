"""Emissive materials: glTF's emissiveFactor, emissive triangles as Lambertian lamps, their
light in the frame and their emitted radiance where the camera sees their front."""

import math

import numpy as np
import pytest
import trimesh

import lpv
from lpv import lamp_set as lamps
from lpv.reference.point_lights import direct_radiance
from lpv.scene.builtin import _Builder

PANEL = (4.0, 3.0, 2.0)  # emitted radiance [W/(m^2 sr)]


def panel_scene(panel_half=0.15, height=1.0):
    """A 4 x 4 m floor under an emissive square panel facing down, seen from the side."""
    b = _Builder()
    floor = b.material("floor", (0.7, 0.6, 0.5))
    b.quad(floor, [(-2, 0, -2), (2, 0, -2), (2, 0, 2), (-2, 0, 2)], (0, 1, 0))
    b.materials.append(lpv.Material("panel", albedo=(0.2, 0.2, 0.2), emission=PANEL))
    h = panel_half
    b.quad(
        len(b.materials) - 1,
        [(-h, height, -h), (h, height, -h), (h, height, h), (-h, height, h)],
        (0, -1, 0),
    )
    camera = lpv.Camera(position=(0, 0.6, 3.0), target=(0, 0.45, 0), fov=50)
    return lpv.Scene([b.mesh("panel")], b.materials, [], camera, "panel", exposure=1.0)


def test_emissive_triangles_carry_the_panels_flux():
    scene = panel_scene()
    positions, intensities, axes, soft = lamps.emissive(scene)
    assert len(positions) == 2  # the panel's two triangles; the floor emits nothing
    np.testing.assert_allclose(axes, [(0, -1, 0)] * 2, atol=1e-6)
    np.testing.assert_allclose(positions[:, 1], 1.0, atol=1e-6)
    # Flux of a Lambertian emitter: pi L A; the lamps' I(w) = I max(0, a.w) has flux pi I.
    area = 0.3 * 0.3
    np.testing.assert_allclose(
        math.pi * intensities.sum(axis=0), math.pi * np.asarray(PANEL) * area, rtol=1e-5
    )
    np.testing.assert_allclose(math.pi * soft, area / 2)  # the disc of each triangle's area


def test_bad_emission_is_rejected():
    with pytest.raises(ValueError, match="emission"):
        lpv.Material("bad", emission=(-1, 0, 0))


def test_frame_shows_the_panel_and_its_light(ctx):
    scene = panel_scene()
    renderer = lpv.Renderer(lpv.Settings(width=64, height=64, grid=16, edge_aa=False), ctx=ctx)
    frame = renderer.render(
        scene, aovs=("direct", "indirect", "albedo", "normal", "position"), image=False
    )
    renderer.release()
    a = frame.aovs
    assert frame.info["point_lights"] == 2
    panel = np.isclose(a["position"][..., 1], 1.0, atol=1e-4)
    floor = np.isclose(a["position"][..., 1], 0.0, atol=1e-4) & a["position"].any(axis=-1)
    assert panel.sum() > 0 and floor.sum() > 1000
    # The camera is below the panel, in front of it: its pixels show its radiance (in the
    # plane of its own lamps, it gets no light from them).
    np.testing.assert_allclose(
        a["direct"][panel], np.broadcast_to(PANEL, (panel.sum(), 3)), rtol=1e-6
    )
    # The floor is lit by it: the brute-force sum over the two triangle lamps.
    used = lamps.select([], 10, scene.exposure, extra=lamps.emissive(scene))
    expected = direct_radiance(
        a["position"][floor],
        a["normal"][floor],
        a["albedo"][floor],
        used.positions,
        used.intensities,
        used.ranges,
        used.axes,
        used.soft,
    )
    np.testing.assert_allclose(a["direct"][floor], expected, rtol=1e-4, atol=1e-7)
    assert a["indirect"][floor].mean() > 0  # the lamps went into the volume too


@pytest.mark.parametrize("eye, seen", [(0.2, PANEL), (1.8, (0, 0, 0))], ids=["front", "back"])
def test_panel_emits_from_its_front_only(ctx, eye, seen):
    scene = panel_scene(panel_half=1.0, height=1.0)
    scene.camera = lpv.Camera(position=(0, eye, 0.01), target=(0, 1.0, 0), up=(0, 0, -1), fov=60)
    renderer = lpv.Renderer(lpv.Settings(width=32, height=32, grid=8, gi="none"), ctx=ctx)
    a = renderer.render(scene, aovs=("direct",), image=False).aovs
    renderer.release()
    # The panel fills the view: its radiance from below (its normal's side), none from
    # above; its own lamps, in its plane, give it no light on either side.
    np.testing.assert_allclose(
        a["direct"], np.broadcast_to(seen, a["direct"].shape), rtol=1e-6, atol=1e-6
    )


def test_gltf_emissive_factor_becomes_the_materials_emission(tmp_path):
    mesh = trimesh.creation.box(extents=(1, 1, 1))
    mesh.visual = trimesh.visual.TextureVisuals(
        material=trimesh.visual.material.PBRMaterial(
            baseColorFactor=(0.5, 0.5, 0.5, 1.0), emissiveFactor=(1.0, 0.5, 0.25)
        )
    )
    path = tmp_path / "lamp.glb"
    trimesh.Scene({"lamp": mesh}).export(path)
    loaded = lpv.load_scene(path)
    np.testing.assert_allclose(loaded.materials[0].emission, (1.0, 0.5, 0.25), atol=1e-6)


def test_gltf_emissive_strength_scales_the_factor(tmp_path):
    import json

    mesh = trimesh.creation.box(extents=(1, 1, 1))
    mesh.visual = trimesh.visual.TextureVisuals(
        material=trimesh.visual.material.PBRMaterial(name="glow", emissiveFactor=(1.0, 0.5, 0.25))
    )
    path = tmp_path / "lamp.gltf"
    trimesh.Scene({"lamp": mesh}).export(path)
    tree = json.loads(path.read_text())
    tree["materials"][0]["extensions"] = {
        "KHR_materials_emissive_strength": {"emissiveStrength": 6.0}
    }
    path.write_text(json.dumps(tree))
    np.testing.assert_allclose(
        lpv.load_scene(path).materials[0].emission, (6.0, 3.0, 1.5), atol=1e-6
    )
