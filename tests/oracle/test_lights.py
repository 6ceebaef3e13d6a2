"""Light units through the RSM and direct passes, against closed-form answers."""

import math

import numpy as np
import pytest

import lpv
from lpv.gpu.lights import light_view
from lpv.scene.builtin import _Builder


def _plane_scene(light, albedo=(0.5, 0.5, 0.5), half=3.0, blocker=False):
    b = _Builder()
    m = b.material("plane", albedo)
    b.quad(m, [(-half, 0, -half), (half, 0, -half), (half, 0, half), (-half, 0, half)], (0, 1, 0))
    if blocker:
        b.box(m, (-0.3, 0.5, -0.3), (0.3, 0.6, 0.3))
    cam = lpv.Camera(position=(0, 4, 0.001), target=(0, 0, 0), fov=40)
    return lpv.Scene([b.mesh("plane")], b.materials, [light], cam, "plane")


def _rsm_total_flux(renderer, scene):
    renderer.render(scene, aovs=(), image=False)
    rsm = renderer.textures()["rsm"][0]
    n = rsm.flux.size[0]
    return np.frombuffer(rsm.flux.read(), np.float32).reshape(n, n, 4)[..., :3].sum(axis=(0, 1))


def test_rsm_flux_of_a_directional_light(renderer):
    """A plane of area A under a sun of irradiance E at angle theta reflects
    albedo * E * A * cos(theta) [W], wherever the RSM texels fall."""
    theta = math.radians(30)
    sun = lpv.DirectionalLight(
        direction=(math.sin(theta), -math.cos(theta), 0), irradiance=(2, 1, 4)
    )
    scene = _plane_scene(sun, albedo=(0.5, 0.25, 1.0))
    total = _rsm_total_flux(renderer, scene)
    expected = np.array([0.5 * 2, 0.25 * 1, 1.0 * 4]) * 36.0 * math.cos(theta)
    np.testing.assert_allclose(total, expected, rtol=0.01)


def test_rsm_flux_of_a_spot_light(renderer):
    """A plane that catches the whole cone reflects albedo * integral of I(w) dw."""
    spot = lpv.SpotLight(
        position=(0, 1, 0),
        direction=(0, -1, 0),
        intensity=(3, 3, 3),
        cutoff_angle=40,
        beam_width=25,
    )
    scene = _plane_scene(spot, half=20.0)
    # The cone's flux by quadrature over the polar angle: 2 pi int falloff(theta) sin(theta).
    t = np.linspace(0, math.radians(40), 20001)
    cone = 2 * math.pi * np.trapezoid(spot.falloff(np.cos(t)) * np.sin(t), t)
    total = _rsm_total_flux(renderer, scene)
    np.testing.assert_allclose(total, 0.5 * 3 * cone, rtol=0.01)


def test_direct_radiance_under_a_spot_and_its_shadow(renderer):
    spot = lpv.SpotLight(
        position=(0, 2, 0), direction=(0, -1, 0), intensity=(4, 4, 4), cutoff_angle=60
    )
    scene = _plane_scene(spot)
    f = renderer.render(scene, aovs=("direct",), image=False)
    centre = f.aovs["direct"][62:66, 62:66].mean(axis=(0, 1))
    # L = albedo/pi * I / d^2 straight below the light.
    np.testing.assert_allclose(centre, 0.5 / math.pi * 4 / 4.0, rtol=0.01)
    shadowed = renderer.render(_plane_scene(spot, blocker=True), aovs=("direct",), image=False)
    d = shadowed.aovs["direct"].mean(axis=-1)
    # Seen from above, the blocker's shadow on the plane shows as a ring around its top face
    # (tan radii 0.088 to 0.107, i.e. 15.5 to 18.8 pixels from the centre).
    assert d[64, 81] < 1e-3 * f.aovs["direct"][64, 81].mean()
    assert d[64, 64] > 0  # the blocker's lit top
    # Outside the shadow the plane keeps its light.
    assert d[64, 20] == pytest.approx(f.aovs["direct"][64, 20].mean(), rel=1e-3)


def test_spot_falloff_matches_mitsuba_definition():
    spot = lpv.SpotLight(cutoff_angle=30, beam_width=20)
    c = np.cos(np.radians([0, 19.9, 25, 29.9, 30.1]))
    np.testing.assert_allclose(spot.falloff(c), [1, 1, 0.5, 0.01, 0], atol=1e-3)


def test_light_view_frustum_contains_the_scene():
    scene = lpv.load_scene("sunroom")
    lo, hi = scene.bounds()
    view = light_view(scene.lights[0], lo, hi)
    corners = np.array(
        [[x, y, z, 1] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
    )
    clip = corners @ view.view_proj.T
    ndc = clip[:, :3] / clip[:, 3:]
    assert np.all(np.abs(ndc) <= 1.0)
