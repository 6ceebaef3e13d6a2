"""Camera G-buffer: world position, normal (facing the camera), albedo, roughness/metallic."""

from __future__ import annotations

import math

import moderngl

from ... import transforms
from ..bindings import ALPHA_MASK, MATERIAL
from ..programs import Programs


class GBufferPass:
    def __init__(
        self,
        ctx: moderngl.Context,
        programs: Programs,
        size: tuple[int, int],
        geometry_only: bool = False,
    ):
        """`geometry_only`: position and normal alone (albedo and material None)."""
        self.ctx = ctx
        self.size = size
        self.position = ctx.texture(size, 4, dtype="f4")
        self.normal = ctx.texture(size, 4, dtype="f4")
        self.albedo = None if geometry_only else ctx.texture(size, 4, dtype="f2")
        # roughness, metallic
        self.material = None if geometry_only else ctx.texture(size, 2, dtype="f1")
        self.depth = ctx.depth_texture(size)
        targets = [self.position, self.normal, self.albedo, self.material]
        self.fbo = ctx.framebuffer([t for t in targets if t is not None], self.depth)
        self.program = programs.surface(
            "gbuffer.glsl", MATERIAL | ALPHA_MASK, {"GEOMETRY_ONLY": 1} if geometry_only else None
        )

    def run(self, buffers, scene, camera, near: float, far: float):
        w, h = self.size
        view = transforms.look_at(camera.position, camera.target, camera.up)
        proj = transforms.perspective(camera.fov, w / h, near, far)
        self.view_proj = proj @ view  # the camera's, for passes that draw over the G-buffer
        self.fbo.use()
        self.fbo.clear(0.0, 0.0, 0.0, 0.0, depth=1.0)
        self.ctx.enable(moderngl.DEPTH_TEST)
        self.ctx.disable(moderngl.CULL_FACE | moderngl.BLEND)
        self.program.set(
            {
                "view_proj": transforms.gl_bytes(self.view_proj),
                "eye": camera.position,
                "tan_half_fov": math.tan(math.radians(camera.fov) / 2),
                "image_size": (w, h),
            }
        )
        buffers.draw(scene, self.program)

    def release(self):
        for obj in (self.fbo, self.position, self.normal, self.albedo, self.material, self.depth):
            if obj is not None:
                obj.release()
