"""Brute-force RSM gather (--gi rsm-gather): indirect light from a stratified subset of the
VPLs to every pixel, without visibility. Not real-time; it separates the error of the RSM
(missing visibility, one bounce) from the error the LPV grid adds."""

from __future__ import annotations

import math

import moderngl

from ..bindings import INDIRECT_OUTPUT, Bindings
from ..programs import Programs, set_uniforms

VPL_BYTES = 3 * 16  # position, normal, flux (vec4 each)
# gather_vpls.glsl reduces the RSMs to VPLs, gather.glsl gathers them for each pixel.
BINDINGS = INDIRECT_OUTPUT | Bindings(
    textures={"rsm_flux": 5, "rsm_normal": 6, "rsm_position": 7}, buffers={"vpls": 0}
)


class GatherPass:
    def __init__(self, ctx: moderngl.Context, programs: Programs, size: tuple[int, int], side: int):
        self.ctx = ctx
        self.side = side  # VPLs per side of each light's subset
        self.reduce = programs.compute("gather_vpls.glsl", bindings=BINDINGS)
        self.program = programs.render("gather.glsl", bindings=BINDINGS)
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
        b = BINDINGS
        self.vpls.bind_to_storage_buffer(b["vpls"])
        for i, rsm in enumerate(rsms):
            rsm.flux.use(b["rsm_flux"]), rsm.normal.use(b["rsm_normal"])
            rsm.position.use(b["rsm_position"])
            block = max(1, rsm.flux.size[0] // self.side)
            set_uniforms(
                self.reduce,
                {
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
        b = BINDINGS
        gbuffer.position.use(b["g_position"]), gbuffer.normal.use(b["g_normal"])
        gbuffer.albedo.use(b["g_albedo"]), direct.use(b["direct_map"])
        self.vpls.bind_to_storage_buffer(b["vpls"])
        set_uniforms(self.program, {"vpl_count": count})
        self.vao.render(moderngl.TRIANGLES, vertices=3)

    def release(self):
        for obj in (self.vao, self.fbo, self.color, self.indirect) + (
            (self.vpls,) if self.vpls else ()
        ):
            obj.release()
