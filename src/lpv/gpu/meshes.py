"""GPU copies of meshes and material textures, made once per object and kept while it lives."""
from __future__ import annotations

import weakref

import moderngl
import numpy as np

from ..scene.model import Material, Mesh

# Interleaved vertex attributes and their float counts.
ATTRIBUTES = (("in_position", 3), ("in_normal", 3), ("in_uv", 2))


class MeshBuffers:
    def __init__(self, ctx: moderngl.Context, mesh: Mesh):
        self.vbo = ctx.buffer(_interleaved(mesh))
        self.ibo = ctx.buffer(mesh.indices.tobytes())
        self.ranges = list(mesh.ranges)
        self._ctx = ctx
        self._vaos: dict[int, moderngl.VertexArray] = {}

    def vao(self, program: moderngl.Program) -> moderngl.VertexArray:
        key = program.glo
        if key not in self._vaos:
            used = [name for name, _ in ATTRIBUTES if name in program]
            # Attributes the program does not read are skipped as padding ("3x4").
            layout = " ".join(f"{k}f" if name in used else f"{k}x4" for name, k in ATTRIBUTES)
            self._vaos[key] = self._ctx.vertex_array(
                program, [(self.vbo, layout, *used)], index_buffer=self.ibo, index_element_size=4)
        return self._vaos[key]

    def release(self):
        for vao in self._vaos.values():
            vao.release()
        self.vbo.release()
        self.ibo.release()


def _interleaved(mesh: Mesh) -> bytes:
    return np.hstack([mesh.positions, mesh.normals, mesh.uvs]).astype(np.float32).tobytes()


class SceneBuffers:
    """Uploads each Mesh and Material texture once; `uploads` counts the uploads made."""

    def __init__(self, ctx: moderngl.Context):
        self.ctx = ctx
        self._meshes: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
        self._textures: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
        self.uploads = 0
        self.white = ctx.texture((1, 1), 3, np.ones(3, np.float32).tobytes(), dtype="f4")

    def mesh(self, mesh: Mesh) -> MeshBuffers:
        buf = self._meshes.get(mesh)
        if buf is None:
            buf = self._meshes[mesh] = MeshBuffers(self.ctx, mesh)
            weakref.finalize(mesh, buf.release)
            self.uploads += 1
        return buf

    def refresh(self, mesh: Mesh) -> None:
        """Rewrite the GPU copy of a mesh whose vertex data changed in place (same vertex
        count): an animated mesh then costs one small buffer write per frame, not a new
        upload with new vertex arrays."""
        buf = self._meshes.get(mesh)
        if buf is not None:
            buf.vbo.write(_interleaved(mesh))

    def texture(self, material: Material) -> moderngl.Texture:
        if material.texture is None:
            return self.white
        tex = self._textures.get(material)
        if tex is None:
            img = material.texture
            # Image row 0 is the top (v = 1); GL's row 0 is t = 0.
            tex = self.ctx.texture((img.shape[1], img.shape[0]), 3,
                                   np.ascontiguousarray(img[::-1]).astype(np.float16).tobytes(),
                                   dtype="f2")
            tex.build_mipmaps()
            tex.filter = (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR)
            tex.anisotropy = 8.0
            self._textures[material] = tex
            weakref.finalize(material, tex.release)
            self.uploads += 1
        return tex

    def draw(self, scene, program: moderngl.Program, materials: bool = True):
        """Draw every mesh of `scene` with `program`, setting albedo uniforms per range."""
        for mesh in scene.meshes:
            buf = self.mesh(mesh)
            vao = buf.vao(program)
            for start, stop, mat_index in buf.ranges:
                if materials:
                    mat = scene.materials[mat_index]
                    program["albedo"].value = mat.albedo
                    self.texture(mat).use(location=0)
                    program["albedo_map"].value = 0
                vao.render(moderngl.TRIANGLES, vertices=3 * (stop - start), first=3 * start)
