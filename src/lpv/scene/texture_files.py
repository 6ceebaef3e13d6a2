"""The images a scene file uses, checked before trimesh decodes them: trimesh drops an image
it cannot decode without a word (the scene renders untextured), and decodes any size.

Policy (README, "Scene files"):
- An image of more than MAX_TEXTURE_PIXELS pixels is refused, read from its header before
  any pixel is decoded (a 12000^2 map took minutes; PIL's own bomb check starts at 179 M).
- An image that cannot be decoded (corrupt, empty, truncated) is an error naming it; with
  `lenient` (--lenient) one warning line instead, and the material goes untextured.
- Wider or taller than the driver's GL_MAX_TEXTURE_SIZE: downscaled when uploaded, with
  one warning (gpu/meshes.py)."""

from __future__ import annotations

import base64
import binascii
import io
import warnings
from contextlib import contextmanager
from pathlib import Path
from urllib.parse import unquote

from PIL import Image

from ..errors import InputError
from ..notices import warn
from .references import glb_chunks, gltf_tree, obj_files

MAX_TEXTURE_PIXELS = 1 << 26  # 64 M: an 8192^2 map


@contextmanager
def pixel_cap():
    """PIL refuses images over MAX_TEXTURE_PIXELS at open time within the block (for the
    images trimesh decodes itself)."""
    old = Image.MAX_IMAGE_PIXELS
    Image.MAX_IMAGE_PIXELS = MAX_TEXTURE_PIXELS
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", Image.DecompressionBombWarning)
            yield
    finally:
        Image.MAX_IMAGE_PIXELS = old


def check_image(source, label: str, scene: Path, lenient: bool) -> None:
    """Open `source` (a path or bytes), check its size from the header, decode it."""
    try:
        with (
            pixel_cap(),
            Image.open(io.BytesIO(source) if isinstance(source, bytes) else source) as image,
        ):
            width, height = image.size
            image.load()
    except (Image.DecompressionBombError, Image.DecompressionBombWarning):
        raise InputError(
            f"{scene}: image {label} has more than {MAX_TEXTURE_PIXELS} pixels (the most lpv reads)"
        ) from None
    except Exception as exc:  # noqa: BLE001 - PIL's decoders raise many kinds: all mean corrupt
        reason = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        if not lenient:
            raise InputError(
                f"{scene}: image {label} cannot be decoded ({reason}; --lenient renders without it)"
            ) from None
        warn(f"{scene}: image {label} cannot be decoded ({reason}): left out (--lenient)")
        return
    if width * height > MAX_TEXTURE_PIXELS:
        raise InputError(
            f"{scene}: image {label} is {width}x{height}, more than "
            f"{MAX_TEXTURE_PIXELS} pixels (the most lpv reads)"
        )


def check_images(path: Path, lenient: bool = False, allow_outside: bool = False) -> None:
    """Check every image that the scene file `path` uses (its references were checked)."""
    if path.suffix.lower() == ".obj":
        for name in obj_files(path, allow_outside)[1]:
            check_image(path.parent / name, repr(name), path, lenient)
        return
    for label, data in _gltf_images(path):
        check_image(data, label, path, lenient)


def _gltf_images(path: Path):
    """(label, file path or bytes) of each image of a glTF/GLB that can be found; those
    whose buffer view is not there are left to trimesh's own error."""
    tree = gltf_tree(path)
    binary = glb_chunks(path)[1] if path.suffix.lower() == ".glb" else None
    for i, image in enumerate(tree.get("images") or []):
        uri, view = image.get("uri"), image.get("bufferView")
        if isinstance(uri, str) and uri.startswith("data:"):
            try:
                yield f"{i} (data URI)", base64.b64decode(uri.split(",", 1)[-1], validate=False)
            except (binascii.Error, ValueError):
                yield f"{i} (data URI)", b""
        elif isinstance(uri, str):
            yield repr(unquote(uri)), path.parent / unquote(uri)
        elif isinstance(view, int) and not isinstance(view, bool):
            data = _view_bytes(tree, view, binary, path)
            if data is not None:
                yield f"{i} (buffer view {view})", data


def _view_bytes(tree: dict, index: int, binary: bytes | None, path: Path) -> bytes | None:
    views, buffers = tree.get("bufferViews") or [], tree.get("buffers") or []
    if not 0 <= index < len(views):
        return None
    view = views[index]
    buf, offset, length = view.get("buffer"), view.get("byteOffset", 0), view.get("byteLength")
    if not all(
        isinstance(v, int) and not isinstance(v, bool) and v >= 0 for v in (buf, offset, length)
    ) or buf >= len(buffers):
        return None
    uri = buffers[buf].get("uri")
    if uri is None:
        data = binary
    elif isinstance(uri, str) and uri.startswith("data:"):
        try:
            data = base64.b64decode(uri.split(",", 1)[-1])
        except (binascii.Error, ValueError):
            return None
    elif isinstance(uri, str):
        try:
            data = (path.parent / unquote(uri)).read_bytes()
        except OSError:
            return None
    else:
        return None
    if data is None or offset + length > len(data):
        return None
    return data[offset : offset + length]
