"""Built-in scenes, built in code so that they need no data files."""

from __future__ import annotations

import numpy as np

from .. import transforms
from .animation import Slide
from .model import Camera, DirectionalLight, Material, Mesh, PointLight, Scene, SpotLight


class _Builder:
    """Collects triangles per material and emits one Mesh with a range per material."""

    def __init__(self):
        self.materials: list[Material] = []
        self.parts: dict[int, list] = {}

    def material(self, name, albedo, **maps) -> int:
        """A material (texture=, opacity=, roughness=, ... as Material takes them); returns
        its index."""
        self.materials.append(Material(name=name, albedo=albedo, **maps))
        return len(self.materials) - 1

    def quad(self, mat: int, corners, normal):
        """Four corners in order around the quad; `normal` is its front side."""
        p = np.asarray(corners, np.float64)
        n = np.asarray(normal, np.float64)
        n = n / np.linalg.norm(n)
        uv = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], np.float64)
        # Wind counter-clockwise seen from the front, whatever order the caller used.
        if np.dot(np.cross(p[1] - p[0], p[2] - p[0]), n) < 0:
            p, uv = p[::-1], uv[::-1]
        self.parts.setdefault(mat, []).append((p, np.tile(n, (4, 1)), uv, [[0, 1, 2], [0, 2, 3]]))

    def transformed_cube(self, mat: int, rows):
        """Mitsuba's `cube` ([-1, 1]^3, outward normals) under a 3x4 affine `rows`."""
        m = np.asarray(rows, np.float64).reshape(3, 4)
        lin, t = m[:, :3], m[:, 3]
        normals = transforms.normal_matrix(lin)
        for axis in range(3):
            for sign in (-1.0, 1.0):
                n = np.zeros(3)
                n[axis] = sign
                u, v = np.eye(3)[(axis + 1) % 3], np.eye(3)[(axis + 2) % 3]
                local = [n + a * u + b * v for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
                world = [lin @ q + t for q in local]
                self.quad(mat, world, normals @ n)

    def box(self, mat: int, lo, hi):
        lo, hi = np.asarray(lo, float), np.asarray(hi, float)
        c, h = (lo + hi) / 2, (hi - lo) / 2
        self.transformed_cube(mat, np.hstack([np.diag(h), c[:, None]]))

    def mesh(self, name: str) -> Mesh:
        """The triangles added since the last mesh() as one Mesh."""
        pos, nrm, uvs, idx, ranges = [], [], [], [], []
        base, tri = 0, 0
        for mat in sorted(self.parts):
            start = tri
            for p, n, uv, faces in self.parts[mat]:
                pos.append(p), nrm.append(n), uvs.append(uv)
                idx.append(np.asarray(faces) + base)
                base += len(p)
                tri += len(faces)
            ranges.append((start, tri, mat))
        self.parts = {}
        return Mesh(np.vstack(pos), np.vstack(nrm), np.vstack(idx), np.vstack(uvs), ranges, name)


def cornell() -> Scene:
    """Mitsuba's Cornell box, lit by a spot light under the ceiling pointing down.

    Geometry, colours and camera of `mi.cornell_box()` (values in REFERENCE.md). The area
    light is replaced by a spot at (0, 0.95, 0) whose 60 degree cone lights the floor, the
    boxes and the lower walls; the ceiling lies outside any cone pointing down, so it
    receives indirect light alone. The tall box is a mesh of its own, "tall box": its
    animation (`--animate`) slides it under the spot from beside the red wall to beside
    the green one and back, every 2 s.
    """
    b = _Builder()
    white = b.material("white", (0.885809, 0.698859, 0.666422))
    red = b.material("red", (0.570068, 0.0430135, 0.0443706))
    green = b.material("green", (0.105421, 0.37798, 0.076425))
    b.quad(white, [(-1, -1, -1), (1, -1, -1), (1, -1, 1), (-1, -1, 1)], (0, 1, 0))  # floor
    b.quad(white, [(-1, 1, -1), (1, 1, -1), (1, 1, 1), (-1, 1, 1)], (0, -1, 0))  # ceiling
    b.quad(white, [(-1, -1, -1), (1, -1, -1), (1, 1, -1), (-1, 1, -1)], (0, 0, 1))  # back
    b.quad(red, [(-1, -1, -1), (-1, 1, -1), (-1, 1, 1), (-1, -1, 1)], (1, 0, 0))
    b.quad(green, [(1, -1, -1), (1, 1, -1), (1, 1, 1), (1, -1, 1)], (-1, 0, 0))
    b.transformed_cube(
        white, [[0.286891, 0, -0.0877115, 0.335], [0, 0.3, 0, -0.7], [0.0877115, 0, 0.286891, 0.38]]
    )
    room = b.mesh("cornell")
    b.transformed_cube(
        white, [[0.28491, 0, 0.0939491, -0.33], [0, 0.61, 0, -0.4], [-0.0939491, 0, 0.28491, -0.28]]
    )
    tall = b.mesh("tall box")
    # 0.9 m right stops 5 cm short of the green wall; 0.2 m back keeps it at least 5 cm
    # from the short box all the way (a straight slide would cut through its corner).
    slide = Slide("tall box", offset=(0.9, 0.0, -0.2), period_s=2.0)
    # The on-axis intensity of Mitsuba's area light, L * A = (18.387, 13.9873, 6.75357) W/m^2/sr
    # * 0.46 m * 0.38 m; this cone then emits about 1.1 x that light's power pi L A.
    spot = SpotLight(
        position=(0.0, 0.95, 0.0),
        direction=(0, -1, 0),
        intensity=(3.2140476, 2.4449800, 1.1805240),
        cutoff_angle=60.0,
        beam_width=50.0,
    )
    camera = Camera(position=(0, 0, 3.9), target=(0, 0, 0), up=(0, 1, 0), fov=39.3077)
    regions = {
        "floor": ((-1, -1.01, -1), (1, -0.99, 1)),
        "ceiling": ((-1, 0.99, -1), (1, 1.01, 1)),
        "back": ((-1, -1, -1.01), (1, 1, -0.99)),
        "red_wall": ((-1.01, -1, -1), (-0.99, 1, 1)),
        "green_wall": ((0.99, -1, -1), (1.01, 1, 1)),
    }
    return Scene(
        [room, tall],
        b.materials,
        [spot],
        camera,
        "cornell",
        exposure=4.0,
        regions=regions,
        animation=slide,
    )


def _room_materials(b: _Builder) -> list[int]:
    """The furnished room's materials (sunroom, lamp): wall, floor, ceiling, sofa, cabinet."""
    return [
        b.material(name, albedo)
        for name, albedo in (
            ("wall", (0.8, 0.78, 0.74)),
            ("floor", (0.6, 0.45, 0.3)),
            ("ceiling", (0.85, 0.85, 0.85)),
            ("sofa", (0.7, 0.15, 0.1)),
            ("cabinet", (0.2, 0.3, 0.6)),
        )
    ]


def _room(b: _Builder, floor: int, ceiling: int, wall: int, lo, hi, open_x1: bool = False):
    """The floor, ceiling and walls of the box room [lo, hi], facing in; with `open_x1` the
    +x wall is left for the caller (sunroom's, with its window)."""
    (x0, y0, z0), (x1, y1, z1) = lo, hi
    b.quad(floor, [(x0, y0, z0), (x1, y0, z0), (x1, y0, z1), (x0, y0, z1)], (0, 1, 0))
    b.quad(ceiling, [(x0, y1, z0), (x1, y1, z0), (x1, y1, z1), (x0, y1, z1)], (0, -1, 0))
    b.quad(wall, [(x0, y0, z0), (x1, y0, z0), (x1, y1, z0), (x0, y1, z0)], (0, 0, 1))
    b.quad(wall, [(x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1)], (0, 0, -1))
    b.quad(wall, [(x0, y0, z0), (x0, y1, z0), (x0, y1, z1), (x0, y0, z1)], (1, 0, 0))
    if not open_x1:
        b.quad(wall, [(x1, y0, z0), (x1, y1, z0), (x1, y1, z1), (x1, y0, z1)], (-1, 0, 0))


def sunroom() -> Scene:
    """A closed room lit by the sun through one window.

    The room is 4 x 2.8 x 4 m inside. Its shell is 0.1 m thick and black outside, so that
    sunlight on the outside does not become bounce light that a volume without occlusion
    would leak inside. The sun comes in through a window in the +x wall and lights a patch
    of the floor; everything else is lit indirectly.
    """
    b = _Builder()
    wall, floor, ceiling, sofa, cabinet = _room_materials(b)
    x0, x1, y0, y1, z0, z1 = -2.0, 2.0, 0.0, 2.8, -2.0, 2.0
    wy0, wy1, wz0, wz1 = 1.0, 2.2, -0.8, 0.8  # the window in the +x wall
    _room(b, floor, ceiling, wall, (x0, y0, z0), (x1, y1, z1), open_x1=True)
    for ya, yb, za, zb in (
        (y0, wy0, z0, z1),
        (wy1, y1, z0, z1),
        (wy0, wy1, z0, wz0),
        (wy0, wy1, wz1, z1),
    ):
        b.quad(wall, [(x1, ya, za), (x1, yb, za), (x1, yb, zb), (x1, ya, zb)], (-1, 0, 0))
    shell = _black_shell(b, (x0, y0, z0), (x1, y1, z1), skip=("+x",))
    t, e = 0.1, 1e-3
    for ya, yb, za, zb in (
        (y0 - t, wy0, z0 - t, z1 + t),
        (wy1, y1 + t, z0 - t, z1 + t),
        (wy0, wy1, z0 - t, wz0),
        (wy0, wy1, wz1, z1 + t),
    ):
        b.box(shell, (x1 + e, ya, za), (x1 + t, yb, zb))
    b.box(sofa, (-1.95, 0.0, -1.6), (-1.2, 0.7, -0.2))
    b.box(cabinet, (1.2, 0.0, 1.3), (1.9, 1.8, 1.9))
    sun = DirectionalLight(direction=(-1.0, -0.7, 0.25), irradiance=(3.0, 2.85, 2.6))
    camera = Camera(position=(-1.85, 1.6, 1.85), target=(1.0, 0.6, -0.6), fov=60.0)
    regions = {  # what the camera sees
        "ceiling": ((x0, y1 - 0.01, z0), (x1, y1 + 0.01, z1)),
        "window_wall": ((x1 - 0.01, y0, z0), (x1 + 0.01, y1, z1)),
        "left_wall": ((x0, y0, z0 - 0.01), (x1, y1, z0 + 0.01)),
        "floor": ((x0, y0 - 0.01, z0), (x1, y0 + 0.01, z1)),
    }
    # Metered (lpv/exposure.py): the fixed 1.5 it had left all but the sun patch near black.
    return Scene(
        [b.mesh("sunroom")], b.materials, [sun], camera, "sunroom", exposure=None, regions=regions
    )


def _black_shell(b: _Builder, lo, hi, t: float = 0.1, e: float = 1e-3, skip=()):
    """Black slabs just outside the box [lo, hi] (1 mm gap against z-fighting), one per
    side except those named in `skip` ("-x", "+y", ...). Sunlight that lands on a black
    surface reflects nothing, so it cannot leak inside as bounce light."""
    shell = b.material("shell", (0.0, 0.0, 0.0))
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    for axis in range(3):
        for sign, bound in ((-1, lo), (1, hi)):
            if f"{'-+'[sign > 0]}{'xyz'[axis]}" in skip:
                continue
            a, c = lo - t, hi + t
            a[axis], c[axis] = (
                (bound[axis] - t, bound[axis] - e)
                if sign < 0
                else (bound[axis] + e, bound[axis] + t)
            )
            b.box(shell, a, c)
    return shell


def leak() -> Scene:
    """Two rooms side by side, only one of them sunlit, sharing a wall thinner than a cell.
    Cameras: dark_room (the shared wall from the dark room's side).

    Rooms 3 x 2.5 x 3 m at x in [-3, 0] (lit, through a hole in its roof) and [0, 3]
    (closed but for its front); both fronts are open towards the camera. The shared wall at
    x = 0 has no thickness. Without occlusion the volume carries the lit room's bounce light
    through it; the path tracer's dark room receives almost none.
    """
    b = _Builder()
    wall = b.material("wall", (0.75, 0.75, 0.75))
    floor = b.material("floor", (0.7, 0.6, 0.45))
    x0, xm, x1, y0, y1, z0, z1 = -3.0, 0.0, 3.0, 0.0, 2.5, -1.5, 1.5
    hx0, hx1, hz0, hz1 = -2.2, -0.8, -0.8, 0.5  # the hole in the lit room's roof
    b.quad(floor, [(x0, y0, z0), (x1, y0, z0), (x1, y0, z1), (x0, y0, z1)], (0, 1, 0))
    b.quad(wall, [(x0, y0, z0), (x1, y0, z0), (x1, y1, z0), (x0, y1, z0)], (0, 0, 1))
    b.quad(wall, [(x0, y0, z0), (x0, y1, z0), (x0, y1, z1), (x0, y0, z1)], (1, 0, 0))
    b.quad(wall, [(x1, y0, z0), (x1, y1, z0), (x1, y1, z1), (x1, y0, z1)], (-1, 0, 0))
    b.quad(wall, [(xm, y0, z0), (xm, y1, z0), (xm, y1, z1), (xm, y0, z1)], (1, 0, 0))
    b.quad(wall, [(xm, y1, z0), (x1, y1, z0), (x1, y1, z1), (xm, y1, z1)], (0, -1, 0))
    for xa, xb, za, zb in (
        (x0, hx0, z0, z1),
        (hx1, xm, z0, z1),
        (hx0, hx1, z0, hz0),
        (hx0, hx1, hz1, z1),
    ):
        b.quad(wall, [(xa, y1, za), (xb, y1, za), (xb, y1, zb), (xa, y1, zb)], (0, -1, 0))
    shell = _black_shell(b, (x0, y0, z0), (x1, y1, z1), skip=("+z", "+y"))
    e, t = 1e-3, 0.1
    for xa, xb, za, zb in (
        (x0 - t, hx0, z0 - t, z1),
        (hx1, x1 + t, z0 - t, z1),
        (hx0, hx1, z0 - t, hz0),
        (hx0, hx1, hz1, z1),
    ):
        b.box(shell, (xa, y1 + e, za), (xb, y1 + t, zb))
    sun = DirectionalLight(direction=(0.45, -1.0, 0.3), irradiance=(3.0, 2.9, 2.7))
    camera = Camera(position=(-0.9, 1.4, 5.0), target=(0.3, 1.0, 0.0), fov=55.0)
    # From the dark room's side: the shared wall's dark face, which the volume lights from
    # behind where the lookup reads the lit room's cells across it (what damping is for).
    cameras = {"dark_room": Camera(position=(2.4, 1.4, 5.0), target=(-0.4, 1.0, 0.0), fov=55.0)}
    regions = {
        "lit_room": ((x0, y0, z0), (xm - 0.01, y1, z1)),
        "dark_room": ((xm + 0.01, y0, z0), (x1, y1, z1)),
        "shared_wall": ((xm - 0.01, y0, z0), (xm + 0.01, y1, z1)),
    }
    return Scene(
        [b.mesh("leak")],
        b.materials,
        [sun],
        camera,
        "leak",
        exposure=4.0,
        regions=regions,
        cameras=cameras,
    )


def lamp() -> Scene:
    """Two closed rooms joined by a door, lit only by a shadowed lamp (a point light) in one.

    Inside 6 x 2.6 x 4 m (x in [-3, 3], y in [0, 2.6], z in [-2, 2]), split at x = 0 by a
    partition 0.1 m thick with a door 0.9 m wide and 2 m high (z in [-0.45, 0.45]). The
    lamp hangs at (-1.6, 2.1, 0.6) in the left room: the right room gets direct light only
    through the door, on a patch of its floor and a band of its far wall; the partition's
    shadow covers the rest of it (the region "shadowed_floor" is lit by bounces alone:
    every ray from the lamp to it meets the partition at z > 0.45). Nothing is outside the
    rooms, so no shell is needed: the lamp lights only their insides.
    """
    b = _Builder()
    wall, floor, ceiling, sofa, cabinet = _room_materials(b)
    x0, x1, y0, y1, z0, z1 = -3.0, 3.0, 0.0, 2.6, -2.0, 2.0
    t, dz, dy = 0.05, 0.45, 2.0  # half the partition's thickness; the door's half width, height
    _room(b, floor, ceiling, wall, (x0, y0, z0), (x1, y1, z1))
    b.box(wall, (-t, y0, z0), (t, y1, -dz))  # the partition either side of the door
    b.box(wall, (-t, y0, dz), (t, y1, z1))
    b.box(wall, (-t, dy, -dz), (t, y1, dz))  # and above it
    b.box(sofa, (-2.9, 0.0, -1.9), (-2.1, 0.7, -0.6))
    b.box(cabinet, (2.2, 0.0, -1.9), (2.9, 1.6, -1.2))
    light = PointLight(position=(-1.6, 2.1, 0.6), intensity=(3.0, 2.6, 2.0), shadows=True)
    camera = Camera(position=(-2.8, 1.6, -1.7), target=(0.6, 0.8, 0.4), fov=65.0)
    cameras = {"dark_room": Camera(position=(2.8, 1.8, 0.0), target=(0.3, 0.3, 1.0), fov=70.0)}
    e = 0.01
    regions = {
        "lamp_room": ((x0, y0, z0), (-t - e, y1, z1)),
        "dark_room": ((t + e, y0, z0), (x1, y1, z1)),
        "lit_floor": ((0.8, y0 - e, -0.6), (1.4, y0 + e, 0.1)),  # lit through the door
        "shadowed_floor": ((t + e, y0 - e, 1.0), (1.5, y0 + e, z1)),
        "ceiling": ((x0, y1 - e, z0), (x1, y1 + e, z1)),
    }
    return Scene(
        [b.mesh("lamp")],
        b.materials,
        [light],
        camera,
        "lamp",
        exposure=3.0,
        regions=regions,
        cameras=cameras,
    )


def atrium() -> Scene:
    """An open courtyard 40 x 16 x 25 m, two storeys of arcades, textured, with banners."""
    from .atrium_scene import atrium as build  # a module of its own: it is the largest scene

    return build()


def glossy() -> Scene:
    """A glossy floor next to a red wall (scene/glossy_scene.py)."""
    from .glossy_scene import glossy as build

    return build()


def lamps() -> Scene:
    """A market hall at night lit by 544 small coloured unshadowed point lights."""
    from .lamps_scene import lamps as build

    return build()


BUILTIN = {
    "atrium": atrium,
    "cornell": cornell,
    "glossy": glossy,
    "lamp": lamp,
    "lamps": lamps,
    "leak": leak,
    "sunroom": sunroom,
}
