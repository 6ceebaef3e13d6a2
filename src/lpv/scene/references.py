"""Files that a scene file refers to (glTF buffers and images, OBJ material libraries and
their maps), checked before loading: trimesh skips a missing texture or .mtl with no more
than a log message, which would render a wrong scene without a word.

Every referenced file must lie in the scene file's folder or below it, unless the caller
allows others (`--allow-outside-paths`): a scene file from elsewhere must not make lpv
read /etc/passwd. The glTF JSON is read strictly: a duplicate key, nesting deeper than
MAX_DEPTH or a top-level array of the wrong type is an error naming the file."""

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
_GLB_BIN_CHUNK = 0x004E4942
_MTLLIB = re.compile(rb"^[ \t]*mtllib[ \t]+(.+?)[ \t]*\r?$", re.MULTILINE)
_MTL_MAPS = ("map_kd", "map_d")  # the maps we read
MAX_DEPTH = 64  # the deepest glTF JSON nesting read (real files stay below 10)
_ARRAYS = (
    "accessors",
    "bufferViews",
    "buffers",
    "images",
    "materials",
    "meshes",
    "nodes",
    "scenes",
    "textures",
    "samplers",
    "cameras",
    "skins",
    "animations",
)


def _unreadable(path: Path, what: str) -> InputError:
    return InputError(f"{path}: cannot read scene file ({what})")


def _no_duplicates(pairs):
    keys = [k for k, _ in pairs]
    if len(set(keys)) != len(keys):
        duplicate = next(k for k in keys if keys.count(k) > 1)
        raise ValueError(f"duplicate key {duplicate!r}")
    return dict(pairs)


def _depth_ok(text: str) -> bool:
    """Whether JSON `text` nests at most MAX_DEPTH deep (brackets in strings count too: a
    bound, not a parse), without recursing."""
    import numpy as np

    raw = np.frombuffer(text.encode("utf-8", "replace"), np.uint8)
    step = (
        (raw == ord("[")).astype(np.int32)
        + (raw == ord("{"))
        - (raw == ord("]"))
        - (raw == ord("}"))
    )
    return not len(step) or int(np.cumsum(step).max()) <= MAX_DEPTH


def _parse_json(text: str, path: Path) -> dict:
    if not _depth_ok(text):
        raise _unreadable(path, f"JSON nested deeper than {MAX_DEPTH} levels")
    try:
        tree = json.loads(text, object_pairs_hook=_no_duplicates)
    except (ValueError, RecursionError) as exc:
        raise _unreadable(path, f"invalid glTF JSON: {str(exc).splitlines()[0]}") from None
    if not isinstance(tree, dict):
        raise _unreadable(path, "the glTF JSON is not an object")
    for key in _ARRAYS:
        value = tree.get(key)
        if value is not None and not (
            isinstance(value, list) and all(isinstance(v, dict) for v in value)
        ):
            raise _unreadable(path, f"glTF {key!r} must be an array of objects")
    return tree


def glb_chunks(path: Path) -> tuple[bytes, bytes | None]:
    """The JSON and BIN chunks of a .glb. Raises InputError for a malformed header."""
    data = path.read_bytes()
    try:
        magic, _, _ = struct.unpack_from("<4sII", data, 0)
        length, kind = struct.unpack_from("<II", data, 12)
    except struct.error:
        raise _unreadable(path, "not a GLB file: too short") from None
    if magic != _GLB_MAGIC or kind != _GLB_JSON_CHUNK or 20 + length > len(data):
        raise _unreadable(path, "not a GLB file: bad header")
    text, rest, binary = data[20 : 20 + length], 20 + length, None
    if rest + 8 <= len(data):
        blen, bkind = struct.unpack_from("<II", data, rest)
        if bkind == _GLB_BIN_CHUNK:
            binary = data[rest + 8 : rest + 8 + blen]
    return text, binary


def gltf_tree(path: Path) -> dict:
    """The checked JSON of a .gltf, or of a .glb's first chunk (InputError if malformed)."""
    try:
        if path.suffix.lower() == ".gltf":
            return _parse_json(path.read_bytes().decode("utf-8"), path)
        return _parse_json(glb_chunks(path)[0].decode("utf-8"), path)
    except UnicodeDecodeError:
        raise _unreadable(path, "the glTF JSON is not UTF-8") from None


def _gltf_json(path: Path) -> dict | None:
    """gltf_tree, or None where the file is malformed (the caller reads what it can)."""
    try:
        return gltf_tree(path)
    except (InputError, OSError):
        return None


def _gltf_files(tree: dict) -> list[str]:
    uris = [item.get("uri") for key in ("buffers", "images") for item in tree.get(key) or []]
    return [unquote(u) for u in uris if isinstance(u, str) and not u.startswith("data:")]


def obj_files(path: Path, allow_outside: bool = False) -> tuple[list[str], list[str]]:
    """The material libraries an OBJ names and the maps (map_Kd, map_d) they name (those
    of libraries outside its folder only if `allow_outside`)."""
    # A regular expression over the bytes, not a Python loop over a large file's lines.
    libraries = [m.decode("utf-8", "replace") for m in _MTLLIB.findall(path.read_bytes())]
    maps = []
    for name in libraries:
        mtl = path.parent / name
        if not (allow_outside or _inside(mtl, path.parent)) or not mtl.is_file():
            continue  # reported by check_references
        for line in mtl.read_text(encoding="utf-8", errors="replace").splitlines():
            tokens = line.split()
            if len(tokens) > 1 and tokens[0].lower() in _MTL_MAPS:
                maps.append(map_file(tokens[1:])[0])
    return libraries, maps


def _inside(file: Path, folder: Path) -> bool:
    try:
        return file.resolve().is_relative_to(folder.resolve())
    except (OSError, RuntimeError, ValueError):  # loops of links, names the OS refuses
        return False


def check_references(path: Path, allow_outside: bool = False) -> None:
    """Raise InputError naming the first file that `path` refers to and that is missing,
    or that lies outside its folder (unless `allow_outside`)."""
    if path.suffix.lower() == ".obj":
        libraries, maps = obj_files(path, allow_outside)
        names = libraries + maps
    else:
        names = _gltf_files(gltf_tree(path))
    for name in names:
        file = path.parent / name
        if not allow_outside and not _inside(file, path.parent):
            raise InputError(
                f"{path}: refers to {name!r}, outside the scene file's folder "
                f"(--allow-outside-paths reads it)"
            )
        try:
            present = file.is_file()
        except OSError:
            present = False
        if not present:
            raise InputError(f"{path}: refers to {name!r}, which is missing")
