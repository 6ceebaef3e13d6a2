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
        "aov": 4,  # an array of MAX_AOVS: units 4 to 7
    }
)
DEFINES = {
    "NORMAL_COS": oracle.NORMAL_COS,
    "PLANE_TOLERANCE": oracle.PLANE_TOLERANCE,
    "SIDE_WEIGHT": oracle.CORNER_WEIGHTS[0],
    "DIAGONAL_WEIGHT": oracle.CORNER_WEIGHTS[2],
}


# GPU memory per pixel of the frame: 2 x 2 samples of position, normal (f4) and depth, and
# up to MAX_AOVS resolved rgba32f AOVs (limits.frame_bytes counts it before allocating).
SAMPLE_BYTES = 16 + 16 + 4
BYTES_PER_PIXEL = 4 * SAMPLE_BYTES + MAX_AOVS * 16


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
        return SAMPLE_BYTES * w * h + outputs

    def draw(self, buffers, scene, camera, near: float, far: float) -> None:
        """The 2 x 2 samples' position and normal (as the frame's G-buffer has them, at
        twice its size)."""
        self.samples.run(buffers, scene, camera, near, far)

    def _target(self, names: tuple[str, ...]):
        """The framebuffer of the outputs of `names` and the resolve's VAO for them."""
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
        """`aovs` (name -> rgba32f texture of the frame's size, at most MAX_AOVS; None: left
        out) resolved at the edges, into this pass's own textures (name -> texture; kept
        until release)."""
        named = {name: t for name, t in aovs.items() if t is not None}
        if len(named) > MAX_AOVS:
            raise ValueError(f"at most {MAX_AOVS} AOVs are resolved at once, got {len(named)}")
        b = BINDINGS
        self.ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE | moderngl.BLEND)
        gbuffer.position.use(b["g_position"]), gbuffer.normal.use(b["g_normal"])
        self.samples.position.use(b["s_position"]), self.samples.normal.use(b["s_normal"])
        for i, texture in enumerate(named.values()):
            texture.use(b["aov"] + i)
        fbo, vao = self._target(tuple(named))
        fbo.use()
        vao.render(moderngl.TRIANGLES, vertices=3)
        return {name: self.outputs[name] for name in named}

    def release(self) -> None:
        self.samples.release()
        for fbo, vao in self.targets.values():
            vao.release(), fbo.release()
        for t in self.outputs.values():
            t.release()
        self.outputs, self.targets = {}, {}
