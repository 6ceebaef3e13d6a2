"""glTF lights in the Mitsuba reference: the file's photometric intensities converted once
(683 lm/W, scene/gltf_extras.py), so that ours and Mitsuba's direct light agree."""

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

import lpv
from lpv.compare import mitsuba as lm
from lpv.compare.metrics import nrmse

sys.path.insert(0, str(Path(__file__).parent.parent))
from gltf_files import add_nodes, floor_glb, x_rotation

if importlib.util.find_spec("mitsuba") is None:
    pytest.skip("Mitsuba 3 is not installed", allow_module_level=True)

SIZE, SPP = 64, 16


@pytest.mark.parametrize(
    "light",
    [
        {
            "type": "spot",
            "intensity": 683.0 * 3,
            "color": [1.0, 0.8, 0.6],
            "spot": {"innerConeAngle": 0.3, "outerConeAngle": 0.6},
        },
        {"type": "point", "intensity": 683.0 * 2},
    ],
    ids=["spot", "point"],
)
def test_gltf_light_agrees_with_the_reference(tmp_path, ctx, gate_variant, light):
    path = add_nodes(
        floor_glb(tmp_path / "f.glb", side=6.0),
        lights=[(light, (0.4, 1.2, -0.3), x_rotation(-80))],
        cameras=[("top", 1.0, (0, 4, 0.01), x_rotation(-90))],
    )
    scene = lpv.load_scene(path)
    emitter = lm.to_mitsuba(scene, scene.camera, SIZE, SIZE, SPP, 2)["light0"]
    assert emitter["intensity"]["value"] == pytest.approx(
        list(np.asarray(light.get("color", [1, 1, 1])) * light["intensity"] / 683.0)
    )
    renderer = lpv.Renderer(lpv.Settings(width=SIZE, height=SIZE), ctx=ctx)
    mine = renderer.render(scene, aovs=("direct",), image=False).aovs["direct"]
    ref = lm.reference_aovs(scene, scene.camera, SIZE, SIZE, SPP, progress=False)["direct"]
    # Measured 2026-12-16: spot +0.09%, NRMSE 0.063 (the cone's edge); point +0.01%, 0.014.
    assert abs(mine.mean() / ref.mean() - 1) < 0.02
    assert nrmse(mine, ref) < 0.1
