"""Dear ImGui's draw data drawn through moderngl.

moderngl-window 3.1.1 ships an imgui-bundle integration written for Dear ImGui before
1.92; with imgui-bundle 1.92+ it fails (ImFontAtlas has no get_tex_data_as_rgba32: fonts
now arrive through the texture protocol, ImGuiBackendFlags_RendererHasTextures). This
renderer speaks that protocol: Dear ImGui asks for textures to be created, updated in
rectangles and destroyed, and every draw command names its texture by our id.
"""

from __future__ import annotations

import ctypes

import moderngl
import numpy as np
from imgui_bundle import imgui

from ..gpu.bindings import Bindings
from .programs import render_program

BINDINGS = Bindings(textures={"atlas": 0})  # imgui.glsl's texture unit


class ImGuiRenderer:
    def __init__(self, ctx: moderngl.Context):
        self.ctx = ctx
        self.program = render_program(ctx, "imgui.glsl", BINDINGS)
        self.vbo = ctx.buffer(reserve=imgui.VERTEX_SIZE * 4096, dynamic=True)
        self.ibo = ctx.buffer(reserve=imgui.INDEX_SIZE * 8192, dynamic=True)
        # ImDrawVert: pos (2 floats), uv (2 floats), col (4 unsigned bytes, normalised).
        self.vao = ctx.vertex_array(
            self.program,
            [(self.vbo, "2f 2f 4f1", "in_position", "in_uv", "in_color")],
            index_buffer=self.ibo,
            index_element_size=imgui.INDEX_SIZE,
        )
        self.textures: dict[int, moderngl.Texture] = {}
        self._next_id = 1
        io = imgui.get_io()
        io.backend_flags |= imgui.BackendFlags_.renderer_has_textures
        side = int(ctx.info.get("GL_MAX_TEXTURE_SIZE", 4096))
        platform = imgui.get_platform_io()
        platform.renderer_texture_max_width = platform.renderer_texture_max_height = side

    def _update_texture(self, tex) -> None:
        status = imgui.ImTextureStatus
        if tex.status == status.want_create:
            pixels = np.asarray(tex.get_pixels_array(), np.uint8)
            gl_tex = self.ctx.texture((tex.width, tex.height), 4, pixels.tobytes())
            gl_tex.repeat_x = gl_tex.repeat_y = False
            key, self._next_id = self._next_id, self._next_id + 1
            self.textures[key] = gl_tex
            tex.set_tex_id(key)
            tex.status = status.ok
        elif tex.status == status.want_updates:
            gl_tex = self.textures[tex.tex_id]
            pixels = np.asarray(tex.get_pixels_array(), np.uint8).reshape(tex.height, tex.width, 4)
            for r in tex.updates:  # a few rectangles of the atlas, not pixels
                block = np.ascontiguousarray(pixels[r.y : r.y + r.h, r.x : r.x + r.w])
                gl_tex.write(block.tobytes(), viewport=(r.x, r.y, r.w, r.h))
            tex.status = status.ok
        elif tex.status == status.want_destroy:
            self.textures.pop(tex.tex_id).release()
            tex.set_tex_id(0)
            tex.status = status.destroyed

    def render(self, draw_data, framebuffer_size) -> None:
        for tex in imgui.get_platform_io().textures:
            if tex.status != imgui.ImTextureStatus.ok:
                self._update_texture(tex)
        w, h = draw_data.display_size
        if w <= 0 or h <= 0:
            return
        ctx = self.ctx
        ctx.enable_only(moderngl.BLEND)
        ctx.blend_equation = moderngl.FUNC_ADD
        ctx.blend_func = moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA
        self.program["display_size"].value = (float(w), float(h))
        fb_h = framebuffer_size[1]
        for commands in draw_data.cmd_lists:
            vtx_bytes = commands.vtx_buffer.size() * imgui.VERTEX_SIZE
            idx_bytes = commands.idx_buffer.size() * imgui.INDEX_SIZE
            if vtx_bytes > self.vbo.size:
                self.vbo.orphan(2 * vtx_bytes)
            if idx_bytes > self.ibo.size:
                self.ibo.orphan(2 * idx_bytes)
            self.vbo.write(
                (ctypes.c_byte * vtx_bytes).from_address(commands.vtx_buffer.data_address())
            )
            self.ibo.write(
                (ctypes.c_byte * idx_bytes).from_address(commands.idx_buffer.data_address())
            )
            for cmd in commands.cmd_buffer:
                self.textures[cmd.tex_ref.get_tex_id()].use(BINDINGS["atlas"])
                x0, y0, x1, y1 = cmd.clip_rect
                ctx.scissor = int(x0), int(fb_h - y1), int(x1 - x0), int(y1 - y0)
                self.vao.render(moderngl.TRIANGLES, vertices=cmd.elem_count, first=cmd.idx_offset)
        ctx.scissor = None
        ctx.disable(moderngl.BLEND)

    def release(self) -> None:
        for tex in imgui.get_platform_io().textures:
            if tex.tex_id in self.textures:
                tex.set_tex_id(0)
                tex.status = imgui.ImTextureStatus.destroyed
        for obj in (*self.textures.values(), self.vao, self.vbo, self.ibo, self.program):
            obj.release()
        self.textures.clear()
        imgui.get_io().backend_flags &= ~imgui.BackendFlags_.renderer_has_textures
