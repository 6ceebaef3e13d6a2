"""Scene files written by standard exporters for the tests: geometry through trimesh's glTF
exporter, lights and cameras added with pygltflib (as a DCC tool's exporter writes them)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import trimesh
from pygltflib import GLTF2, Camera, Node, Perspective

LIGHTS = "KHR_lights_punctual"


def x_rotation(degrees: float) -> list:
    """glTF quaternion (x, y, z, w) of a rotation about +x: -z turns to (0, sin, -cos)."""
    half = math.radians(degrees) / 2
    return [math.sin(half), 0.0, 0.0, math.cos(half)]


def floor_glb(path: Path, side: float = 4.0) -> Path:
    """A grey square floor of `side` metres at y = 0, centred on the origin."""
    floor = trimesh.creation.box(extents=(side, 0.02, side))
    floor.apply_translation((0, -0.01, 0))
    floor.visual = trimesh.visual.ColorVisuals(floor, face_colors=(180, 180, 180, 255))
    trimesh.Scene(floor).export(path)
    return path


def add_nodes(path: Path, lights=(), cameras=(), out: Path | None = None) -> Path:
    """Add KHR_lights_punctual lights and perspective cameras, each on its own root node.
    lights: (light dict, translation, rotation quaternion); cameras: (name, yfov radians,
    translation, rotation quaternion)."""
    gltf = GLTF2().load(str(path))
    roots = gltf.scenes[gltf.scene or 0].nodes
    specs = []
    for spec, translation, rotation in lights:
        specs.append(spec)
        gltf.nodes.append(
            Node(
                name=spec.get("name"),
                translation=list(translation),
                rotation=list(rotation),
                extensions={LIGHTS: {"light": len(specs) - 1}},
            )
        )
        roots.append(len(gltf.nodes) - 1)
    for name, yfov, translation, rotation in cameras:
        gltf.cameras.append(
            Camera(
                type="perspective",
                name=f"{name}_camera",
                perspective=Perspective(yfov=yfov, znear=0.01, aspectRatio=1.5),
            )
        )
        gltf.nodes.append(
            Node(
                name=name,
                camera=len(gltf.cameras) - 1,
                translation=list(translation),
                rotation=list(rotation),
            )
        )
        roots.append(len(gltf.nodes) - 1)
    if specs:
        gltf.extensionsUsed = sorted(set(gltf.extensionsUsed or []) | {LIGHTS})
        gltf.extensions = dict(gltf.extensions or {}, **{LIGHTS: {"lights": specs}})
    out = out or path
    gltf.save(str(out))
    return out


def project(camera, point, width: int, height: int) -> np.ndarray:
    """Pixel (column, row from the top) where `camera` sees the world `point`."""
    forward = camera.forward
    right = np.cross(forward, camera.up)
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    d = np.asarray(point, np.float64) - camera.position
    z = d @ forward
    t = math.tan(math.radians(camera.fov) / 2)
    x, y = (d @ right) / (z * t * width / height), (d @ up) / (z * t)
    return np.array([(x + 1) / 2 * width, (1 - y) / 2 * height])


def room_obj(path: Path, size=(6.0, 2.8, 4.0)) -> Path:
    """A closed room (walls, floor and ceiling facing in) with a table, written by trimesh's
    OBJ exporter, without lights or camera."""
    room = trimesh.creation.box(extents=size)
    room.apply_translation((0, size[1] / 2, 0))
    room.invert()  # faces and normals point into the room
    table = trimesh.creation.box(extents=(1.2, 0.75, 0.8))
    table.apply_translation((1.0, 0.375, -0.5))
    trimesh.Scene({"room": room, "table": table}).export(path)
    return path


def objects_obj(path: Path) -> Path:
    """An open scene: a ground plane with two boxes and a ball (a closed solid, facing out)."""
    ground = trimesh.creation.box(extents=(8.0, 0.1, 8.0))
    ground.apply_translation((0, -0.05, 0))
    a = trimesh.creation.box(extents=(1, 2, 1))
    a.apply_translation((-1.5, 1, 0))
    b = trimesh.creation.box(extents=(1.5, 1, 1.5))
    b.apply_translation((1.5, 0.5, 1))
    ball = trimesh.creation.icosphere(subdivisions=2, radius=0.8)
    ball.apply_translation((0, 0.8, -2))
    trimesh.Scene({"ground": ground, "a": a, "b": b, "ball": ball}).export(path)
    return path
