"""Edge antialiasing (Settings.edge_aa): the camera's geometry drawn again at 2 x 2 samples
per pixel, and the frame's radiance AOVs resolved at the edges it finds
(edge_resolve.glsl; reference/edge_resolve.py is its oracle; docs/antialiasing.md)."""

from __future__ import annotations

import moderngl

from ...reference import edge_resolve as oracle
from ..bindings import Bindings
from ..programs import Programs
from .gbuffer import GBufferPass

MAX_AOVS = 4  # the outputs of one full-screen pass
BINDINGS = Bindings(
    textures={
        "g_position": 0,
        "g_normal": 1,
        "s_position": 2,
        "s_normal": 3,
        **{f"aov{i}": 4 + i for i in range(MAX_AOVS)},
    }
)
DEFINES = {
    "NORMAL_COS": oracle.NORMAL_COS,
    "PLANE_TOLERANCE": oracle.PLANE_TOLERANCE,
    "SIDE_WEIGHT": oracle.CORNER_WEIGHTS[0],
    "DIAGONAL_WEIGHT": oracle.CORNER_WEIGHTS[2],
}


class EdgeResolvePass:
    def __init__(self, ctx: moderngl.Context, programs: Programs, size: tuple[int, int]):
        self.ctx, self.programs, self.size = ctx, programs, size
        self.samples = GBufferPass(ctx, programs, (2 * size[0], 2 * size[1]), geometry_only=True)
        self.outputs: dict[str, moderngl.Texture] = {}
        self.targets: dict[tuple, tuple] = {}  # per AOV group: its framebuffer and VAO

    @property
    def nbytes(self) -> int:
        """The samples' position, normal and depth and the resolved AOVs [bytes]."""
        w, h = self.samples.size
        outputs = sum(16 * t.size[0] * t.size[1] for t in self.outputs.values())
        return (16 + 16 + 4) * w * h + outputs

    def draw(self, buffers, scene, camera, near: float, far: float) -> None:
        """The 2 x 2 samples' position and normal (as the frame's G-buffer has them, at
        twice its size)."""
        self.samples.run(buffers, scene, camera, near, far)

    def _target(self, names: tuple[str, ...]):
        if names not in self.targets:
            for name in names:
                if name not in self.outputs:
                    self.outputs[name] = self.ctx.texture(self.size, 4, dtype="f4")
            program = self.programs.render(
                "edge_resolve.glsl", {**DEFINES, "AOVS": len(names)}, BINDINGS
            )
            fbo = self.ctx.framebuffer([self.outputs[name] for name in names])
            self.targets[names] = (fbo, self.ctx.vertex_array(program, []))
        return self.targets[names]

    def resolve(self, gbuffer, aovs: dict) -> dict:
        """`aovs` (name -> rgba32f texture of the frame's size; None: left out) resolved at
        the edges, into this pass's own textures (name -> texture; kept until release)."""
        named = [(name, t) for name, t in aovs.items() if t is not None]
        b = BINDINGS
        self.ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE | moderngl.BLEND)
        gbuffer.position.use(b["g_position"]), gbuffer.normal.use(b["g_normal"])
        self.samples.position.use(b["s_position"]), self.samples.normal.use(b["s_normal"])
        for first in range(0, len(named), MAX_AOVS):
            group = named[first : first + MAX_AOVS]
            fbo, vao = self._target(tuple(name for name, _ in group))
            for i, (_, texture) in enumerate(group):
                texture.use(b[f"aov{i}"])
            fbo.use()
            vao.render(moderngl.TRIANGLES, vertices=3)
        return {name: self.outputs[name] for name, _ in named}

    def release(self) -> None:
        self.samples.release()
        for fbo, vao in self.targets.values():
            vao.release(), fbo.release()
        for t in self.outputs.values():
            t.release()
        self.outputs, self.targets = {}, {}
