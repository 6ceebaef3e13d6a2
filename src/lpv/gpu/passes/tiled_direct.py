"""Direct light of the unshadowed point lights: a tiled compute pass over the G-buffer that
adds to the direct-radiance target of DirectPass (see tiled_direct.glsl)."""

from __future__ import annotations

import math

import moderngl

from ..lamp_buffer import LampBuffer
from ..programs import Programs, set_uniforms

TILE = 16  # pixels per side of a tile: the shader's work-group size


class TiledDirectPass:
    def __init__(self, ctx: moderngl.Context, programs: Programs):
        self.ctx = ctx
        self.programs = programs

    def run(
        self,
        gbuffer,
        radiance: moderngl.Texture,
        lamps: LampBuffer,
        bounce_flux: moderngl.Texture | None = None,
    ):
        """Add the lamps' direct radiance [W/(m^2 sr)] to `radiance` (rgba32f, the G-buffer's
        size); `gbuffer` has position, normal and albedo textures. With `bounce_flux`
        (rgba32f, the same size), also write there the flux [W] each pixel's patch
        reflects of the lamps' light (0 where there is no surface)."""
        if lamps.count == 0:
            return
        program = self.programs.compute(
            "tiled_direct.glsl", {"BOUNCE": int(bounce_flux is not None)}
        )
        self.ctx.memory_barrier()  # the direct pass's fragments are in `radiance`
        gbuffer.position.use(0), gbuffer.normal.use(1), gbuffer.albedo.use(2)
        set_uniforms(
            program, {"g_position": 0, "g_normal": 1, "g_albedo": 2, "lamp_count": lamps.count}
        )
        radiance.bind_to_image(0, read=True, write=True)
        if bounce_flux is not None:
            bounce_flux.bind_to_image(1, read=False, write=True)
        lamps.bind()
        w, h = radiance.size
        program.run(math.ceil(w / TILE), math.ceil(h / TILE))
        self.ctx.memory_barrier()
