"""Emitted radiance of the emissive surfaces the camera sees, added to the direct light."""

from __future__ import annotations

import moderngl
import numpy as np

from ... import transforms
from ..bindings import ALPHA_MASK, Bindings
from ..programs import Programs, set_uniforms

BINDINGS = ALPHA_MASK | Bindings(textures={"g_position": 0})


class EmissionPass:
    def __init__(self, ctx: moderngl.Context, programs: Programs, radiance: moderngl.Texture):
        self.ctx = ctx
        self.program = programs.surface("emission.glsl", BINDINGS)
        self.fbo = ctx.framebuffer([radiance])

    def run(self, buffers, scene, gbuffer, eye) -> None:
        """Draw the ranges of emissive materials (none: nothing is drawn)."""
        emissive = [
            (mesh, r)
            for mesh in scene.meshes
            for r in mesh.ranges
            if np.any(np.asarray(scene.materials[r[2]].emission) > 0)
        ]
        if not emissive:
            return
        self.fbo.use()
        ctx = self.ctx
        ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
        ctx.enable(moderngl.BLEND)
        ctx.blend_func = moderngl.ONE, moderngl.ONE
        gbuffer.position.use(BINDINGS["g_position"])
        self.program.set({"view_proj": transforms.gl_bytes(gbuffer.view_proj), "eye": eye})
        for mesh, (start, stop, m) in emissive:
            self.program.set(buffers.mesh(mesh).placement(mesh))  # where its transform puts it
            mat = scene.materials[m]
            prog = self.program.opaque if mat.opacity is None else self.program.masked
            set_uniforms(prog, {"emission": mat.emission})
            if mat.opacity is not None:
                buffers.opacity(mat).use(BINDINGS["opacity_map"])
                set_uniforms(prog, {"alpha_cutoff": mat.alpha_cutoff})
            buffers.mesh(mesh).vao(prog).render(
                moderngl.TRIANGLES, vertices=3 * (stop - start), first=3 * start
            )
        ctx.disable(moderngl.BLEND)

    def release(self):
        self.fbo.release()
