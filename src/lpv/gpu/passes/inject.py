"""VPL injection into the light volume (compute), with exact integer sums."""

from __future__ import annotations

import math

import moderngl
import numpy as np

from ... import sh
from ...grid import Grid
from ..bindings import Bindings
from ..programs import Programs, set_uniforms
from ..volume import LightVolume

# The largest |SH coefficient| a VPL of flux Phi injects is Phi * (2 pi/3) * Y1 / pi.
MAX_COEFF_PER_FLUX = sh.COSINE_BAND[1] * sh.Y1 / math.pi

SUMS = Bindings(buffers={"sums": 0})  # the fixed-point sums, which point lights add to too
# inject.glsl adds the RSMs' VPLs to the sums, inject_resolve.glsl writes them out.
BINDINGS = SUMS | Bindings(
    textures={"rsm_flux": 0, "rsm_normal": 1, "rsm_position": 2},
    buffers={"injected": 1, "accumulated": 2},
)


def fixed_point_scale(max_total_flux: float, other_sources: float = 0.0) -> float:
    """Units per W/sr such that the largest possible per-cell sum (every VPL's largest
    coefficient, all in one cell, plus `other_sources` [W/sr], the bound of what else
    goes into the sums: point lights) stays below 2^30, half the int32 range."""
    bound = max(MAX_COEFF_PER_FLUX * max_total_flux + other_sources, 1e-30)
    return float(2**30) / bound


def grid_uniforms(grid: Grid) -> dict:
    return {"grid_origin": grid.origin, "grid_cell": grid.cell_size, "grid_n": grid.n}


class InjectPass:
    def __init__(self, ctx: moderngl.Context, programs: Programs, n: int):
        self.ctx = ctx
        self.n = n
        # 12 int32 sums per cell: SH coefficient k of channel c at (4 c + k) n^3 + cell.
        self.sums = ctx.buffer(np.zeros(12 * n**3, np.int32).tobytes())
        self.inject = programs.compute("inject.glsl", bindings=BINDINGS)
        self.resolver = programs.compute("inject_resolve.glsl", bindings=BINDINGS)

    @property
    def nbytes(self) -> int:
        return self.sums.size

    def run(
        self,
        rsms,
        grid: Grid,
        scale: float,
        out: LightVolume,
        acc: LightVolume,
        max_area: float = math.inf,
    ):
        """Inject every RSM's VPLs, those whose patch is at most `max_area` [m^2]; write the
        volume to `out` and to `acc` (the start of the accumulation). `rsms` are objects with
        flux, normal and position textures."""
        self.add(rsms, grid, scale, max_area)
        self.resolve(grid, scale, out, acc)

    def add(self, rsms, grid: Grid, scale: float, max_area: float = math.inf):
        """The VPLs into the sums; other sources may add theirs before resolve()."""
        values = {
            **grid_uniforms(grid),
            "fixed_scale": scale,
            "max_area": min(max_area, 3e38),
        }
        set_uniforms(self.inject, values)
        b = BINDINGS
        self.sums.bind_to_storage_buffer(b["sums"])
        for rsm in rsms:
            rsm.flux.use(b["rsm_flux"]), rsm.normal.use(b["rsm_normal"])
            rsm.position.use(b["rsm_position"])
            w, h = rsm.flux.size
            self.inject.run(math.ceil(w / 8), math.ceil(h / 8), 1)
        self.ctx.memory_barrier()

    def resolve(self, grid: Grid, scale: float, out: LightVolume, acc: LightVolume):
        """The sums into `out` and `acc`; the sums are zeroed for the next frame."""
        set_uniforms(self.resolver, {**grid_uniforms(grid), "fixed_scale": scale})
        self.sums.bind_to_storage_buffer(BINDINGS["sums"])
        out.bind(BINDINGS["injected"])
        acc.bind(BINDINGS["accumulated"])
        self.resolver.run(math.ceil(self.n / 8), math.ceil(self.n / 8), self.n)
        self.ctx.memory_barrier()

    def release(self):
        self.sums.release()
