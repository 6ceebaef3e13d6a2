"""A good first picture of a file that brings no camera or no light (README: "First view").

Camera. The outside view (the whole scene's box seen from the front, above and to the right)
suits an object; a closed room seen from there is its outer shell. A scene is taken as a
room when, from the middle of its largest open space (the free voxel farthest from any
surface), at least ENCLOSED of the rays in every direction hit a surface that faces them
(a room's inner walls face in; a solid object's inside shows back faces, so a hollow
statue is not a room). A room gets a camera at EYE_HEIGHT of the way from the floor to the
ceiling there, backed up against the wall behind it and looking across the room along its
longest horizontal chord through that point, slightly down.

Light. A view from inside a room gets a point light (with shadows) below the ceiling, above
the middle of what the camera looks at, bright enough to give the floor below it the default
sun's irradiance; any other view gets the sun from behind the camera's shoulder, 50 degrees
up, so that what the camera sees is lit.
"""

from __future__ import annotations

import math

import numpy as np

from . import occupancy
from .model import Camera, DirectionalLight, PointLight

ENCLOSED = 0.8  # share of rays that must hit an inward-facing surface: a room
EYE_HEIGHT = 0.6  # of the way from floor to ceiling
LIGHT_HEIGHT = 0.85  # the room's light, of the way from floor to ceiling
SUN_IRRADIANCE = 3.0  # W/m^2, the default sun's
SUN_ELEVATION = 50.0  # degrees above the horizon
SUN_SIDE = 25.0  # degrees the sun comes from to the camera's left of straight behind it
ROOM_FOV = 60.0
RAYS = 256
AZIMUTHS = 32
UP = np.array([0.0, 1.0, 0.0])


def outside_camera(lo: np.ndarray, hi: np.ndarray) -> Camera:
    """The whole scene's box seen from the front (+z), above and to the right."""
    centre, size = (lo + hi) / 2, float(np.linalg.norm(hi - lo))
    eye = centre + np.array([0.35, 0.3, 1.0]) / np.linalg.norm([0.35, 0.3, 1.0]) * size * 1.1
    return Camera(position=eye, target=centre, fov=45.0)


def enclosure(grid: occupancy.Occupancy, point) -> float:
    """Share of rays from `point` that hit a surface facing back at them."""
    dirs = occupancy.sphere_directions(RAYS)
    distance, normals = grid.march(point, dirs)
    facing = np.einsum("ij,ij->i", normals, dirs) < 0
    return float(np.mean(np.isfinite(distance) & facing))


def _open_space(grid: occupancy.Occupancy) -> np.ndarray:
    """The free cell farthest from any filled cell, inside the scene's box (not padding)."""
    from scipy.ndimage import distance_transform_edt

    free = ~grid.filled
    clearance = distance_transform_edt(free)
    clearance[[0, -1], :, :] = clearance[:, [0, -1], :] = clearance[:, :, [0, -1]] = 0
    return np.array(np.unravel_index(int(np.argmax(clearance)), free.shape))


def _floor_ceiling(grid: occupancy.Occupancy, point) -> tuple[float, float]:
    down, _ = grid.march(point, -UP[None])
    up, _ = grid.march(point, UP[None])
    y = float(point[1])
    bottom = float(grid.origin[1]) + grid.cell
    top = float(grid.origin[1]) + grid.cell * (grid.filled.shape[1] - 1)
    lo = y - down[0] if np.isfinite(down[0]) else bottom
    hi = y + up[0] if np.isfinite(up[0]) else top
    return lo, hi


def room_camera(grid: occupancy.Occupancy) -> Camera | None:
    """A camera inside the room, or None when the scene is not a closed room."""
    centre = grid.centre(_open_space(grid))
    if enclosure(grid, centre) < ENCLOSED:
        return None
    floor, ceiling = _floor_ceiling(grid, centre)
    eye = np.array([centre[0], floor + EYE_HEIGHT * (ceiling - floor), centre[2]])
    angles = np.linspace(0, 2 * np.pi, AZIMUTHS, endpoint=False)
    dirs = np.stack([np.sin(angles), np.zeros_like(angles), np.cos(angles)], axis=1)
    reach, _ = grid.march(eye, dirs)
    span = float(np.max(grid.filled.shape)) * grid.cell
    reach = np.minimum(reach, span)
    chord = reach + np.roll(reach, AZIMUTHS // 2)
    view = int(np.argmax(chord))
    back = (view + AZIMUTHS // 2) % AZIMUTHS
    # Back up towards the wall behind, keeping a cell and a half clear of it.
    position = eye + dirs[back] * max(0.9 * (reach[back] - 1.5 * grid.cell), 0.0)
    target = eye + dirs[view] * reach[view]
    target[1] = floor + 0.4 * (ceiling - floor)
    return Camera(position=position, target=target, fov=ROOM_FOV)


def first_camera(scene, grid: occupancy.Occupancy | None = None) -> Camera:
    """The room camera for a closed room, else the outside view."""
    grid = grid or occupancy.build(scene)
    room = room_camera(grid)
    return room if room is not None else outside_camera(*scene.bounds())


def first_light(scene, camera: Camera, grid: occupancy.Occupancy | None = None):
    """A light that reaches what `camera` sees (see the module's docstring)."""
    grid = grid or occupancy.build(scene)
    if enclosure(grid, camera.position) >= ENCLOSED:
        hit, _ = grid.march(camera.position, camera.forward[None])
        ahead = min(float(hit[0]), float(np.linalg.norm(camera.target - camera.position)))
        middle = camera.position + camera.forward * (0.5 * ahead if math.isfinite(ahead) else 0.0)
        floor, ceiling = _floor_ceiling(grid, middle)
        height = LIGHT_HEIGHT * (ceiling - floor)
        position = np.array([middle[0], floor + height, middle[2]])
        return PointLight(position=position, intensity=(SUN_IRRADIANCE * height**2,) * 3)
    forward = camera.forward.copy()
    forward[1] = 0.0
    if np.linalg.norm(forward) < 1e-6:  # looking straight down or up
        forward = np.array([0.0, 0.0, -1.0])
    forward /= np.linalg.norm(forward)
    side = math.radians(SUN_SIDE)
    left = np.cross(UP, forward)
    horizontal = math.cos(side) * forward - math.sin(side) * left
    elevation = math.radians(SUN_ELEVATION)
    direction = math.cos(elevation) * horizontal - math.sin(elevation) * UP
    return DirectionalLight(direction=direction, irradiance=(SUN_IRRADIANCE,) * 3)


def complete(scene, camera: Camera | None, light: bool = True):
    """`scene` seen through `camera` (the file's), else through first_camera; with
    first_light added if `light` and it has no lights. The voxel grid is built only if needed."""
    grid = None
    if camera is None or (light and not scene.lights):
        grid = occupancy.build(scene)
    scene.camera = camera if camera is not None else first_camera(scene, grid)
    if light and not scene.lights:
        scene.lights = [first_light(scene, scene.camera, grid)]
    return scene
