"""Unshadowed point lights injected into the light volume (compute), one invocation a lamp."""

from __future__ import annotations

import math

import moderngl
import numpy as np

from ... import sh
from ...grid import Grid
from ..bindings import LAMP
from ..lamp_buffer import LampBuffer
from ..programs import Programs, set_uniforms
from .inject import SUMS, grid_uniforms

# Band 0 of a constant function I on the sphere: I * integral of Y00 = I * 4 pi Y00 = 2 sqrt(pi) I.
ISOTROPIC_BAND0 = 4.0 * math.pi * sh.Y00
BINDINGS = SUMS | LAMP


def max_coefficient_sum(intensities: np.ndarray) -> float:
    """The largest fixed-point sum the lamps can make in one cell: all in it, each with its
    largest channel [W/sr]; for the fixed-point scale of the injection. An isotropic lamp's
    largest coefficient is 2 sqrt(pi) I = 3.54 I, an emissive triangle's (a cosine lobe)
    (2 pi / 3) Y1 I = 1.02 I: the first bounds both."""
    if len(intensities) == 0:
        return 0.0
    return ISOTROPIC_BAND0 * float(np.max(intensities, axis=1).sum())


class PointLightPass:
    def __init__(self, ctx: moderngl.Context, programs: Programs):
        self.ctx = ctx
        self.program = programs.compute(
            "point_lights.glsl", {"ISOTROPIC_BAND0": repr(ISOTROPIC_BAND0)}, BINDINGS
        )

    def run(self, lamps: LampBuffer, grid: Grid, scale: float, sums: moderngl.Buffer):
        """Add every lamp inside `grid` to the injection sums `sums` (InjectPass.sums, at
        `scale` fixed-point units per W/sr), before InjectPass.resolve."""
        if lamps.count == 0:
            return
        set_uniforms(
            self.program, {**grid_uniforms(grid), "fixed_scale": scale, "lamp_count": lamps.count}
        )
        sums.bind_to_storage_buffer(BINDINGS["sums"])
        lamps.bind()
        self.program.run(math.ceil(lamps.count / 64))
        self.ctx.memory_barrier()
