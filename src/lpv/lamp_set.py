"""Unshadowed point lights ("massive lighting"): which of a scene's lights they are, which of
them a frame uses, and the range at which their direct light is cut off.

Units: a PointLight's intensity I is W/sr in every direction (its flux 4 pi I). On a surface
at distance d facing it, it gives the irradiance E = I / d^2 [W/m^2], and a diffuse surface
of albedo 1 the radiance L = E / pi [W/(m^2 sr)].

Range (the culling radius of the tiled direct pass). Mitsuba's point light reaches every
distance with 1/d^2; ours stops at the distance beyond which its light cannot show in the
picture: where a white surface facing it would get a displayed (exposure-scaled, linear)
value below CUTOFF_DISPLAY,
    exposure * (1 / pi) * I_max / d^2 < CUTOFF_DISPLAY
    <=>  d > sqrt(exposure I_max / (pi CUTOFF_DISPLAY)),
I_max the largest channel (Settings.light_cutoff is CUTOFF_DISPLAY; 0 means no cut-off).
The bias against the unbounded 1/d^2 is a loss: each lamp beyond its range leaves out less
than CUTOFF_DISPLAY / exposure of radiance at a point, but these tails add up over many
lamps (1/d^2 summed over lamps spread on a plane grows like the log of the distance): on
`lamps` the default cut-off loses 8-13% of the mean direct light (numpy, cut against
unbounded on the frame's G-buffer: 544 lamps -9.6% at 64x64, -12.9% at 96x54; 1000 lamps
-7.8% at 160x90), and a 10x coarser one (1e-2) 46% (docs/lamps.md#range-and-what-it-costs).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from operator import attrgetter

import numpy as np

from .reference.placement import world_vertices
from .scene.model import PointLight, Scene
from .settings import Settings

CUTOFF_DISPLAY = Settings.light_cutoff  # the default


def is_unshadowed(light) -> bool:
    return isinstance(light, PointLight) and not light.shadows


def split(scene: Scene) -> tuple[Scene, list]:
    """The scene with only its shadow-casting lights (those that get a shadow map and an
    RSM), and its unshadowed point lights. The same scene object when it has none."""
    lamps = [light for light in scene.lights if is_unshadowed(light)]
    if not lamps:
        return scene, []
    return replace(
        scene, lights=[light for light in scene.lights if not is_unshadowed(light)]
    ), lamps


@dataclass
class LampSet:
    """The lamps a frame uses, as arrays, brightest first: positions [m] (N, 3), intensities
    [W/sr] (N, 3), ranges [m] (N,), and axes (N, 3): zero for an isotropic lamp (a
    PointLight, intensity I in every direction), else the unit normal of an emissive
    triangle, whose intensity is I max(0, axis.w) (a Lambertian emitter; see emissive()),
    and soft (N,) [m^2], added to d^2 in the falloff (0 for a point light: exact 1/d^2)."""

    positions: np.ndarray
    intensities: np.ndarray
    ranges: np.ndarray
    axes: np.ndarray | None = None
    soft: np.ndarray | None = None

    def __post_init__(self):
        if self.axes is None:
            self.axes = np.zeros((len(self.positions), 3))
        if self.soft is None:
            self.soft = np.zeros(len(self.positions))

    def __len__(self) -> int:
        return len(self.positions)

    def packed(self) -> np.ndarray:
        """float32 (N, 12) as the shaders' Lamp struct: position, range; intensity, 0;
        axis, soft."""
        out = np.zeros((len(self), 12), np.float32)
        out[:, :3], out[:, 3], out[:, 4:7] = self.positions, self.ranges, self.intensities
        out[:, 8:11], out[:, 11] = self.axes, self.soft
        return out


def cutoff_range(
    intensities: np.ndarray, exposure: float, cutoff: float = CUTOFF_DISPLAY
) -> np.ndarray:
    """Culling radius [m] of lamps of intensities (N, 3) [W/sr] (derived above)."""
    i_max = np.max(np.asarray(intensities, np.float64), axis=-1)
    if cutoff == 0:
        return np.full(i_max.shape, np.inf)
    return np.sqrt(exposure * i_max / (math.pi * cutoff))


def emissive(scene: Scene) -> tuple:
    """Emissive triangles as lamps at their centroids: positions (T, 3), on-axis
    intensities (T, 3) [W/sr], axes (T, 3), the triangles' normals (their vertex normals'
    mean: the side that Mitsuba's `area` emitter and our display emit from), and soft (T,)
    [m^2]. A Lambertian emitter of radiance L and area A has the intensity
    I(w) = L A max(0, n.w), its flux pi L A; so has the lamp, with I = L A on its axis.
    Close to the triangle a point's 1/d^2 would diverge; a disc of the same area,
    radius^2 R^2 = A / pi, gives on its axis exactly E = pi L R^2 / (R^2 + d^2)
    = I / (d^2 + R^2): soft = R^2 is added to d^2. Exact far away (d >> the triangle);
    near it, approximate (one point, a disc, unshadowed). Vectorised per material range."""
    positions, intensities, axes = [np.zeros((0, 3))], [np.zeros((0, 3))], [np.zeros((0, 3))]
    soft = [np.zeros(0)]
    for mesh in scene.meshes:
        ranges = [
            (start, stop, np.asarray(scene.materials[m].emission))
            for start, stop, m in mesh.ranges
            if stop > start and any(scene.materials[m].emission)
        ]  # emission >= 0
        if not ranges:
            continue
        world_p, world_n = world_vertices(mesh)  # where the mesh's transform puts it
        for start, stop, emission in ranges:
            p = world_p[mesh.indices[start:stop]]  # (T, 3, 3)
            area = 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)
            n = world_n[mesh.indices[start:stop]].sum(axis=1)
            n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-30)
            positions.append(p.mean(axis=1))
            intensities.append(area[:, None] * emission)
            axes.append(n)
            soft.append(area / math.pi)
    return np.vstack(positions), np.vstack(intensities), np.vstack(axes), np.concatenate(soft)


def select(
    lamps: list, max_lights: int, exposure: float, cutoff: float = CUTOFF_DISPLAY, extra=None
) -> LampSet:
    """The `max_lights` brightest of the PointLights `lamps` and the (positions,
    intensities, axes, soft) of `extra` (emissive()), by their largest channel; ties
    keep their order. The objects' arrays are gathered with C-level map/stack, no Python
    loop body per light."""
    positions, intensities, axes = [np.zeros((0, 3))], [np.zeros((0, 3))], [np.zeros((0, 3))]
    soft = [np.zeros(0)]
    if lamps:
        positions.append(np.stack(list(map(attrgetter("position"), lamps))))
        intensities.append(np.stack(list(map(attrgetter("intensity"), lamps))))
        axes.append(np.zeros((len(lamps), 3))), soft.append(np.zeros(len(lamps)))
    if extra is not None:
        positions.append(extra[0]), intensities.append(extra[1])
        axes.append(extra[2]), soft.append(extra[3])
    positions, intensities, axes = np.vstack(positions), np.vstack(intensities), np.vstack(axes)
    soft = np.concatenate(soft)
    if len(positions) == 0:
        return LampSet(positions, intensities, np.zeros(0), axes, soft)
    order = np.argsort(-intensities.max(axis=1), kind="stable")[:max_lights]
    positions, intensities = positions[order], intensities[order]
    return LampSet(
        positions,
        intensities,
        cutoff_range(intensities, exposure, cutoff),
        axes[order],
        soft[order],
    )
