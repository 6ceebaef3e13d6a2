"""GPU copies of meshes and material textures, made once per object and kept while it lives."""

from __future__ import annotations

import weakref

import moderngl
import numpy as np

from .. import transforms
from ..limits import fit_texture
from ..scene.model import Material, Mesh
from .bindings import ALPHA_MASK, MATERIAL
from .programs import set_uniforms

# Interleaved vertex attributes and their float counts.
ATTRIBUTES = (("in_position", 3), ("in_normal", 3), ("in_uv", 2), ("in_tangent", 4))


class DrawState:
    """What SceneBuffers.draw(scene) draws, so that a pass can keep what it drew from it:
    the meshes in order (by identity), their transforms and material ranges, and each
    material's albedo and alpha mask (by identity). same() holds while every one of those
    objects lives and nothing else changed."""

    def __init__(self, scene):
        masks = [m.opacity for m in scene.materials if m.opacity is not None]
        self._alive = [weakref.ref(obj) for obj in [*scene.meshes, *scene.materials, *masks]]
        self._key = (
            tuple((id(m), m.transform.tobytes(), tuple(m.ranges)) for m in scene.meshes),
            tuple(
                (id(m), np.asarray(m.albedo, np.float64).tobytes(), id(m.opacity))
                for m in scene.materials
            ),
        )

    def same(self, other: DrawState | None) -> bool:
        """Whether `other`, taken before, draws what this one draws."""
        return (
            other is not None
            and other._key == self._key
            and all(ref() is not None for ref in other._alive)
        )


class MeshBuffers:
    def __init__(self, ctx: moderngl.Context, mesh: Mesh):
        self.vbo = ctx.buffer(_interleaved(mesh))
        self.ibo = ctx.buffer(mesh.indices.tobytes())
        self.ranges = list(mesh.ranges)
        self._ctx = ctx
        self._vaos: dict[int, moderngl.VertexArray] = {}
        self._placed: tuple = (None, None)  # (transform bytes, its uniforms)

    def placement(self, mesh: Mesh) -> dict:
        """The vertex stage's per-draw uniforms (surface_vertex.glsl) for the mesh's
        transform, remade only when it changed (the normal matrix costs ~0.1 ms in numpy:
        per pass and mesh, it would add up in scenes of many meshes)."""
        key = mesh.transform.tobytes()
        if key != self._placed[0]:
            m = mesh.transform
            self._placed = (
                key,
                {
                    "model": transforms.gl_bytes(m),
                    "normal_matrix": transforms.gl_bytes(transforms.normal_matrix(m[:3, :3])),
                },
            )
        return self._placed[1]

    def vao(self, program: moderngl.Program) -> moderngl.VertexArray:
        key = program.glo
        if key not in self._vaos:
            used = [name for name, _ in ATTRIBUTES if name in program]
            # Attributes the program does not read are skipped as padding ("3x4").
            layout = " ".join(f"{k}f" if name in used else f"{k}x4" for name, k in ATTRIBUTES)
            self._vaos[key] = self._ctx.vertex_array(
                program, [(self.vbo, layout, *used)], index_buffer=self.ibo, index_element_size=4
            )
        return self._vaos[key]

    def release(self):
        for vao in self._vaos.values():
            vao.release()
        self.vbo.release()
        self.ibo.release()


def world_size(mesh: Mesh) -> float:
    """The diagonal [m] of the mesh's world bounding box, where its transform puts it."""
    box = mesh.bounds()
    return float(np.linalg.norm(box[1] - box[0])) if box is not None else 0.0


def _interleaved(mesh: Mesh) -> bytes:
    """Zero tangents for a mesh without: the G-buffer then leaves its normals unmapped."""
    tangents = mesh.tangents if mesh.tangents is not None else np.zeros((len(mesh.positions), 4))
    data = np.hstack([mesh.positions, mesh.normals, mesh.uvs, tangents])
    return data.astype(np.float32).tobytes()


