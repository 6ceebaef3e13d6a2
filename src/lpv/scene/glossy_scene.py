"""The `glossy` built-in scene: a room with a glossy floor next to a red wall."""

from __future__ import annotations

from .model import Camera, Scene, SpotLight


def glossy() -> Scene:
    """A 4 x 2.5 x 4 m room open towards the camera, whose floor is a glossy dielectric
    (roughness 0.2, so GGX alpha 0.04: a blurred mirror) of a dark grey base colour; the
    wall at x = -2 is red, the others white. A spot under the ceiling points at the red
    wall, so the red wall is lit directly and the floor shows its reflection: light that
    reaches the camera by one bounce, the indirect light the glossy march is for. The
    camera looks across the floor at a grazing angle, where the coat reflects most."""
    from .builtin import _Builder  # the builder of the other built-in scenes

    b = _Builder()
    white = b.material("white", (0.8, 0.8, 0.8))
    red = b.material("red", (0.7, 0.05, 0.05))
    floor = b.material("glossy floor", (0.15, 0.15, 0.15), roughness=0.2, metallic=0.0)
    x0, x1, y0, y1, z0, z1 = -2.0, 2.0, 0.0, 2.5, -2.0, 2.0
    b.quad(floor, [(x0, y0, z0), (x1, y0, z0), (x1, y0, z1), (x0, y0, z1)], (0, 1, 0))
    b.quad(white, [(x0, y1, z0), (x1, y1, z0), (x1, y1, z1), (x0, y1, z1)], (0, -1, 0))
    b.quad(white, [(x0, y0, z0), (x1, y0, z0), (x1, y1, z0), (x0, y1, z0)], (0, 0, 1))
    b.quad(red, [(x0, y0, z0), (x0, y1, z0), (x0, y1, z1), (x0, y0, z1)], (1, 0, 0))
    b.quad(white, [(x1, y0, z0), (x1, y1, z0), (x1, y1, z1), (x1, y0, z1)], (-1, 0, 0))
    b.box(white, (0.6, 0.0, -1.2), (1.3, 0.9, -0.5))
    spot = SpotLight(
        position=(1.2, 2.2, 0.3),
        direction=(-1.0, -0.45, -0.15),
        intensity=(6.0, 6.0, 6.0),
        cutoff_angle=40.0,
        beam_width=32.0,
    )
    camera = Camera(position=(1.3, 1.3, 3.6), target=(-0.9, 0.2, -0.6), fov=55.0)
    regions = {
        "floor": ((x0, y0 - 0.01, z0), (x1, y0 + 0.01, z1)),
        "red_wall": ((x0 - 0.01, y0, z0), (x0 + 0.01, y1, z1)),
        "back": ((x0, y0, z0 - 0.01), (x1, y1, z0 + 0.01)),
    }
    return Scene(
        [b.mesh("glossy")], b.materials, [spot], camera, "glossy", exposure=3.0, regions=regions
    )
