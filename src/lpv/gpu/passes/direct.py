"""Shadow-mapped direct light of every light, summed into one radiance target; glossy
materials through the microfacet BRDF (brdf.glsl) where a BRDF table is given."""
from __future__ import annotations

import moderngl
import numpy as np

from ... import transforms
from ...settings import MAX_CASCADES
from ..lights import POINT, view_groups
from ..programs import Programs, set_uniforms
from .shadow import group_tiles


class DirectPass:
    def __init__(self, ctx: moderngl.Context, programs: Programs, size: tuple[int, int]):
        self.ctx = ctx
        self.radiance = ctx.texture(size, 4, dtype="f4")
        self.fbo = ctx.framebuffer([self.radiance])
        self.programs = programs
        # Per (glossy, atlas) variant, atlas "point" (a shadowed point light's six faces),
        # "cascades" (a sun's shadow cascades) or "" (one map): one full-screen pass per
        # light; glossy materials only where the scene has them.
        self.vaos: dict[tuple[bool, str], moderngl.VertexArray] = {}

    def _variant(self, glossy: bool, atlas: str):
        defines = {"POINT_FACES": int(atlas == "point"), "CASCADES": int(atlas == "cascades"),
                   "MAX_SHADOW_CASCADES": MAX_CASCADES, **({"G_MATERIAL": 1} if glossy else {})}
        program = self.programs.render("direct.glsl", defines)
        if (glossy, atlas) not in self.vaos:
            self.vaos[glossy, atlas] = self.ctx.vertex_array(program, [])
        return program, self.vaos[glossy, atlas]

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
        max_side = int(self.ctx.info.get("GL_MAX_TEXTURE_SIZE") or 16384)
        i = 0  # the group's first view: shadow_maps has an entry per view
        for group in view_groups(views):
            view = group[0]
            atlas = ("point" if view.kind == POINT else
                     "cascades" if "light_cascades" in view.uniforms else "")
            program, vao = self._variant(glossy, atlas)
            shadow_maps[i].use(3)  # a point light's or a sun's cascades': their atlas
            uniforms = {**common, **view.uniforms,
                        "atlas_tiles": group_tiles(group, shadow_size, max_side)}
            if atlas == "point":
                uniforms["face_view_proj"] = b"".join(transforms.gl_bytes(v.view_proj)
                                                      for v in group)
            elif atlas == "cascades":
                # Each cascade's texel [m], for the lookup's offset (its side / map side).
                # The arrays are MAX_CASCADES long: the unused entries are zeros.
                texels = np.zeros(MAX_CASCADES, np.float32)
                texels[:len(group)] = [2 * v.uniforms["light_half_extent"] / shadow_size
                                       for v in group]
                matrices = b"".join(transforms.gl_bytes(v.view_proj) for v in group)
                uniforms.update(cascade_view_proj=matrices.ljust(64 * MAX_CASCADES, b"\0"),
                                cascade_texel=texels.tobytes(), cascade_count=len(group))
            else:
                uniforms["light_view_proj"] = transforms.gl_bytes(view.view_proj)
            set_uniforms(program, uniforms)
            vao.render(moderngl.TRIANGLES, vertices=3)
            i += len(group)
        self.ctx.disable(moderngl.BLEND)

    def release(self):
        for obj in (*self.vaos.values(), self.fbo, self.radiance):
            obj.release()
