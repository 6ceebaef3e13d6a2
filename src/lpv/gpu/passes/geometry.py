"""The geometry volume: how much of each cell the scene's surfaces cover and how that
coverage is shared out over the axes (from which propagation evaluates their blocking
potential in any direction, see geometry_volume.glsl), and their mean albedo, from the RSM
surfels and the camera's G-buffer surfels, rebuilt every frame, or from the scene's triangles,
drawn again only when the grid or what the scene draws changed."""

from __future__ import annotations

import math

import moderngl
import numpy as np

from ... import transforms
from ...grid import Grid
from ..bindings import ALPHA_MASK, MATERIAL, Bindings
from ..meshes import DrawState
from ..programs import Programs, set_uniforms
from .inject import grid_uniforms

# Fixed-point units per unit of coverage; per-surfel values are at most 1 and a cell's sum
# stays far below 2^31 / FIXED_SCALE = 2048 full cells' worth.
FIXED_SCALE = float(2**20)
# Surfels per source are thinned to about this many, each standing for the area of the
# texels it skips: a 256^2 RSM gives every 2nd texel per axis, a 640x360 G-buffer every
# 4th pixel; still several surfels per geometry cell on a surface (cells are much larger).
MAX_SURFELS = 128 * 128
# The occluder texture is 8-bit, in units of GV_RANGE coverage (geometry_volume.glsl): a
# step is 0.008 of a cell's cross-section, and light crossing one cell of coverage 1 is
# already blocked completely.
GV_RANGE = 2.0
DEFINES = {"GV_RANGE": f"{GV_RANGE:.1f}"}
# Pixels per geometry cell's side when the triangles are drawn into it (voxelize): 2 x 2
# surfels per cell face, as many as the RSM's and the camera's thinned surfels give a
# surface near the camera (docs/geometry_volume.md, "From the scene's triangles").
VOXEL_SAMPLES = 2
# With SIDES, the triangles' faces towards +k and -k summed apart and the larger kept per
# axis (a closed solid thinner than a cell counted once: docs/geometry_volume.md, "Two
# sides"). Off: atrium's second bounce got 0.37 -> 0.48, worse than one bounce.
SIDES = False


# GPU memory per geometry cell [bytes]: the sums (2 sources x GV_VALUES int32,
# geometry_sums.glsl), the occluder texture (rgba8) and the albedo texture (rgba32f).
SUMS_BYTES, OCCLUDER_BYTES, ALBEDO_BYTES = 2 * 6 * 4, 4, 16


def geometry_bytes(n: int) -> int:
    """A GeometryPass's GPU memory for an n^3 light volume [bytes]: (n + 1)^3 cells."""
    return (SUMS_BYTES + OCCLUDER_BYTES + ALBEDO_BYTES) * (n + 1) ** 3


def occluder_axes(occluders: moderngl.Texture) -> np.ndarray:
    """The coverage's axis shares (m, m, m, 3) float32 [x, y, z] that an m^3 occluder
    texture (GeometryPass.occluders, Renderer.cascades()' "geometry") holds."""
    m = occluders.size[0]
    texels = np.frombuffer(occluders.read(), np.uint8).reshape(m, m, m, 4)
    return (texels[..., :3].astype(np.float32) * (GV_RANGE / 255.0)).transpose(2, 1, 0, 3)


# geometry_inject.glsl adds the surfels to the sums (geometry_voxelize.glsl the triangles),
# geometry_resolve.glsl turns the sums into the volume's two textures, geometry_faces.glsl
# the occluder texture into faces' blocking.
BINDINGS = Bindings(
    textures={"surfel_position": 0, "surfel_normal": 1, "surfel_albedo": 2, "occluders": 3},
    images={"coverage_volume": 0, "albedo_volume": 1},
    buffers={"geometry_sums": 0, "faces": 1},
)
VOXELIZE_BINDINGS = MATERIAL | ALPHA_MASK | Bindings(buffers={"geometry_sums": 0})


