"""The gathered light volume (--gi gathered): the VPL maps become a tree of records
(gather_records.glsl), and every cell of every cascade gathers from it (gather_volume.glsl).
The numpy oracle is reference/gather.py; docs/gathered_volume.md derives the method."""

from __future__ import annotations

import math
from dataclasses import dataclass

import moderngl
import numpy as np

from ...grid import Grid
from ...reference import gather as oracle
from ...reference import lookup
from ...settings import MAX_CASCADES
from ..bindings import Bindings
from ..programs import Programs, set_uniforms
from ..volume import LightVolume, cascade_uniforms
from .geometry import DEFINES as GEOMETRY_DEFINES
from .inject import grid_uniforms
from .shade import GLOSSY_CELLS

RECORD_BYTES = 3 * 16  # (centroid, mean texel area), (normal, radius), (flux, 0)
DEFINES = {
    "LEAF": oracle.LEAF,
    "FAN": oracle.FAN,
    "LEVELS": oracle.LEVELS,
    "K_CELL": oracle.K_CELL,
    "OPEN_FROM": oracle.OPEN_FROM,
    "OPEN_TO": oracle.OPEN_TO,
    "VIS_SAMPLES": oracle.VIS_SAMPLES,
    "VIS_MARGIN": oracle.VIS_MARGIN,
    "VIS_REACH": oracle.VIS_REACH,
    "VIS_END": oracle.VIS_END,
    "VIS_SPLIT": oracle.VIS_SPLIT,
    "VIS_LIFT": oracle.VIS_LIFT,
}
# gather_records.glsl builds a level of `records` from the one below (or from the maps);
# gather_marks.glsl marks cells; gather_planes.glsl finds the geometry volumes' occupied
# planes; gather_volume.glsl gathers from the levels top to leaves.
BINDINGS = Bindings(
    textures={
        "map_flux": 0,
        "map_normal": 1,
        "map_position": 2,
        "g_position": 3,
        "g_normal": 4,
        "occluders": 5,
        "coarse_occluders": 6,
    },
    buffers={
        "records": 0,
        "volume": 5,
        "marks": 6,
        "total": 7,
        "cells": 8,
        "planes": 9,
        "coarse_planes": 10,
    },
)
GATHER_GROUP = 64  # listed cells per workgroup of the sparse gather
# gather_emitters.glsl: the next bounce's emitter map from the bounce before (EmitterMap).
EMITTER_BINDINGS = Bindings(
    textures={"occluders": 0, "geometry_albedo": 1, "camera_occluders": 2, "camera_albedo": 3},
    images={"map_flux": 0, "map_normal": 1, "map_position": 2},
    buffers={"light": 0, "cells": 1},
)
# gather_occluder_marks.glsl
OCCLUDER_MARK_BINDINGS = Bindings(textures={"geometry_albedo": 0}, buffers={"marks": 0})


@dataclass(frozen=True)
class Occluders:
    """The geometry volume textures (GeometryPass.occluders) of the cascade that gathers,
    `own`, and of the coarsest, `coarse`, placed at `coarse_grid`."""

    own: moderngl.Texture
    coarse: moderngl.Texture
    coarse_grid: Grid

    @property
    def one(self) -> bool:
        """The cascade that gathers is the coarsest: one texture for both."""
        return self.own is self.coarse


