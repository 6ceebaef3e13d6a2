"""The geometry volume from the scene's triangles (GeometryPass.voxelize,
geometry_voxelize.glsl): each cell sums the area of the surfaces around it, as the surfels
do (docs/geometry_volume.md, "From the scene's triangles"); these check the sums against
the triangles' own areas and normals, and that the volume does not depend on the camera."""

import numpy as np
import pytest

import lpv
from lpv import transforms
from lpv.gpu.meshes import SceneBuffers
from lpv.gpu.passes import geometry as geometry_pass
from lpv.gpu.passes.geometry import GV_RANGE, VOXEL_SAMPLES, GeometryPass
from lpv.grid import Grid
from lpv.reference.geometry import sided_geometry
from lpv.scene.builtin import _Builder

N, H = 16, 0.125  # the grid: 2 m across
GRID = Grid((-1.0, -1.0, -1.0), H, N)


def _scene(corners, normal, **material) -> lpv.Scene:
    b = _Builder()
    m = b.material("m", (0.6, 0.3, 0.2), **material)
    b.quad(m, corners, normal)
    sun = lpv.DirectionalLight(direction=(0.0, -1.0, 0.0), irradiance=(1.0, 1.0, 1.0))
    return lpv.Scene([b.mesh("quad")], b.materials, [sun], lpv.Camera(), "quad")


@pytest.fixture(scope="module")
def voxelize(ctx, programs):
    buffers, geometry = SceneBuffers(ctx), GeometryPass(ctx, programs, N)
    # moderngl binds the framebuffer used last again: not one released (Renderer parks too)
    parking = ctx.simple_framebuffer((1, 1))

    def run(scene):
        geometry.voxelize(buffers, scene, GRID, albedo=True)
        return geometry.read()

    yield run
    parking.use()
    geometry.release()
    buffers.release()


def _tilted(angle_deg: float, side=(1.3, 0.9)):
    """A quad of side[0] along its slope x side[1] along z, centred off the lattice, its
    normal tilted by `angle_deg` from +y towards +x."""
    t = np.radians(angle_deg)
    normal = np.array([np.sin(t), np.cos(t), 0.0])
    along = np.array([np.cos(t), -np.sin(t), 0.0])
    c = np.array([0.07, 0.03, -0.11])
    a, b = 0.5 * side[0] * along, np.array([0.0, 0.0, 0.5 * side[1]])
    return [c - a - b, c + a - b, c + a + b, c - a + b], normal


@pytest.mark.parametrize("angle", [0.0, 30.0, 60.0])
def test_coverage_sums_to_the_area_along_the_normal(voxelize, angle):
    """The coverage over all cells is the quad's area in cell faces (each fragment's area
    over h^2, splatted with weights that sum to 1), within the rasterisation's sampling
    of its edges (2 x 2 pixels per cell) and the 8-bit texture's steps; the axis shares
    are the normal's squared components."""
    corners, normal = _tilted(angle)
    axes, _ = voxelize(_scene(corners, normal))
    area = 1.3 * 0.9
    total = axes.sum(axis=(0, 1, 2))
    assert total.sum() == pytest.approx(area / H**2, rel=0.03)
    np.testing.assert_allclose(total / total.sum(), normal**2, atol=0.01)


def test_albedo_and_alpha_mask(voxelize):
    """The albedo volume holds coverage times the material's albedo; a mask that opens
    half of the quad (its texels of u < 1/2) leaves half the coverage."""
    corners, normal = _tilted(0.0)
    axes, albedo = voxelize(_scene(corners, normal))
    coverage = albedo[..., 3].sum()
    mean = albedo[..., :3].sum(axis=(0, 1, 2)) / coverage  # fixed-point sums: 1e-4
    np.testing.assert_allclose(mean, (0.6, 0.3, 0.2), rtol=1e-4)
    half = np.tile(np.repeat([1.0, 0.0], 32), (64, 1)).astype(np.float32)  # 64 x 64
    masked, _ = voxelize(_scene(corners, normal, opacity=half))
    assert masked.sum() == pytest.approx(0.5 * axes.sum(), rel=0.05)


def test_the_volume_does_not_follow_the_camera(ctx):
    """From triangles, two cameras give the same geometry volume, texel for texel; from the
    RSMs' and the camera's surfels they do not (what the camera sees is in it)."""
    scene = lpv.load_scene("cornell")
    moved = lpv.Camera(
        position=tuple(np.add(scene.camera.position, (0.3, 0.1, 0.0))),
        target=scene.camera.target,
        fov=scene.camera.fov,
    )
    volumes = {}
    for geometry in ("triangles", "surfels"):
        settings = lpv.Settings(width=64, height=64, grid=16, cascades=0, geometry=geometry)
        with lpv.Renderer(settings, ctx=ctx) as r:
            volumes[geometry] = []
            for camera in (scene.camera, moved):
                r.render(scene, camera, aovs=("color",), image=False)
                volumes[geometry].append(r.cascades()[0]["geometry"].read())
    assert volumes["triangles"][0] == volumes["triangles"][1]
    assert volumes["surfels"][0] != volumes["surfels"][1]


def _box_scene(lo, hi) -> lpv.Scene:
    b = _Builder()
    b.box(b.material("m", (0.6, 0.3, 0.2)), lo, hi)
    sun = lpv.DirectionalLight(direction=(0.0, -1.0, 0.0), irradiance=(1.0, 1.0, 1.0))
    return lpv.Scene([b.mesh("box")], b.materials, [sun], lpv.Camera(), "box")


