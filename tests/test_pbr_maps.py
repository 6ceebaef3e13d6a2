"""metallicRoughness textures and normal maps: tangents from the UVs, the G-buffer's normal
and material, and the direct light they change."""

import numpy as np
import trimesh
from PIL import Image

import lpv
from lpv import Renderer, Settings
from lpv.scene.model import Camera, DirectionalLight, Material, Mesh, Scene
from lpv.scene.tangents import vertex_tangents

QUAD = np.array([(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)], np.float64)
FACES = np.array([(0, 1, 2), (0, 2, 3)])
NORMALS = np.tile((0.0, 0.0, 1.0), (4, 1))
TILT = np.array([np.sqrt(0.5), 0.0, np.sqrt(0.5)])  # 45 degrees towards +u


def test_tangents_follow_u_with_the_bitangents_sign():
    uv = (QUAD[:, :2] + 1) / 2  # u along +x, v along +y
    t = vertex_tangents(QUAD, NORMALS, uv, FACES)
    np.testing.assert_allclose(t, np.tile((1, 0, 0, 1), (4, 1)), atol=1e-6)
    mirrored = uv[:, ::-1]  # u along +y, v along +x: B = -cross(N, T)
    t = vertex_tangents(QUAD, NORMALS, mirrored, FACES)
    np.testing.assert_allclose(t, np.tile((0, 1, 0, -1), (4, 1)), atol=1e-6)


def _quad_scene(uv, material, sun=(0.0, 0.0, -1.0)) -> Scene:
    mesh = Mesh(QUAD, NORMALS, FACES, uvs=uv, tangents=vertex_tangents(QUAD, NORMALS, uv, FACES))
    return Scene(
        [mesh],
        [material],
        [DirectionalLight(sun, (1, 1, 1))],
        Camera(position=(0, 0, 3), target=(0, 0, 0), fov=30),
        "quad",
        exposure=1.0,
    )


def test_normal_map_tilts_the_gbuffer_normal_and_the_direct_light(ctx):
    renderer = Renderer(Settings(width=32, height=32, grid=8), ctx=ctx)
    tilted = np.broadcast_to(TILT, (4, 4, 3)).copy()
    uv = (QUAD[:, :2] + 1) / 2
    sun = -TILT  # travelling against the mapped normal: full sun on it, cos 45 without
    flat = renderer.render(_quad_scene(uv, Material("m"), sun), image=False).aovs
    mapped = renderer.render(
        _quad_scene(uv, Material("m", normal_map=tilted), sun), image=False
    ).aovs
    np.testing.assert_allclose(mapped["normal"][16, 16], TILT, atol=2e-3)
    ratio = mapped["direct"][8:24, 8:24].mean() / flat["direct"][8:24, 8:24].mean()
    assert abs(ratio - np.sqrt(2)) < 0.01, ratio
    # The same map on UVs turned a quarter: +u is now +y, so the normal tilts towards +y.
    turned = np.stack([(QUAD[:, 1] + 1) / 2, (1 - QUAD[:, 0]) / 2], axis=1)
    frame = renderer.render(_quad_scene(turned, Material("m", normal_map=tilted)), image=False)
    np.testing.assert_allclose(frame.aovs["normal"][16, 16], TILT[[1, 0, 2]], atol=2e-3)


def test_metallic_map_makes_one_half_metal(ctx):
    renderer = Renderer(Settings(width=32, height=32, grid=8), ctx=ctx)
    uv = (QUAD[:, :2] + 1) / 2
    maps = np.zeros((64, 64, 2), np.float32)  # fine enough that filtering blends 1/64 only
    maps[..., 0] = 1.0  # roughness 1 everywhere
    maps[:, :32, 1] = 1.0  # metallic on the left half (u < 0.5)
    half = Material("m", albedo=(0.8, 0.8, 0.8), metallic=1.0, metal_rough=maps)
    assert not half.diffuse
    sun = (-0.3, 0.0, -1.0)
    direct = renderer.render(_quad_scene(uv, half, sun), image=False).aovs["direct"]
    left, right = direct[10:22, 3:13].mean(), direct[10:22, 19:29].mean()
    assert left < 0.7 * right, (left, right)  # a rough metal sends less back this way
    # Each half is the material its map says, as without a map.
    plain = renderer.render(
        _quad_scene(uv, Material("m", albedo=(0.8, 0.8, 0.8)), sun), image=False
    ).aovs["direct"]
    metal = renderer.render(
        _quad_scene(uv, Material("m", albedo=(0.8, 0.8, 0.8), metallic=1.0), sun), image=False
    ).aovs["direct"]
    np.testing.assert_allclose(plain[10:22, 19:29].mean(), right, rtol=0.01)
    np.testing.assert_allclose(metal[10:22, 3:13].mean(), left, rtol=0.01)


def test_gltf_maps_written_by_trimesh_are_read_and_drawn(tmp_path, ctx):
    uv = (QUAD[:, :2] + 1) / 2
    mr = np.zeros((4, 4, 3), np.uint8)
    mr[..., 1], mr[..., 2] = 128, 255  # roughness 0.5, metallic 1
    normal = np.full((4, 4, 3), np.round((np.append(TILT[:2], TILT[2]) + 1) / 2 * 255), np.uint8)
    material = trimesh.visual.material.PBRMaterial(
        baseColorFactor=(200, 200, 200, 255),
        roughnessFactor=1.0,
        metallicFactor=1.0,
        metallicRoughnessTexture=Image.fromarray(mr),
        normalTexture=Image.fromarray(normal),
    )
    quad = trimesh.Trimesh(
        QUAD, FACES, process=False, visual=trimesh.visual.TextureVisuals(uv=uv, material=material)
    )
    path = tmp_path / "maps.glb"
    trimesh.Scene(quad).export(path)
    scene = lpv.load_scene(path)
    (m,) = scene.materials
    np.testing.assert_allclose(m.metal_rough[0, 0], (128 / 255, 1.0), atol=1e-6)
    np.testing.assert_allclose(m.normal_map[0, 0], TILT, atol=5e-3)
    assert scene.meshes[0].tangents is not None
    scene.camera = Camera(position=(0, 0, 3), target=(0, 0, 0), fov=30)
    frame = Renderer(Settings(width=32, height=32, grid=8), ctx=ctx).render(scene, image=False)
    np.testing.assert_allclose(frame.aovs["normal"][16, 16], TILT, atol=5e-3)
