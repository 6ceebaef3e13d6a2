"""Light propagation: K iterations ping-ponging between two volumes, summed into a third."""

from __future__ import annotations

import math

import moderngl

from ...grid import Grid
from ...settings import MAX_CASCADES
from ..bindings import Bindings
from ..programs import Programs, set_uniforms
from ..volume import LightVolume, cascade_uniforms
from .geometry import DEFINES as GEOMETRY_DEFINES
from .inject import grid_uniforms

# Buffers named for propagate.glsl's blocks: first and spare the ping-pong pair.
BINDINGS = Bindings(
    textures={
        "geometry": 0,
        "geometry_albedo": 1,
        "lpv_r": 2,
        "lpv_g": 3,
        "lpv_b": 4,
        "far_r": 5,
        "far_g": 6,
        "far_b": 7,
    },
    buffers={
        "first": 0,
        "spare": 1,
        "accumulated": 2,
        "faces": 3,
        "far": 4,
        "reflected": 5,
        "first_step": 6,
        "early": 7,
    },
)


class PropagatePass:
    def __init__(self, ctx: moderngl.Context, programs: Programs):
        self.ctx = ctx
        self.programs = programs
        self._scratch: dict[int, tuple[LightVolume, LightVolume]] = {}

    def _volumes(self, n: int) -> tuple[LightVolume, LightVolume]:
        """(the first step's light s, the glossy march's snapshot) for n^3 grids; those of
        another grid size are released (a renderer whose grid changes keeps one pair)."""
        if n not in self._scratch:
            self.release()
            self._scratch[n] = (LightVolume(self.ctx, n), LightVolume(self.ctx, n))
        return self._scratch[n]

    @property
    def nbytes(self) -> int:
        return sum(v.nbytes for pair in self._scratch.values() for v in pair)

    def run(
        self,
        grid: Grid,
        iterations: int,
        first: LightVolume,
        spare: LightVolume,
        acc: LightVolume,
        geometry: moderngl.Texture | None = None,
        albedo: moderngl.Texture | None = None,
        inflow=None,
        snapshot=None,
        faces: moderngl.Buffer | None = None,
        far: tuple[LightVolume, int] | None = None,
        bounces: int = 1,
        reflected: LightVolume | None = None,
        keep: tuple | None = None,
        kernel: str = "beam",
    ) -> LightVolume:
        """Propagate the injected light in `first` (which the first step reads as its VPLs'
        lobes: propagate.glsl FIRST) `iterations` times and add the propagated light, the
        light of every path of 1 to `iterations` steps (reference.propagate), to `acc`,
        which holds the injected light; with a geometry volume (its occluder texture
        `geometry`, GeometryPass.occluders, and the blocking of every face, `faces`,
        FaceBlocking.buffer), through its occluders. With `inflow` = (textures, fars, grids,
        parent): in the first iteration, light enters from the parent cascade grids[parent],
        its light of its first far_from(near_steps) steps (its layer of `textures` less that
        of `fars`). With `far` = (volume, k): volume is cleared and gets the light beyond
        the first k steps (acc after all steps less acc after k). With `snapshot` =
        (k, call): call(volume) with a volume that holds acc after the first k steps of the
        last bounce (0: its injected light alone), for the glossy lookup's earlier
        accumulation. With `keep` = (first, last), inclusive cell indices
        (Grid.cells_around), only those cells get light (reference.propagate_step `keep`).

        `bounces` B > 1 (with the albedo volume `albedo` and a spare volume `reflected`):
        what the occluders reflect of bounce b's light goes to `reflected` (and to `acc`,
        as injection adds the VPLs' light), and bounce b + 1 then propagates that
        `iterations` times (read as lobes, as injected light is; no inflow: the parent's
        light entered with the first bounce, all of its bounces). Each bounce's reflected
        light so propagates as far as the first's, and bounce B reflects nothing: exactly B
        bounces (reference.propagate `bounces`). `kernel` "paper" re-emits each face's flux
        as a cosine lobe about the face's normal instead of a beam (Settings.kernel).

        Returns the volume holding the last bounce's propagated light (first or spare) as
        the next step would send it on (reference.as_sent)."""
        if bounces > 1 and (albedo is None or reflected is None or faces is None):
            raise ValueError(
                "bounces > 1 need the geometry, its albedo volume and a volume for the "
                "reflected light"
            )
        if far is not None:
            far[0].buffer.clear()
        last = first
        for bounce in range(bounces):
            final = bounce == bounces - 1
            if bounce > 0:
                self.ctx.copy_buffer(first.buffer, reflected.buffer)
            if not final:
                reflected.buffer.clear()
            last = self._bounce(
                grid,
                iterations,
                first,
                spare,
                acc,
                geometry,
                None if final else albedo,
                inflow if bounce == 0 else None,
                snapshot if final else None,
                faces,
                far,
                None if final else reflected,
                keep,
                kernel,
            )
        return last

    def _bounce(
        self,
        grid,
        iterations,
        first,
        spare,
        acc,
        geometry,
        albedo,
        inflow,
        snapshot,
        faces,
        far,
        reflected,
        keep,
        kernel,
    ) -> LightVolume:
        """The `iterations` steps of one bounce (run's arguments; with `albedo` and
        `reflected`, adding what they reflect to `reflected`)."""
        first_step, early = self._volumes(grid.n)
        reflect = (
            faces is not None
            and geometry is not None
            and albedo is not None
            and reflected is not None
        )
        features = {
            "OCCLUSION": int(faces is not None),
            "FAR": int(far is not None),
            "PAPER_KERNEL": int(kernel == "paper"),
            **GEOMETRY_DEFINES,
        }

        # A variant per feature set, so that what is off costs nothing; of each, one that
        # reads `first` and writes `spare` (even iterations) and one the other way (odd ones).
        # Iteration k (from 0) gathers z_(k+1); the first reflects the injected light, the
        # last z_(K-1) (propagate.glsl REFLECTION).
        def variant(k):
            defines = {
                **features,
                "SOURCE": k % 2,
                "FIRST": int(k == 0),
                "INFLOW": int(k == 0 and inflow is not None),
                "REFLECTION": int(reflect and k in (0, iterations - 1)),
                "EARLY": int(snapshot is not None and snapshot[0] == k + 1 < iterations),
            }
            if defines["INFLOW"]:
                defines["MAX_CASCADES"] = MAX_CASCADES
            return self.programs.compute("propagate.glsl", defines, BINDINGS)

        # far_acc gets the light beyond the first k steps: z_K - z_k (far_mode 1 at
        # iteration k - 1, 2 at the last; nothing where k >= iterations).
        far_steps = far[1] if far is not None else iterations
        far_start = far_steps - 1 if 0 < far_steps < iterations else None
        steps = [variant(k) for k in range(iterations)]
        for program in set(steps):
            set_uniforms(
                program,
                {
                    **grid_uniforms(grid),
                    "keep_first": keep[0] if keep else (0, 0, 0),
                    "keep_last": keep[1] if keep else (grid.n - 1,) * 3,
                },
            )
        b = BINDINGS
        if inflow is not None and steps:
            textures, fars, grids, parent = inflow
            set_uniforms(
                steps[0],
                {
                    **cascade_uniforms(grids),
                    "parent": parent,
                },
            )
            textures.use(b.rgb("lpv"))
            fars.use(b.rgb("far"))
        if faces is not None:
            faces.bind_to_storage_buffer(b["faces"])
        if geometry is not None:
            geometry.use(b["geometry"])
        if albedo is not None:
            albedo.use(b["geometry_albedo"])
        first.bind(b["first"])
        spare.bind(b["spare"])
        acc.bind(b["accumulated"])
        if far is not None:
            far[0].bind(b["far"])
        if reflected is not None:
            reflected.bind(b["reflected"])
        first_step.bind(b["first_step"])
        early.bind(b["early"])
        groups = (math.ceil(grid.n / 8), math.ceil(grid.n / 8), grid.n)  # 8 x 8 x 1 cells each
        barrier = self.ctx.memory_barrier
        if snapshot is not None and snapshot[0] <= 0 < iterations:  # (else once, below)
            snapshot[1](acc)
        for k, program in enumerate(steps):  # none for 0 iterations
            last = k == iterations - 1
            # Uniforms that change from step to step (set_uniforms skips unchanged ones).
            set_uniforms(
                program,
                {
                    "last_step": int(last),
                    "far_mode": 1
                    if k == far_start
                    else (2 if last and far_steps < iterations else 0),
                },
            )
            program.run(*groups)
            barrier()
            if snapshot is not None and snapshot[0] == k + 1 < iterations:
                snapshot[1](early)
        if snapshot is not None and snapshot[0] >= iterations:
            snapshot[1](acc)
        # Iteration k writes spare when k is even: the last one, k = iterations - 1, tells.
        return first if iterations % 2 == 0 else spare

    def release(self):
        for pair in self._scratch.values():
            for v in pair:
                v.release()
        self._scratch.clear()
