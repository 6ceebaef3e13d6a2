"""The interactive viewer (`lpv view`): a moderngl-window window whose context the Renderer
renders on, debug views of its GPU textures, a Dear ImGui panel, scripted runs for tests.

Modules: window (context), app (the frame loop and input), display (view modes), panel
(settings and controls), imgui_gl (Dear ImGui through moderngl), camera, lights, animate.
"""

from __future__ import annotations


def run_view(
    scene,
    settings,
    backend: str = "glfw",
    vsync: bool = True,
    view: str = "final",
    animate: bool = False,
    script=None,
):
    """Open the window, run until it closes or the script's frames are done, return the
    Viewer (closed) for its counters."""
    from .app import Viewer
    from .window import open_window

    window = open_window(backend, settings.size, vsync, title=f"lpv - {scene.name}")
    try:
        viewer = Viewer(window, scene, settings, view=view, animate=animate, script=script)
        try:
            viewer.run()
        finally:
            viewer.close()
    finally:
        window.destroy()
    return viewer
