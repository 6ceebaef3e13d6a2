"""OpenGL 4.3 core context creation: headless EGL by default."""

from __future__ import annotations

import moderngl

from ..errors import GLContextError

REQUIRED = 430
_SOFTWARE = ("llvmpipe", "softpipe", "swrast", "lavapipe")

_HELP = (
    "lpv needs an OpenGL 4.3 core context. Headless rendering goes through EGL: on "
    "Debian/Ubuntu install Mesa's EGL and llvmpipe with 'apt-get install libegl1 "
    "libegl-mesa0 libgl1-mesa-dri' (or a GPU driver with EGL support), then try again."
)


def create_context(backend: str | None = "egl") -> moderngl.Context:
    """A standalone context (no window). Raises GLContextError with one paragraph of help."""
    try:
        kwargs = {"require": REQUIRED}
        if backend:
            kwargs["backend"] = backend
        ctx = moderngl.create_standalone_context(**kwargs)
    except Exception as exc:
        detail = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise GLContextError(f"{_HELP} (The driver said: {detail}.)") from None
    if ctx.version_code < REQUIRED:
        version = ctx.info.get("GL_VERSION", "?")
        ctx.release()
        raise GLContextError(f"{_HELP} (Got OpenGL {version}.)")
    return ctx


def renderer_name(ctx: moderngl.Context) -> str:
    return str(ctx.info.get("GL_RENDERER", "unknown"))


def is_software(ctx: moderngl.Context) -> bool:
    """True on CPU rasterisers, whose GL timer queries are not to be trusted."""
    name = renderer_name(ctx).lower()
    return any(s in name for s in _SOFTWARE)


def check_error(ctx: moderngl.Context, where: str) -> None:
    err = ctx.error
    if err != "GL_NO_ERROR":
        raise RuntimeError(f"OpenGL error {err} after {where}")
