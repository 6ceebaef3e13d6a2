"""The geometry volume: how much of each cell the scene's surfaces cover (their 2-band
blocking potential is half of it in every direction, see geometry_inject.glsl) and their
mean albedo, from the RSM surfels and the camera's G-buffer surfels, rebuilt every frame."""
from __future__ import annotations

import math

import moderngl
import numpy as np

from ...grid import Grid
from ..programs import Programs, set_uniforms
from .inject import grid_uniforms

# Fixed-point units per unit of coverage; per-surfel values are at most 1 and a cell's sum
# stays far below 2^31 / FIXED_SCALE = 2048 full cells' worth.
FIXED_SCALE = float(2 ** 20)
# Surfels per source are thinned to about this many, each standing for the area of the
# texels it skips: a 256^2 RSM gives every 2nd texel per axis, a 640x360 G-buffer every
# 4th pixel; still several surfels per geometry cell on a surface (cells are much larger).
MAX_SURFELS = 128 * 128


def surfel_stride(width: int, height: int) -> int:
    return max(1, math.ceil(math.sqrt(width * height / MAX_SURFELS)))


class GeometryPass:
    def __init__(self, ctx: moderngl.Context, programs: Programs, n: int):
        self.ctx = ctx
        self.n = n
        m = n + 1  # cells centred on the light volume's n + 1 corners per side
        # Per source and cell: coverage, coverage * albedo (3); as in geometry_sums.glsl.
        self.sums = ctx.buffer(np.zeros(2 * 4 * m ** 3, np.int32).tobytes())
        self.coverage = ctx.texture3d((m, m, m), 1, dtype="f4")
        self.albedo = ctx.texture3d((m, m, m), 4, dtype="f4")
        for tex in (self.coverage, self.albedo):
            tex.filter = (moderngl.LINEAR, moderngl.LINEAR)
            tex.repeat_x = tex.repeat_y = tex.repeat_z = False
        self.programs = programs
        self.resolve = programs.compute("geometry_resolve.glsl")

    @property
    def nbytes(self) -> dict:
        m3 = (self.n + 1) ** 3
        return {"coverage": 4 * m3, "albedo": 16 * m3, "sums": self.sums.size}

    def read(self) -> tuple[np.ndarray, np.ndarray]:
        """Coverage (n+1, n+1, n+1) and albedo volume (n+1, n+1, n+1, 4), float32 [x, y, z]."""
        m = self.n + 1
        coverage = np.frombuffer(self.coverage.read(), np.float32).reshape(m, m, m)
        albedo = np.frombuffer(self.albedo.read(), np.float32).reshape(m, m, m, 4)
        return coverage.transpose(2, 1, 0), albedo.transpose(2, 1, 0, 3)

    def run(self, grid: Grid, rsm_surfels, camera_surfels, albedo: bool = True,
            max_area: float = math.inf):
        """Each surfel argument: a list of (position, normal, albedo) textures (normal.w =
        area); surfels larger than `max_area` [m^2] are left out. Without `albedo` (no
        reflections) the albedo volume stays zero, and costs no atomics."""
        inject = self.programs.compute("geometry_inject.glsl", {"ALBEDO": int(albedo)})
        values = {**grid_uniforms(grid), "fixed_scale": FIXED_SCALE, "max_area": min(max_area, 3e38),
                  "surfel_position": 0, "surfel_normal": 1, "surfel_albedo": 2}
        set_uniforms(inject, values)
        self.sums.bind_to_storage_buffer(0)  # bindings as in the GLSL
        for source, surfels in enumerate((rsm_surfels, camera_surfels)):
            set_uniforms(inject, {"source": source})
            for position, normal, surface_albedo in surfels:
                position.use(0), normal.use(1), surface_albedo.use(2)
                w, h = position.size
                stride = surfel_stride(w, h)
                set_uniforms(inject, {"stride": stride})
                inject.run(math.ceil(w / stride / 8), math.ceil(h / stride / 8), 1)
        self.ctx.memory_barrier()
        set_uniforms(self.resolve, values)
        self.coverage.bind_to_image(0, read=False, write=True)  # units as in the GLSL
        self.albedo.bind_to_image(1, read=False, write=True)
        m = self.n + 1
        self.resolve.run(math.ceil(m / 8), math.ceil(m / 8), m)
        self.ctx.memory_barrier()

    def release(self):
        for obj in (self.sums, self.coverage, self.albedo):
            obj.release()