def axis_projection(grid: Grid, axis: int) -> np.ndarray:
    """The orthographic view-projection (4, 4) along `axis` whose viewport spans the grid's
    geometry cells (m = n + 1 of side h, centred on its corners) across, and a cell more
    than them along the axis."""
    h, m = grid.cell_size, grid.n + 1
    centre = np.asarray(grid.origin, np.float64) + 0.5 * (m - 1) * h
    half, half_depth = 0.5 * m * h, 0.5 * m * h + h
    proj = np.eye(4)
    for row, (a, scale) in enumerate(
        (((axis + 1) % 3, half), ((axis + 2) % 3, half), (axis, half_depth))
    ):
        proj[row, :3] = 0.0
        proj[row, a] = 1.0 / scale
        proj[row, 3] = -centre[a] / scale
    return proj


def surfel_stride(width: int, height: int) -> int:
    return max(1, math.ceil(math.sqrt(width * height / MAX_SURFELS)))


class FaceBlocking:
    """The blocking potential of every face between two cells of an n^3 light volume in its
    3 crossing directions (geometry_faces.glsl), from a geometry volume's occluder texture:
    what occluded propagation reads in each of its steps (PropagatePass `faces`). The
    cascades share one: each propagates right after its faces are filled."""

    def __init__(self, ctx: moderngl.Context, programs: Programs, n: int):
        self.n = n
        self.buffer = ctx.buffer(reserve=3 * (n + 1) ** 3 * 16)  # vec4 per face and axis
        self.program = programs.compute("geometry_faces.glsl", DEFINES, BINDINGS)

    def run(self, occluders: moderngl.Texture) -> None:
        set_uniforms(self.program, grid_uniforms(Grid((0.0, 0.0, 0.0), 1.0, self.n)))
        occluders.use(BINDINGS["occluders"])
        self.buffer.bind_to_storage_buffer(BINDINGS["faces"])
        m = self.n + 1
        self.program.run(math.ceil(m / 8), math.ceil(m / 8), m)
        self.program.ctx.memory_barrier()

    def release(self):
        self.buffer.release()


