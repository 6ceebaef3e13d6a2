"""Brute-force RSM gather (--gi rsm-gather): indirect light from a stratified subset of the
VPLs to every pixel, without visibility. Not real-time; it separates the error of the RSM
(missing visibility, one bounce) from the error the LPV grid adds."""

from __future__ import annotations

import math

import moderngl

from ..programs import Programs, set_uniforms

VPL_BYTES = 3 * 16  # position, normal, flux (vec4 each)


class GatherPass:
    def __init__(self, ctx: moderngl.Context, programs: Programs, size: tuple[int, int], side: int):
        self.ctx = ctx
        self.side = side  # VPLs per side of each light's subset
        self.reduce = programs.compute("gather_vpls.glsl")
        self.program = programs.render("gather.glsl")
        self.vao = ctx.vertex_array(self.program, [])
        self.color = ctx.texture(size, 4, dtype="f4")
        self.indirect = ctx.texture(size, 4, dtype="f4")
        self.fbo = ctx.framebuffer([self.color, self.indirect])
        self.vpls = None

    def _reduce(self, rsms):
        count = len(rsms) * self.side**2
        size = max(count, 1) * VPL_BYTES  # a scene without lights still binds a buffer
        if self.vpls is None or self.vpls.size < size:
            if self.vpls is not None:
                self.vpls.release()
            self.vpls = self.ctx.buffer(reserve=size)
        self.vpls.bind_to_storage_buffer(0)
        for i, rsm in enumerate(rsms):
            rsm.flux.use(0), rsm.normal.use(1), rsm.position.use(2)
            block = max(1, rsm.flux.size[0] // self.side)
            set_uniforms(
                self.reduce,
                {
                    "rsm_flux": 0,
                    "rsm_normal": 1,
                    "rsm_position": 2,
                    "block": block,
                    "side": self.side,
                    "first": i * self.side**2,
                },
            )
            groups = math.ceil(self.side / 8)
            self.reduce.run(groups, groups, 1)
        self.ctx.memory_barrier()
        return count

    def run(self, gbuffer, direct: moderngl.Texture, rsms):
        count = self._reduce(rsms)
        self.fbo.use()
        self.ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE | moderngl.BLEND)
        gbuffer.position.use(0), gbuffer.normal.use(1), gbuffer.albedo.use(2), direct.use(3)
        self.vpls.bind_to_storage_buffer(0)
        set_uniforms(
            self.program,
            {"g_position": 0, "g_normal": 1, "g_albedo": 2, "direct_map": 3, "vpl_count": count},
        )
        self.vao.render(moderngl.TRIANGLES, vertices=3)

    def release(self):
        for obj in (self.vao, self.fbo, self.color, self.indirect) + (
            (self.vpls,) if self.vpls else ()
        ):
            obj.release()
