"""Unshadowed point lights ("massive lighting"): which of a scene's lights they are, which of
them a frame uses, and the range at which their direct light is cut off.

Units: a PointLight's intensity I is W/sr in every direction (its flux 4 pi I). On a surface
at distance d facing it, it gives the irradiance E = I / d^2 [W/m^2], and a diffuse surface
of albedo 1 the radiance L = E / pi [W/(m^2 sr)].

Range (the culling radius of the tiled direct pass). Mitsuba's point light reaches every
distance with 1/d^2; ours stops at the distance beyond which its light cannot show in the
picture: where a white surface facing it would get a displayed (exposure-scaled, linear)
value below CUTOFF_DISPLAY,
    exposure * (1 / pi) * I_max / d^2 < CUTOFF_DISPLAY  <=>  d > sqrt(exposure I_max / (pi CUTOFF_DISPLAY)),
I_max the largest channel (Settings.light_cutoff is CUTOFF_DISPLAY; 0 means no cut-off).
The bias against the unbounded 1/d^2 is a loss: each lamp beyond its range leaves out less
than CUTOFF_DISPLAY / exposure of radiance at a point, but these tails add up over many
lamps (1/d^2 summed over lamps spread on a plane grows like the log of the distance): on
`lamps` the default cut-off loses 13% of the mean direct light (benchmarks/README.md).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from operator import attrgetter

import numpy as np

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
    return replace(scene, lights=[light for light in scene.lights if not is_unshadowed(light)]), lamps


@dataclass
class LampSet:
    """The lamps a frame uses, as arrays: positions [m] (N, 3), intensities [W/sr] (N, 3),
    ranges [m] (N,), brightest first."""
    positions: np.ndarray
    intensities: np.ndarray
    ranges: np.ndarray

    def __len__(self) -> int:
        return len(self.positions)

    def packed(self) -> np.ndarray:
        """float32 (N, 8) as the shaders' Lamp struct: position, range; intensity, 0."""
        out = np.zeros((len(self), 8), np.float32)
        out[:, :3], out[:, 3], out[:, 4:7] = self.positions, self.ranges, self.intensities
        return out


def cutoff_range(intensities: np.ndarray, exposure: float,
                 cutoff: float = CUTOFF_DISPLAY) -> np.ndarray:
    """Culling radius [m] of lamps of intensities (N, 3) [W/sr] (derived above)."""
    i_max = np.max(np.asarray(intensities, np.float64), axis=-1)
    if cutoff == 0:
        return np.full(i_max.shape, np.inf)
    return np.sqrt(exposure * i_max / (math.pi * cutoff))


def select(lamps: list, max_lights: int, exposure: float,
           cutoff: float = CUTOFF_DISPLAY) -> LampSet:
    """The `max_lights` brightest lamps (by their largest channel; ties keep scene order).
    The objects' arrays are gathered with C-level map/stack, no Python loop body per light."""
    if not lamps:
        empty = np.zeros((0, 3))
        return LampSet(empty, empty, np.zeros(0))
    positions = np.stack(list(map(attrgetter("position"), lamps)))
    intensities = np.stack(list(map(attrgetter("intensity"), lamps)))
    order = np.argsort(-intensities.max(axis=1), kind="stable")[:max_lights]
    positions, intensities = positions[order], intensities[order]
    return LampSet(positions, intensities, cutoff_range(intensities, exposure, cutoff))
