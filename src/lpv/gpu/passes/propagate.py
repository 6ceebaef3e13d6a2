"""Light propagation: K iterations ping-ponging between two volumes, summed into a third."""
from __future__ import annotations

import math

import moderngl

from ...grid import Grid
from ...settings import MAX_CASCADES
from ..programs import Programs, set_uniforms
from ..volume import LightVolume, cascade_uniforms
from .geometry import DEFINES as GEOMETRY_DEFINES
from .inject import grid_uniforms


class PropagatePass:
    def __init__(self, ctx: moderngl.Context, programs: Programs):
        self.ctx = ctx
        self.programs = programs

    def run(self, grid: Grid, iterations: int, first: LightVolume, spare: LightVolume,
            acc: LightVolume, geometry: moderngl.Texture | None = None,
            albedo: moderngl.Texture | None = None, inflow=None, snapshot=None,
            faces: moderngl.Buffer | None = None, far: tuple[LightVolume, int] | None = None
            ) -> LightVolume:
        """Propagate from `first` (the injected light, which the first step reads as its
        VPLs' lobes: propagate.glsl FIRST) `iterations` times, each from the previous
        result, adding each result to `acc`; with a geometry volume (its occluder
        texture `geometry`, GeometryPass.occluders, and the blocking of every face, `faces`,
        FaceBlocking.buffer), through its occluders, and with its albedo volume too,
        reflecting what they block. With `inflow` = (textures, fars, grids, parent): in the
        first iteration, light enters from the parent cascade grids[parent], its light of
        its first far_from(near_steps) steps (its layer of `textures` less that of `fars`).
        With `far` = (volume, k): volume is cleared and sums iterations k + 1 onwards (the
        cascade's light beyond its first k steps). With `snapshot` = (k, call): call(acc)
        once `acc` holds the sum of the first k iterations (0: the injected light alone),
        for the glossy lookup's earlier accumulation. Returns the volume holding the last
        iteration (first or spare) as the next step would send it on (reference.as_sent;
        `acc` gets each iteration as it is)."""
        # A variant per feature set, so that what is off costs nothing; of each, one that
        # reads binding 0 and writes 1 (even steps) and one the other way (odd steps).
        features = {"OCCLUSION": int(faces is not None),
                    "REFLECTION": int(faces is not None and geometry is not None
                                      and albedo is not None),
                    **GEOMETRY_DEFINES}
        def variant(**defines):
            return self.programs.compute("propagate.glsl", {**features, "INFLOW": 0, "FIRST": 0,
                                                            "FAR": 0, **defines})

        # Iteration k (from 0) is step k + 1; with `far`, iterations far[1] on also sum it
        # (the FAR variants are compiled only where some iteration needs them). The first
        # reads the injected volume as its VPLs' lobes (FIRST).
        first_far = far[1] if far is not None else iterations
        regular = [variant(SOURCE=0), variant(SOURCE=1)]  # iteration k takes [k % 2]
        regular_far = ([variant(SOURCE=0, FAR=1), variant(SOURCE=1, FAR=1)]
                       if first_far < iterations else None)
        first_step = variant(FIRST=1, SOURCE=0, FAR=int(first_far == 0))
        if inflow is not None:
            textures, fars, grids, parent = inflow
            first_step = variant(INFLOW=1, FIRST=1, SOURCE=0, MAX_CASCADES=MAX_CASCADES,
                                 FAR=int(first_far == 0))
            set_uniforms(first_step, {**cascade_uniforms(grids), "parent": parent,
                                      "lpv_r": 2, "lpv_g": 3, "lpv_b": 4,
                                      "far_r": 5, "far_g": 6, "far_b": 7})
            textures.use(2)
            fars.use(5)
        steps = [first_step] + [(regular_far if k >= first_far else regular)[k % 2]
                                for k in range(1, iterations)]
        for program in set(steps):
            set_uniforms(program, {**grid_uniforms(grid), "geometry": 0, "geometry_albedo": 1})
        if faces is not None:
            faces.bind_to_storage_buffer(3)  # bindings as in the GLSL
        if geometry is not None:
            geometry.use(0)
        if albedo is not None:
            albedo.use(1)
        first.bind(0)  # bindings as in the GLSL
        spare.bind(1)
        acc.bind(2)
        if far is not None:
            far[0].buffer.clear()
            far[0].bind(4)
        groups = (math.ceil(grid.n / 8), math.ceil(grid.n / 8), grid.n)  # 8 x 8 x 1 cells each
        barrier = self.ctx.memory_barrier
        for k, program in enumerate(steps[:iterations]):  # none for 0 iterations
            if snapshot is not None and snapshot[0] == k:
                snapshot[1](acc)
            program.run(*groups)
            barrier()
        if snapshot is not None and snapshot[0] >= iterations:
            snapshot[1](acc)
        # Step k writes spare when k is even: the last one, k = iterations - 1, tells.
        return first if iterations % 2 == 0 else spare
