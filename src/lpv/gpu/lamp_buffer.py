"""The frame's unshadowed point lights on the GPU: one storage buffer, written once per frame
and read by the injection (passes/point_lights.py) and the tiled direct light
(passes/tiled_direct.py). Layout: lamp.glsl's Lamp struct, 48 bytes a lamp."""

from __future__ import annotations

import moderngl

from ..lamp_set import LampSet
from .bindings import LAMP

LAMP_BYTES = 48


class LampBuffer:
    def __init__(self, ctx: moderngl.Context):
        self.ctx = ctx
        self.buffer = ctx.buffer(reserve=LAMP_BYTES)
        self.count = 0

    def upload(self, lamps: LampSet) -> None:
        data = lamps.packed().tobytes()
        if len(data) > self.buffer.size:
            self.buffer.orphan(len(data))
        if data:
            self.buffer.write(data)
        self.count = len(lamps)

    def bind(self) -> None:
        self.buffer.bind_to_storage_buffer(LAMP["lamps"])

    def release(self) -> None:
        self.buffer.release()
