"""Scene files (.obj, .gltf, .glb) through trimesh, turned into our Scene model.

Node transforms are baked into the vertices: a mesh's object space is where the file puts
it, its Mesh.transform starts as the identity, and Scene.set_transform(node name, M) moves
the node from there (M is applied after the file's own transform)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .. import transforms
from ..errors import InputError
from . import first_view, validate
from .gltf_extras import read_extras
from .materials import convert, gltf_emissive_strengths
from .model import Mesh, Scene
from .obj_indices import check_obj_indices
from .references import check_references
from .tangents import vertex_tangents
from .texture_files import check_images, pixel_cap

SUFFIXES = (".obj", ".gltf", ".glb")


def _first_line(exc: Exception) -> str:
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__


def load_file(
    path: str | Path, auto_light: bool = True, lenient: bool = False, allow_outside: bool = False
) -> Scene:
    """Load a scene file; anything wrong with it raises InputError with a one-line message.

    The file's own lights and cameras (glTF, scene/gltf_extras.py) are kept; without a camera
    it gets first_view's, and without lights (if `auto_light`) first_view's light. Its
    exposure is None: automatic (lpv/exposure.py). `lenient`: an image that cannot be
    decoded is left out with a warning, not an error; `allow_outside`: the file may refer to
    files outside its folder (scene/references.py)."""
    import trimesh

    path = Path(path)
    if path.suffix.lower() not in SUFFIXES:
        raise InputError(f"{path}: unsupported scene file type (use {', '.join(SUFFIXES)})")
    if not path.is_file():
        raise InputError(f"{path}: no such file")
    check_references(path, allow_outside)
    check_images(path, lenient, allow_outside)
    if path.suffix.lower() == ".obj":
        try:
            check_obj_indices(path.read_bytes())
        except ValueError as exc:
            raise InputError(f"{path}: {exc}") from None
    try:  # numpy's warnings on absurd values: validate says what is wrong, in one line
        with pixel_cap(), np.errstate(all="ignore"):
            loaded = trimesh.load(str(path), force="scene", process=False)
    except Exception as exc:  # trimesh raises many kinds of errors on malformed files
        raise InputError(f"{path}: cannot read scene file ({_first_line(exc)})") from None
    try:
        with pixel_cap(), np.errstate(all="ignore"):
            return _convert(loaded, path, auto_light, lenient)
    except (ValueError, OSError) as exc:  # bad values, unreadable texture maps
        raise InputError(f"{path}: {_first_line(exc)}") from None


def _world(geom, transform: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """World positions and unit normals of a trimesh geometry under its node's transform
    (trimesh computes normals from the faces where the file has none)."""
    linear, offset = transform[:3, :3], transform[:3, 3]
    positions = np.asarray(geom.vertices, np.float64) @ linear.T + offset
    normals = np.asarray(geom.vertex_normals, np.float64) @ transforms.normal_matrix(linear).T
    length = np.linalg.norm(normals, axis=1, keepdims=True)
    return positions, normals / np.where(length > 0, length, 1.0)


def _convert(loaded, path: Path, auto_light: bool = True, lenient: bool = False) -> Scene:
    import trimesh

    meshes, materials = [], []
    strengths = gltf_emissive_strengths(path)
    for node in loaded.graph.nodes_geometry:
        transform, geom_name = loaded.graph[node]
        geom = loaded.geometry.get(geom_name)
        if not isinstance(geom, trimesh.Trimesh) or len(geom.faces) == 0:
            continue
        validate.faces(path, geom_name, geom.faces, len(geom.vertices))
        positions, normals = _world(geom, np.asarray(transform, np.float64))
        validate.positions(path, geom_name, positions)
        normals = validate.normals(path, geom_name, normals, positions, np.asarray(geom.faces))
        uv = getattr(geom.visual, "uv", None)
        uvs = (
            np.asarray(uv, np.float32) if uv is not None and len(uv) == len(geom.vertices) else None
        )
        materials.append(convert(geom.visual, f"{geom_name}", path.parent, strengths, lenient))
        validate.emission(path, geom_name, materials[-1].emission)
        tangents = (
            vertex_tangents(positions, normals, uvs, np.asarray(geom.faces))
            if materials[-1].normal_map is not None and uvs is not None
            else None
        )
        meshes.append(
            Mesh(
                positions=positions,
                normals=normals,
                indices=geom.faces,
                uvs=uvs,
                ranges=[(0, len(geom.faces), len(materials) - 1)],
                name=str(node),
                tangents=tangents,
            )
        )
    if not meshes:
        raise InputError(f"{path}: the file contains no triangles")
    scene_lo = np.min([m.positions.min(0) for m in meshes], axis=0).astype(np.float64)
    scene_hi = np.max([m.positions.max(0) for m in meshes], axis=0).astype(np.float64)
    extras = read_extras(path, scene_lo, scene_hi)
    scene = Scene(
        meshes,
        materials,
        extras.lights,
        first_view.outside_camera(scene_lo, scene_hi),
        path.stem,
        exposure=None,
        cameras=extras.cameras,
    )
    return first_view.complete(scene, next(iter(extras.cameras.values()), None), auto_light)
