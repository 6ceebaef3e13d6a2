"""`lamps`: a closed market hall at night, lit only by 544 small coloured lamps.

The hall is 24 m (x) by 16 m (z) and 7 m high, with two rows of pillars and six market
stalls. Six garlands of 64 bulbs each hang across it between 4.5 m (at the walls) and 3.8 m
(in the middle); 160 lanterns stand between the stalls, 0.4 to 1.5 m above the floor. Every
lamp is an unshadowed PointLight (the slides' "massive lighting"): no sun, no shadow maps,
no RSMs, so the volume's light is the lamps' alone. Colours and lantern places come from a
seeded RNG, so the scene is the same on every call.
"""

from __future__ import annotations

import numpy as np

from .builtin import _Builder
from .model import Camera, PointLight, Scene

X, Z, HEIGHT = 12.0, 8.0, 7.0  # half length, half width, height [m]
GARLANDS, BULBS, LANTERNS = 6, 64, 160
STALLS = [
    ((-7.5, -3.0), (-4.5, -1.8)),
    ((-1.5, -3.0), (1.5, -1.8)),
    ((4.5, -3.0), (7.5, -1.8)),
    ((-7.5, 1.8), (-4.5, 3.0)),
    ((-1.5, 1.8), (1.5, 3.0)),
    ((4.5, 1.8), (7.5, 3.0)),
]
STALL_HEIGHT = 1.1
PILLAR, PILLAR_X, PILLAR_Z = 0.5, (-9.0, -3.0, 3.0, 9.0), (-5.0, 5.0)


def _hsv(h, s, v) -> np.ndarray:
    """HSV in [0, 1] (arrays) -> RGB (..., 3)."""
    k = (np.array([5.0, 3.0, 1.0])[:, None] + h[None] * 6.0) % 6.0
    return (v[None] - v[None] * s[None] * np.clip(np.minimum(k, 4.0 - k), 0.0, 1.0)).T


def _lamps(rng, lanterns: int) -> list[PointLight]:
    # Garlands along x, sagging as parabolas between the walls.
    x = np.linspace(-X + 0.4, X - 0.4, BULBS)
    sag = 4.5 - 0.7 * (1.0 - (x / X) ** 2)
    zs = np.linspace(-Z + 1.5, Z - 1.5, GARLANDS)
    bulbs = np.stack([np.tile(x, GARLANDS), np.tile(sag, GARLANDS), np.repeat(zs, BULBS)], 1)
    # Lanterns where there is floor: not inside a stall or a pillar.
    cand = np.column_stack(
        [
            rng.uniform(-X + 0.5, X - 0.5, 4 * lanterns),
            rng.uniform(0.4, 1.5, 4 * lanterns),
            rng.uniform(-Z + 0.5, Z - 0.5, 4 * lanterns),
        ]
    )
    free = np.ones(len(cand), bool)
    for (x0, z0), (x1, z1) in STALLS:
        free &= ~(
            (cand[:, 0] > x0 - 0.2)
            & (cand[:, 0] < x1 + 0.2)
            & (cand[:, 2] > z0 - 0.2)
            & (cand[:, 2] < z1 + 0.2)
        )
    for px in PILLAR_X:
        for pz in PILLAR_Z:
            free &= (np.abs(cand[:, 0] - px) > PILLAR) | (np.abs(cand[:, 2] - pz) > PILLAR)
    positions = np.vstack([bulbs, cand[free][:lanterns]])
    count = len(positions)
    colour = _hsv(rng.uniform(0.0, 1.0, count), rng.uniform(0.3, 0.9, count), np.ones(count))
    # Bulbs 0.03-0.06 W/sr, lanterns 0.1-0.2 W/sr (their largest channel).
    strength = np.concatenate(
        [rng.uniform(0.03, 0.06, len(bulbs)), rng.uniform(0.1, 0.2, count - len(bulbs))]
    )
    intensity = colour * strength[:, None]
    return [
        PointLight(position=p, intensity=i, shadows=False) for p, i in zip(positions, intensity)
    ]


def lamps(lanterns: int = LANTERNS) -> Scene:
    """A market hall at night lit by 544 small coloured unshadowed point lights (384 garland
    bulbs and `lanterns` lanterns: 616 make the benchmark's 1000)."""
    rng = np.random.default_rng(7)
    b = _Builder()
    floor = b.material("floor", (0.55, 0.5, 0.45))
    wall = b.material("wall", (0.7, 0.68, 0.62))
    ceiling = b.material("ceiling", (0.6, 0.6, 0.62))
    stall = b.material("stall", (0.6, 0.35, 0.2))
    pillar = b.material("pillar", (0.75, 0.75, 0.75))
    b.quad(floor, [(-X, 0, -Z), (X, 0, -Z), (X, 0, Z), (-X, 0, Z)], (0, 1, 0))
    b.quad(
        ceiling, [(-X, HEIGHT, -Z), (X, HEIGHT, -Z), (X, HEIGHT, Z), (-X, HEIGHT, Z)], (0, -1, 0)
    )
    b.quad(wall, [(-X, 0, -Z), (X, 0, -Z), (X, HEIGHT, -Z), (-X, HEIGHT, -Z)], (0, 0, 1))
    b.quad(wall, [(-X, 0, Z), (X, 0, Z), (X, HEIGHT, Z), (-X, HEIGHT, Z)], (0, 0, -1))
    b.quad(wall, [(-X, 0, -Z), (-X, HEIGHT, -Z), (-X, HEIGHT, Z), (-X, 0, Z)], (1, 0, 0))
    b.quad(wall, [(X, 0, -Z), (X, HEIGHT, -Z), (X, HEIGHT, Z), (X, 0, Z)], (-1, 0, 0))
    for (x0, z0), (x1, z1) in STALLS:
        b.box(stall, (x0, 0.0, z0), (x1, STALL_HEIGHT, z1))
    for px in PILLAR_X:
        for pz in PILLAR_Z:
            b.box(
                pillar,
                (px - PILLAR / 2, 0.0, pz - PILLAR / 2),
                (px + PILLAR / 2, HEIGHT, pz + PILLAR / 2),
            )
    camera = Camera(position=(-11.0, 2.2, 6.5), target=(2.0, 1.6, -2.0), fov=60.0)
    e = 0.01
    regions = {
        "floor": ((-X, -e, -Z), (X, e, Z)),
        "ceiling": ((-X, HEIGHT - e, -Z), (X, HEIGHT + e, Z)),
        "back_wall": ((-X, 0, -Z - e), (X, HEIGHT, -Z + e)),
        "end_wall": ((X - e, 0, -Z), (X + e, HEIGHT, Z)),
        "stall_tops": ((-X, STALL_HEIGHT - e, -Z), (X, STALL_HEIGHT + e, Z)),
    }
    return Scene(
        [b.mesh("lamps")],
        b.materials,
        _lamps(rng, lanterns),
        camera,
        "lamps",
        exposure=4.0,
        regions=regions,
    )
