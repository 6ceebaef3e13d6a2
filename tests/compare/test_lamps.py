"""Unshadowed point lights against Mitsuba's `point` emitters: on a plane that no lamp can
shadow, our tiled direct light without a cut-off is the path tracer's direct light."""
import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

import lpv
from lpv.compare.metrics import nrmse

if importlib.util.find_spec("mitsuba") is None:
    pytest.skip("Mitsuba 3 is not installed", allow_module_level=True)

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from test_point_lights import _plane_with_lamps  # noqa: E402

SIZE, SPP, BLOCK = 32, 256, 8


def _blocks(image):
    n = SIZE // BLOCK
    return image.reshape(n, BLOCK, n, BLOCK, 3).mean(axis=(1, 3))


# 300 lamps 0.2-1 m over a 6 x 6 m plane. Mitsuba samples one lamp per light sample, so a
# pixel is noisy (NRMSE 0.26 at 256 spp); 8 x 8 pixel blocks average that away. Measured
# (references with seeds 0, 1, 2): block NRMSE 0.035, 0.035, 0.041; mean -0.4%, -0.1%, +0.9%.
def test_lamps_over_a_plane_match_the_path_tracer(ctx):
    from lpv.compare.mitsuba import reference_aovs

    scene = _plane_with_lamps(300, 2)
    renderer = lpv.Renderer(lpv.Settings(width=SIZE, height=SIZE, gi="none", light_cutoff=0.0),
                            ctx=ctx)
    mine = renderer.render(scene, aovs=("direct",), image=False).aovs["direct"]
    renderer.release()
    ref = reference_aovs(scene, scene.camera, SIZE, SIZE, SPP, progress=False)["direct"]
    assert nrmse(_blocks(mine), _blocks(ref)) < 0.06
    assert abs(mine.mean() / ref.mean() - 1) < 0.02