class GatheredVolumePass:
    def __init__(self, ctx: moderngl.Context, programs: Programs):
        self.ctx = ctx
        self.leaves_program = programs.compute(
            "gather_records.glsl", {**DEFINES, "LEAVES": 1}, BINDINGS
        )
        self.join_program = programs.compute(
            "gather_records.glsl", {**DEFINES, "LEAVES": 0}, BINDINGS
        )
        self.programs = programs
        self.records: moderngl.Buffer | None = None  # every level, top first
        self.top_count = 0
        self.marks: moderngl.Buffer | None = None  # a uint per cell and cascade, or None
        self.cells: moderngl.Buffer | None = None  # gather_cells.glsl's list of one cascade
        self.planes: list[moderngl.Buffer] = []  # the occupied planes of own, coarse

    @property
    def nbytes(self) -> int:
        made = self.planes + [self.records, self.marks, self.cells]
        return sum(b.size for b in made if b is not None)

    def level_firsts(self) -> list[int]:
        """The first record of every level in `records`, top first."""
        per_top = [oracle.FAN ** (2 * k) for k in range(oracle.LEVELS)]
        return [self.top_count * sum(per_top[:k]) for k in range(oracle.LEVELS)]

    def _reserve(self, top: int) -> None:
        size = max(top, 1) * sum(oracle.FAN ** (2 * k) for k in range(oracle.LEVELS))
        if self.records is not None and self.records.size >= size * RECORD_BYTES:
            return
        if self.records is not None:
            self.records.release()
        self.records = self.ctx.buffer(reserve=size * RECORD_BYTES)

    def build(self, maps) -> None:
        """The record tree of `maps`, objects with flux, normal and position textures (RSMs,
        lamp-lit camera patches), each a subtree of whole top records."""
        shapes = [oracle.level_shapes(*m.flux.size) for m in maps]
        tops = [s[0][0] * s[0][1] for s in shapes]
        self.top_count = sum(tops)
        self._reserve(self.top_count)
        firsts = self.level_firsts()
        b = BINDINGS
        self.records.bind_to_storage_buffer(b["records"])
        first = 0
        for m, shape, count in zip(maps, shapes, tops):
            m.flux.use(b["map_flux"]), m.normal.use(b["map_normal"])
            m.position.use(b["map_position"])
            cols, rows = shape[-1]
            set_uniforms(
                self.leaves_program,
                {
                    "map_width": m.flux.size[0],
                    "map_height": m.flux.size[1],
                    "leaf_columns": cols,
                    "top_columns": shape[0][0],
                    "first": firsts[-1] + first * oracle.FAN ** (2 * (oracle.LEVELS - 1)),
                    "count": cols * rows,
                },
            )
            self.leaves_program.run(math.ceil(cols * rows / 64))
            first += count
        self.ctx.memory_barrier()
        for depth in range(oracle.LEVELS - 2, -1, -1):  # each level from the one below
            count = self.top_count * oracle.FAN ** (2 * depth)
            set_uniforms(
                self.join_program,
                {"first": firsts[depth], "below": firsts[depth + 1], "count": count},
            )
            self.join_program.run(max(1, math.ceil(count / 64)))
            self.ctx.memory_barrier()

    def mark(self, gbuffer, grids: list[Grid], lookup_offset: float, eye=None) -> None:
        """Mark the cells of `grids` that the shade pass reads for the G-buffer's pixels
        (gather_marks.glsl), with the camera's position `eye` also those the glossy march
        reads; gather(layer=c) then gathers only those of cascade c."""
        size = 4 * grids[0].n ** 3 * len(grids)
        if self.marks is None or self.marks.size != size:
            if self.marks is not None:
                self.marks.release()
            self.marks = self.ctx.buffer(reserve=size)
        self.marks.clear()
        self.marks.bind_to_storage_buffer(BINDINGS["marks"])
        gbuffer.position.use(BINDINGS["g_position"]), gbuffer.normal.use(BINDINGS["g_normal"])
        program = self.programs.compute(
            "gather_marks.glsl",
            {
                "MAX_CASCADES": MAX_CASCADES,
                "AHEAD": lookup.AHEAD,
                **({} if eye is None else {"GLOSSY_CELLS": GLOSSY_CELLS}),
            },
            BINDINGS,
        )
        if eye is not None:
            set_uniforms(program, {"eye": eye})
        set_uniforms(
            program,
            {
                **grid_uniforms(grids[0]),
                **cascade_uniforms(grids),
                "lookup_offset": lookup_offset,
            },
        )
        w, h = gbuffer.position.size
        program.run(math.ceil(w / 8), math.ceil(h / 8))
        self.ctx.memory_barrier()

    def mark_occluders(self, geometry_albedo, grid: Grid, layer: int) -> None:
        """Also mark, in cascade `layer` (of `grid`), the cells whose light EmitterMap.run
        reads for the geometry volume whose albedo texture is `geometry_albedo`
        (gather_occluder_marks.glsl); after mark()."""
        b = OCCLUDER_MARK_BINDINGS
        program = self.programs.compute("gather_occluder_marks.glsl", None, b)
        set_uniforms(program, {**grid_uniforms(grid), "layer": layer})
        geometry_albedo.use(b["geometry_albedo"])
        self.marks.bind_to_storage_buffer(b["marks"])
        groups = math.ceil((grid.n + 1) / 4)
        program.run(groups, groups, groups)
        self.ctx.memory_barrier()

    def gather(
        self,
        grid: Grid,
        out: LightVolume,
        layer: int | None = None,
        occluders: Occluders | None = None,
        total: LightVolume | None = None,
        marks: moderngl.Buffer | None = None,
        surfaces: bool = True,
    ) -> None:
        """The cells of `grid` gather from the tree built last, into `out`: every cell, or
        with `layer` those that mark() marked in that cascade (the others get none). With
        `occluders`, through the geometry volumes of this cascade and of the coarsest. With
        `total` (as many bands as `out`), also adds the light to it; `marks`: another
        pass's mark() (default: this pass's); `surfaces`: False for a tree of emitter cells
        (oracle.gather's)."""
        planes = oracle.VIS_PLANES and surfaces
        b = BINDINGS
        self.records.bind_to_storage_buffer(b["records"])
        out.bind(b["volume"])
        if total is not None:
            total.bind(b["total"])
        program = self.programs.compute(
            "gather_volume.glsl",
            {
                **DEFINES,
                **GEOMETRY_DEFINES,
                "SPARSE": int(layer is not None),
                "GATHER_GROUP": GATHER_GROUP,
                "VISIBILITY": int(occluders is not None),
                "ONE_VOLUME": int(occluders is not None and occluders.one),
                # read at each gather, not at import (tests and benchmarks switch them)
                "VIS_PLANES": int(planes),
                "MIDDLE_SAMPLES": oracle.MIDDLE_SAMPLES if surfaces else 0,
                "SH_BANDS": out.bands,
                "ACCUMULATE": int(total is not None),
            },
            BINDINGS,
        )
        if layer is not None:
            self._list(marks or self.marks, grid, layer)
            out.buffer.clear()  # the cells not listed hold no light
        if occluders is not None:
            if planes:
                self._find_planes(grid.n, occluders)
            occluders.own.use(b["occluders"]), occluders.coarse.use(b["coarse_occluders"])
            set_uniforms(
                program,
                {
                    "coarse_origin": occluders.coarse_grid.origin,
                    "coarse_cell": occluders.coarse_grid.cell_size,
                },
            )
        firsts = np.array(self.level_firsts(), np.int32).tobytes()
        set_uniforms(
            program, {**grid_uniforms(grid), "top_count": self.top_count, "level_first": firsts}
        )
        if layer is not None:
            self.cells.bind_to_storage_buffer(b["cells"])
            program.run_indirect(self.cells)
        else:
            groups = math.ceil(grid.n / 4)
            program.run(groups, groups, groups)
        self.ctx.memory_barrier()

    def _list(self, marks: moderngl.Buffer, grid: Grid, layer: int) -> None:
        """self.cells: the indirect dispatch and the cells of cascade `layer` marked in
        `marks` (gather_cells.glsl)."""
        size = 4 * (4 + grid.n**3)
        if self.cells is None or self.cells.size != size:
            if self.cells is not None:
                self.cells.release()
            self.cells = self.ctx.buffer(reserve=size)
        self.cells.write(np.array([0, 1, 1, 0], np.uint32).tobytes())
        program = self.programs.compute(
            "gather_cells.glsl", {"GATHER_GROUP": GATHER_GROUP}, BINDINGS
        )
        marks.bind_to_storage_buffer(BINDINGS["marks"])
        self.cells.bind_to_storage_buffer(BINDINGS["cells"])
        set_uniforms(program, {**grid_uniforms(grid), "layer": layer})
        groups = math.ceil(grid.n / 4)
        program.run(groups, groups, groups)
        self.ctx.memory_barrier()

    def _find_planes(self, n: int, occluders: Occluders) -> None:
        """The planes of geometry cells of `occluders`' two volumes that hold occluders, per
        axis (gather_planes.glsl), bound for the gather."""
        size = 4 * 3 * ((n + 32) // 32)
        if not self.planes or self.planes[0].size != size:
            for buffer in self.planes:
                buffer.release()
            self.planes = [self.ctx.buffer(reserve=size) for _ in range(2)]
        program = self.programs.compute("gather_planes.glsl", None, BINDINGS)
        set_uniforms(program, {"grid_n": n})
        one = occluders.one
        volumes = (occluders.own,) if one else (occluders.own, occluders.coarse)
        for texture, buffer in zip(volumes, self.planes):
            buffer.clear()
            texture.use(BINDINGS["occluders"])
            buffer.bind_to_storage_buffer(BINDINGS["planes"])
            program.run(math.ceil(3 * (n + 1) / 64))
            self.ctx.memory_barrier()
        self.planes[0].bind_to_storage_buffer(BINDINGS["planes"])
        self.planes[0 if one else 1].bind_to_storage_buffer(BINDINGS["coarse_planes"])

    def release(self) -> None:
        for b in self.planes + [m for m in (self.records, self.marks, self.cells) if m]:
            b.release()
        self.records, self.planes, self.marks, self.cells = None, [], None, None


class EmitterMap:
    """The next bounce's emitters of one grid's geometry volume as a map that
    GatheredVolumePass.build() takes (flux, normal, position textures; layout
    reference/gather.py emitter_layout()), from the bounce before (gather_emitters.glsl)."""

    def __init__(self, ctx: moderngl.Context, programs: Programs, n: int):
        self.ctx, self.n = ctx, n
        layout = oracle.emitter_layout(n)
        h, w = layout.shape
        self.layout = ctx.buffer(np.ascontiguousarray(layout, np.int32).tobytes())
        self.flux, self.normal, self.position = (
            ctx.texture((w, h), 4, dtype="f4") for _ in range(3)
        )
        self.programs = programs

    @property
    def nbytes(self) -> int:
        return self.layout.size + 3 * 16 * self.flux.size[0] * self.flux.size[1]

    def run(
        self,
        grid: Grid,
        light: LightVolume,
        occluders,
        geometry_albedo,
        camera=None,
        damping: bool = True,
    ) -> None:
        """The emitters of the surfaces in `grid`'s geometry volume (its occluder and
        albedo textures, GeometryPass), lit by `light`, the bounce before in `grid` (its
        first 2 SH bands); with `camera` (the occluder and albedo textures of a geometry
        volume of the camera's surfels alone), those of its cells that hold any;
        `damping`: the irradiance they receive damped as the shade pass damps it."""
        b = EMITTER_BINDINGS
        w, h = self.flux.size
        light.bind(b["light"])
        self.layout.bind_to_storage_buffer(b["cells"])
        occluders.use(b["occluders"]), geometry_albedo.use(b["geometry_albedo"])
        program = self.programs.compute(
            "gather_emitters.glsl",
            {
                **GEOMETRY_DEFINES,
                "CAMERA": int(camera is not None),
                "DAMPING": int(damping),
                "AHEAD": lookup.AHEAD,
            },
            b,
        )
        if camera is not None:
            camera[0].use(b["camera_occluders"]), camera[1].use(b["camera_albedo"])
        for name, tex in (
            ("map_flux", self.flux),
            ("map_normal", self.normal),
            ("map_position", self.position),
        ):
            tex.bind_to_image(b[name], read=False, write=True)
        set_uniforms(program, {**grid_uniforms(grid), "map_width": w, "map_height": h})
        program.run(math.ceil(w / 8), math.ceil(h / 8))
        self.ctx.memory_barrier()

    def read(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """flux (H, W, 3), normal (H, W, 4), position (H, W, 4), as emitters() has them."""
        w, h = self.flux.size
        flux, normal, position = (
            np.frombuffer(t.read(), np.float32).reshape(h, w, 4)
            for t in (self.flux, self.normal, self.position)
        )
        return flux[..., :3], normal, position

    def release(self) -> None:
        for obj in (self.layout, self.flux, self.normal, self.position):
            obj.release()
