"""The window and its OpenGL 4.3 core context, through moderngl-window."""

from __future__ import annotations

import warnings

from ..errors import GLContextError, InputError
from ..gpu.context import REQUIRED

BACKENDS = ("glfw", "headless", "pyglet")


def open_window(backend: str, size: tuple[int, int], vsync: bool = True, title: str = "lpv"):
    """A moderngl-window window; `headless` is its offscreen EGL one (no display needed)."""
    if backend not in BACKENDS:
        raise InputError(f"backend {backend!r} is not one of {', '.join(BACKENDS)}")
    try:
        import moderngl_window
    except ImportError:
        raise InputError("lpv view needs the viewer extra: pip install 'lpv[viewer]'") from None
    kwargs = dict(
        title=title,
        gl_version=(REQUIRED // 100, REQUIRED % 100 // 10),
        size=size,
        vsync=vsync,
        resizable=True,
    )
    if backend == "headless":
        kwargs["backend"] = "egl"  # the default (GLX) needs a display
    try:
        with warnings.catch_warnings():  # glfw reports a missing display as a warning first
            warnings.simplefilter("ignore")
            window = moderngl_window.get_local_window_cls(backend)(**kwargs)
    except Exception as exc:
        detail = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        hint = (
            " (no display? run under xvfb-run, or use --backend headless)"
            if backend != "headless"
            else ""
        )
        raise GLContextError(
            f"cannot open a {backend} window with OpenGL 4.3 core: {detail}{hint}"
        ) from None
    if window.ctx.version_code < REQUIRED:
        version = window.ctx.info.get("GL_VERSION", "?")
        window.destroy()
        raise GLContextError(f"the {backend} window got OpenGL {version}; lpv needs 4.3 core")
    return window