class GeometryPass:
    def __init__(self, ctx: moderngl.Context, programs: Programs, n: int):
        self.ctx = ctx
        self.n = n
        m = n + 1  # cells centred on the light volume's n + 1 corners per side
        # Per source and cell: the coverage's 3 axis shares, coverage * albedo (3); as in
        # geometry_sums.glsl.
        self.sums = ctx.buffer(np.zeros(SUMS_BYTES // 4 * m**3, np.int32).tobytes())
        # rgb: axis shares, a: coverage, over GV_RANGE (geometry_volume.glsl).
        self.occluders = ctx.texture3d((m, m, m), 4, dtype="f1")
        self.albedo = ctx.texture3d((m, m, m), 4, dtype="f4")
        for tex in (self.occluders, self.albedo):
            tex.filter = (moderngl.LINEAR, moderngl.LINEAR)
            tex.repeat_x = tex.repeat_y = tex.repeat_z = False
        self.programs = programs
        self.resolve = programs.compute("geometry_resolve.glsl", DEFINES, BINDINGS)
        self._viewport = None  # voxelize()'s framebuffer, without attachments
        self._voxelized: tuple | None = None  # what voxelize() last drew: (settings, DrawState)

    @property
    def nbytes(self) -> dict:
        m3 = (self.n + 1) ** 3
        return {
            "occluders": OCCLUDER_BYTES * m3,
            "albedo": ALBEDO_BYTES * m3,
            "sums": self.sums.size,
        }

    def read(self) -> tuple[np.ndarray, np.ndarray]:
        """The axis shares of the coverage (n+1, n+1, n+1, 3), as the 8-bit texture holds
        them, and the albedo volume (n+1, n+1, n+1, 4), float32 [x, y, z]."""
        m = self.n + 1
        albedo = np.frombuffer(self.albedo.read(), np.float32).reshape(m, m, m, 4)
        return occluder_axes(self.occluders), albedo.transpose(2, 1, 0, 3)

    def voxelize(self, buffers, scene, grid: Grid, albedo: bool = True) -> None:
        """The geometry volume of `grid` from the scene's triangles (geometry_voxelize.glsl),
        drawn by `buffers` (gpu/meshes.py SceneBuffers) with their materials' albedo and
        alpha masks; in place of run()'s surfels. Static geometry is drawn once: while the
        grid, `albedo` and what the scene draws (DrawState) stay the same, the volume is."""
        settings, state = (grid, albedo, SIDES), DrawState(scene)
        kept = self._voxelized
        if kept is not None and kept[0] == settings and state.same(kept[1]):
            return
        self._voxelized = None
        program = self.programs.surface(
            "geometry_voxelize.glsl", VOXELIZE_BINDINGS, {**DEFINES, "ALBEDO": int(albedo)}
        )
        side = VOXEL_SAMPLES * (self.n + 1)
        if self._viewport is None:
            self._viewport = self.ctx.empty_framebuffer((side, side))
        values = {
            **grid_uniforms(grid),
            "fixed_scale": FIXED_SCALE,
            "pixel": grid.cell_size / VOXEL_SAMPLES,
            "sides": int(SIDES),
        }
        self.sums.bind_to_storage_buffer(VOXELIZE_BINDINGS["geometry_sums"])
        self._viewport.use()
        self.ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE | moderngl.BLEND)
        for axis in range(3):
            program.set(
                {
                    **values,
                    "axis": axis,
                    "view_proj": transforms.gl_bytes(axis_projection(grid, axis)),
                }
            )
            buffers.draw(scene, program)
        self.ctx.memory_barrier()
        self._resolve(grid, sides=SIDES)
        self._voxelized = (settings, state)

    def run(
        self,
        grid: Grid,
        rsm_surfels,
        camera_surfels,
        albedo: bool = True,
        max_area: float = math.inf,
    ):
        """Each surfel argument: a list of (position, normal, albedo) textures (normal.w =
        area); surfels larger than `max_area` [m^2] are left out. Without `albedo` (no
        reflections) the albedo volume stays zero, and costs no atomics."""
        self._voxelized = None
        inject = self.programs.compute("geometry_inject.glsl", {"ALBEDO": int(albedo)}, BINDINGS)
        values = {
            **grid_uniforms(grid),
            "fixed_scale": FIXED_SCALE,
            "max_area": min(max_area, 3e38),
        }
        set_uniforms(inject, values)
        b = BINDINGS
        self.sums.bind_to_storage_buffer(b["geometry_sums"])
        for source, surfels in enumerate((rsm_surfels, camera_surfels)):
            set_uniforms(inject, {"source": source})
            for position, normal, surface_albedo in surfels:
                position.use(b["surfel_position"]), normal.use(b["surfel_normal"])
                surface_albedo.use(b["surfel_albedo"])
                w, h = position.size
                stride = surfel_stride(w, h)
                set_uniforms(inject, {"stride": stride})
                inject.run(math.ceil(w / stride / 8), math.ceil(h / stride / 8), 1)
        self.ctx.memory_barrier()
        self._resolve(grid)

    def _resolve(self, grid: Grid, sides: bool = False) -> None:
        """The sums into the occluder and albedo textures (geometry_resolve.glsl), which
        zeroes them for the next frame; with `sides` the two sources are faces towards +k
        and -k, else the RSMs' and the camera's surfels."""
        b = BINDINGS
        values = {**grid_uniforms(grid), "fixed_scale": FIXED_SCALE, "sides": int(sides)}
        self.sums.bind_to_storage_buffer(b["geometry_sums"])
        set_uniforms(self.resolve, values)
        self.occluders.bind_to_image(b["coverage_volume"], read=False, write=True)
        self.albedo.bind_to_image(b["albedo_volume"], read=False, write=True)
        m = self.n + 1
        self.resolve.run(math.ceil(m / 8), math.ceil(m / 8), m)
        self.ctx.memory_barrier()

    def release(self):
        for obj in (self.sums, self.occluders, self.albedo, self._viewport):
            if obj is not None:
                obj.release()
