"""What trimesh drops from a glTF 2.0 file, read through pygltflib: KHR_lights_punctual
lights and perspective cameras, placed by their nodes' world transforms.

Photometric -> radiometric: glTF gives a point or spot light's intensity in candela (lm/sr)
and a directional light's in lux (lm/m^2). We read them at the luminous efficacy of
monochromatic 555 nm light, 683 lm/W, for every colour channel:

    W/sr = cd / 683,   W/m^2 = lux / 683

(times the light's linear `color`). The scene then holds radiometric lights only, so the
Mitsuba export (compare/mitsuba.py), which copies the scene's lights, uses the same numbers.

glTF's `range` (a cut-off distance that renderers may use) is read and kept on the light
report (`lpv info`) but not applied: our lights and Mitsuba's fall off as 1/d^2 without end.
Spot cones: glTF's outerConeAngle is our cutoff_angle and innerConeAngle our beam_width (the
falloff between them is linear in angle, Mitsuba's, where glTF suggests a smooth curve).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .model import Camera, DirectionalLight, PointLight, SpotLight

LUMENS_PER_WATT = 683.0  # luminous efficacy at 555 nm: lm/W
LIGHTS_EXTENSION = "KHR_lights_punctual"
# Our spot cone must stay below a hemisphere; glTF allows an outer angle of up to pi/2.
MAX_CUTOFF_DEG = 89.9


@dataclass
class GltfExtras:
    """Lights (our model, radiometric), named perspective cameras in file order, and per
    light its glTF description for reports."""

    lights: list
    cameras: dict
    light_notes: list


def node_matrix(node) -> np.ndarray:
    """A node's local 4x4 matrix: `matrix` (column-major) or translation, rotation (x, y, z,
    w quaternion) and scale, as T R S."""
    if node.matrix is not None and len(node.matrix) == 16:
        return np.asarray(node.matrix, np.float64).reshape(4, 4).T
    t = np.asarray(node.translation if node.translation is not None else (0, 0, 0), np.float64)
    x, y, z, w = node.rotation if node.rotation is not None else (0, 0, 0, 1)
    s = np.asarray(node.scale if node.scale is not None else (1, 1, 1), np.float64)
    rotation = np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )
    m = np.eye(4)
    m[:3, :3] = rotation * s
    m[:3, 3] = t
    return m


def world_matrices(gltf) -> list[tuple[int, np.ndarray]]:
    """(node index, world matrix) of every node in the file's default scene, parents first."""
    scene = gltf.scene if gltf.scene is not None else 0
    roots = gltf.scenes[scene].nodes if gltf.scenes and scene < len(gltf.scenes) else []
    out, stack, seen = [], [(int(i), np.eye(4)) for i in reversed(roots or [])], set()
    while stack:
        index, parent = stack.pop()
        if index in seen or not 0 <= index < len(gltf.nodes):
            continue  # a cycle or a dangling index: glTF forbids both, skip rather than loop
        seen.add(index)
        world = parent @ node_matrix(gltf.nodes[index])
        out.append((index, world))
        stack += [(int(c), world) for c in reversed(gltf.nodes[index].children or [])]
    return out


def _axis(world: np.ndarray, column: int, sign: float, what: str) -> np.ndarray:
    v = sign * world[:3, column]
    n = float(np.linalg.norm(v))
    if not n > 0 or not math.isfinite(n):
        raise ValueError(f"{what}: its node's transform has no direction")
    return v / n


def _number(value, default: float, what: str, low: float = 0.0) -> float:
    v = default if value is None else value
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not low <= v < float("inf"):
        raise ValueError(f"{what} must be a number >= {low:g}, got {value!r}")
    return float(v)


def _colour(value, what: str) -> np.ndarray:
    c = np.asarray((1.0, 1.0, 1.0) if value is None else value, dtype=np.float64).reshape(-1)
    if c.shape != (3,) or not np.all(np.isfinite(c)) or np.any(c < 0):
        raise ValueError(f"{what}: color must be three non-negative numbers")
    return c


