"""Scene files through trimesh, and the one-line errors for bad ones."""

import numpy as np
import pytest
import trimesh
from cli_in_process import run
from PIL import Image

import lpv
from lpv.errors import InputError


def test_obj_loads_with_material_colour(tmp_path):
    (tmp_path / "m.mtl").write_text("newmtl red\nKd 0.8 0.1 0.1\n")
    (tmp_path / "box.obj").write_text(
        "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\nusemtl red\n"
        "f 1//1 2//1 3//1\nf 1//1 3//1 4//1\n"
    )
    scene = lpv.load_scene(tmp_path / "box.obj")
    assert sum(m.triangle_count for m in scene.meshes) == 2
    assert scene.materials[0].albedo[0] > 5 * scene.materials[0].albedo[1]


def test_glb_with_texture_and_node_transform(tmp_path, renderer):
    mesh = trimesh.creation.box(extents=(1, 1, 1))
    uv = np.random.default_rng(0).uniform(size=(len(mesh.vertices), 2))
    image = Image.fromarray(np.full((4, 4, 3), (255, 128, 0), np.uint8))
    mesh.visual = trimesh.visual.TextureVisuals(uv=uv, image=image)
    scene = trimesh.Scene()
    scene.add_geometry(mesh, transform=trimesh.transformations.translation_matrix((5, 0, 0)))
    path = tmp_path / "box.glb"
    scene.export(path)
    loaded = lpv.load_scene(path)
    lo, hi = loaded.bounds()
    np.testing.assert_allclose(lo, (4.5, -0.5, -0.5), atol=1e-5)
    tex = loaded.materials[0].texture
    assert tex is not None and tex.shape == (4, 4, 3)
    # sRGB 128/255 decodes to linear 0.216.
    np.testing.assert_allclose(tex[0, 0], (1.0, 0.2158605, 0.0), atol=1e-4)
    # The texture reaches the G-buffer times the base colour factor (trimesh writes 0.4).
    frame = renderer.render(loaded, aovs=("albedo",), image=False)
    factor = np.asarray(loaded.materials[0].albedo)
    np.testing.assert_allclose(factor, 0.4, atol=1e-3)
    np.testing.assert_allclose(frame.aovs["albedo"][64, 64], factor * tex[0, 0], atol=2e-3)


@pytest.mark.parametrize(
    "content, suffix", [(b"not a gltf", ".glb"), (b"{broken json", ".gltf"), (b"", ".obj")]
)
def test_malformed_files_give_one_line_errors(tmp_path, content, suffix):
    path = tmp_path / f"bad{suffix}"
    path.write_bytes(content)
    with pytest.raises(InputError) as err:
        lpv.load_scene(path)
    assert "\n" not in str(err.value) and str(path) in str(err.value)


def test_unknown_names_and_missing_files():
    with pytest.raises(InputError, match="unknown scene"):
        lpv.load_scene("nope")
    with pytest.raises(InputError, match="no such file"):
        lpv.load_scene("missing.glb")


def _glb_box(path, **export):
    mesh = trimesh.creation.box(extents=(1, 1, 1))
    mesh.visual = trimesh.visual.TextureVisuals(
        uv=np.zeros((len(mesh.vertices), 2)),
        image=Image.fromarray(np.full((4, 4, 3), 200, np.uint8)),
    )
    trimesh.Scene({"box": mesh}).export(path, **export)
    return path


def _gltf_with(tmp_path, edit):
    """A .gltf with its .bin files and an external texture, changed by `edit(tree)`."""
    import json

    path = _glb_box(tmp_path / "box.gltf")
    Image.fromarray(np.full((4, 4, 3), 200, np.uint8)).save(tmp_path / "tex.png")
    tree = json.loads(path.read_text())
    tree["images"] = [{"uri": "tex.png"}]
    edit(tree)
    path.write_text(json.dumps(tree))
    return path


def _truncated_glb(tmp_path, keep):
    data = _glb_box(tmp_path / "whole.glb").read_bytes()
    path = tmp_path / "cut.glb"
    path.write_bytes(data[: int(len(data) * keep)])
    return path


def _obj(tmp_path, faces, mtl=None):
    if mtl is not None:
        (tmp_path / "m.mtl").write_text(mtl)
    (tmp_path / "f.obj").write_text(
        ("mtllib m.mtl\nusemtl a\n" if mtl is not None else "")
        + "v 0 0 0\nv 1 0 0\nv 1 1 0\nvt 0 0\n"
        + faces
    )
    return tmp_path / "f.obj"


def _obj_without_its_mtl(tmp_path):
    path = _obj(tmp_path, "f 1 2 3\n", "newmtl a\n")
    (tmp_path / "m.mtl").unlink()
    return path


def _obj_with_map_d(tmp_path, image_bytes, mtl_extra=""):
    (tmp_path / "m.png").write_bytes(image_bytes)
    return _obj(tmp_path, "f 1/1 2/1 3/1\n", f"newmtl a\n{mtl_extra}map_d m.png\n")


