"""Scene model, built-in scenes and scene files."""

from __future__ import annotations

from pathlib import Path

from ..errors import InputError
from .builtin import BUILTIN
from .io import SUFFIXES, load_file
from .model import Camera, DirectionalLight, Material, Mesh, PointLight, Scene, SpotLight

__all__ = [
    "Camera",
    "DirectionalLight",
    "Material",
    "Mesh",
    "PointLight",
    "Scene",
    "SpotLight",
    "BUILTIN",
    "load_scene",
]


def load_scene(
    name_or_path: str | Path,
    auto_light: bool = True,
    lenient: bool = False,
    allow_outside: bool = False,
) -> Scene:
    """A built-in scene by name (see BUILTIN) or a .obj/.gltf/.glb file (one without lights
    gets first_view's, unless not `auto_light`; scene.io.load_file says what `lenient` and
    `allow_outside` allow)."""
    key = str(name_or_path)
    if key in BUILTIN:
        return BUILTIN[key]()
    if Path(key).suffix.lower() in SUFFIXES:
        return load_file(key, auto_light, lenient, allow_outside)
    raise InputError(
        f"unknown scene {key!r}: built-in scenes are {', '.join(sorted(BUILTIN))}, "
        f"or give a {'/'.join(SUFFIXES)} file"
    )
