"""Seed scene files and a seeded mutator for the loader fuzz tests (tests/test_fuzz.py) and
the atheris target (tools/fuzz_loaders.py).

A case is a folder of files: the scene file (OBJ with its MTL and PNG map, glTF with an
external buffer and image, GLB with embedded ones) with one of its files mutated, at the
byte level (flips, cuts, repeats, inserted bytes) or, for text and JSON, at the token
level (numbers replaced by huge, tiny, non-finite or negative ones, indices out of range,
JSON values of the wrong type, deep nesting, duplicate keys, paths out of the folder)."""

from __future__ import annotations

import base64
import functools
import io
import json
import random
import struct
import zlib

import numpy as np
from PIL import Image


def png_bytes(size=(4, 4), mode="RGB") -> bytes:
    image = Image.fromarray(
        np.random.default_rng(1).integers(0, 255, (size[1], size[0], len(mode)), np.uint8), mode
    )
    out = io.BytesIO()
    image.save(out, format="PNG")
    return out.getvalue()


OBJ = b"""mtllib m.mtl
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
vn 0 0 1
vt 0 0
vt 1 0
vt 1 1
vt 0 1
usemtl tex
f 1/1/1 2/2/1 3/3/1
f 1/1/1 3/3/1 4/4/1
"""
MTL = b"""newmtl tex
Kd 0.8 0.6 0.4
d 1
map_Kd t.png
map_d a.png
"""


def _gltf_tree(buffer_uri: str, image_uri: str, nbytes: int) -> dict:
    return {
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0, "translation": [0, 0, 0]}],
        "meshes": [
            {
                "primitives": [
                    {"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "indices": 2, "material": 0}
                ]
            }
        ],
        "materials": [
            {
                "name": "m",
                "pbrMetallicRoughness": {
                    "baseColorFactor": [1, 1, 1, 1],
                    "baseColorTexture": {"index": 0},
                    "roughnessFactor": 0.5,
                    "metallicFactor": 0.0,
                },
                "emissiveFactor": [0.1, 0.1, 0.1],
                "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 2.0}},
            }
        ],
        "textures": [{"source": 0}],
        "images": [{"uri": image_uri}]
        if image_uri
        else [{"bufferView": 3, "mimeType": "image/png"}],
        "accessors": [
            {
                "bufferView": 0,
                "componentType": 5126,
                "count": 4,
                "type": "VEC3",
                "min": [0, 0, 0],
                "max": [1, 1, 0],
            },
            {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC2"},
            {"bufferView": 2, "componentType": 5125, "count": 6, "type": "SCALAR"},
        ],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 48},
            {"buffer": 0, "byteOffset": 48, "byteLength": 32},
            {"buffer": 0, "byteOffset": 80, "byteLength": 24},
        ],
        "buffers": [{"byteLength": nbytes, **({"uri": buffer_uri} if buffer_uri else {})}],
    }


def _geometry() -> bytes:
    positions = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], np.float32)
    uvs = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], np.float32)
    indices = np.array([0, 1, 2, 0, 2, 3], np.uint32)
    return positions.tobytes() + uvs.tobytes() + indices.tobytes()


def seeds() -> dict:
    """{kind: (scene file name, {file name: bytes})}."""
    png = png_bytes()
    geometry = _geometry()
    gltf = _gltf_tree("b.bin", "t.png", len(geometry))
    embedded = _gltf_tree(
        "data:application/octet-stream;base64," + base64.b64encode(geometry).decode(),
        "t.png",
        len(geometry),
    )
    # GLB: the geometry and the PNG in the binary chunk.
    blob = geometry + png + b"\0" * (-len(png) % 4)
    tree = _gltf_tree(None, None, len(blob))
    tree["bufferViews"].append({"buffer": 0, "byteOffset": len(geometry), "byteLength": len(png)})
    text = json.dumps(tree).encode()
    text += b" " * (-len(text) % 4)
    glb = (
        struct.pack("<4sII", b"glTF", 2, 12 + 8 + len(text) + 8 + len(blob))
        + struct.pack("<II", len(text), 0x4E4F534A)
        + text
        + struct.pack("<II", len(blob), 0x004E4942)
        + blob
    )
    return {
        "obj": (
            "s.obj",
            {"s.obj": OBJ, "m.mtl": MTL, "t.png": png, "a.png": png_bytes(mode="RGBA")},
        ),
        "gltf": ("s.gltf", {"s.gltf": json.dumps(gltf).encode(), "b.bin": geometry, "t.png": png}),
        "gltf-embedded": ("s.gltf", {"s.gltf": json.dumps(embedded).encode(), "t.png": png}),
        "glb": ("s.glb", {"s.glb": glb}),
    }


