"""Files that a scene file refers to (glTF buffers and images, OBJ material libraries and
their maps), checked before loading: trimesh skips a missing texture or .mtl with no more
than a log message, which would render a wrong scene without a word."""
from __future__ import annotations

import json
import re
import struct
from pathlib import Path
from urllib.parse import unquote

from ..errors import InputError
from .mtl import map_file

_GLB_MAGIC = b"glTF"
_GLB_JSON_CHUNK = 0x4E4F534A
_MTLLIB = re.compile(rb"^[ \t]*mtllib[ \t]+(.+?)[ \t]*\r?$", re.MULTILINE)
_MTL_MAPS = ("map_kd", "map_d")  # the maps we read


def _gltf_json(path: Path) -> dict | None:
    """The JSON of a .gltf, or of a .glb's first chunk; None where it cannot be read (the
    loader then says what is wrong with the file)."""
    try:
        if path.suffix.lower() == ".gltf":
            return json.loads(path.read_text(encoding="utf-8"))
        with path.open("rb") as f:
            magic, _, _ = struct.unpack("<4sII", f.read(12))
            length, kind = struct.unpack("<II", f.read(8))
            if magic != _GLB_MAGIC or kind != _GLB_JSON_CHUNK:
                return None
            return json.loads(f.read(length).decode("utf-8"))
    except (OSError, ValueError, struct.error):  # JSON and Unicode errors are ValueErrors
        return None


def _gltf_files(path: Path) -> list[str]:
    tree = _gltf_json(path)
    if not isinstance(tree, dict):
        return []
    uris = [item.get("uri") for key in ("buffers", "images")
            for item in tree.get(key) or [] if isinstance(item, dict)]
    return [unquote(u) for u in uris if isinstance(u, str) and not u.startswith("data:")]


def _obj_files(path: Path) -> list[str]:
    # A regular expression over the bytes, not a Python loop over a large file's lines.
    libraries = [m.decode("utf-8", "replace") for m in _MTLLIB.findall(path.read_bytes())]
    files = list(libraries)
    for name in libraries:
        mtl = path.parent / name
        if not mtl.is_file():
            continue  # reported below with the others
        for line in mtl.read_text(encoding="utf-8", errors="replace").splitlines():
            tokens = line.split()
            if len(tokens) > 1 and tokens[0].lower() in _MTL_MAPS:
                files.append(map_file(tokens[1:])[0])
    return files


def check_references(path: Path) -> None:
    """Raise InputError naming the first file that `path` refers to and that is missing."""
    names = _obj_files(path) if path.suffix.lower() == ".obj" else _gltf_files(path)
    for name in names:
        if not (path.parent / name).is_file():
            raise InputError(f"{path}: refers to {name!r}, which is missing")
