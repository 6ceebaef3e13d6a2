"""Light volumes on the GPU.

A LightVolume is one shader storage buffer of 3 n^3 vec4 (float32): for each colour channel
c in R, G, B and each cell (x, y, z), the 4 SH coefficients of the cell's radiant intensity
[W/sr] at index (c n^3 + (z n + y) n + x). Storage buffers, not 3D images: on llvmpipe
image stores cost about five times a buffer store, and rgba16f image stores round toward
zero, which made the propagated sum drift darker step by step.

VolumeTextures are the 3 rgba32f 3D textures (R, G, B) that the shading samples with
hardware trilinear filtering; they are filled from a LightVolume by GPU-side copies. With
cascades, the cascades' volumes are stacked along z in the same textures (layer c holds
z = c n .. c n + n - 1), so that the shading needs 3 samplers however many cascades there are.
"""

from __future__ import annotations

import moderngl
import numpy as np

from ..grid import Grid
from ..settings import MAX_CASCADES  # the GLSL arrays' length (a compile-time define)

VEC4 = 16  # bytes


def cascade_uniforms(grids: list[Grid]) -> dict:
    """The cascades' placement for cascades.glsl, finest first."""
    origins = np.zeros((MAX_CASCADES, 3), np.float32)
    cells = np.zeros(MAX_CASCADES, np.float32)
    origins[: len(grids)] = [g.origin for g in grids]
    cells[: len(grids)] = [g.cell_size for g in grids]
    return {
        "cascade_count": len(grids),
        "cascade_origin": origins.tobytes(),
        "cascade_cell": cells.tobytes(),
    }


class LightVolume:
    def __init__(self, ctx: moderngl.Context, n: int):
        self.n = n
        self.buffer = ctx.buffer(reserve=self.nbytes)

    @property
    def nbytes(self) -> int:
        return 3 * self.n**3 * VEC4

    def bind(self, binding: int) -> None:
        self.buffer.bind_to_storage_buffer(binding)

    def read(self) -> np.ndarray:
        """(n, n, n, 3, 4) float32 indexed [x, y, z, rgb, sh]."""
        n = self.n
        a = np.frombuffer(self.buffer.read(), np.float32).reshape(3, n, n, n, 4)  # [c, z, y, x]
        return a.transpose(3, 2, 1, 0, 4)

    def write(self, volume: np.ndarray) -> None:
        v = np.asarray(volume, np.float32).transpose(3, 2, 1, 0, 4)  # [c, z, y, x, sh]
        self.buffer.write(np.ascontiguousarray(v).tobytes())

    def release(self) -> None:
        self.buffer.release()


class VolumeTextures:
    def __init__(self, ctx: moderngl.Context, n: int, layers: int = 1):
        self.ctx, self.n, self.layers = ctx, n, layers
        self.channels, self._staging = [], []
        for _ in range(3):
            tex = ctx.texture3d((n, n, n * layers), 4, dtype="f4")
            tex.filter = (moderngl.LINEAR, moderngl.LINEAR)
            tex.repeat_x = tex.repeat_y = tex.repeat_z = False  # clamp to edge
            self.channels.append(tex)
            self._staging.append(ctx.buffer(reserve=n**3 * VEC4))

    @property
    def layer_nbytes(self) -> int:
        """One cascade's share of the textures."""
        return 3 * self.n**3 * VEC4

    @property
    def nbytes(self) -> int:
        """The textures and their staging copies."""
        return (self.layers + 1) * self.layer_nbytes

    def upload(self, volume: LightVolume, layer: int = 0) -> None:
        n, size = self.n, self.n**3 * VEC4
        for c, (tex, staging) in enumerate(zip(self.channels, self._staging)):
            self.ctx.copy_buffer(staging, volume.buffer, size, read_offset=c * size)
            tex.write(staging, viewport=(0, 0, layer * n, n, n, n))

    def read(self) -> list[np.ndarray]:
        """Each layer as LightVolume.read() has it, (n, n, n, 3, 4) float32 [x, y, z, rgb, sh]."""
        n = self.n
        data = np.stack(
            [
                np.frombuffer(t.read(), np.float32).reshape(self.layers * n, n, n, 4)
                for t in self.channels
            ],
            axis=3,
        )  # [z, y, x, rgb, sh]
        return [data[c * n : (c + 1) * n].transpose(2, 1, 0, 3, 4) for c in range(self.layers)]

    def write(self, volumes) -> None:
        """The layers from volumes (n, n, n, 3, 4) each, laid out as read() returns them."""
        data = np.concatenate([np.asarray(v).transpose(2, 1, 0, 3, 4) for v in volumes], axis=0)
        for c, tex in enumerate(self.channels):
            tex.write(np.ascontiguousarray(data[:, :, :, c, :], np.float32).tobytes())

    def use(self, units: tuple[int, int, int]) -> None:
        """R, G, B to texture units `units` (a table's Bindings.rgb)."""
        for tex, unit in zip(self.channels, units, strict=True):
            tex.use(location=unit)

    def release(self) -> None:
        for obj in self.channels + self._staging:
            obj.release()