def _png() -> bytes:
    import io

    buffer = io.BytesIO()
    Image.new("L", (2, 2)).save(buffer, format="png")
    return buffer.getvalue()


BAD_FILES = {
    "glb cut in its JSON": (lambda p: _truncated_glb(p, 0.05), "cannot read"),
    "glb cut in its buffer": (lambda p: _truncated_glb(p, 0.9), "cannot read"),
    "gltf buffer missing": (
        lambda p: _gltf_with(p, lambda t: t["buffers"][0].update(uri="gone.bin")),
        "refers to 'gone.bin', which is missing",
    ),
    "gltf texture missing": (  # URIs are percent-encoded
        lambda p: _gltf_with(p, lambda t: t["images"][0].update(uri="no%20tex.png")),
        "refers to 'no tex.png', which is missing",
    ),
    "obj index beyond the vertices": (lambda p: _obj(p, "f 1 2 9\n"), "cannot read"),
    "obj negative index beyond": (lambda p: _obj(p, "f 1 2 -7\n"), "cannot read"),
    "obj index 0": (lambda p: _obj(p, "f 0 1 2\n"), "index 0"),
    "obj texture index 0": (lambda p: _obj(p, "f 1/0 2/1 3/1\n"), "index 0"),
    "obj index not a number": (lambda p: _obj(p, "f 1 2 x\n"), "cannot read"),
    "mtl missing": (_obj_without_its_mtl, "refers to 'm.mtl'"),
    "map_Kd missing": (
        lambda p: _obj(p, "f 1/1 2/1 3/1\n", "newmtl a\nmap_Kd gone.png\n"),
        "refers to 'gone.png'",
    ),
    "map_d missing": (
        lambda p: _obj(p, "f 1/1 2/1 3/1\n", "newmtl a\nmap_d -clamp on gone.png\n"),
        "refers to 'gone.png'",
    ),
    "map_d not an image": (lambda p: _obj_with_map_d(p, b"text"), "m.png"),
    "dissolve out of range": (lambda p: _obj_with_map_d(p, _png(), "d 2\n"), "dissolve"),
}


@pytest.mark.parametrize("case", sorted(BAD_FILES))
def test_malformed_scene_files(tmp_path, case):
    make, message = BAD_FILES[case]
    path = make(tmp_path)
    with pytest.raises(InputError) as err:
        lpv.load_scene(path)
    text = str(err.value)
    assert "\n" not in text and text.startswith(str(path)) and message in text, text


def test_cli_bad_file_exits_2_and_writes_nothing(tmp_path):
    path = _truncated_glb(tmp_path, 0.5)
    out, aovs = tmp_path / "out.png", tmp_path / "aovs"
    done = run("render", path, "-o", out, "--aovs", aovs)
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1 and str(path) in done.stderr
    assert not out.exists() and not aovs.exists()


@pytest.mark.parametrize(
    "linear",
    [
        np.diag([2.0, 1.0, 0.25]),  # non-uniform scale
        np.diag([-1.0, 1.0, 1.0]),  # a mirror
        trimesh.transformations.rotation_matrix(0.7, (1, 2, 3))[:3, :3] @ np.diag([3.0, -0.5, 1.0]),
    ],
    ids=["scale", "mirror", "rotated-mirrored-scale"],
)
@pytest.mark.parametrize("with_normals", [True, False], ids=["file-normals", "computed"])
def test_node_transforms_carry_normals(tmp_path, linear, with_normals):
    """A unit sphere under a node transform is an ellipsoid: its outward normal at the image
    of p is inverse-transpose(L) p, whatever the transform does to the triangles' winding."""
    sphere = trimesh.creation.icosphere(subdivisions=3)
    if with_normals:
        sphere.vertex_normals = sphere.vertices / np.linalg.norm(sphere.vertices, axis=1)[:, None]
    transform = np.eye(4)
    transform[:3, :3], transform[:3, 3] = linear, (1.0, -2.0, 0.5)
    path = tmp_path / "e.glb"
    scene = trimesh.Scene()
    scene.add_geometry(sphere, transform=transform)
    scene.export(path, include_normals=with_normals)
    mesh = lpv.load_scene(path).meshes[0]
    local = (mesh.positions - transform[:3, 3]) @ np.linalg.inv(linear).T
    np.testing.assert_allclose(np.linalg.norm(local, axis=1), 1.0, atol=1e-5)
    want = local @ np.linalg.inv(linear)  # rows: (inv(L)^T p)^T
    want /= np.linalg.norm(want, axis=1, keepdims=True)
    cos = np.sum(mesh.normals * want, axis=1)
    # The file's normals are exact; normals computed from the faces of a 642-vertex sphere
    # deviate from the true ones by the facets' angle (about 5 degrees).
    assert cos.min() > (0.99999 if with_normals else 0.99), cos.min()
