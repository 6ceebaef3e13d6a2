"""Light propagation: K iterations ping-ponging between two volumes, summed into a third."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace

import moderngl

from ...grid import Grid
from ...settings import MAX_CASCADES
from ..bindings import Bindings
from ..programs import Programs, set_uniforms
from ..volume import LightVolume, VolumeTextures, cascade_uniforms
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


@dataclass(frozen=True)
class Volumes:
    """The working volumes: `first` holds the injected light (the first step reads it as
    lobes), `spare` its ping-pong partner, `acc` the sum, which starts as the injected light."""

    first: LightVolume
    spare: LightVolume
    acc: LightVolume


@dataclass(frozen=True)
class Reflection:
    """`bounces` > 1: what the occluders reflect (their albedo volume, GeometryPass.albedo)
    is summed in `volume` and propagated as the next bounce."""

    bounces: int
    albedo: moderngl.Texture
    volume: LightVolume


@dataclass(frozen=True)
class Occlusion:
    """A geometry volume: its occluder texture (GeometryPass.occluders) and the blocking of
    every face (FaceBlocking.buffer), with `reflection` for more than one bounce."""

    occluders: moderngl.Texture
    faces: moderngl.Buffer
    reflection: Reflection | None = None


@dataclass(frozen=True)
class Inflow:
    """A nested cascade's inflow: the parent cascade grids[parent]'s light of its first
    far.after steps, its layer of `textures` less that of `fars` (lpv/cascades.py)."""

    textures: VolumeTextures
    fars: VolumeTextures
    grids: list
    parent: int


@dataclass(frozen=True)
class FarSplit:
    """`volume` gets the light beyond the first `after` steps (acc after all steps less acc
    after `after`)."""

    volume: LightVolume
    after: int


@dataclass(frozen=True)
class Snapshot:
    """take(volume) is called with a volume that holds acc after the first `after` steps of
    the last bounce (0: its injected light alone), for the glossy lookup's earlier
    accumulation."""

    after: int
    take: Callable[[LightVolume], None]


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
        volumes: Volumes,
        occlusion: Occlusion | None = None,
        inflow: Inflow | None = None,
        snapshot: Snapshot | None = None,
        far: FarSplit | None = None,
        keep: tuple | None = None,
        kernel: str = "beam",
    ) -> LightVolume:
        """Propagate the injected light in volumes.first (which the first step reads as its
        VPLs' lobes: propagate.glsl FIRST) `iterations` times and add the propagated light,
        the light of every path of 1 to `iterations` steps (reference.propagate), to
        volumes.acc, which holds the injected light; with `occlusion`, through its occluders.
        With `inflow`, light enters from the parent cascade in the first iteration. With
        `far`, far.volume is cleared and gets the light beyond the first far.after steps.
        With `snapshot`, snapshot.take(volume) gets acc after the first snapshot.after steps
        of the last bounce. With `keep` = (first, last), inclusive cell indices
        (Grid.cells_around), only those cells get light (reference.propagate_step `keep`).

        With occlusion.reflection (bounces B > 1): what the occluders reflect of bounce b's
        light goes to reflection.volume (and to acc, as injection adds the VPLs' light), and
        bounce b + 1 then propagates that `iterations` times (read as lobes, as injected
        light is; no inflow: the parent's light entered with the first bounce, all of its
        bounces). Each bounce's reflected light so propagates as far as the first's, and
        bounce B reflects nothing: exactly B bounces (reference.propagate `bounces`).
        `kernel` "paper" re-emits each face's flux as a cosine lobe about the face's normal
        instead of a beam (Settings.kernel).

        Returns the volume holding the last bounce's propagated light (first or spare) as
        the next step would send it on (reference.as_sent)."""
        reflection = occlusion.reflection if occlusion is not None else None
        bounces = reflection.bounces if reflection is not None else 1
        if far is not None:
            far.volume.buffer.clear()
        last = volumes.first
        for bounce in range(bounces):
            final = bounce == bounces - 1
            if bounce > 0:
                self.ctx.copy_buffer(volumes.first.buffer, reflection.volume.buffer)
            if not final:
                reflection.volume.buffer.clear()
            last = self._bounce(
                grid,
                iterations,
                volumes,
                replace(occlusion, reflection=None) if final and occlusion else occlusion,
                inflow if bounce == 0 else None,
                snapshot if final else None,
                far,
                keep,
                kernel,
            )
        return last

    def _bounce(
        self,
        grid: Grid,
        iterations: int,
        volumes: Volumes,
        occlusion: Occlusion | None,
        inflow: Inflow | None,
        snapshot: Snapshot | None,
        far: FarSplit | None,
        keep: tuple | None,
        kernel: str,
    ) -> LightVolume:
        """The `iterations` steps of one bounce (run's arguments; with occlusion.reflection,
        adding what the occluders reflect to reflection.volume)."""
        first_step, early = self._volumes(grid.n)
        reflection = occlusion.reflection if occlusion is not None else None
        reflect = reflection is not None
        features = {
            "OCCLUSION": int(occlusion is not None),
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
                "EARLY": int(snapshot is not None and snapshot.after == k + 1 < iterations),
            }
            if defines["INFLOW"]:
                defines["MAX_CASCADES"] = MAX_CASCADES
            return self.programs.compute("propagate.glsl", defines, BINDINGS)

        # far_acc gets the light beyond the first k steps: z_K - z_k (far_mode 1 at
        # iteration k - 1, 2 at the last; nothing where k >= iterations).
        far_steps = far.after if far is not None else iterations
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
            set_uniforms(
                steps[0],
                {
                    **cascade_uniforms(inflow.grids),
                    "parent": inflow.parent,
                },
            )
            inflow.textures.use(b.rgb("lpv"))
            inflow.fars.use(b.rgb("far"))
        if occlusion is not None:
            occlusion.faces.bind_to_storage_buffer(b["faces"])
            occlusion.occluders.use(b["geometry"])
        if reflection is not None:
            reflection.albedo.use(b["geometry_albedo"])
            reflection.volume.bind(b["reflected"])
        volumes.first.bind(b["first"])
        volumes.spare.bind(b["spare"])
        volumes.acc.bind(b["accumulated"])
        if far is not None:
            far.volume.bind(b["far"])
        first_step.bind(b["first_step"])
        early.bind(b["early"])
        groups = (math.ceil(grid.n / 8), math.ceil(grid.n / 8), grid.n)  # 8 x 8 x 1 cells each
        barrier = self.ctx.memory_barrier
        if snapshot is not None and snapshot.after <= 0 < iterations:  # (else once, below)
            snapshot.take(volumes.acc)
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
            if snapshot is not None and snapshot.after == k + 1 < iterations:
                snapshot.take(early)
        if snapshot is not None and snapshot.after >= iterations:
            snapshot.take(volumes.acc)
        # Iteration k writes spare when k is even: the last one, k = iterations - 1, tells.
        return volumes.first if iterations % 2 == 0 else volumes.spare

    def release(self):
        for pair in self._scratch.values():
            for v in pair:
                v.release()
        self._scratch.clear()
