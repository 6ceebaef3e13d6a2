"""Reflective shadow maps: per light view, flux [W], normal and position of every texel's VPL.

A shadowed point light has six views, the faces of a cube (gpu/lights.py point_faces), so
six RSMs of rsm^2 texels, each texel a VPL of flux albedo * I * dw (rsm.glsl) taken by
injection and the geometry volume as a spot's are. Memory per RSM: rsm^2 x 60 bytes (flux,
normal, position rgba32f, albedo rgba16f, depth), six of them per point light; the
cascades share a spot's or point light's RSMs unless they leave out different meshes."""

from __future__ import annotations

from dataclasses import dataclass

import moderngl

from ... import transforms
from ..bindings import ALPHA_MASK, MATERIAL
from ..meshes import world_size
from ..programs import Programs


@dataclass
class RSM:
    flux: moderngl.Texture
    normal: moderngl.Texture
    position: moderngl.Texture
    albedo: moderngl.Texture
    depth: moderngl.Texture
    fbo: moderngl.Framebuffer

    def release(self):
        for obj in (self.fbo, self.flux, self.normal, self.position, self.albedo, self.depth):
            obj.release()


class RSMPass:
    def __init__(self, ctx: moderngl.Context, programs: Programs, size: int):
        self.ctx = ctx
        self.size = size
        self.program = programs.surface("rsm.glsl", MATERIAL | ALPHA_MASK)
        self.maps: list[RSM] = []

    def _ensure(self, count: int):
        size = (self.size, self.size)
        while len(self.maps) < count:
            flux, normal, position = (self.ctx.texture(size, 4, dtype="f4") for _ in range(3))
            albedo = self.ctx.texture(size, 4, dtype="f2")
            depth = self.ctx.depth_texture(size)
            fbo = self.ctx.framebuffer([flux, normal, position, albedo], depth)
            self.maps.append(RSM(flux, normal, position, albedo, depth, fbo))

    def run(self, buffers, scene, views, min_sizes=None) -> list[RSM]:
        """One RSM per view; with `min_sizes`, the view's RSM leaves out meshes smaller than
        its entry [m] (a cascade's small objects). A view object that comes again with the
        same meshes to draw (a spot's or point light's in every cascade) is rendered once:
        its entries in the returned list are the same RSM."""
        min_sizes = min_sizes or [0.0] * len(views)
        keys = [
            (id(view), tuple(world_size(m) >= size for m in scene.meshes))
            for view, size in zip(views, min_sizes)
        ]
        first: dict = {}  # key -> index of its RSM in self.maps
        for key in keys:
            first.setdefault(key, len(first))
        self._ensure(len(first))
        self.ctx.enable(moderngl.DEPTH_TEST)
        self.ctx.disable(moderngl.CULL_FACE | moderngl.BLEND)
        done = set()
        for key, view, min_size in zip(keys, views, min_sizes):
            if key in done:
                continue
            done.add(key)
            rsm = self.maps[first[key]]
            rsm.fbo.use()
            rsm.fbo.clear(0.0, 0.0, 0.0, 0.0, depth=1.0)
            self.program.set(
                {
                    "view_proj": transforms.gl_bytes(view.view_proj),
                    **view.uniforms,
                    "rsm_size": self.size,
                }
            )
            buffers.draw(scene, self.program, min_size=min_size)
        return [self.maps[first[key]] for key in keys]

    def release(self):
        for rsm in self.maps:
            rsm.release()
