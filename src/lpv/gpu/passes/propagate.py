"""Light propagation: K iterations ping-ponging between two volumes, summed into a third."""
from __future__ import annotations

import math

import moderngl

from ...grid import Grid
from ..programs import Programs, set_uniforms
from ..volume import LightVolume
from .inject import grid_uniforms
from .transfer import MAX_CASCADES, cascade_uniforms


class PropagatePass:
    def __init__(self, ctx: moderngl.Context, programs: Programs):
        self.ctx = ctx
        self.programs = programs

    def run(self, grid: Grid, iterations: int, first: LightVolume, spare: LightVolume,
            acc: LightVolume, geometry: moderngl.Texture | None = None,
            albedo: moderngl.Texture | None = None, inflow=None, snapshot=None) -> LightVolume:
        """Propagate from `first` (the injected light) `iterations` times, each from the
        previous result, adding each result to `acc`; with a geometry-volume texture, through
        its occluders, and with its albedo volume too, reflecting what they block. With
        `inflow` = (textures, grids, parent): in the first iteration, light enters from
        the parent cascade grids[parent] (its layer of `textures`). With `snapshot` =
        (k, call): call(acc) once `acc` holds the sum of the first k iterations (0: the
        injected light alone), for the glossy lookup's earlier accumulation. Returns the
        volume holding the last iteration (first or spare)."""
        # A variant per feature set, so that what is off costs nothing.
        features = {"OCCLUSION": int(geometry is not None),
                    "REFLECTION": int(geometry is not None and albedo is not None)}
        regular = first_step = self.programs.compute("propagate.glsl", {**features, "INFLOW": 0})
        if inflow is not None:
            textures, grids, parent = inflow
            first_step = self.programs.compute(
                "propagate.glsl", {**features, "INFLOW": 1, "MAX_CASCADES": MAX_CASCADES})
            set_uniforms(first_step, {**cascade_uniforms(grids), "parent": parent,
                                      "lpv_r": 2, "lpv_g": 3, "lpv_b": 4})
            textures.use(2)
        for program in {regular, first_step}:
            set_uniforms(program, {**grid_uniforms(grid), "geometry": 0, "geometry_albedo": 1})
        if geometry is not None:
            geometry.use(0)
        if albedo is not None:
            albedo.use(1)
        acc.bind(2)  # bindings as in the GLSL
        groups = (math.ceil(grid.n / 8), math.ceil(grid.n / 8), grid.n)  # 8 x 8 x 1 cells each
        src, dst = first, spare
        for k in range(iterations):
            if snapshot is not None and snapshot[0] == k:
                snapshot[1](acc)
            src.bind(0)
            dst.bind(1)
            (first_step if k == 0 else regular).run(*groups)
            self.ctx.memory_barrier()
            src, dst = dst, src
        if snapshot is not None and snapshot[0] >= iterations:
            snapshot[1](acc)
        return src