_NUMBERS = [
    b"0",
    b"-1",
    b"1e300",
    b"-1e300",
    b"1e38",
    b"nan",
    b"inf",
    b"-inf",
    b"1e-45",
    b"4294967295",
    b"2147483648",
    b"99999999",
    b"0.5",
    b"-0",
    b"1e999",
    b"3",
]
_JSON_VALUES = [
    None,
    True,
    -1,
    0,
    5,
    1e300,
    2**40,
    "x",
    "../../etc/passwd",
    "/etc/hostname",
    [],
    {},
    [1, 2, 3],
    {"uri": "../x"},
    [[[[]]]],
    "data:image/png;base64,AAAA",
    float("nan"),
    "MASK",
    "VEC4",
    5123,
    99,
]


def _mutate_bytes(data: bytes, rng: random.Random) -> bytes:
    data = bytearray(data)
    op = rng.randrange(6)
    if not data:
        return bytes(rng.randbytes(rng.randrange(1, 64)))
    i = rng.randrange(len(data))
    if op == 0:  # flip bits
        for _ in range(rng.randrange(1, 8)):
            data[rng.randrange(len(data))] ^= 1 << rng.randrange(8)
    elif op == 1:  # cut
        del data[i:]
    elif op == 2:  # delete a span
        del data[i : i + rng.randrange(1, 64)]
    elif op == 3:  # repeat a span
        data[i:i] = data[i : i + rng.randrange(1, 256)] * rng.randrange(1, 64)
    elif op == 4:  # random bytes
        data[i:i] = rng.randbytes(rng.randrange(1, 32))
    else:  # overwrite a 32-bit word with an interesting value
        value = rng.choice([0, 1, 0xFFFFFFFF, 0x7FFFFFFF, 0x80000000, 20000, 16385, 1 << 20])
        data[i : i + 4] = struct.pack("<I", value)
    return bytes(data)


def _mutate_text(data: bytes, rng: random.Random) -> bytes:
    tokens = data.split(b" ") if rng.random() < 0.5 else data.split(b"\n")
    if not tokens:
        return data
    for _ in range(rng.randrange(1, 4)):
        i = rng.randrange(len(tokens))
        op = rng.randrange(5)
        if op == 0:
            tokens[i] = rng.choice(_NUMBERS)
        elif op == 1:
            del tokens[i]
        elif op == 2:
            tokens.insert(i, tokens[rng.randrange(len(tokens))])
        elif op == 3:
            tokens[i] = rng.choice(
                [
                    b"vn 0 0 0",
                    b"v 1e38 0 0",
                    b"f 1 2 99",
                    b"f 0 1 2",
                    b"f -9 1 2",
                    b"mtllib ../../etc/passwd",
                    b"Ke 1e300 0 0",
                    b"map_Kd /etc/hostname",
                    b"map_Kd big.png",
                    b"v nan 0 0",
                    b"vt 1e300 0",
                    b"usemtl nope",
                    b"f 1/99/1 2/2/1 3/3/1",
                    b"map_d -imfchan",
                    b"newmtl",
                    b"d 7",
                ]
            )
        else:
            tokens[i] = tokens[i] * rng.randrange(2, 5)
    sep = b" " if b" ".join(tokens).count(b"\n") == data.count(b"\n") else b"\n"
    return sep.join(tokens)


def _paths(tree, prefix=()):
    yield prefix
    if isinstance(tree, dict):
        for k, v in tree.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(tree, list):
        for i, v in enumerate(tree):
            yield from _paths(v, prefix + (i,))


