"""Propagated light handed from each nested cascade to its parent (transfer.glsl)."""
from __future__ import annotations

import math

import moderngl
import numpy as np

from ...grid import Grid
from ...settings import MAX_CASCADES  # the GLSL arrays' length (a compile-time define)
from ..programs import Programs, set_uniforms
from ..volume import VolumeTextures
from .inject import grid_uniforms


def cascade_uniforms(grids: list[Grid]) -> dict:
    """The cascades' placement for cascades.glsl, finest first."""
    origins = np.zeros((MAX_CASCADES, 3), np.float32)
    cells = np.zeros(MAX_CASCADES, np.float32)
    origins[:len(grids)] = [g.origin for g in grids]
    cells[:len(grids)] = [g.cell_size for g in grids]
    return {"cascade_count": len(grids), "cascade_origin": origins.tobytes(),
            "cascade_cell": cells.tobytes()}


class TransferPass:
    def __init__(self, ctx: moderngl.Context, programs: Programs):
        self.ctx = ctx
        self.program = programs.compute("transfer.glsl", {"MAX_CASCADES": MAX_CASCADES})

    def run(self, grids: list[Grid], child: int, textures: VolumeTextures):
        """Overwrite the accumulated light of the parent grids[child + 1] (its layer of
        `textures`) where the nested grids[child] (layer `child`) covers it."""
        parent = grids[child + 1]
        set_uniforms(self.program, {**grid_uniforms(parent), **cascade_uniforms(grids),
                                    "child": child})
        for unit, tex in enumerate(textures.channels):  # units as in the GLSL
            tex.bind_to_image(unit, read=True, write=True)
        n = parent.n
        self.program.run(math.ceil(n / 8), math.ceil(n / 8), n)
        self.ctx.memory_barrier()
