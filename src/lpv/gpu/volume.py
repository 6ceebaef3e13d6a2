"""Light volumes on the GPU.

A LightVolume is one shader storage buffer of planes of n^3 vec4 (float32), the vec4 of cell
(x, y, z) of plane p at index (p n^3 + (z n + y) n + x). With 2 SH bands there are 3 planes:
the 4 coefficients of the cell's radiant intensity [W/sr] in R, G and B. With 3 bands
(9 coefficients) 7: R, G, B coefficients 0-3, then R, G, B coefficients 4-7, then
coefficient 8 of R, G and B (w unused). Storage buffers, not 3D images: on llvmpipe
image stores cost about five times a buffer store, and rgba16f image stores round toward
zero, which made the propagated sum drift darker step by step.

VolumeTextures are an rgba32f 3D texture per plane that the shading samples with
hardware trilinear filtering; they are filled from a LightVolume by GPU-side copies. With
cascades, the cascades' volumes are stacked along z in the same textures (layer c holds
z = c n .. c n + n - 1), so that the shading needs a sampler per plane however many
cascades there are.
"""

from __future__ import annotations

import moderngl
import numpy as np

from ..grid import Grid
from ..settings import MAX_CASCADES  # the GLSL arrays' length (a compile-time define)

VEC4 = 16  # bytes
PLANES = {2: 3, 3: 7}  # vec4 planes per SH band count


def _unpack(planes: np.ndarray) -> np.ndarray:
    """(P, ...cells, 4) planes -> (...cells, 3, K): K = 4 or 9 coefficients per colour."""
    rgb = np.stack(list(planes[:3]), -2)  # (..., 3, 4)
    if len(planes) == 3:
        return rgb
    band2 = np.concatenate([np.stack(list(planes[3:6]), -2), planes[6][..., :3, None]], -1)
    return np.concatenate([rgb, band2], -1)


def _pack(volume: np.ndarray) -> np.ndarray:
    """_unpack's inverse: (...cells, 3, K) -> (P, ...cells, 4)."""
    v = np.asarray(volume, np.float32)
    planes = [v[..., c, :4] for c in range(3)]
    if v.shape[-1] == 9:
        planes += [v[..., c, 4:8] for c in range(3)]
        planes.append(np.concatenate([v[..., :, 8], np.zeros(v.shape[:-2] + (1,), np.float32)], -1))
    return np.stack(planes)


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


def volume_bytes(n: int, bands: int = 2) -> int:
    """A LightVolume's (and a layer of VolumeTextures') size [bytes]: 48 n^3 with 2 SH
    bands, 112 n^3 with 3."""
    return PLANES[bands] * VEC4 * n**3


class LightVolume:
    def __init__(self, ctx: moderngl.Context, n: int, bands: int = 2):
        self.n, self.bands, self.planes = n, bands, PLANES[bands]
        self.buffer = ctx.buffer(reserve=self.nbytes)

    @property
    def nbytes(self) -> int:
        return volume_bytes(self.n, self.bands)

    def bind(self, binding: int) -> None:
        self.buffer.bind_to_storage_buffer(binding)

    def read(self) -> np.ndarray:
        """(n, n, n, 3, K) float32 indexed [x, y, z, rgb, sh], K = bands^2."""
        n = self.n
        a = np.frombuffer(self.buffer.read(), np.float32).reshape(self.planes, n, n, n, 4)
        return _unpack(a.transpose(0, 3, 2, 1, 4))  # planes were [p, z, y, x]

    def write(self, volume: np.ndarray) -> None:
        v = _pack(volume).transpose(0, 3, 2, 1, 4)  # [p, z, y, x, 4]
        self.buffer.write(np.ascontiguousarray(v).tobytes())

    def release(self) -> None:
        self.buffer.release()


class VolumeTextures:
    """`channels`: the textures, one per plane (the first 3, R, G and B's coefficients 0-3,
    are all that a 2-band reader needs)."""

    def __init__(self, ctx: moderngl.Context, n: int, layers: int = 1, bands: int = 2):
        self.ctx, self.n, self.layers, self.bands = ctx, n, layers, bands
        self.channels = []
        for _ in range(PLANES[bands]):
            tex = ctx.texture3d((n, n, n * layers), 4, dtype="f4")
            tex.filter = (moderngl.LINEAR, moderngl.LINEAR)
            tex.repeat_x = tex.repeat_y = tex.repeat_z = False  # clamp to edge
            self.channels.append(tex)
        # A plane's copy on its way from a LightVolume (one buffer, reused plane by plane).
        self._staging = ctx.buffer(reserve=n**3 * VEC4)

    @property
    def layer_nbytes(self) -> int:
        """One cascade's share of the textures."""
        return volume_bytes(self.n, self.bands)

    @property
    def nbytes(self) -> int:
        """The textures and their staging copy."""
        return self.layers * self.layer_nbytes + self._staging.size

    def upload(self, volume: LightVolume, layer: int = 0) -> None:
        n, size = self.n, self.n**3 * VEC4
        for c, tex in enumerate(self.channels):
            self.ctx.copy_buffer(self._staging, volume.buffer, size, read_offset=c * size)
            tex.write(self._staging, viewport=(0, 0, layer * n, n, n, n))

    def read(self) -> list[np.ndarray]:
        """Each layer as LightVolume.read() has it, (n, n, n, 3, K) float32 [x, y, z, rgb, sh]."""
        n = self.n
        planes = np.stack(
            [
                np.frombuffer(t.read(), np.float32).reshape(self.layers * n, n, n, 4)
                for t in self.channels
            ]
        )  # [p, z, y, x, 4]
        data = _unpack(planes.transpose(0, 3, 2, 1, 4))  # [x, y, z of all layers, rgb, sh]
        return [data[:, :, c * n : (c + 1) * n] for c in range(self.layers)]

    def write(self, volumes) -> None:
        """The layers from volumes (n, n, n, 3, K) each, laid out as read() returns them."""
        planes = np.concatenate([_pack(v).transpose(0, 3, 2, 1, 4) for v in volumes], axis=1)
        for tex, plane in zip(self.channels, planes, strict=True):
            tex.write(np.ascontiguousarray(plane).tobytes())

    def use(self, units: tuple[int, ...]) -> None:
        """R, G, B (and with 3 bands the band-2 planes) to texture units `units` (a table's
        Bindings.rgb, or as many units as the textures read); extra planes stay unbound."""
        for tex, unit in zip(self.channels, units):
            tex.use(location=unit)

    def release(self) -> None:
        for obj in self.channels + [self._staging]:
            obj.release()
