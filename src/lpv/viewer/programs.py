"""The viewer's GLSL programs: files in viewer/shaders, whose #include may also name a file
of the renderer's shaders (gpu/shaders), so that shared code such as the tone curve exists
once. Stage guards as in lpv.gpu.programs: VERTEX_SHADER / FRAGMENT_SHADER in one file."""
from __future__ import annotations

import re
from importlib import resources

import moderngl

from ..gpu import programs as gpu_programs

_INCLUDE = re.compile(r'^\s*#include\s+"([^"]+)"\s*$', re.MULTILINE)
_HERE = resources.files("lpv.viewer").joinpath("shaders")


def source(name: str) -> str:
    text = _HERE.joinpath(name).read_text()

    def include(m):
        inc = m.group(1)
        return source(inc) if _HERE.joinpath(inc).is_file() else gpu_programs.source(inc)

    return _INCLUDE.sub(include, text)


def render_program(ctx: moderngl.Context, name: str) -> moderngl.Program:
    body = source(name)
    return ctx.program(vertex_shader=gpu_programs.VERSION + "#define VERTEX_SHADER\n" + body,
                       fragment_shader=gpu_programs.VERSION + "#define FRAGMENT_SHADER\n" + body)
