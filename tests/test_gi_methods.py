"""The GI methods behind one interface (lpv.gi): every Settings.gi has a method, the
renderer names none of them, and each fills what the frame promises."""

from pathlib import Path

import numpy as np
import pytest

import lpv
from lpv.gi import METHODS
from lpv.settings import GI_MODES


def test_every_gi_mode_has_a_method_and_the_renderer_tests_no_gi_strings():
    assert set(METHODS) == set(GI_MODES)
    source = (Path(lpv.__file__).parent / "renderer.py").read_text()
    assert "gi ==" not in source and "gi !=" not in source


@pytest.mark.parametrize("gi", GI_MODES)
def test_each_method_renders_and_reports_its_volumes(make_renderer, gi):
    renderer = make_renderer(gi=gi)
    frame = renderer.render(lpv.load_scene("cornell"))
    volumes = renderer.cascades()
    indirect = frame.aovs["indirect"]
    assert np.all(np.isfinite(indirect))
    assert (indirect.mean() > 0) == (gi != "none")
    assert (len(volumes) > 0) == METHODS[gi].volume == (len(frame.grids) > 0)
    if volumes:
        light = volumes[0]["light"].read()[0]
        assert np.abs(light).max() > 0


def test_gathered_volume_reports_its_memory(make_renderer):
    renderer = make_renderer(gi="gathered")
    renderer.render(lpv.load_scene("sunroom"))
    memory = renderer.memory_bytes()
    # The VPL tree of one 256^2 RSM (and the cell marks), under 2 MiB; a cascade's light:
    # 3 SH bands, 9 coefficients per colour in 7 vec4 planes (gpu/volume.py).
    assert 0 < memory["gather_tree"] < 2 * 2**20
    assert memory["accumulated_per_cascade"] == 7 * 32**3 * 16


@pytest.mark.parametrize(
    "scene, visible", [("cornell", False), ("glossy", False), ("cornell", True)]
)
def test_gathered_volume_gathers_every_cell_the_frame_reads(ctx, monkeypatch, scene, visible):
    """The gathered volume gathers only the cells that gather_marks.glsl marks, and the
    frame is the one with every cell gathered: the shade pass (its lookup and damping,
    with `visible` the visibility-aware lookup's, and the glossy march) reads no other."""
    from lpv.gi import gathering
    from lpv.gpu.passes.gather_volume import GatheredVolumePass

    monkeypatch.setattr(gathering, "VISIBLE_LOOKUP", visible)
    renderer = lpv.Renderer(lpv.Settings(width=64, height=64), ctx=ctx)
    loaded = lpv.load_scene(scene)
    sparse = renderer.render(loaded, aovs=("indirect", "glossy"), image=False)
    gather = renderer.resources.get("gathered", 0, None)
    marked = np.frombuffer(gather.marks.read(), np.uint32)
    assert 0 < marked.sum() < 0.5 * marked.size
    mark = GatheredVolumePass.mark

    def mark_all(self, *args, **kwargs):
        mark(self, *args, **kwargs)
        self.marks.write(np.ones(self.marks.size // 4, np.uint32).tobytes())

    monkeypatch.setattr(GatheredVolumePass, "mark", mark_all)
    dense = renderer.render(loaded, aovs=("indirect", "glossy"), image=False)
    renderer.release()
    for name in ("indirect", "glossy"):
        a, b = sparse.aovs[name], dense.aovs[name]
        np.testing.assert_allclose(a, b, rtol=1e-5, atol=1e-6 * np.abs(b).max())
    assert dense.aovs["indirect"].mean() > 0
