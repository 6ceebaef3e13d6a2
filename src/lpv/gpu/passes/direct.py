"""Shadow-mapped direct light of every light, summed into one radiance target; glossy
materials through the microfacet BRDF (brdf.glsl) where a BRDF table is given."""
from __future__ import annotations

import moderngl

from ... import transforms
from ..programs import Programs, set_uniforms


class DirectPass:
    def __init__(self, ctx: moderngl.Context, programs: Programs, size: tuple[int, int]):
        self.ctx = ctx
        self.radiance = ctx.texture(size, 4, dtype="f4")
        self.fbo = ctx.framebuffer([self.radiance])
        self.programs = programs
        self.vaos: dict[bool, moderngl.VertexArray] = {}  # per variant: Lambertian only, glossy

    def run(self, gbuffer, shadow_maps, views, shadow_size: int, eye=None, brdf_table=None):
        """`brdf_table` (a scene with glossy materials; `eye` the camera's position): read
        the G-buffer's roughness/metallic and shade those pixels with the microfacet BRDF.
        None: every surface is Lambertian, as before glossy materials."""
        glossy = brdf_table is not None
        program = self.programs.render("direct.glsl", {"G_MATERIAL": 1} if glossy else None)
        if glossy not in self.vaos:
            self.vaos[glossy] = self.ctx.vertex_array(program, [])
        self.fbo.use()
        self.fbo.clear(0.0, 0.0, 0.0, 0.0)
        self.ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
        self.ctx.enable(moderngl.BLEND)
        self.ctx.blend_func = moderngl.ONE, moderngl.ONE
        gbuffer.position.use(0), gbuffer.normal.use(1), gbuffer.albedo.use(2)
        set_uniforms(program, {"g_position": 0, "g_normal": 1, "g_albedo": 2,
                               "shadow_map": 3, "shadow_size": shadow_size})
        if glossy:
            gbuffer.material.use(4), brdf_table.use(5)
            set_uniforms(program, {"g_material": 4, "brdf_table": 5, "eye": eye})
        for shadow, view in zip(shadow_maps, views):
            shadow.use(3)
            program["light_view_proj"].write(transforms.gl_bytes(view.view_proj))
            set_uniforms(program, view.uniforms)
            self.vaos[glossy].render(moderngl.TRIANGLES, vertices=3)
        self.ctx.disable(moderngl.BLEND)

    def release(self):
        for obj in (*self.vaos.values(), self.fbo, self.radiance):
            obj.release()
