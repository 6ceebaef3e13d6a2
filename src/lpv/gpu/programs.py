"""Shader sources from the package's .glsl files, with #include, compiled once per context.

A file holds one program. Render programs keep their stages in one file behind
`#ifdef VERTEX_SHADER` / `#ifdef FRAGMENT_SHADER`; compute programs need no guard.
`#include "name.glsl"` pulls in another file of the shaders folder, or a generated header
(sh.glsl comes from lpv.sh, so the constants are written once). A program's binding points
come from its pass's table (gpu/bindings.py) as #defines.
"""

from __future__ import annotations

import re
from importlib import resources

import moderngl
import numpy as np

from .. import sh
from .bindings import Bindings

VERSION = "#version 430 core\n"
_INCLUDE = re.compile(r'^\s*#include\s+"([^"]+)"\s*$', re.MULTILINE)
_GENERATED = {"sh.glsl": sh.glsl_header}


SHADERS = resources.files("lpv.gpu").joinpath("shaders")


def source(name: str, folders=(SHADERS,)) -> str:
    """The text of NAME, from the first of `folders` that has it, with its includes
    expanded from the same folders; each file goes in at most once, however many files
    include it."""
    seen: set = set()

    def expand(file: str) -> str:
        if file in seen:
            return ""
        seen.add(file)
        if file in _GENERATED:
            return _GENERATED[file]()
        path = next((f.joinpath(file) for f in folders if f.joinpath(file).is_file()), None)
        if path is None:
            raise FileNotFoundError(f"shader {file} is in none of {[str(f) for f in folders]}")
        return _INCLUDE.sub(lambda m: expand(m.group(1)), path.read_text())

    return expand(name)


def header(defines: dict | None = None) -> str:
    """The version line and the defines a program is compiled with."""
    return VERSION + "".join(f"#define {k} {v}\n" for k, v in sorted((defines or {}).items()))


class Programs:
    """Compiles each (file, defines, bindings) once for the lifetime of the context."""

    def __init__(self, ctx: moderngl.Context):
        self.ctx = ctx
        self._cache: dict = {}
        self._tables: dict = {}  # key -> the Bindings the program was compiled with
        self.compiled = 0  # how many programs were built: a second frame adds none

    def _key(self, name, defines, bindings):
        table = bindings.defines() if bindings is not None else {}
        return name, tuple(sorted({**(defines or {}), **table}.items()))

    def render(
        self, name: str, defines: dict | None = None, bindings: Bindings | None = None
    ) -> moderngl.Program:
        key = self._key(name, defines, bindings)
        if key not in self._cache:
            body, head = source(name), header(dict(key[1]))
            self._cache[key] = self.ctx.program(
                vertex_shader=head + "#define VERTEX_SHADER\n" + body,
                fragment_shader=head + "#define FRAGMENT_SHADER\n" + body,
            )
            self._tables[key] = bindings
            self.compiled += 1
        return self._cache[key]

    def surface(
        self, name: str, bindings: Bindings | None = None, defines: dict | None = None
    ) -> SurfaceProgram:
        """A rasterising program and its ALPHA_MASK variant (masked materials draw with it)."""
        defines = defines or {}
        return SurfaceProgram(
            self.render(name, defines, bindings),
            self.render(name, {**defines, "ALPHA_MASK": 1}, bindings),
        )

    def compute(
        self, name: str, defines: dict | None = None, bindings: Bindings | None = None
    ) -> moderngl.ComputeShader:
        key = self._key(name, defines, bindings)
        if key not in self._cache:
            self._cache[key] = self.ctx.compute_shader(header(dict(key[1])) + source(name))
            self._tables[key] = bindings
            self.compiled += 1
        return self._cache[key]

    def built(self) -> list[tuple[str, moderngl.Program | moderngl.ComputeShader, Bindings]]:
        """(file, program, its Bindings or None) of every program compiled so far."""
        return [(key[0], prog, self._tables[key]) for key, prog in self._cache.items()]

    def release(self):
        for prog in self._cache.values():
            prog.release()
        self._cache.clear()
        self._tables.clear()


class SurfaceProgram:
    """The two variants a scene is drawn with (SceneBuffers.draw): `opaque`, and `masked`
    for materials with an opacity map, which discards their holes. Uniforms go to both."""

    def __init__(self, opaque: moderngl.Program, masked: moderngl.Program):
        self.opaque, self.masked = opaque, masked

    def set(self, values: dict) -> None:
        for program in (self.opaque, self.masked):
            set_uniforms(program, values)


def set_uniforms(program, values: dict) -> None:
    """Set the uniforms the program has; the GLSL compiler drops unused ones, so a shared
    set of values (a light's, a grid's) may name more than one program reads.

    Values equal to the last ones set are skipped: most uniforms stay the same from frame
    to frame, and a write through moderngl costs a few microseconds of Python (packing and
    a GL call) against a tuple comparison. The cache lives on the program object, so the
    renderer's programs are only ever given uniforms through here."""
    cache = program.extra  # name -> [last value, the program's uniform or None]
    if cache is None:
        cache = program.extra = {}
    for name, value in values.items():
        kind = type(value)
        if kind is not bytes and kind not in _SCALARS:
            value = tuple(map(float, value))  # vectors, numpy arrays
        entry = cache.get(name)
        if entry is None:
            entry = cache[name] = [_UNSET, program.get(name, None)]
        member = entry[1]
        if member is None or entry[0] == value:
            continue
        if kind is bytes:
            member.write(value)
        else:
            member.value = value
        entry[0] = value


_UNSET = object()
_SCALARS = (int, float, bool, np.float32, np.float64, np.int32, np.int64)
