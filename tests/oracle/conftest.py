"""The GPU passes against an oracle: the numpy reference (lpv.reference), which mirrors them
pass by pass, or a closed form (test_lights.py). The passes run one by one on inputs made
here, through the session's context."""

import pytest

from lpv.gpu.programs import Programs


@pytest.fixture(scope="session")
def programs(ctx):
    """The shader programs, compiled once for every oracle test."""
    programs = Programs(ctx)
    yield programs
    programs.release()


@pytest.fixture
def gathered_lookup(ctx):
    """render(scene_name): one 64^2 frame of `scene_name` with one gathered 3-band volume
    (grid 16); returns the frame, its cascade (Renderer.cascades()), its light volume
    (n, n, n, 3, 9), its geometry volume's axis shares, and for the pixels on a surface
    their mask, lookup points (LOOKUP_OFFSET cells out along the normal) and normals."""
    import numpy as np

    import lpv
    from lpv.gi.gathering import LOOKUP_OFFSET
    from lpv.gpu.passes.geometry import occluder_axes

    def render(scene_name: str):
        settings = lpv.Settings(width=64, height=64, grid=16, cascades=0, sh_bands=3, edge_aa=False)
        with lpv.Renderer(settings, ctx=ctx) as renderer:
            frame = renderer.render(
                lpv.load_scene(scene_name), aovs=("indirect", "albedo", "normal", "position")
            )
            (cascade,) = renderer.cascades()
            volume = cascade["light"].read()[0]
            axes = occluder_axes(cascade["geometry"])
        valid = np.linalg.norm(frame.aovs["normal"], axis=-1) > 0.5
        n = frame.aovs["normal"][valid]
        points = frame.aovs["position"][valid] + LOOKUP_OFFSET[3] * cascade["grid"].cell_size * n
        return frame, cascade, volume, axes, valid, points, n

    return render
