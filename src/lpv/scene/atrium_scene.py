"""`atrium`: a large open courtyard with two storeys of arcades, built in code.

The courtyard is 40 m (x) by 25 m (z), its walls 16 m high, open to the sky. Along both
long sides runs a gallery 4 m deep on two storeys (floors at y = 0 and 6 m, a roof slab at
12 m): an arcade of square piers every 4 m carrying round arches (polygons of 12 segments)
opens it to the courtyard. Cloth banners with holes (alpha-tested) hang from the first
storey between the piers. Floor, walls and banners carry textures generated here (stone
flags, plaster with noise, a woven pattern). The sun lights the courtyard floor and the
front of the south arcade; the galleries behind the arcades, and the north gallery, are
lit mostly by light bounced off the sunlit floor: the kind of scene Crytek Sponza is.
"""

from __future__ import annotations

import math

import numpy as np

from .builtin import _Builder
from .model import Camera, DirectionalLight, Scene

X, Z, HEIGHT = 20.0, 12.5, 16.0  # half length, half width, wall height [m]
DEPTH = 4.0  # gallery depth
STOREY = 6.0  # height of a storey
SPAN = 4.0  # pier spacing along x
PIER = 0.6  # pier side
SPRING = 3.6  # height above the storey's floor where an arch starts
SLAB = 0.3  # floor slab thickness


def _stone(size=256, tiles=8, seed=1) -> np.ndarray:
    """Square stone flags with dark joints and a little noise per flag (linear RGB)."""
    rng = np.random.default_rng(seed)
    u = np.arange(size) / size * tiles
    fu, fv = np.meshgrid(u % 1.0, u % 1.0)
    joint = np.minimum(np.minimum(fu, 1 - fu), np.minimum(fv, 1 - fv)) < 0.04
    tone = rng.uniform(0.8, 1.1, (tiles, tiles))[np.floor(u).astype(int)][
        :, np.floor(u).astype(int)
    ]
    base = (
        np.array([0.55, 0.5, 0.42])
        * tone[..., None]
        * (1 + 0.06 * rng.normal(size=(size, size, 1)))
    )
    return np.clip(np.where(joint[..., None], 0.25, base), 0, 1).astype(np.float32)


