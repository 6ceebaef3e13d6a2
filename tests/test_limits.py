"""Settings against the driver's limits (lpv.limits), and warnings one line per cause."""

import warnings

import numpy as np
import pytest
from fuzz_inputs import seeds

from lpv import Settings, cli, limits, notices
from lpv.errors import InputError
from lpv.gpu.passes.geometry import SUMS_BYTES


class _Driver:
    """What limits.py reads of a context: info and extensions."""

    def __init__(self, side=16384, depth=2048, renderer="SomeGPU", extensions=()):
        self.info = {
            "GL_MAX_TEXTURE_SIZE": side,
            "GL_MAX_RENDERBUFFER_SIZE": side,
            "GL_MAX_VIEWPORT_DIMS": (side, side),
            "GL_MAX_3D_TEXTURE_SIZE": depth,
            "GL_RENDERER": renderer,
        }
        self.extensions = set(extensions)


def test_size_maps_and_volumes_against_the_driver():
    small = _Driver(side=1024, depth=64)
    with pytest.raises(InputError, match="larger than this OpenGL allows .1024x1024"):
        limits.check_settings(small, Settings(width=2048, height=16))
    with pytest.raises(InputError, match="rsm 2048 is larger"):
        limits.check_settings(small, Settings(width=16, height=16, rsm=2048))
    with pytest.raises(InputError, match="GL_MAX_3D_TEXTURE_SIZE"):
        limits.check_settings(small, Settings(width=16, height=16, grid=32), cascades=4)
    limits.check_settings(small, Settings(width=1024, height=1024, grid=16), cascades=4)


def test_memory_beyond_what_is_free(monkeypatch):
    monkeypatch.setattr(limits, "free_memory", lambda ctx: 2**30)
    with pytest.raises(InputError, match=r"need about \d+\.\d GiB of GPU memory, 1.0 GiB is free"):
        limits.check_settings(_Driver(), Settings(width=8192, height=8192))
    limits.check_settings(_Driver(), Settings(width=640, height=360))


@pytest.mark.parametrize(
    "gi, bounces, bands",
    [("lpv", 1, 2), ("gathered", 1, 3), ("gathered", 2, 3), ("gathered", 1, 2)],
)
def test_the_estimate_counts_what_a_frame_allocates(make_renderer, gi, bounces, bands):
    """frame_bytes() bounds the volumes and geometry volumes the renderer reports it
    allocated, for each method's volumes (gi.METHODS[...].volume_bytes)."""
    from lpv.scene import load_scene

    renderer = make_renderer(gi=gi, bounces=bounces, sh_bands=bands)
    frame = renderer.render(load_scene("sunroom"), aovs=(), image=False)
    memory = renderer.memory_bytes()
    geometry = sum(b for k, b in memory.items() if k.startswith("geometry_")) * len(frame.grids)
    settings = renderer.settings
    estimate = limits.frame_bytes(settings, views=1, cascades=len(frame.grids))
    assert estimate > memory["volumes_total"] + geometry
    assert limits.frame_bytes(settings) > 128 * 128 * 100


def test_the_estimate_counts_the_edge_antialiasing(make_renderer):
    """Edge antialiasing's 2 x 2 samples and resolved AOVs are in frame_bytes(), as many
    bytes as the pass allocates at least."""
    from dataclasses import replace

    from lpv.scene import load_scene

    renderer = make_renderer()
    renderer.render(load_scene("cornell"), aovs=(), image=False)
    allocated = renderer.resources.find("edges").nbytes
    s = renderer.settings
    counted = limits.frame_bytes(s) - limits.frame_bytes(replace(s, edge_aa=False))
    assert allocated <= counted < 1.2 * allocated


def test_the_drivers_limit_in_the_cli(capsys):
    """16384^2 passed the per-side limit of llvmpipe and died in 'framebuffer is not
    complete'; now it is one line (memory, or the driver's refusal)."""
    status = cli.main(
        [
            "render",
            "cornell",
            "--size",
            "16384x16384",
            "--grid",
            "4",
            "--rsm",
            "16",
            "--shadow-map",
            "16",
            "-o",
            "/tmp/lpv-never-written.png",
        ]
    )
    err = capsys.readouterr().err.splitlines()
    assert status == 2 and len(err) == 1 and err[0].startswith("lpv: error:"), err


def test_wider_textures_are_downscaled_by_the_smallest_factor(capsys):
    image = np.arange(5000 * 3, dtype=np.float32).reshape(1, 5000, 3)
    with notices.one_line_warnings():
        small = limits.fit_texture(image, 2048, "'t'")
        limits.fit_texture(image, 2048, "'t'")  # the same cause again: no second line
    assert small.shape == (1, 1667, 3) and small[0, 1, 0] == image[0, 3, 0]
    assert len(capsys.readouterr().err.splitlines()) == 1


def test_absurd_coordinates_give_one_line_and_no_numpy_warning(tmp_path, capsys):
    name, files = seeds()["obj"]
    for file, data in files.items():
        (tmp_path / file).write_bytes(data)
    (tmp_path / name).write_bytes(files[name].replace(b"v 1 1 0", b"v 1e38 1e38 1e38"))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        status = cli.main(
            ["render", str(tmp_path / name), "--size", "16x16", "-o", str(tmp_path / "x.png")]
        )
    err = capsys.readouterr().err.splitlines()
    assert status == 2 and len(err) == 1 and "from the origin" in err[0], err


def test_python_warnings_become_one_line_each(capsys):
    with notices.one_line_warnings():
        for _ in range(3):
            warnings.warn("something odd\nwith a second line", UserWarning, stacklevel=1)
        np.float32(1e38) * np.float32(1e38)  # numpy's overflow warning: silenced
    err = capsys.readouterr().err.splitlines()
    assert err == ["lpv: warning: something odd (UserWarning)"], err


def test_a_three_band_light_volume_is_held_to_the_drivers_buffer_limit(renderer):
    """The gathered volume's storage buffer is 112 n^3 bytes with 3 SH bands, 48 n^3 with
    2: a grid between the two limits is refused with 3 bands only."""
    from lpv.gi import METHODS

    limit = int(renderer.ctx.info.get("GL_MAX_SHADER_STORAGE_BLOCK_SIZE") or 2**24)
    n = int((limit / 112) ** (1 / 3)) + 1
    assert 48 * n**3 <= limit and SUMS_BYTES * (n + 1) ** 3 <= limit
    method = METHODS["gathered"](renderer)
    with pytest.raises(InputError, match=rf"grid {n} needs .* use --grid {n - 1} or less"):
        method.check(Settings(grid=n))
    method.check(Settings(grid=n, sh_bands=2))
