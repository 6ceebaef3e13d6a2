"""Shadow maps: depth from each light view, sampled with hardware comparison for PCF.

A shadowed point light is six views (gpu/lights.py point_faces), drawn one after the other
into the six tiles of one depth atlas, 3 x 2 faces of shadow_map^2 texels: face f is tile
(f mod 3, f div 3). moderngl 5 refuses a depth cube map as a depth attachment ("invalid
depth attachment") and cannot attach one layer of an array; and one texture, unlike six,
lets the direct pass look every pixel up in its own face without a branch per face (six
samplers behind a switch were slower: docs/direct_light.md#shadow-atlases). Memory:
6 x shadow_map^2 x 4 bytes per point light.

A sun with shadow cascades (gpu/lights.py cascade_views) is drawn the same way, cascade c
into tile (c mod cols, c div cols) of one atlas of cascade_tiles(K): K x shadow_map^2 x 4
bytes per sun (16 MiB for 4 cascades of 1024^2)."""

from __future__ import annotations

import moderngl

from ... import transforms
from ...errors import InputError
from ..bindings import ALPHA_MASK
from ..lights import POINT, view_groups
from ..programs import Programs

ATLAS_TILES = (3, 2)  # faces across and up the atlas


def cascade_tiles(count: int, size: int, max_side: int) -> tuple[int, int]:
    """(across, up) tiles of a sun's cascade atlas: a row of `count` maps of `size`^2 where
    the driver's largest texture side `max_side` allows, else as many rows as needed."""
    across = max(1, min(count, max_side // size))
    up = -(-count // across)
    if up * size > max_side:
        raise InputError(
            f"{count} shadow cascades of {size}^2 do not fit this OpenGL's "
            f"largest texture ({max_side}^2): use a smaller --shadow-map or "
            f"fewer --shadow-cascades"
        )
    return across, up


def group_tiles(group, size: int, max_side: int) -> tuple[int, int]:
    """The tiles of the map a group of views (view_groups) is drawn into."""
    if group[0].kind == POINT:
        return ATLAS_TILES
    return cascade_tiles(len(group), size, max_side) if len(group) > 1 else (1, 1)


def _depth(ctx, size) -> moderngl.Texture:
    depth = ctx.depth_texture(size)
    depth.compare_func = "<="
    depth.filter = (moderngl.LINEAR, moderngl.LINEAR)
    depth.repeat_x = depth.repeat_y = False
    return depth


class ShadowPass:
    def __init__(self, ctx: moderngl.Context, programs: Programs, size: int):
        self.ctx = ctx
        self.size = size
        self.max_side = int(ctx.info.get("GL_MAX_TEXTURE_SIZE") or 16384)
        self.program = programs.surface("shadow.glsl", ALPHA_MASK)
        # One depth map per light, of tiles_by_light's tiles: a spot's or uncascaded sun's
        # one view, a point light's six faces, a sun's cascades.
        self.maps: list[moderngl.Texture] = []
        self.tiles: list[tuple[int, int]] = []
        self._fbos: list[moderngl.Framebuffer] = []

    def _ensure(self, index: int, tiles: tuple[int, int]):
        if index < len(self.maps) and self.tiles[index] == tiles:
            return
        if index < len(self.maps):
            self._fbos[index].release()
            self.maps[index].release()
        depth = _depth(self.ctx, (tiles[0] * self.size, tiles[1] * self.size))
        fbo = self.ctx.framebuffer(depth_attachment=depth)
        if index < len(self.maps):
            self.maps[index], self.tiles[index], self._fbos[index] = depth, tiles, fbo
        else:
            self.maps.append(depth), self.tiles.append(tiles), self._fbos.append(fbo)

    def _draw(self, buffers, scene, view):
        self.program.set({"view_proj": transforms.gl_bytes(view.view_proj)})
        buffers.draw(scene, self.program, materials=False)

    def run(self, buffers, scene, views) -> list[moderngl.Texture]:
        """The shadow map of each view: the views of a point light (its faces) or of a sun's
        cascades each get their light's atlas, tile by tile."""
        self.ctx.enable(moderngl.DEPTH_TEST)
        self.ctx.disable(moderngl.CULL_FACE | moderngl.BLEND)
        out = []
        for index, group in enumerate(view_groups(views)):
            tiles = group_tiles(group, self.size, self.max_side)
            self._ensure(index, tiles)
            fbo = self._fbos[index]
            fbo.use()
            fbo.clear(depth=1.0)
            for tile, view in enumerate(group):
                x, y = tile % tiles[0], tile // tiles[0]
                fbo.viewport = (x * self.size, y * self.size, self.size, self.size)
                self._draw(buffers, scene, view)
            out += [self.maps[index]] * len(group)
        return out

    @property
    def nbytes(self) -> int:
        """GPU memory of the maps made so far: 4 bytes a texel (24-bit depth, padded)."""
        return sum(4 * self.size**2 * t[0] * t[1] for t in self.tiles)

    def release(self):
        for obj in self._fbos + self.maps:
            obj.release()
