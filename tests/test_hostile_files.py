"""The reproducers of issue 19, one by one: malformed or hostile scene files end in one
InputError line naming the file (or load repaired, with one warning line), never another
exception, a NaN or black image, or a file read outside the scene's folder."""

import json
import time
import warnings

import numpy as np
import pytest
from fuzz_inputs import _zero_png, png_bytes, seeds

from lpv import cli
from lpv.errors import InputError
from lpv.scene import load_scene

FAST = ["--size", "32x32", "--grid", "8", "--rsm", "32", "--shadow-map", "64"]


def _write(folder, kind, edit=None):
    """The seed file set `kind` in `folder`, with edit(files) applied; the scene's path."""
    name, files = seeds()[kind]
    files = dict(files)
    if edit:
        edit(files)
    for file, data in files.items():
        (folder / file).write_bytes(data)
    return folder / name


def _gltf(folder, change):
    def edit(files):
        tree = json.loads(files["s.gltf"])
        change(tree)
        files["s.gltf"] = json.dumps(tree).encode()

    return _write(folder, "gltf", edit)


def _obj(folder, obj=None, mtl=None, **extra):
    def edit(files):
        if obj is not None:
            files["s.obj"] = obj
        if mtl is not None:
            files["m.mtl"] = mtl
        files.update(extra)

    return _write(folder, "obj", edit)


def _index_beyond(tree):
    tree["accessors"][2]["count"] = 6  # indices 0..3 of 4 vertices, then a 9
    tree["accessors"][0]["count"] = 3  # three vertices, faces still refer to the fourth


HOSTILE = {
    "gltf indices beyond the vertices": (lambda d: _gltf(d, _index_beyond), "beyond its"),
    "gltf buffers is a number": (
        lambda d: _gltf(d, lambda t: t.update(buffers=5)),
        "'buffers' must be an array",
    ),
    "gltf accessor type mismatch": (
        lambda d: _gltf(d, lambda t: t["accessors"][0].update(type="VEC4")),
        "cannot read",
    ),
    "gltf accessor count beyond its view": (
        lambda d: _gltf(d, lambda t: t["accessors"][0].update(count=4000)),
        "cannot read",
    ),
    "gltf duplicate key": (
        lambda d: _write(
            d,
            "gltf",
            lambda f: f.update({"s.gltf": f["s.gltf"][:-1] + b', "asset": {"version": "2.0"}}'}),
        ),
        "duplicate key 'asset'",
    ),
    "gltf nested 100000 deep": (
        lambda d: _write(
            d,
            "gltf",
            lambda f: f.update(
                {
                    "s.gltf": f["s.gltf"][:-1]
                    + b', "extras": '
                    + b"[" * 100000
                    + b"]" * 100000
                    + b"}"
                }
            ),
        ),
        "nested deeper",
    ),
    "gltf emissive strength 1e300": (
        lambda d: _gltf(
            d,
            lambda t: t["materials"][0]["extensions"]["KHR_materials_emissive_strength"].update(
                emissiveStrength=1e300
            ),
        ),
        "emits",
    ),
    "gltf image outside the folder": (
        lambda d: _gltf(d, lambda t: t["images"][0].update(uri="../../../../../../etc/passwd")),
        "outside the scene file's folder",
    ),
    "gltf image corrupt": (
        lambda d: _write(d, "gltf", lambda f: f.update({"t.png": b"\x89PNG junk"})),
        "image 't.png' cannot be decoded",
    ),
    "gltf image truncated": (
        lambda d: _write(d, "gltf", lambda f: f.update({"t.png": f["t.png"][:60]})),
        "image 't.png' cannot be decoded",
    ),
    "gltf image empty": (
        lambda d: _write(d, "gltf", lambda f: f.update({"t.png": b""})),
        "image 't.png' cannot be decoded",
    ),
    "glb embedded image corrupt": (
        lambda d: _write(d, "glb", lambda f: f.update({"s.glb": f["s.glb"][:-40] + b"\0" * 40})),
        "cannot be decoded",
    ),
    "map_Kd corrupt": (
        lambda d: _obj(d, **{"t.png": b"\x89PNG\r\n\x1a\n" + b"x" * 30}),
        "image 't.png' cannot be decoded",
    ),
    "map_Kd empty": (lambda d: _obj(d, **{"t.png": b""}), "image 't.png' cannot be decoded"),
    "map_Kd 12000^2": (
        lambda d: _obj(d, **{"t.png": _zero_png(12000, 12000)}),
        "more than 67108864 pixels",
    ),
    "map_d 20000^2 bomb": (
        lambda d: _obj(d, **{"a.png": _zero_png(20000, 20000)}),
        "more than 67108864 pixels",
    ),
    "mtllib outside the folder": (
        lambda d: _obj(
            d, obj=seeds()["obj"][1]["s.obj"].replace(b"m.mtl", b"../../../../../etc/passwd")
        ),
        "outside the scene file's folder",
    ),
    "map_Kd absolute path": (
        lambda d: _obj(
            d, mtl=seeds()["obj"][1]["m.mtl"].replace(b"map_Kd t.png", b"map_Kd /etc/hostname")
        ),
        "outside the scene file's folder",
    ),
    "vertex at 1e38": (
        lambda d: _obj(d, obj=seeds()["obj"][1]["s.obj"].replace(b"v 1 1 0", b"v 1e38 1 0")),
        "from the origin",
    ),
    "vertex not finite": (
        lambda d: _obj(d, obj=seeds()["obj"][1]["s.obj"].replace(b"v 1 1 0", b"v inf 1 0")),
        "not finite",
    ),
}