def _box_surfels(lo, hi):
    """The fragments that voxelize() draws of an axis-aligned box's faces, as surfels
    (positions, outward normals, areas, albedos): per face, the centres of the pixels
    (VOXEL_SAMPLES per cell side, over the geometry cells of GRID) that fall inside it."""
    h, m = GRID.cell_size, GRID.n + 1
    pixel = h / VOXEL_SAMPLES
    centres = [
        GRID.origin[a] - 0.5 * h + (np.arange(VOXEL_SAMPLES * m) + 0.5) * pixel for a in range(3)
    ]
    out = []
    for k in range(3):
        u, v = (k + 1) % 3, (k + 2) % 3
        cu = centres[u][(centres[u] > lo[u]) & (centres[u] < hi[u])]
        cv = centres[v][(centres[v] > lo[v]) & (centres[v] < hi[v])]
        gu, gv = (a.reshape(-1) for a in np.meshgrid(cu, cv, indexing="ij"))
        for side, at in ((-1.0, lo[k]), (1.0, hi[k])):
            p = np.zeros((len(gu), 3))
            p[:, k], p[:, u], p[:, v] = at, gu, gv
            n = np.zeros_like(p)
            n[:, k] = side
            out.append((p, n))
    positions, normals = (np.concatenate(a) for a in zip(*out, strict=True))
    areas = np.full(len(positions), pixel * pixel)
    return positions, normals, areas, np.tile((0.6, 0.3, 0.2), (len(positions), 1))


# A slab thinner than a cell, and a box larger than one, both off the lattice.
BOXES = [((-0.43, -0.02, -0.31), (0.47, 0.03, 0.38)), ((-0.36, -0.29, -0.18), (0.21, 0.44, 0.33))]


@pytest.mark.parametrize("sides", [True, False])
@pytest.mark.parametrize("box", BOXES)
def test_voxelized_box_matches_the_sided_oracle(voxelize, monkeypatch, box, sides):
    """GPU == reference/geometry.py sided_geometry() on the fragments that voxelize() draws
    of a box (their positions are pixel centres): the faces towards +k and -k summed apart
    and, with SIDES, the larger kept (else both added), to the 8-bit texture's step; the
    albedo volume holds every face."""
    monkeypatch.setattr(geometry_pass, "SIDES", sides)
    lo, hi = np.asarray(box[0]), np.asarray(box[1])
    axes, albedo = voxelize(_box_scene(lo, hi))
    want_axes, want_albedo = sided_geometry(GRID, *_box_surfels(lo, hi), sides=sides)
    np.testing.assert_allclose(axes, want_axes, atol=GV_RANGE / 255 + 1e-3)
    np.testing.assert_allclose(albedo, want_albedo, atol=1e-3)


def _tent(y: float) -> np.ndarray:
    """The weights with which a point at height y splats onto GRID's geometry cells in y."""
    f = (y - GRID.origin[1]) / H
    weights = np.zeros(N + 1)
    weights[int(np.floor(f))], weights[int(np.floor(f)) + 1] = 1 - f % 1, f % 1
    return weights


def test_a_slab_thinner_than_a_cell_counts_once(voxelize, monkeypatch):
    """With SIDES, a closed slab 5 cm thick in 12.5 cm cells: its top and bottom faces fall
    in the same cells, and a ray through it is stopped once. Its coverage along y is the
    larger of the two faces' splats per cell (1.24 faces' area here, their splat weights
    differing), where summing both faces gave 2; its albedo volume's coverage holds every
    face."""
    monkeypatch.setattr(geometry_pass, "SIDES", True)
    lo, hi = np.asarray(BOXES[0][0]), np.asarray(BOXES[0][1])
    axes, albedo = voxelize(_box_scene(lo, hi))
    positions, normals, areas, _ = _box_surfels(lo, hi)
    face = areas[normals[:, 1] > 0].sum() / H**2  # as drawn: whole pixels
    once = np.maximum(_tent(lo[1]), _tent(hi[1])).sum()
    assert once == pytest.approx(1.24)
    assert axes[..., 1].sum() == pytest.approx(once * face, rel=0.03)
    assert albedo[..., 3].sum() == pytest.approx(areas.sum() / H**2, rel=1e-3)


def test_static_geometry_is_drawn_once_and_again_when_it_changes(ctx, programs, monkeypatch):
    """voxelize() keeps its volume while the grid, `albedo` and what the scene draws stay
    the same (it draws nothing), and draws again when a mesh moves, a material's albedo
    changes or the grid moves: each time its volume is a fresh pass's."""
    buffers, kept = SceneBuffers(ctx), GeometryPass(ctx, programs, N)
    parking = ctx.simple_framebuffer((1, 1))
    draws = []
    draw = buffers.draw
    monkeypatch.setattr(buffers, "draw", lambda *a, **k: (draws.append(1), draw(*a, **k)))
    scene = _box_scene(np.asarray(BOXES[1][0]), np.asarray(BOXES[1][1]))

    def check(grid, expected_draws):
        kept.voxelize(buffers, scene, grid)
        assert len(draws) == expected_draws
        fresh_buffers, fresh = SceneBuffers(ctx), GeometryPass(ctx, programs, N)
        fresh.voxelize(fresh_buffers, scene, grid)
        for got, want in zip(kept.read(), fresh.read(), strict=True):
            np.testing.assert_array_equal(got, want)
        parking.use()
        fresh.release(), fresh_buffers.release()

    check(GRID, 3)  # one draw per axis
    check(GRID, 3)  # the same: nothing drawn
    scene.set_transform("box", transforms.translation((0.07, 0.0, 0.0)))
    check(GRID, 6)
    check(GRID, 6)
    scene.materials[0].albedo = np.array([0.1, 0.8, 0.3])
    check(GRID, 9)
    check(Grid((GRID.origin[0] + H, *GRID.origin[1:]), H, N), 12)
    parking.use()
    kept.release(), buffers.release(), parking.release()
