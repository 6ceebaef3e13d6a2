"""Final shading: indirect light looked up in the accumulated volume, plus direct light;
glossy materials' specular part from a march through the volume (glossy.glsl)."""

from __future__ import annotations

from dataclasses import dataclass

import moderngl

from ...grid import Grid
from ...reference import lookup
from ...settings import MAX_CASCADES
from ..bindings import BRDF, INDIRECT_OUTPUT, Bindings
from ..programs import Programs, set_uniforms
from ..volume import cascade_uniforms
from .geometry import DEFINES as GEOMETRY_DEFINES
from .inject import grid_uniforms

# The glossy march's length in cells, and how many propagation steps earlier the
# accumulation it reads at its far end is (glossy.glsl): the slides' 4.
GLOSSY_CELLS = 4

# The visibility-aware lookup of the gathered volume (shade.glsl VISIBLE_LOOKUP; its oracle
# reference/lookup.py visible_sample(); docs/gathered_volume.md, "The leak through thin walls").
LOOKUP = {
    "LOOKUP_PLANES": 0,
    "LOOKUP_OWN": "false",
    "LOOKUP_SAMPLES": 1,
    "LOOKUP_FLOOR": "1e-3",
}

BINDINGS = (
    INDIRECT_OUTPUT
    | BRDF
    | Bindings(
        textures={
            "lpv_r": 6,
            "lpv_g": 7,
            "lpv_b": 8,
            "early_r": 9,
            "early_g": 10,
            "early_b": 11,
            "far_r": 12,
            "far_g": 13,
            "far_b": 14,
            "band2_r": 15,
            "band2_g": 16,
            "band2_b": 17,
            "band2_last": 18,
        }
    )
)


# With the visibility-aware lookup: an array, cascade c's geometry volume at unit 19 + c
# (up to 26 with MAX_CASCADES 8; llvmpipe has 32 texture units).
LOOKUP_BINDINGS = Bindings(textures={"occluders": 19})


@dataclass(frozen=True)
class Materials:
    """Glossy materials' inputs: the BRDF table texture (gpu/brdf_table.py) and the camera's
    position."""

    table: moderngl.Texture
    eye: tuple


class ShadePass:
    def __init__(self, ctx: moderngl.Context, programs: Programs, size: tuple[int, int]):
        self.ctx = ctx
        self.color = ctx.texture(size, 4, dtype="f4")
        self.indirect = ctx.texture(size, 4, dtype="f4")
        self.glossy = ctx.texture(size, 4, dtype="f4")  # the specular part of `indirect`
        self.fbo = ctx.framebuffer([self.color, self.indirect, self.glossy])
        self.programs = programs
        self.vaos: dict[tuple, moderngl.VertexArray] = {}  # per variant (its defines)

    def run(
        self,
        gbuffer,
        direct: moderngl.Texture,
        light,
        grids: list[Grid],
        damping: bool = True,
        materials: Materials | None = None,
    ):
        """`light` None: no indirect light (direct only); else a gi.VolumeLight: the light
        of the cascades `grids` (finest first), one layer each, with the propagation's
        cascades their light beyond their first far_from steps (lpv/cascades.py
        CascadeSchedule decides the split), the glossy march's earlier accumulation, the
        lookup's offset along the normal and, for a visibility-aware lookup, each cascade's
        geometry volume. `materials`: None where every surface is
        Lambertian."""
        self.fbo.use()
        self.ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE | moderngl.BLEND)
        b = BINDINGS
        gbuffer.position.use(b["g_position"]), gbuffer.normal.use(b["g_normal"])
        gbuffer.albedo.use(b["g_albedo"]), direct.use(b["direct_map"])
        fars = light is not None and light.fars is not None
        bands = 2 if light is None else light.textures.bands
        if light is not None:
            band2 = (b["band2_r"], b["band2_g"], b["band2_b"], b["band2_last"])
            light.textures.use(b.rgb("lpv") + (band2 if bands == 3 else ()))
            if fars:
                light.fars.use(b.rgb("far"))
        defines = {
            "DAMPING": int(damping),
            "AHEAD": lookup.AHEAD,
            "MAX_CASCADES": MAX_CASCADES,
            "FARS": int(fars),
        }
        table = BINDINGS
        if light is not None and light.occluders is not None:
            table = BINDINGS | LOOKUP_BINDINGS
            for c, texture in enumerate(light.occluders):
                texture.use(table["occluders"] + c)
            defines.update({"VISIBLE_LOOKUP": 1, **LOOKUP, **GEOMETRY_DEFINES})
        if bands == 3:
            defines["SH_BANDS"] = 3
        if materials is not None:
            glossy = light is not None and light.early is not None
            defines.update({"G_MATERIAL": 1, "GLOSSY": int(glossy), "GLOSSY_CELLS": GLOSSY_CELLS})
            gbuffer.material.use(b["g_material"]), materials.table.use(b["brdf_table"])
            if glossy:
                light.early.use(b.rgb("early"))
        program = self.programs.render("shade.glsl", defines, table)
        key = tuple(sorted(defines.items()))
        if key not in self.vaos:
            self.vaos[key] = self.ctx.vertex_array(program, [])
        set_uniforms(
            program,
            {
                "indirect_scale": 0.0 if light is None else 1.0,
                "lookup_offset": 0.0 if light is None else light.lookup_offset,
                **grid_uniforms(grids[0]),
                **cascade_uniforms(grids),
            },
        )
        if materials is not None:
            set_uniforms(program, {"eye": materials.eye})
        self.vaos[key].render(moderngl.TRIANGLES, vertices=3)

    def release(self):
        for obj in (*self.vaos.values(), self.fbo, self.color, self.indirect, self.glossy):
            obj.release()
