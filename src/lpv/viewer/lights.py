"""Light control: the scene's first light turned by an azimuth and an elevation offset (and
a spot light moved), made anew each frame from the original, so that nothing drifts."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ..scene.model import DirectionalLight, SpotLight

MAX_ELEVATION = 89.9  # degrees; at +-90 the azimuth is undefined


def _angles(d: np.ndarray) -> tuple[float, float]:
    """Azimuth (degrees, about +y, 0 along +x) and elevation (degrees above the horizon)."""
    return (
        math.degrees(math.atan2(-d[2], d[0])),
        math.degrees(math.asin(float(np.clip(d[1], -1.0, 1.0)))),
    )


def _direction(azimuth: float, elevation: float) -> np.ndarray:
    a, e = math.radians(azimuth), math.radians(elevation)
    return np.array([math.cos(e) * math.cos(a), math.sin(e), -math.cos(e) * math.sin(a)])


class LightRig:
    @staticmethod
    def can_steer(light) -> bool:
        """Lights with a direction to turn: a point light shines everywhere alike."""
        return isinstance(light, (DirectionalLight, SpotLight))

    def __init__(self, light):
        if not self.can_steer(light):
            raise TypeError(f"cannot steer a {type(light).__name__}")
        self.original = light
        self.reset()

    def reset(self):
        self.azimuth, self.elevation = _angles(self.original.direction)
        self.offset = np.zeros(3)  # spot light position offset [m]

    @property
    def is_spot(self) -> bool:
        return isinstance(self.original, SpotLight)

    def turn(self, d_azimuth: float, d_elevation: float = 0.0):
        self.azimuth = (self.azimuth + d_azimuth) % 360.0
        self.elevation = float(np.clip(self.elevation + d_elevation, -MAX_ELEVATION, MAX_ELEVATION))

    def light(self):
        """The light as it stands now (a new object: lights are plain data)."""
        d = _direction(self.azimuth, self.elevation)
        if self.is_spot:
            return replace(
                self.original, direction=d, position=self.original.position + self.offset
            )
        return replace(self.original, direction=d)
