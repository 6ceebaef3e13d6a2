"""The luminance histogram of a frame's linear colour, on the GPU: BINS counts come back,
not the image (lpv/exposure.py turns them into an exposure)."""

from __future__ import annotations

import moderngl
import numpy as np

from ... import exposure
from ..bindings import Bindings
from ..programs import Programs

BINDINGS = Bindings(textures={"color_map": 0}, buffers={"histogram": 0})


class HistogramPass:
    def __init__(self, ctx: moderngl.Context, programs: Programs):
        self.ctx = ctx
        self.program = programs.compute(
            "luminance_histogram.glsl", exposure.SHADER_DEFINES, BINDINGS
        )
        self.counts = ctx.buffer(reserve=4 * exposure.BINS)

    def run(self, color: moderngl.Texture) -> np.ndarray:
        """(BINS,) int64 pixel counts of `color`'s luminance (exposure.bin_edges)."""
        self.counts.clear()
        self.counts.bind_to_storage_buffer(BINDINGS["histogram"])
        color.use(BINDINGS["color_map"])
        w, h = color.size
        self.program.run((w + 15) // 16, (h + 15) // 16, 1)
        self.ctx.memory_barrier(moderngl.SHADER_STORAGE_BARRIER_BIT)
        return np.frombuffer(self.counts.read(), np.uint32).astype(np.int64)

    def release(self):
        self.counts.release()
