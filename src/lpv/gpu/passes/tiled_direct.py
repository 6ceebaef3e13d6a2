"""Direct light of the unshadowed point lights: a tiled compute pass over the G-buffer that
adds to the direct-radiance target of DirectPass (see tiled_direct.glsl)."""

from __future__ import annotations

import math

import moderngl

from ..bindings import GBUFFER_READ, LAMP, Bindings
from ..lamp_buffer import LampBuffer
from ..programs import Programs, set_uniforms

TILE = 16  # pixels per side of a tile: the shader's work-group size
BINDINGS = GBUFFER_READ | LAMP | Bindings(images={"radiance": 0, "bounce_flux": 1})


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
            "tiled_direct.glsl", {"BOUNCE": int(bounce_flux is not None)}, BINDINGS
        )
        self.ctx.memory_barrier()  # the direct pass's fragments are in `radiance`
        b = BINDINGS
        gbuffer.position.use(b["g_position"]), gbuffer.normal.use(b["g_normal"])
        gbuffer.albedo.use(b["g_albedo"])
        set_uniforms(program, {"lamp_count": lamps.count})
        radiance.bind_to_image(b["radiance"], read=True, write=True)
        if bounce_flux is not None:
            bounce_flux.bind_to_image(b["bounce_flux"], read=False, write=True)
        lamps.bind()
        w, h = radiance.size
        program.run(math.ceil(w / TILE), math.ceil(h / TILE))
        self.ctx.memory_barrier()
