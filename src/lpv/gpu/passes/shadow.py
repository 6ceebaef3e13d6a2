"""Shadow maps: depth from each light view, sampled with hardware comparison for PCF.

A shadowed point light is six views (gpu/lights.py point_faces), so its omnidirectional
map is six 2D depth maps of 90 degrees drawn one after the other: moderngl 5 refuses a
depth cube map as a depth attachment ("invalid depth attachment") and has no way to attach
one layer of an array, and a layered draw would need a geometry shader emitting each
triangle to six layers. Memory: 6 x shadow_map^2 x 4 bytes per point light."""
from __future__ import annotations

import moderngl

from ... import transforms
from ..programs import Programs


class ShadowPass:
    def __init__(self, ctx: moderngl.Context, programs: Programs, size: int):
        self.ctx = ctx
        self.size = size
        self.program = programs.surface("shadow.glsl")
        self.maps: list[moderngl.Texture] = []
        self._fbos: list[moderngl.Framebuffer] = []

    def _ensure(self, count: int):
        while len(self.maps) < count:
            depth = self.ctx.depth_texture((self.size, self.size))
            depth.compare_func = "<="
            depth.filter = (moderngl.LINEAR, moderngl.LINEAR)
            depth.repeat_x = depth.repeat_y = False
            self.maps.append(depth)
            self._fbos.append(self.ctx.framebuffer(depth_attachment=depth))

    def run(self, buffers, scene, views) -> list[moderngl.Texture]:
        self._ensure(len(views))
        self.ctx.enable(moderngl.DEPTH_TEST)
        self.ctx.disable(moderngl.CULL_FACE | moderngl.BLEND)
        for fbo, view in zip(self._fbos, views):
            fbo.use()
            fbo.clear(depth=1.0)
            self.program.set({"view_proj": transforms.gl_bytes(view.view_proj)})
            buffers.draw(scene, self.program, materials=False)
        return self.maps[:len(views)]

    def release(self):
        for obj in self._fbos + self.maps:
            obj.release()