def _mutate_json(data: bytes, rng: random.Random) -> bytes:
    try:
        tree = json.loads(data)
    except ValueError:
        return _mutate_bytes(data, rng)
    op = rng.randrange(10)
    if op == 0:  # nested deep
        depth = rng.choice([100, 1000, 100_000])
        return data[:-1] + b', "extras": ' + b"[" * depth + b"]" * depth + b"}"
    if op == 1:  # a duplicate key
        return data[:-1] + b', "buffers": 5, "buffers": [{"byteLength": 1}]}'
    paths = [p for p in _paths(tree) if p]
    for _ in range(rng.randrange(1, 4)):
        path = rng.choice(paths)
        parent = tree
        try:
            for key in path[:-1]:
                parent = parent[key]
            if rng.random() < 0.8:
                value = rng.choice(_JSON_VALUES)
                if (
                    isinstance(parent[path[-1]], (int, float))
                    and not isinstance(parent[path[-1]], bool)
                    and rng.random() < 0.5
                ):
                    value = rng.choice([-1, 0, 1, 3, 7, 1000, 20000, 1e300, 2**31, 2**63])
                parent[path[-1]] = value
            else:
                del parent[path[-1]]
        except (KeyError, IndexError, TypeError):
            continue
        paths = [p for p in _paths(tree) if p]
        if not paths:
            break
    return json.dumps(tree).encode()


def _mutate_glb(data: bytes, rng: random.Random) -> bytes:
    """The JSON chunk mutated as JSON (lengths fixed up), or the bytes anywhere."""
    if rng.random() < 0.4 or len(data) < 20:
        return _mutate_bytes(data, rng)
    length = struct.unpack_from("<I", data, 12)[0]
    text = _mutate_json(data[20 : 20 + length].rstrip(b" "), rng)
    text += b" " * (-len(text) % 4)
    rest = data[20 + length :]
    return (
        struct.pack("<4sII", b"glTF", 2, 20 + len(text) + len(rest))
        + struct.pack("<II", len(text), 0x4E4F534A)
        + text
        + rest
    )


def _big_png(rng: random.Random) -> bytes:
    """A PNG whose header claims a size worth checking (decompression bombs, wider than
    GL_MAX_TEXTURE_SIZE) while its pixels compress to almost nothing."""
    return _zero_png(
        *rng.choice([(20000, 1), (1, 20000), (16385, 2), (20000, 20000), (12000, 12000)])
    )


@functools.cache
def _zero_png(width: int, height: int) -> bytes:
    """A valid greyscale PNG of zeros, made without holding its pixels."""

    def chunk(kind: bytes, body: bytes) -> bytes:
        return (
            struct.pack(">I", len(body))
            + kind
            + body
            + struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF)
        )

    packer, row, parts = zlib.compressobj(9), bytes(width + 1), []
    for _ in range(height):
        parts.append(packer.compress(row))
    parts.append(packer.flush())
    header = struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)
    return (
        b"\x89PNG\r\n\x1a\n"
        + chunk(b"IHDR", header)
        + chunk(b"IDAT", b"".join(parts))
        + chunk(b"IEND", b"")
    )


def mutate(kind: str, seed: int) -> tuple[str, dict]:
    """Case `seed` of seed file set `kind`: (scene file name, {name: bytes})."""
    rng = random.Random(f"{kind}:{seed}")
    name, files = seeds()[kind]
    files = dict(files)
    target = rng.choice(sorted(files))
    data = files[target]
    if target.endswith(".png"):
        files[target] = _big_png(rng) if rng.random() < 0.15 else _mutate_bytes(data, rng)
    elif target.endswith(".gltf"):
        files[target] = _mutate_json(data, rng) if rng.random() < 0.8 else _mutate_bytes(data, rng)
    elif target.endswith(".glb"):
        files[target] = _mutate_glb(data, rng)
    elif target.endswith((".obj", ".mtl")):
        files[target] = _mutate_text(data, rng) if rng.random() < 0.7 else _mutate_bytes(data, rng)
    else:
        files[target] = _mutate_bytes(data, rng)
    return name, files


KINDS = tuple(seeds())
