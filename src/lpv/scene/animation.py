"""Animations: functions of the time t [s] to {mesh name: 4x4 object -> world transform},
kept as Scene.animation and applied by Scene.pose(t)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import transforms


@dataclass(frozen=True)
class Slide:
    """Mesh `name` slides by `offset` [m] and back once per `period_s` [s], easing in and out
    (a cosine): at rest at t = 0, so the first frame of an animation is the still scene."""

    name: str
    offset: tuple
    period_s: float

    def __call__(self, t: float) -> dict:
        along = (1.0 - math.cos(2.0 * math.pi * t / self.period_s)) / 2.0
        return {self.name: transforms.translation(along * np.asarray(self.offset, np.float64))}
