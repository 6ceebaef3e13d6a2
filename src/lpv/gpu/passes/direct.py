"""Shadow-mapped direct light of every light, summed into one radiance target."""
from __future__ import annotations

import moderngl

from ... import transforms
from ..lights import FACES, POINT
from ..programs import Programs, set_uniforms


class DirectPass:
    def __init__(self, ctx: moderngl.Context, programs: Programs, size: tuple[int, int]):
        self.ctx = ctx
        self.radiance = ctx.texture(size, 4, dtype="f4")
        self.fbo = ctx.framebuffer([self.radiance])
        # One full-screen pass per light: a point light's six faces in one.
        self.program = programs.render("direct.glsl", {"POINT_FACES": 0})
        self.point_program = programs.render("direct.glsl", {"POINT_FACES": 1})
        self.vao = ctx.vertex_array(self.program, [])
        self.point_vao = ctx.vertex_array(self.point_program, [])

    def run(self, gbuffer, shadow_maps, views, shadow_size: int):
        self.fbo.use()
        self.fbo.clear(0.0, 0.0, 0.0, 0.0)
        self.ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
        self.ctx.enable(moderngl.BLEND)
        self.ctx.blend_func = moderngl.ONE, moderngl.ONE
        gbuffer.position.use(0), gbuffer.normal.use(1), gbuffer.albedo.use(2)
        common = {"g_position": 0, "g_normal": 1, "g_albedo": 2, "shadow_size": shadow_size}
        set_uniforms(self.program, {**common, "shadow_map": 3})
        set_uniforms(self.point_program, {**common, "shadow_atlas": 3})
        i = 0
        while i < len(views):
            view = views[i]
            if view.kind == POINT:
                faces = views[i:i + FACES]
                assert [v.uniforms["light_face"] for v in faces] == list(range(FACES))
                shadow_maps[i].use(3)  # the faces' atlas (gpu/passes/shadow.py)
                matrices = b"".join(transforms.gl_bytes(v.view_proj) for v in faces)
                set_uniforms(self.point_program, {**view.uniforms, "face_view_proj": matrices})
                self.point_vao.render(moderngl.TRIANGLES, vertices=3)
                i += FACES
            else:
                shadow_maps[i].use(3)
                set_uniforms(self.program, {**view.uniforms,
                                            "light_view_proj": transforms.gl_bytes(view.view_proj)})
                self.vao.render(moderngl.TRIANGLES, vertices=3)
                i += 1
        self.ctx.disable(moderngl.BLEND)

    def release(self):
        for obj in (self.vao, self.point_vao, self.fbo, self.radiance):
            obj.release()
