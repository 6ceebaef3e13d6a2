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
