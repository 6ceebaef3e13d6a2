"""lpv.brdf.split_sum_table as the 2D texture brdf.glsl samples (x: cos_v, y: roughness)."""

from __future__ import annotations

import moderngl
import numpy as np

from .. import brdf


def make_brdf_table(ctx: moderngl.Context) -> moderngl.Texture:
    table = np.ascontiguousarray(brdf.split_sum_table(), np.float32)  # [roughness, mu, 4]
    n = brdf.TABLE_SIZE
    tex = ctx.texture((n, n), 4, table.tobytes(), dtype="f4")
    tex.filter = (moderngl.LINEAR, moderngl.LINEAR)
    tex.repeat_x = tex.repeat_y = False
    return tex
