"""The viewer: one window, one Renderer on the window's context, a loop of frames.

Each frame: input and scripted motion move the camera, the light and the box; the renderer
renders without reading anything back; the chosen view of its textures is drawn into the
window, then the panel. Screenshots are the only readback.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from imgui_bundle import imgui

from .. import output
from ..renderer import AOVS, Renderer
from ..scene.model import Scene
from .animate import MovingBox
from .camera import FlyCamera
from .display import Display, ViewState
from .imgui_gl import ImGuiRenderer
from .lights import LightRig
from .panel import Panel, apply_edits

SCRIPT_DT = 1.0 / 30.0  # scripted runs advance the animation by a fixed step per frame


@dataclass
class Script:
    """What a scripted run does per frame (degrees), and what it saves at the end."""

    frames: int | None = None
    orbit_light: float = 0.0
    orbit_camera: float = 0.0
    light_elevation: float | None = None  # start elevation of the light, degrees
    screenshot: str | None = None
    aovs: str | None = None


class Viewer:
    def __init__(
        self,
        window,
        scene: Scene,
        settings,
        view: str = "final",
        animate: bool = False,
        script: Script | None = None,
    ):
        self.wnd, self.ctx = window, window.ctx
        self.script = script or Script()
        self.renderer = Renderer(settings, ctx=self.ctx)
        # Our own copy of the scene's lists: the viewer swaps the light and adds the box.
        self.scene = Scene(
            list(scene.meshes),
            list(scene.materials),
            list(scene.lights),
            scene.camera,
            scene.name,
            scene.exposure,
            dict(scene.regions),
            animation=scene.animation,
        )
        self._static_meshes = list(scene.meshes)
        # Animation: the scene's own where it has one (Scene.animation, as `lpv render
        # --animate` plays it), else a box the viewer adds that circles through the scene.
        self.box = None if scene.animation is not None else MovingBox(scene, len(scene.materials))
        if self.box is not None:
            self.scene.materials.append(self.box.material)
        lo, hi = scene.bounds()
        self.centre = (lo + hi) / 2
        self.fly = FlyCamera(scene.camera, speed=0.5 * float(np.max(hi - lo)))
        # The first light is steered if it has a direction (a sun or a spot; not a lamp).
        self.rig = (
            LightRig(scene.lights[0])
            if scene.lights and LightRig.can_steer(scene.lights[0])
            else None
        )
        if self.rig is not None and self.script.light_elevation is not None:
            self.rig.turn(0.0, self.script.light_elevation - self.rig.elevation)
        self.view = ViewState(mode=view)
        self.animate = animate
        self.display = Display(self.ctx)
        self.imgui_context = imgui.create_context()
        imgui.get_io().set_ini_filename("")  # no imgui.ini in the user's directory
        self.gui = ImGuiRenderer(self.ctx)
        self.panel = Panel()
        self.last_frame = None
        self.frames = 0
        self.time = 0.0
        self.fps = self.frame_ms = 0.0
        self.speed_factor = 1.0
        self._shot_wanted = False
        self._shots = 0
        self._last = time.perf_counter()
        self._connect()
        self.resize(*window.buffer_size)

    # --- window events -----------------------------------------------------------------
    def _connect(self):
        w = self.wnd
        w.resize_func = self.resize
        w.key_event_func = self._key
        w.mouse_position_event_func = self._mouse_move
        w.mouse_drag_event_func = self._mouse_drag
        w.mouse_press_event_func = lambda x, y, b: self._mouse_button(x, y, b, True)
        w.mouse_release_event_func = lambda x, y, b: self._mouse_button(x, y, b, False)
        w.mouse_scroll_event_func = self._scroll
        w.unicode_char_entered_func = lambda c: imgui.get_io().add_input_character(ord(c))

    def resize(self, width: int, height: int):
        """The framebuffer is now width x height: render at that size (reallocates the
        renderer's screen-sized targets on the next frame)."""
        if width > 0 and height > 0:
            self.panel.message = apply_edits(
                self.renderer, {"width": int(width), "height": int(height)}
            )

    @property
    def window_size(self):
        return self.wnd.size

    def _imgui_key(self, key):
        k = self.wnd.keys
        table = {
            k.TAB: imgui.Key.tab,
            k.LEFT: imgui.Key.left_arrow,
            k.RIGHT: imgui.Key.right_arrow,
            k.UP: imgui.Key.up_arrow,
            k.DOWN: imgui.Key.down_arrow,
            k.BACKSPACE: imgui.Key.backspace,
            k.DELETE: imgui.Key.delete,
            k.ENTER: imgui.Key.enter,
            k.HOME: imgui.Key.home,
            k.END: imgui.Key.end,
            k.ESCAPE: imgui.Key.escape,
        }
        return table.get(key)

    def _key(self, key, action, modifiers):
        k, io = self.wnd.keys, imgui.get_io()
        down = action == k.ACTION_PRESS or action == getattr(k, "ACTION_REPEAT", None)
        io.add_key_event(imgui.Key.mod_shift, bool(modifiers.shift))
        io.add_key_event(imgui.Key.mod_ctrl, bool(modifiers.ctrl))
        mapped = self._imgui_key(key)
        if mapped is not None:
            io.add_key_event(mapped, down)
        if action != k.ACTION_PRESS or io.want_capture_keyboard:
            return
        if key == k.F1:
            self.panel.show_help = not self.panel.show_help
        elif key == k.F2:
            self.request_screenshot()
        elif key == k.F3:
            self.panel.visible = not self.panel.visible
        elif key == k.R:
            self.fly.reset()

    def _mouse_move(self, x, y, dx, dy):
        imgui.get_io().add_mouse_pos_event(x, y)

    def _mouse_drag(self, x, y, dx, dy):
        io = imgui.get_io()
        io.add_mouse_pos_event(x, y)
        if io.want_capture_mouse:
            return
        states = self.wnd.mouse_states
        if states.right:
            self.fly.look(dx, dy)
        elif states.left and self.rig is not None:
            self.rig.turn(-0.3 * dx, -0.3 * dy)

    def _mouse_button(self, x, y, button, down):
        io = imgui.get_io()
        io.add_mouse_pos_event(x, y)
        index = {self.wnd.mouse.left: 0, self.wnd.mouse.right: 1, self.wnd.mouse.middle: 2}.get(
            button
        )
        if index is not None:
            io.add_mouse_button_event(index, down)

    def _scroll(self, dx, dy):
        io = imgui.get_io()
        io.add_mouse_wheel_event(dx, dy)
        if not io.want_capture_mouse:
            self.speed_factor = float(np.clip(self.speed_factor * 1.25**dy, 0.01, 100.0))

    def request_screenshot(self):
        self._shot_wanted = True

    # --- one frame ---------------------------------------------------------------------
    def _held_motion(self, dt: float):
        if imgui.get_io().want_capture_keyboard:
            return
        k, held = self.wnd.keys, self.wnd.is_key_pressed
        axis = lambda plus, minus: float(held(plus)) - float(held(minus))
        fast = 4.0 if self.wnd.modifiers.shift else 1.0
        move = axis(k.W, k.S), axis(k.D, k.A), axis(k.E, k.Q)
        if any(move):
            self.fly.move(dt, *move, self.speed_factor * fast)
        turn = axis(k.LEFT, k.RIGHT), axis(k.UP, k.DOWN)
        if self.rig is not None and any(turn):
            self.rig.turn(60.0 * dt * turn[0], 60.0 * dt * turn[1])

    def _advance(self, dt: float):
        self._held_motion(dt)
        if self.script.orbit_camera:
            self.fly.orbit(self.script.orbit_camera, self.centre)
        if self.rig is not None:
            if self.script.orbit_light:
                self.rig.turn(self.script.orbit_light)
            self.scene.lights[0] = self.rig.light()
        if self.box is not None:
            meshes = self._static_meshes + ([self.box.mesh] if self.animate else [])
            if len(meshes) != len(self.scene.meshes):
                self.scene.meshes = meshes
        if self.animate:
            self.time += dt
            if self.box is not None:
                self.box.update(self.time)
            else:
                self.scene.pose(self.time)

    def step(self) -> None:
        now = time.perf_counter()
        dt = SCRIPT_DT if self.script.frames is not None else min(now - self._last, 0.25)
        self._last = now
        self._advance(dt)
        shot = self._shot_wanted or (
            self.script.frames is not None
            and self.script.screenshot
            and self.frames + 1 == self.script.frames
        )
        camera = self.fly.camera()
        frame = self.renderer.render(self.scene, camera, aovs=AOVS if shot else (), image=False)
        self.last_frame = frame
        size = self.renderer.settings.size
        self.wnd.use()
        self.ctx.viewport = (0, 0, *size)
        exposure = frame.info["exposure"]  # --exposure, the scene's, or metered (automatic)
        self.display.draw(self.view, self.renderer, frame, self.scene, camera, size, exposure)
        if shot:
            self._save_screenshot(frame, size)
        self._draw_panel(size)
        self.wnd.swap_buffers()
        self.frames += 1
        elapsed = time.perf_counter() - now
        self.frame_ms = elapsed * 1e3
        self.fps = 1.0 / elapsed if self.fps == 0 else 0.9 * self.fps + 0.1 / elapsed

    def _draw_panel(self, size):
        io = imgui.get_io()
        io.display_size = self.wnd.size
        io.display_framebuffer_scale = (
            size[0] / max(self.wnd.size[0], 1),
            size[1] / max(self.wnd.size[1], 1),
        )
        io.delta_time = max(self.frame_ms / 1e3, 1e-4)
        imgui.new_frame()
        self.panel.draw(self)
        imgui.render()
        self.gui.render(imgui.get_draw_data(), size)

    def read_view(self, size) -> np.ndarray:
        """The window's picture as drawn so far this frame (H, W, 3) uint8, top row first."""
        w, h = size
        data = self.wnd.fbo.read(viewport=(0, 0, w, h), components=3, alignment=1)
        return np.frombuffer(data, np.uint8).reshape(h, w, 3)[::-1].copy()

    def _save_screenshot(self, frame, size):
        self._shot_wanted = False
        if self.script.screenshot and self.frames + 1 == self.script.frames:
            png, aov_dir = Path(self.script.screenshot), self.script.aovs
        else:
            self._shots += 1
            png = Path(f"lpv-{self.scene.name}-{self._shots:03d}.png")
            aov_dir = png.with_suffix("")
        output.save_png(png, self.read_view(size))
        if aov_dir:
            output.save_aovs(aov_dir, frame.aovs)

    def run(self) -> None:
        start, first = time.perf_counter(), self.frames
        while not self.wnd.is_closing and (
            self.script.frames is None or self.frames < self.script.frames
        ):
            self.step()
        self.mean_fps = (self.frames - first) / max(time.perf_counter() - start, 1e-9)

    def close(self) -> None:
        self.gui.release()
        imgui.destroy_context(self.imgui_context)
        self.display.release()
        self.renderer.release()