class SceneBuffers:
    """Uploads each Mesh and Material texture once; `uploads` counts the uploads made.

    A GPU copy is freed after its scene object is collected (a weakref.finalize on the
    object queues it; the next draw, in this context, releases it: moderngl's calls go to
    the current context, which at collection time may be another's), or by release(),
    which also detaches those finalizers: a scene that outlives the renderer must not keep
    the renderer's buffers, and so its context, alive."""

    def __init__(self, ctx: moderngl.Context):
        self.ctx = ctx
        self._meshes: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
        self._textures: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
        self._opacities: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
        self._metal_rough: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
        self._normal_maps: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
        self.uploads = 0
        self._finalizers: list[weakref.finalize] = []
        self._collected: list = []  # GPU copies of collected scene objects, to release
        self.white = ctx.texture((1, 1), 3, np.ones(3, np.float32).tobytes(), dtype="f4")
        self.flat = ctx.texture((1, 1), 3, np.array([0, 0, 1], np.float32).tobytes(), dtype="f4")

    def mesh(self, mesh: Mesh) -> MeshBuffers:
        buf = self._meshes.get(mesh)
        if buf is None:
            buf = self._meshes[mesh] = MeshBuffers(self.ctx, mesh)
            self._finalize(mesh, buf)
            self.uploads += 1
        return buf

    def _upload(self, cache, material: Material, img: np.ndarray) -> moderngl.Texture:
        tex = cache.get(material)
        if tex is None:
            img = fit_texture(
                img, int(self.ctx.info.get("GL_MAX_TEXTURE_SIZE") or 16384), repr(material.name)
            )
            components = 1 if img.ndim == 2 else img.shape[2]
            # Image row 0 is the top (v = 1); GL's row 0 is t = 0.
            tex = self.ctx.texture(
                (img.shape[1], img.shape[0]),
                components,
                np.ascontiguousarray(img[::-1]).astype(np.float16).tobytes(),
                dtype="f2",
            )
            tex.build_mipmaps()
            tex.filter = (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR)
            tex.anisotropy = 8.0
            cache[material] = tex
            self._finalize(material, tex)
            self.uploads += 1
        return tex

    def _finalize(self, owner, gpu_copy) -> None:
        finalizers = self._finalizers
        finalizers.append(weakref.finalize(owner, self._collected.append, gpu_copy))
        if len(finalizers) > 64 and not finalizers[0].alive:  # scenes come and go
            finalizers[:] = [f for f in finalizers if f.alive]

    def release_collected(self) -> None:
        """Free the GPU copies of the scene objects collected since the last call."""
        while self._collected:
            self._collected.pop().release()

    def release(self) -> None:
        """Free every GPU copy now and forget the scene objects they were made for."""
        for finalizer in self._finalizers:
            finalizer()  # queues the copy once and drops the finalizer's reference to it
        self._finalizers.clear()
        self.release_collected()
        for cache in (self._meshes, self._textures, self._opacities):
            cache.clear()
        self.white.release()

    def texture(self, material: Material) -> moderngl.Texture:
        if material.texture is None:
            return self.white
        return self._upload(self._textures, material, material.texture)

    def opacity(self, material: Material) -> moderngl.Texture:
        """The mipmapped opacity map of a masked material (one with `opacity`)."""
        return self._upload(self._opacities, material, material.opacity)

    def _maps(self, material: Material) -> None:
        """The metallicRoughness map and the normal map on their units (MATERIAL), white and
        flat where the material has none."""
        mr, nm = material.metal_rough, material.normal_map
        mr_tex = self.white if mr is None else self._upload(self._metal_rough, material, mr)
        nm_tex = self.flat if nm is None else self._upload(self._normal_maps, material, nm)
        mr_tex.use(MATERIAL["metal_rough_map"]), nm_tex.use(MATERIAL["normal_map"])

    def draw(self, scene, program, materials: bool = True, min_size: float = 0.0):
        """Draw every mesh of `scene` with `program` (a SurfaceProgram): ranges of masked
        materials with its masked variant, the others with its opaque one; with
        `materials`, albedo uniforms are set per range; each mesh's transform per mesh.
        Meshes whose world bounding box's diagonal is below `min_size` [m] are skipped."""
        self.release_collected()
        for mesh in scene.meshes:
            buf = self.mesh(mesh)
            if min_size > 0.0 and world_size(mesh) < min_size:
                continue
            program.set(buf.placement(mesh))
            for start, stop, mat_index in buf.ranges:
                mat = scene.materials[mat_index]
                prog = program.opaque if mat.opacity is None else program.masked
                if materials:
                    # roughness, metallic: read by the G-buffer alone (set_uniforms skips
                    # the names a program lacks)
                    set_uniforms(
                        prog,
                        {
                            "albedo": mat.albedo,
                            "roughness": mat.roughness,
                            "metallic": mat.metallic,
                            "has_normal_map": mat.normal_map is not None,
                        },
                    )
                    self.texture(mat).use(MATERIAL["albedo_map"])
                    self._maps(mat)
                if mat.opacity is not None:
                    self.opacity(mat).use(ALPHA_MASK["opacity_map"])
                    set_uniforms(prog, {"alpha_cutoff": mat.alpha_cutoff})
                buf.vao(prog).render(
                    moderngl.TRIANGLES, vertices=3 * (stop - start), first=3 * start
                )
