"""Shadow maps: depth from each light view, sampled with hardware comparison for PCF.

A shadowed point light is six views (gpu/lights.py point_faces), drawn one after the other
into the six tiles of one depth atlas, 3 x 2 faces of shadow_map^2 texels: face f is tile
(f mod 3, f div 3). moderngl 5 refuses a depth cube map as a depth attachment ("invalid
depth attachment") and cannot attach one layer of an array; and one texture, unlike six,
lets the direct pass look every pixel up in its own face without a branch per face (six
samplers behind a switch took 42.6 ms against the atlas's 18.8 ms at 640x360 on llvmpipe,
which runs every case of a divergent switch). Memory: 6 x shadow_map^2 x 4 bytes per point light."""
from __future__ import annotations

import moderngl

from ... import transforms
from ..lights import FACES, POINT, view_groups
from ..programs import Programs

ATLAS_TILES = (3, 2)  # faces across and up the atlas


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
        self.program = programs.surface("shadow.glsl")
        self.maps: list[moderngl.Texture] = []     # one per spot or directional view
        self.atlases: list[moderngl.Texture] = []  # one per point light
        self._fbos: list[moderngl.Framebuffer] = []
        self._atlas_fbos: list[moderngl.Framebuffer] = []

    def _ensure(self, maps: int, atlases: int):
        while len(self.maps) < maps:
            self.maps.append(_depth(self.ctx, (self.size, self.size)))
            self._fbos.append(self.ctx.framebuffer(depth_attachment=self.maps[-1]))
        while len(self.atlases) < atlases:
            tiles = ATLAS_TILES
            self.atlases.append(_depth(self.ctx, (tiles[0] * self.size, tiles[1] * self.size)))
            self._atlas_fbos.append(self.ctx.framebuffer(depth_attachment=self.atlases[-1]))

    def _draw(self, buffers, scene, view):
        self.program.set({"view_proj": transforms.gl_bytes(view.view_proj)})
        buffers.draw(scene, self.program, materials=False)

    def run(self, buffers, scene, views) -> list[moderngl.Texture]:
        """The shadow map of each view: a point light's six views each get its atlas."""
        groups = view_groups(views)
        points = sum(group[0].kind == POINT for group in groups)
        self._ensure(len(groups) - points, points)
        self.ctx.enable(moderngl.DEPTH_TEST)
        self.ctx.disable(moderngl.CULL_FACE | moderngl.BLEND)
        out, single, atlas = [], 0, 0
        for group in groups:
            if group[0].kind == POINT:
                fbo = self._atlas_fbos[atlas]
                fbo.use()
                fbo.clear(depth=1.0)
                for face, view in enumerate(group):
                    x, y = face % ATLAS_TILES[0], face // ATLAS_TILES[0]
                    fbo.viewport = (x * self.size, y * self.size, self.size, self.size)
                    self._draw(buffers, scene, view)
                out += [self.atlases[atlas]] * FACES
                atlas += 1
            else:
                fbo = self._fbos[single]
                fbo.use()
                fbo.clear(depth=1.0)
                self._draw(buffers, scene, group[0])
                out.append(self.maps[single])
                single += 1
        return out

    def release(self):
        for obj in self._fbos + self._atlas_fbos + self.maps + self.atlases:
            obj.release()
