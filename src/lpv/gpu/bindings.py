"""Binding points, written once: a pass's table compiles into its GLSL as #defines.

A Bindings table names a program's texture units (its samplers), image units and
shader-storage-buffer bindings. Programs compiles a program with `#define BINDING_<NAME> unit`
for every entry, the GLSL declares `layout(binding = BINDING_<NAME>)`, and the pass binds
through the same table (`texture.use(B["lpv_r"])`). Names are the GLSL's: a sampler's or
image's uniform name, a storage block's name in snake case (`FirstStep` -> "first_step").

A header that several passes include has its own table here; a pass's table is the union
(`|`) of its headers' tables and its own entries, and a union refuses a unit given twice.
"""

from __future__ import annotations

KINDS = ("textures", "images", "buffers")


class Bindings:
    def __init__(self, textures=None, images=None, buffers=None, *, parts=None):
        self.units = {"textures": textures or {}, "images": images or {}, "buffers": buffers or {}}
        names = [name for kind in KINDS for name in self.units[kind]]
        if len(set(names)) != len(names):
            raise ValueError(f"a binding name is given twice: {sorted(names)}")
        for kind in KINDS:
            units = list(self.units[kind].values())
            if len(set(units)) != len(units):
                raise ValueError(f"two {kind} share a unit: {self.units[kind]}")
        # The header and pass tables this one was made of (themselves for a declared table).
        self.parts = parts if parts is not None else (self,)

    def __or__(self, other: Bindings) -> Bindings:
        merged = {kind: dict(self.units[kind]) for kind in KINDS}
        for kind in KINDS:
            for name, unit in other.units[kind].items():
                if merged[kind].setdefault(name, unit) != unit:
                    raise ValueError(f"{name} is bound at {merged[kind][name]} and at {unit}")
        parts = self.parts + tuple(p for p in other.parts if p not in self.parts)
        return Bindings(**merged, parts=parts)

    def __getitem__(self, name: str) -> int:
        for kind in KINDS:
            if name in self.units[kind]:
                return self.units[kind][name]
        raise KeyError(name)

    def rgb(self, prefix: str) -> tuple[int, int, int]:
        """The units of a light volume's three channel textures (VolumeTextures.use)."""
        return self[f"{prefix}_r"], self[f"{prefix}_g"], self[f"{prefix}_b"]

    def items(self):
        """(kind, name, unit) of every entry."""
        return [(kind, name, unit) for kind in KINDS for name, unit in self.units[kind].items()]

    def defines(self) -> dict:
        return {f"BINDING_{name.upper()}": unit for _, name, unit in self.items()}


# Headers' tables, named for the header (shaders/<name>.glsl).
GBUFFER_READ = Bindings(textures={"g_position": 0, "g_normal": 1, "g_albedo": 2, "g_material": 3})
INDIRECT_OUTPUT = GBUFFER_READ | Bindings(textures={"direct_map": 4})
BRDF = Bindings(textures={"brdf_table": 5})
LAMP = Bindings(buffers={"lamps": 3})
MATERIAL = Bindings(textures={"albedo_map": 0, "metal_rough_map": 2, "normal_map": 3})
ALPHA_MASK = Bindings(textures={"opacity_map": 1})
