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
# (references with seeds 0, 1, 2): block NRMSE 0.035, 0.035, 0.041; mean -0.4%, -0.1%, +0.9%
# (seed 0 again 2026-12-16: 0.0349, -0.41%).
def test_lamps_over_a_plane_match_the_path_tracer(ctx, gate_variant):
    from lpv.compare.mitsuba import reference_aovs

    scene = _plane_with_lamps(300, 2)
    renderer = lpv.Renderer(
        lpv.Settings(width=SIZE, height=SIZE, gi="none", light_cutoff=0.0), ctx=ctx
    )
    mine = renderer.render(scene, aovs=("direct",), image=False).aovs["direct"]
    renderer.release()
    ref = reference_aovs(scene, scene.camera, SIZE, SIZE, SPP, progress=False)["direct"]
    assert nrmse(_blocks(mine), _blocks(ref)) < 0.06
    assert abs(mine.mean() / ref.mean() - 1) < 0.02


# An emissive 0.3 x 0.3 m panel 1 m over a floor (Mitsuba: an `area` emitter on the same
# two triangles). Its two triangle lamps light the floor within 0.7% of the path tracer
# (measured with reference seeds 0, 1: -0.5%, -0.7%, seed 0 -0.53% on 2026-12-16; the floor
# share is of our image alone; a 0.8 m panel, at 1 m no longer small:
# -5.1%, -5.5%). Seen from below (its front) the panel shows its radiance in both.
def test_emissive_panel_against_the_area_emitter(ctx, gate_variant):
    from test_emission import PANEL, panel_scene

    from lpv.compare.mitsuba import reference_aovs

    scene = panel_scene(panel_half=0.15)
    renderer = lpv.Renderer(
        lpv.Settings(width=SIZE, height=SIZE, gi="none", light_cutoff=0.0), ctx=ctx
    )
    mine = renderer.render(scene, aovs=("direct", "position"), image=False).aovs
    ref = reference_aovs(scene, scene.camera, SIZE, SIZE, SPP, progress=False)["direct"]
    floor = np.isclose(mine["position"][..., 1], 0.0, atol=1e-4) & mine["position"].any(axis=-1)
    assert floor.mean() > 0.4  # measured 0.434: the rest is the sky above the floor
    assert abs(mine["direct"][floor].mean() / ref[floor].mean() - 1) < 0.02
    below = panel_scene(panel_half=1.0)
    below.camera = lpv.Camera(position=(0, 0.2, 0.01), target=(0, 1.0, 0), up=(0, 0, -1), fov=60)
    front = renderer.render(below, aovs=("direct",), image=False).aovs["direct"]
    renderer.release()
    ref_front = reference_aovs(below, below.camera, 8, 8, 4, progress=False)["direct"]
    np.testing.assert_allclose(front.mean(axis=(0, 1)), PANEL, rtol=1e-6)
    np.testing.assert_allclose(ref_front.mean(axis=(0, 1)), PANEL, rtol=1e-3)