def _plaster(size=128, seed=2) -> np.ndarray:
    """Warm plaster: low-frequency blotches and grain."""
    rng = np.random.default_rng(seed)
    coarse = rng.normal(size=(8, 8))
    blot = np.kron(coarse, np.ones((size // 8, size // 8)))
    value = 1 + 0.05 * blot + 0.03 * rng.normal(size=(size, size))
    return np.clip(np.array([0.78, 0.7, 0.58]) * value[..., None], 0, 1).astype(np.float32)


def _banner(size=128) -> tuple[np.ndarray, np.ndarray]:
    """A woven banner: texture (stripes) and opacity (a lattice of round holes)."""
    v, u = np.mgrid[0:size, 0:size] / size
    stripes = np.where((u * 6) % 1.0 < 0.5, 1.0, 0.75)
    texture = np.stack([0.7 * stripes, 0.08 * stripes, 0.06 * stripes], -1).astype(np.float32)
    holes = (((u * 4) % 1.0 - 0.5) ** 2 + ((v * 8) % 1.0 - 0.5) ** 2) < 0.3**2
    opacity = np.where(holes, 0.0, 1.0).astype(np.float32)
    return texture, opacity


def _arch_face(
    b: _Builder,
    mat: int,
    x0: float,
    x1: float,
    y_spring: float,
    y_top: float,
    z: float,
    normal,
    segments: int = 12,
):
    """The wall above one arched opening between x0 and x1 at depth z: a strip of quads from
    the semicircle (centre at the spring line) up to y_top."""
    cx, r = (x0 + x1) / 2, (x1 - x0) / 2
    angles = np.linspace(math.pi, 0.0, segments + 1)
    for a0, a1 in zip(angles[:-1], angles[1:]):
        p0 = (cx + r * math.cos(a0), y_spring + r * math.sin(a0))
        p1 = (cx + r * math.cos(a1), y_spring + r * math.sin(a1))
        b.quad(
            mat,
            [(p0[0], p0[1], z), (p1[0], p1[1], z), (p1[0], y_top, z), (p0[0], y_top, z)],
            normal,
        )


def _arch_soffit(
    b: _Builder,
    mat: int,
    x0: float,
    x1: float,
    y_spring: float,
    z0: float,
    z1: float,
    segments: int = 12,
):
    """The underside of the arch, facing its centre."""
    cx, r = (x0 + x1) / 2, (x1 - x0) / 2
    angles = np.linspace(math.pi, 0.0, segments + 1)
    for a0, a1 in zip(angles[:-1], angles[1:]):
        am = (a0 + a1) / 2
        p0 = (cx + r * math.cos(a0), y_spring + r * math.sin(a0))
        p1 = (cx + r * math.cos(a1), y_spring + r * math.sin(a1))
        b.quad(
            mat,
            [(p0[0], p0[1], z0), (p1[0], p1[1], z0), (p1[0], p1[1], z1), (p0[0], p0[1], z1)],
            (-math.cos(am), -math.sin(am), 0.0),
        )


def atrium() -> Scene:
    """Open courtyard, 40 x 16 x 25 m, two storeys of arcades, textured, banners with holes."""
    b = _Builder()
    floor = b.material("stone", (1.0, 1.0, 1.0), texture=_stone())
    wall = b.material("plaster", (1.0, 1.0, 1.0), texture=_plaster())
    ceiling = b.material("ceiling", (0.7, 0.68, 0.64))
    pier = b.material("pier", (0.62, 0.58, 0.52))
    texture, opacity = _banner()
    banner = b.material("banner", (1.0, 1.0, 1.0), texture=texture, opacity=opacity)

    # Ground, tiled: one quad per 5 m so that the 8 x 8 flags texture repeats.
    for x in np.arange(-X, X, 5.0):
        for z in np.arange(-Z, Z, 5.0):
            b.quad(
                floor,
                [(x, 0, z), (x + 5, 0, z), (x + 5, 0, min(z + 5, Z)), (x, 0, min(z + 5, Z))],
                (0, 1, 0),
            )
    # Outer walls, facing in.
    b.quad(wall, [(-X, 0, -Z), (X, 0, -Z), (X, HEIGHT, -Z), (-X, HEIGHT, -Z)], (0, 0, 1))
    b.quad(wall, [(-X, 0, Z), (X, 0, Z), (X, HEIGHT, Z), (-X, HEIGHT, Z)], (0, 0, -1))
    b.quad(wall, [(-X, 0, -Z), (-X, HEIGHT, -Z), (-X, HEIGHT, Z), (-X, 0, Z)], (1, 0, 0))
    b.quad(wall, [(X, 0, -Z), (X, HEIGHT, -Z), (X, HEIGHT, Z), (X, 0, Z)], (-1, 0, 0))

    piers_x = np.arange(-X + SPAN, X - SPAN / 2, SPAN)
    for side in (-1.0, 1.0):  # the south (z < 0) and north galleries
        z_wall, z_front = side * Z, side * (Z - DEPTH)
        inward = (0.0, 0.0, -side)
        for level in (0, 1):
            y0 = level * STOREY
            y_slab = y0 + STOREY
            # The slab above this storey: a box from the wall to the arcade.
            za, zb = sorted((z_wall, z_front - side * 0.3))
            b.box(ceiling, (-X, y_slab - SLAB, za), (X, y_slab, zb))
            # Piers and the arcade wall with its arches between them.
            edges = np.concatenate([[-X], piers_x, [X]])
            for x in piers_x:
                lo = (x - PIER / 2, y0, z_front - PIER / 2)
                hi = (x + PIER / 2, y_slab - SLAB, z_front + PIER / 2)
                b.box(pier, lo, hi)
            for xa, xb in zip(edges[:-1], edges[1:]):
                xa, xb = xa + PIER / 2, xb - PIER / 2
                for z, n in (
                    (z_front - side * PIER / 2, inward),
                    (z_front + side * PIER / 2, (0, 0, side)),
                ):
                    _arch_face(b, pier, xa, xb, y0 + SPRING, y_slab - SLAB, z, n)
                _arch_soffit(b, pier, xa, xb, y0 + SPRING, z_front - PIER / 2, z_front + PIER / 2)
            if level == 1:  # banners hang from the first-floor slab into the courtyard
                for x in piers_x[1::2]:
                    zb_ = z_front - side * 0.6
                    b.quad(
                        banner,
                        [
                            (x - 1.2, STOREY - 4.5, zb_),
                            (x + 1.2, STOREY - 4.5, zb_),
                            (x + 1.2, STOREY - 0.5, zb_),
                            (x - 1.2, STOREY - 0.5, zb_),
                        ],
                        inward,
                    )
    sun = DirectionalLight(direction=(-0.3, -1.0, 0.45), irradiance=(3.2, 3.0, 2.7))
    cameras = {
        "gallery": Camera(position=(-14.0, 1.7, -10.5), target=(6.0, 2.2, -9.0), fov=60.0),
        "courtyard": Camera(position=(-17.0, 5.0, 0.0), target=(10.0, 3.0, 0.0), fov=65.0),
        "upper": Camera(position=(12.0, 8.0, 10.0), target=(-6.0, 6.5, 9.0), fov=60.0),
    }
    regions = {
        "south_gallery": ((-X, 0.0, -Z), (X, STOREY - SLAB, -(Z - DEPTH) - PIER)),
        "north_gallery": ((-X, 0.0, Z - DEPTH + PIER), (X, STOREY - SLAB, Z)),
        "courtyard_floor": ((-X, -0.01, -(Z - DEPTH)), (X, 0.01, Z - DEPTH)),
    }
    return Scene(
        [b.mesh("atrium")],
        b.materials,
        [sun],
        cameras["gallery"],
        "atrium",
        exposure=2.0,
        regions=regions,
        cameras=cameras,
    )