@pytest.mark.parametrize("case", sorted(HOSTILE))
def test_hostile_files_are_one_input_error_naming_the_file(tmp_path, case):
    make, message = HOSTILE[case]
    path = make(tmp_path)
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # nor a raw warning on the way
        with pytest.raises(InputError) as err:
            load_scene(path)
    text = str(err.value)
    assert "\n" not in text and text.startswith(str(path)) and message in text, text
    assert time.perf_counter() - t0 < 5.0


def test_outside_paths_are_read_when_allowed(tmp_path):
    (tmp_path / "scene").mkdir()
    (tmp_path / "mask.png").write_bytes(png_bytes(mode="RGBA"))
    path = _obj(
        tmp_path / "scene",
        mtl=seeds()["obj"][1]["m.mtl"].replace(b"map_d a.png", b"map_d ../mask.png"),
    )
    with pytest.raises(InputError, match="outside"):
        load_scene(path)
    assert load_scene(path, allow_outside=True).materials[0].opacity.shape == (4, 4)


def test_lenient_leaves_a_corrupt_texture_out_with_one_warning(tmp_path, capsys):
    _obj(tmp_path, **{"t.png": b"\x89PNG junk"})
    status = cli.main(
        ["render", str(tmp_path / "s.obj"), *FAST, "-o", str(tmp_path / "x.png"), "--lenient"]
    )
    err = capsys.readouterr().err.splitlines()
    assert (
        status == 0 and len(err) == 1 and err[0].startswith("lpv: warning:") and "t.png" in err[0]
    )
    status = cli.main(["render", str(tmp_path / "s.obj"), *FAST, "-o", str(tmp_path / "y.png")])
    err = capsys.readouterr().err.splitlines()
    assert status == 2 and len(err) == 1 and "--lenient" in err[0]


def test_zero_normals_are_recomputed_with_one_warning(tmp_path, capsys):
    obj = seeds()["obj"][1]["s.obj"].replace(b"vn 0 0 1", b"vn 0 0 0")
    _obj(tmp_path, obj=obj)
    aovs = tmp_path / "aovs"
    status = cli.main(
        [
            "render",
            str(tmp_path / "s.obj"),
            *FAST,
            "-o",
            str(tmp_path / "x.png"),
            "--aovs",
            str(aovs),
        ]
    )
    err = capsys.readouterr().err.splitlines()
    assert status == 0 and len(err) == 1 and "normals" in err[0] and "recomputed" in err[0], err
    normal = np.load(aovs / "normal.npy")
    color = np.load(aovs / "color.npy")
    assert np.isfinite(normal).all() and np.isfinite(color).all()
    assert color.max() > 0.01  # lit, not black
    hit = np.linalg.norm(normal, axis=2) > 0.5
    np.testing.assert_allclose(np.abs(normal[hit][:, 2]), 1.0, atol=1e-3)  # the quad's +-z


def test_a_texture_wider_than_the_driver_allows_is_downscaled_with_one_warning(tmp_path, capsys):
    wide = _zero_png(20000, 1)
    _obj(tmp_path, **{"t.png": wide})
    status = cli.main(["render", str(tmp_path / "s.obj"), *FAST, "-o", str(tmp_path / "x.png")])
    err = capsys.readouterr().err.splitlines()
    assert status == 0 and len(err) == 1, err
    assert "GL_MAX_TEXTURE_SIZE" in err[0] and "downscaled by 2" in err[0]


def test_lenient_glb_with_a_corrupt_embedded_image(tmp_path, capsys):
    """trimesh decodes embedded images lazily: the corrupt one used to end in an error after
    the --lenient warning (two lines)."""
    path = _write(tmp_path, "glb", lambda f: f.update({"s.glb": f["s.glb"][:-40] + b"\0" * 40}))
    from lpv import notices

    with notices.one_line_warnings():
        scene = load_scene(path, lenient=True)
    err = capsys.readouterr().err.splitlines()
    assert scene.materials[0].texture is None and len(err) == 1 and "--lenient" in err[0], err