def convert_light(spec: dict, world: np.ndarray, what: str):
    """One KHR_lights_punctual light at a node's world matrix, in our radiometric units."""
    if not isinstance(spec, dict):
        raise ValueError(f"{what} is not an object")  # noqa: TRY004 (InputError is a ValueError)
    kind = spec.get("type")
    colour = _colour(spec.get("color"), what)
    intensity = _number(spec.get("intensity"), 1.0, f"{what} intensity")
    radiometric = colour * intensity / LUMENS_PER_WATT
    if kind == "directional":  # lux -> W/m^2, travelling along the node's -z
        return DirectionalLight(direction=_axis(world, 2, -1.0, what), irradiance=radiometric)
    position = world[:3, 3]
    if kind == "point":  # cd -> W/sr
        return PointLight(position=position, intensity=radiometric)
    if kind == "spot":
        cone = spec.get("spot") or {}
        if not isinstance(cone, dict):
            raise ValueError(f"{what}: spot is not an object")
        outer = _number(cone.get("outerConeAngle"), math.pi / 4, f"{what} outerConeAngle")
        inner = _number(cone.get("innerConeAngle"), 0.0, f"{what} innerConeAngle")
        if not inner < outer <= math.pi / 2:
            raise ValueError(f"{what}: spot needs 0 <= innerConeAngle < outerConeAngle <= pi/2")
        cutoff = min(math.degrees(outer), MAX_CUTOFF_DEG)
        return SpotLight(
            position=position,
            direction=_axis(world, 2, -1.0, what),
            intensity=radiometric,
            cutoff_angle=cutoff,
            beam_width=min(math.degrees(inner), cutoff),
        )
    raise ValueError(f"{what}: unknown type {kind!r} (directional, point or spot)")


def _camera(gltf_camera, world: np.ndarray, centre: np.ndarray, size: float, what: str) -> Camera:
    """A perspective camera looking down its node's -z with +y up; yfov is vertical, as
    ours; aspectRatio is ignored (the image's comes from --size). The target is the point
    on the view axis nearest the scene's centre (at least a tenth of the scene away)."""
    perspective = gltf_camera.perspective
    yfov = _number(getattr(perspective, "yfov", None), math.radians(45.0), f"{what} yfov")
    if not 0 < yfov < math.pi:
        raise ValueError(f"{what}: yfov must be in (0, pi), got {yfov!r}")
    position = world[:3, 3]
    forward = _axis(world, 2, -1.0, what)
    up = _axis(world, 1, 1.0, what)
    reach = max(float(np.dot(centre - position, forward)), 0.1 * size, 1e-3)
    return Camera(
        position=position, target=position + forward * reach, up=up, fov=math.degrees(yfov)
    )


def _unique(name: str, taken: dict) -> str:
    out, k = name, 2
    while out in taken:
        out, k = f"{name}_{k}", k + 1
    return out


def read_extras(path: Path, lo: np.ndarray, hi: np.ndarray) -> GltfExtras:
    """The lights and perspective cameras of a .gltf/.glb (none for other files). Cameras
    are named by their node, else by their camera, else camera<N>; orthographic ones are
    skipped (our camera is a pinhole). Bad values raise ValueError naming the light."""
    if path.suffix.lower() not in (".gltf", ".glb"):
        return GltfExtras([], {}, [])
    from pygltflib import GLTF2

    try:
        gltf = GLTF2().load(str(path))
    except Exception as exc:  # noqa: BLE001 (pygltflib raises what its JSON parsing raises)
        raise ValueError(f"cannot read its glTF nodes ({type(exc).__name__}: {exc})") from None
    specs = ((gltf.extensions or {}).get(LIGHTS_EXTENSION) or {}).get("lights") or []
    lights, notes, cameras = [], [], {}
    centre, size = (lo + hi) / 2, float(np.linalg.norm(hi - lo))
    for index, world in world_matrices(gltf):
        node = gltf.nodes[index]
        if not np.all(np.isfinite(world)) or abs(np.linalg.det(world[:3, :3])) == 0:
            continue
        ref = ((node.extensions or {}).get(LIGHTS_EXTENSION) or {}).get("light")
        if ref is not None:
            if not isinstance(ref, int) or not 0 <= ref < len(specs):
                raise ValueError(f"node {node.name or index}: light {ref!r} does not exist")
            spec = specs[ref]
            what = f"light {spec.get('name') or ref}" if isinstance(spec, dict) else f"light {ref}"
            lights.append(convert_light(spec, world, what))
            notes.append(
                {
                    "name": (spec.get("name") if isinstance(spec, dict) else None)
                    or node.name
                    or f"light{ref}",
                    "type": spec.get("type"),
                    "range": spec.get("range"),
                }
            )
        cam = node.camera
        if cam is not None and 0 <= cam < len(gltf.cameras or []):
            c = gltf.cameras[cam]
            if c.type != "perspective" or c.perspective is None:
                continue
            name = _unique(str(node.name or c.name or f"camera{cam}"), cameras)
            cameras[name] = _camera(c, world, centre, size, f"camera {name}")
    return GltfExtras(lights, cameras, notes)
