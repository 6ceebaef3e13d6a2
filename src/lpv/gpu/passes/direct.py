"""Shadow-mapped direct light of every light, summed into one radiance target."""
from __future__ import annotations

import moderngl

from ... import transforms
from ..programs import Programs, set_uniforms


class DirectPass:
    def __init__(self, ctx: moderngl.Context, programs: Programs, size: tuple[int, int]):
        self.ctx = ctx
        self.radiance = ctx.texture(size, 4, dtype="f4")
        self.fbo = ctx.framebuffer([self.radiance])
        self.program = programs.render("direct.glsl")
        self.vao = ctx.vertex_array(self.program, [])

    def run(self, gbuffer, shadow_maps, views, shadow_size: int):
        self.fbo.use()
        self.fbo.clear(0.0, 0.0, 0.0, 0.0)
        self.ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
        self.ctx.enable(moderngl.BLEND)
        self.ctx.blend_func = moderngl.ONE, moderngl.ONE
        gbuffer.position.use(0), gbuffer.normal.use(1), gbuffer.albedo.use(2)
        set_uniforms(self.program, {"g_position": 0, "g_normal": 1, "g_albedo": 2,
                                    "shadow_map": 3, "shadow_size": shadow_size})
        for shadow, view in zip(shadow_maps, views):
            shadow.use(3)
            set_uniforms(self.program, {**view.uniforms,
                                        "light_view_proj": transforms.gl_bytes(view.view_proj)})
            self.vao.render(moderngl.TRIANGLES, vertices=3)
        self.ctx.disable(moderngl.BLEND)

    def release(self):
        for obj in (self.vao, self.fbo, self.radiance):
            obj.release()
