"""Linear HDR colour -> 8-bit sRGB for display and PNG files."""

from __future__ import annotations

import moderngl
import numpy as np

from ..bindings import Bindings
from ..programs import Programs, set_uniforms

BINDINGS = Bindings(textures={"color_map": 0})


class TonemapPass:
    def __init__(self, ctx: moderngl.Context, programs: Programs, size: tuple[int, int]):
        self.ctx = ctx
        self.size = size
        self.output = ctx.texture(size, 4, dtype="f1")
        self.fbo = ctx.framebuffer([self.output])
        self.program = programs.render("tonemap.glsl", bindings=BINDINGS)
        self.vao = ctx.vertex_array(self.program, [])

    def run(self, color: moderngl.Texture, exposure: float):
        self.fbo.use()
        self.ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE | moderngl.BLEND)
        color.use(BINDINGS["color_map"])
        set_uniforms(self.program, {"exposure": float(exposure)})
        self.vao.render(moderngl.TRIANGLES, vertices=3)

    def read(self) -> np.ndarray:
        """(H, W, 3) uint8, row 0 at the top of the picture."""
        w, h = self.size
        rgba = np.frombuffer(self.output.read(), np.uint8).reshape(h, w, 4)
        return np.ascontiguousarray(rgba[::-1, :, :3])

    def release(self):
        for obj in (self.vao, self.fbo, self.output):
            obj.release()
