"""Shadow-mapped direct light of every light, summed into one radiance target; glossy
materials through the microfacet BRDF (brdf.glsl) where a BRDF table is given."""
from __future__ import annotations

import moderngl

from ... import transforms
from ..lights import POINT, view_groups
from ..programs import Programs, set_uniforms


class DirectPass:
    def __init__(self, ctx: moderngl.Context, programs: Programs, size: tuple[int, int]):
        self.ctx = ctx
        self.radiance = ctx.texture(size, 4, dtype="f4")
        self.fbo = ctx.framebuffer([self.radiance])
        self.programs = programs
        # Per (glossy, point faces) variant: one full-screen pass per light, a shadowed
        # point light's six faces in one; glossy materials only where the scene has them.
        self.vaos: dict[tuple[bool, bool], moderngl.VertexArray] = {}

    def _variant(self, glossy: bool, point: bool):
        defines = {"POINT_FACES": int(point), **({"G_MATERIAL": 1} if glossy else {})}
        program = self.programs.render("direct.glsl", defines)
        if (glossy, point) not in self.vaos:
            self.vaos[glossy, point] = self.ctx.vertex_array(program, [])
        return program, self.vaos[glossy, point]

    def run(self, gbuffer, shadow_maps, views, shadow_size: int, eye=None, brdf_table=None):
        """`brdf_table` (a scene with glossy materials; `eye` the camera's position): read
        the G-buffer's roughness/metallic and shade those pixels with the microfacet BRDF.
        None: every surface is Lambertian, as before glossy materials."""
        glossy = brdf_table is not None
        self.fbo.use()
        self.fbo.clear(0.0, 0.0, 0.0, 0.0)
        self.ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
        self.ctx.enable(moderngl.BLEND)
        self.ctx.blend_func = moderngl.ONE, moderngl.ONE
        gbuffer.position.use(0), gbuffer.normal.use(1), gbuffer.albedo.use(2)
        common = {"g_position": 0, "g_normal": 1, "g_albedo": 2, "shadow_size": shadow_size,
                  "shadow_map": 3, "shadow_atlas": 3}
        if glossy:
            gbuffer.material.use(4), brdf_table.use(5)
            common.update({"g_material": 4, "brdf_table": 5, "eye": eye})
        i = 0  # the group's first view: shadow_maps has an entry per view
        for group in view_groups(views):
            view = group[0]
            point = view.kind == POINT
            program, vao = self._variant(glossy, point)
            shadow_maps[i].use(3)  # a point light's: the faces' atlas (gpu/passes/shadow.py)
            if point:
                matrices = b"".join(transforms.gl_bytes(v.view_proj) for v in group)
                set_uniforms(program, {**common, **view.uniforms, "face_view_proj": matrices})
            else:
                set_uniforms(program, {**common, **view.uniforms,
                                       "light_view_proj": transforms.gl_bytes(view.view_proj)})
            vao.render(moderngl.TRIANGLES, vertices=3)
            i += len(group)
        self.ctx.disable(moderngl.BLEND)

    def release(self):
        for obj in (*self.vaos.values(), self.fbo, self.radiance):
            obj.release()
