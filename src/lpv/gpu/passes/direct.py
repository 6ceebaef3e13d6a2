"""Shadow-mapped direct light of every light, summed into one radiance target; glossy
materials through the microfacet BRDF (brdf.glsl) where a BRDF table is given."""

from __future__ import annotations

import math

import moderngl
import numpy as np

from ... import transforms
from ...settings import MAX_CASCADES
from ..bindings import BRDF, GBUFFER_READ, Bindings
from ..lights import POINT, view_groups
from ..programs import Programs, set_uniforms
from .shadow import group_tiles

# Shadow lookups filtered over each pixel's footprint (direct.glsl), the whole pixel towards
# neighbours on its plane and up to FOOTPRINT_TEXELS texels across elsewhere, with up to
# FOOTPRINT_TAPS taps along each axis; without a camera (or FOOTPRINT False) the fixed tent
# of 2 x 2 taps (docs/direct_light.md#the-footprint-filter).
FOOTPRINT = True
FOOTPRINT_TEXELS = 12.0
FOOTPRINT_TAPS = 6.0

# shadow_atlas: a point light's faces or a sun's cascades (direct.glsl POINT_FACES, CASCADES).
BINDINGS = GBUFFER_READ | BRDF | Bindings(textures={"shadow_map": 6, "shadow_atlas": 7})


class DirectPass:
    def __init__(self, ctx: moderngl.Context, programs: Programs, size: tuple[int, int]):
        self.ctx = ctx
        self.radiance = ctx.texture(size, 4, dtype="f4")
        self.fbo = ctx.framebuffer([self.radiance])
        self.programs = programs
        # Per (glossy, atlas) variant, atlas "point" (a shadowed point light's six faces),
        # "cascades" (a sun's shadow cascades) or "" (one map): one full-screen pass per
        # light; glossy materials only where the scene has them.
        self.vaos: dict[tuple[bool, str, bool], moderngl.VertexArray] = {}

    def _variant(self, glossy: bool, atlas: str, footprint: bool):
        defines = {
            "POINT_FACES": int(atlas == "point"),
            "CASCADES": int(atlas == "cascades"),
            "MAX_SHADOW_CASCADES": MAX_CASCADES,
            "FOOTPRINT": int(footprint),
            "FOOTPRINT_TEXELS": FOOTPRINT_TEXELS,
            "FOOTPRINT_TAPS": FOOTPRINT_TAPS,
            **({"G_MATERIAL": 1} if glossy else {}),
        }
        program = self.programs.render("direct.glsl", defines, BINDINGS)
        key = (glossy, atlas, footprint)
        if key not in self.vaos:
            self.vaos[key] = self.ctx.vertex_array(program, [])
        return program, self.vaos[key]

    def run(
        self, gbuffer, shadow_maps, views, shadow_size: int, eye=None, brdf_table=None, camera=None
    ):
        """`brdf_table` (a scene with glossy materials; `eye` the camera's position): read
        the G-buffer's roughness/metallic and shade those pixels with the microfacet BRDF.
        None: every surface is Lambertian, as before glossy materials. `camera` (the
        G-buffer's): filter the shadow lookups over each pixel's footprint."""
        glossy = brdf_table is not None
        self.fbo.use()
        self.fbo.clear(0.0, 0.0, 0.0, 0.0)
        self.ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
        self.ctx.enable(moderngl.BLEND)
        self.ctx.blend_func = moderngl.ONE, moderngl.ONE
        b = BINDINGS
        gbuffer.position.use(b["g_position"]), gbuffer.normal.use(b["g_normal"])
        gbuffer.albedo.use(b["g_albedo"])
        common = {"shadow_size": shadow_size}
        if glossy:
            gbuffer.material.use(b["g_material"]), brdf_table.use(b["brdf_table"])
            common["eye"] = eye
        footprint = FOOTPRINT and camera is not None
        if footprint:
            common.update(_camera_uniforms(camera, gbuffer.size))
        max_side = int(self.ctx.info.get("GL_MAX_TEXTURE_SIZE") or 16384)
        i = 0  # the group's first view: shadow_maps has an entry per view
        for group in view_groups(views):
            view = group[0]
            atlas = (
                "point"
                if view.kind == POINT
                else "cascades"
                if "light_cascades" in view.uniforms
                else ""
            )
            # A point light's faces keep the tent: a footprint's taps would leave the face.
            program, vao = self._variant(glossy, atlas, footprint and atlas != "point")
            shadow_maps[i].use(b["shadow_atlas" if atlas else "shadow_map"])
            uniforms = {
                **common,
                **view.uniforms,
                "atlas_tiles": group_tiles(group, shadow_size, max_side),
            }
            if atlas == "point":
                uniforms["face_view_proj"] = b"".join(
                    transforms.gl_bytes(v.view_proj) for v in group
                )
            elif atlas == "cascades":
                # Each cascade's texel [m], for the lookup's offset (its side / map side).
                # The arrays are MAX_CASCADES long: the unused entries are zeros.
                texels = np.zeros(MAX_CASCADES, np.float32)
                texels[: len(group)] = [
                    2 * v.uniforms["light_half_extent"] / shadow_size for v in group
                ]
                matrices = b"".join(transforms.gl_bytes(v.view_proj) for v in group)
                uniforms.update(
                    cascade_view_proj=matrices.ljust(64 * MAX_CASCADES, b"\0"),
                    cascade_texel=texels.tobytes(),
                    cascade_count=len(group),
                )
            else:
                uniforms["light_view_proj"] = transforms.gl_bytes(view.view_proj)
            set_uniforms(program, uniforms)
            vao.render(moderngl.TRIANGLES, vertices=3)
            i += len(group)
        self.ctx.disable(moderngl.BLEND)

    def release(self):
        for obj in (*self.vaos.values(), self.fbo, self.radiance):
            obj.release()


def _camera_uniforms(camera, size) -> dict:
    """The camera's axes as direct.glsl's on_plane reads them, for a G-buffer of `size`."""
    f = camera.forward
    r = transforms.cross3(f, camera.up)
    r /= np.linalg.norm(r)
    u = transforms.cross3(r, f)
    t = math.tan(math.radians(camera.fov) / 2)
    return {
        "eye": camera.position,
        "cam_forward": f,
        "cam_right": r * t * size[0] / size[1],
        "cam_up": u * t,
        "viewport": size,
    }
