"""Final shading: indirect light looked up in the accumulated volume, plus direct light."""
from __future__ import annotations

import moderngl

from ...grid import Grid
from ..programs import Programs, set_uniforms
from ..volume import VolumeTextures
from .inject import grid_uniforms
from .transfer import MAX_CASCADES, cascade_uniforms


class ShadePass:
    def __init__(self, ctx: moderngl.Context, programs: Programs, size: tuple[int, int]):
        self.ctx = ctx
        self.color = ctx.texture(size, 4, dtype="f4")
        self.indirect = ctx.texture(size, 4, dtype="f4")
        self.fbo = ctx.framebuffer([self.color, self.indirect])
        self.programs = programs
        self.vaos: dict[bool, moderngl.VertexArray] = {}  # per variant: with, without damping

    def run(self, gbuffer, direct: moderngl.Texture, volume: VolumeTextures | None,
            grids: list[Grid], damping: bool = True):
        """`volume` None: no indirect light (direct only); else it holds the light of the
        cascades `grids` (finest first), one layer each."""
        self.fbo.use()
        self.ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE | moderngl.BLEND)
        gbuffer.position.use(0), gbuffer.normal.use(1), gbuffer.albedo.use(2), direct.use(3)
        if volume is not None:
            volume.use(4)
        program = self.programs.render("shade.glsl", {"DAMPING": int(damping),
                                                      "MAX_CASCADES": MAX_CASCADES})
        if damping not in self.vaos:
            self.vaos[damping] = self.ctx.vertex_array(program, [])
        set_uniforms(program, {"g_position": 0, "g_normal": 1, "g_albedo": 2,
                               "direct_map": 3, "lpv_r": 4, "lpv_g": 5, "lpv_b": 6,
                               "indirect_scale": 0.0 if volume is None else 1.0,
                               **grid_uniforms(grids[0]), **cascade_uniforms(grids)})
        self.vaos[damping].render(moderngl.TRIANGLES, vertices=3)

    def release(self):
        for obj in (*self.vaos.values(), self.fbo, self.color, self.indirect):
            obj.release()
