"""The viewer's GLSL programs: files in viewer/shaders, whose #include may also name a file
of the renderer's shaders (gpu/shaders), so that shared code such as the tone curve exists
once. Stage guards as in lpv.gpu.programs: VERTEX_SHADER / FRAGMENT_SHADER in one file."""

from __future__ import annotations

from importlib import resources

import moderngl

from ..gpu import programs as gpu_programs
from ..gpu.bindings import Bindings

FOLDERS = (resources.files("lpv.viewer").joinpath("shaders"), gpu_programs.SHADERS)


def render_program(
    ctx: moderngl.Context, name: str, bindings: Bindings | None = None
) -> moderngl.Program:
    """`name` compiled with its binding table's #defines (lpv.gpu.bindings)."""
    body = gpu_programs.source(name, FOLDERS)
    head = gpu_programs.header(bindings.defines() if bindings else None)
    return ctx.program(
        vertex_shader=head + "#define VERTEX_SHADER\n" + body,
        fragment_shader=head + "#define FRAGMENT_SHADER\n" + body,
    )
