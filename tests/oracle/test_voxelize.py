"""The geometry volume from the scene's triangles (GeometryPass.voxelize,
geometry_voxelize.glsl): each cell sums the area of the surfaces around it, as the surfels
do (docs/geometry_volume.md, "From the scene's triangles"); these check the sums against
the triangles' own areas and normals, and that the volume does not depend on the camera."""

import numpy as np
import pytest

import lpv
from lpv.gpu.meshes import SceneBuffers
from lpv.gpu.passes.geometry import GeometryPass
from lpv.grid import Grid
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
