"""Binding points are written once, in the passes' tables (gpu/bindings.py): the GLSL has
no literal binding, and every program the renderer compiles has each of its samplers,
images and storage blocks where its table says, as the GL reports them."""

import re
from dataclasses import replace

import pytest

import lpv
from lpv.gpu import bindings
from lpv.gpu.programs import SHADERS, source
from lpv.reference import gather as gather_oracle

LITERAL = re.compile(r"binding\s*=\s*\d")
# A sampler's or image's declaration (an array too), and a storage block's: (layout, type
# or "", name).
OPAQUE = re.compile(
    r"^(.*)\buniform\s+(?:\w+\s+)*?([iu]?(?:sampler|image)\w*)\s+(\w+)\s*(?:\[\w+\])?\s*;", re.M
)  # fmt: skip
BLOCK = re.compile(r"^(.*)\bbuffer\s+()(\w+)\s*\{", re.M)

# Variants to compile: each GI method, occluded bounces (both methods), cascades (inflow,
# far split), glossy materials, a sun's shadow cascades, shadowed and unshadowed point
# lights, alpha masks, emission.
SMALL = dict(width=48, height=32, grid=8, rsm=32, shadow_map=64, gather_vpls=8)
CONFIGS = [
    ("cornell", dict(gi="lpv", bounces=2, cascades=2)),
    ("cornell", dict(gi="gathered", cascades=2)),
    ("cornell", dict(gi="gathered", bounces=2, sh_bands=2)),
    ("cornell", dict(gi="gathered", bounces=2, geometry="surfels")),
    ("cornell", dict(gi="rsm-gather")),
    ("cornell", dict(gi="none")),
    ("glossy", dict(gi="lpv", cascades=2)),
    ("glossy", dict(gi="gathered")),
    ("sunroom", dict(gi="lpv")),
    ("lamp", dict(gi="lpv")),
    ("lamps", dict(gi="lpv")),
    ("atrium", dict(gi="lpv")),
]


def snake(name: str) -> str:
    return re.sub(r"(?<!^)(?=[A-Z])", "_", name).lower()


def _glsl_files():
    """The renderer's shaders and the viewer's."""
    from lpv.viewer.programs import FOLDERS

    return [
        f for folder in (SHADERS, FOLDERS[0]) for f in folder.iterdir() if f.name.endswith(".glsl")
    ]


def test_no_glsl_file_has_a_literal_binding():
    files = _glsl_files()
    assert len(files) > 24
    literal = [f.name for f in files if LITERAL.search(f.read_text())]
    assert literal == [], f"binding points belong in the passes' tables: {literal}"


def test_every_declaration_takes_its_own_names_binding():
    """A sampler, image or storage block `name` is declared layout(binding = BINDING_NAME),
    so that its unit is its table's entry for that name (a block's name in snake case)."""
    wrong = []
    for f in _glsl_files():
        for layout, _, name in OPAQUE.findall(f.read_text()) + BLOCK.findall(f.read_text()):
            if f"binding = BINDING_{snake(name).upper()})" not in layout:
                wrong.append((f.name, name))
    assert wrong == []


def test_a_union_refuses_a_unit_given_twice():
    a = bindings.Bindings(textures={"a": 0})
    with pytest.raises(ValueError):
        a | bindings.Bindings(textures={"b": 0})
    with pytest.raises(ValueError):
        a | bindings.Bindings(textures={"a": 1})
    with pytest.raises(ValueError):
        bindings.Bindings(buffers={"a": 2, "b": 2})
    both = a | bindings.Bindings(textures={"b": 1}, buffers={"c": 0})
    assert both.defines() == {"BINDING_A": 0, "BINDING_B": 1, "BINDING_C": 0}
    assert both.parts[0] is a


def _emissive(scene):
    """The scene with its first material emitting (the emission pass draws it)."""
    materials = list(scene.materials)
    materials[0] = replace(materials[0], emission=(0.5, 0.5, 0.5))
    return replace(scene, materials=materials)


@pytest.fixture(scope="module")
def built(ctx):
    """(file, program, table) of every program the renderer compiled for CONFIGS."""
    with lpv.Renderer(lpv.Settings(**SMALL), ctx=ctx) as renderer:
        for name, overrides in CONFIGS:
            scene = lpv.load_scene(name)
            if name == "cornell" and overrides["gi"] == "lpv":
                scene = _emissive(scene)
            renderer.settings = lpv.Settings(**SMALL, **overrides)
            renderer.render(scene)
        # The gather's visibility by planes, a switch (reference/gather.py VIS_PLANES).
        with pytest.MonkeyPatch.context() as patch:
            patch.setattr(gather_oracle, "VIS_PLANES", True)
            renderer.settings = lpv.Settings(**SMALL, gi="gathered")
            renderer.render(lpv.load_scene("cornell"))
        yield renderer.programs.built()


def _members(file, program, table):
    """(kind, name, unit) of the program's active samplers, images and storage blocks, their
    units as the GL reports them; an image's from its declaration's #define (moderngl reads
    an image3D uniform's value as garbage)."""
    declared = {name: (kind, layout) for layout, kind, name in OPAQUE.findall(source(file))}
    defines = table.defines() if table is not None else {}
    out = []
    for name in program:
        member = program[name]
        if type(member).__name__ == "StorageBlock":
            out.append(("buffers", snake(name), member.binding))
        elif name in declared and "image" in declared[name][0]:
            macro = re.search(r"binding = (\w+)", declared[name][1])
            out.append(("images", name, defines.get(macro[1] if macro else None)))
        elif name in declared:
            unit = member.value
            if isinstance(unit, list):  # a sampler array: consecutive units from its table's
                assert unit == list(range(unit[0], unit[0] + len(unit))), (file, name, unit)
                unit = unit[0]
            out.append(("textures", name, unit))
    return out


def test_every_program_binds_as_its_table_says(built):
    assert len(built) > 30
    for file, program, table in built:
        members = _members(file, program, table)
        if not members:
            continue
        assert table is not None, f"{file} is compiled without a Bindings table"
        units = {(kind, name): unit for kind, name, unit in table.items()}
        for kind, name, unit in members:
            assert (kind, name) in units, f"{file}: {name} ({kind}) is in no table"
            assert unit == units[kind, name], f"{file}: {name} at {unit}, table {units[kind, name]}"
        for kind in bindings.KINDS:
            taken = [unit for k, _, unit in members if k == kind]
            assert len(taken) == len(set(taken)), f"{file}: two {kind} share a unit"


def test_every_table_entry_is_used(built):
    """Each declared table's entries are active in some program compiled with it (a header's
    table in some pass that includes the header)."""
    used: dict = {}
    for file, program, table in built:
        if table is None:
            continue
        active = set(_members(file, program, table))
        for part in table.parts:
            used.setdefault(id(part), (part, set()))[1].update(active & set(part.items()))
    assert len(used) >= 15
    unused = [
        (kind, name)
        for part, active in used.values()
        for kind, name, unit in part.items()
        if (kind, name, unit) not in active
    ]
    assert unused == []
