"""A moderngl context that remembers every GL object made through it, so that its owner
can count them (a leak shows as a count that grows over frames) and release all of them at
the end, on a context it was given as well as on one it made.

The renderer and its passes call `ctx.texture(...)`, `ctx.buffer(...)` and so on as on a
moderngl.Context; the objects they get are moderngl's own. Everything else (finish, info,
error, enable, ...) goes straight to the wrapped context."""

from __future__ import annotations

from collections import Counter

import moderngl

# The Context methods that make a GL object the caller then owns.
MAKERS = frozenset(
    (
        "buffer",
        "texture",
        "texture_array",
        "texture3d",
        "texture_cube",
        "depth_texture",
        "depth_texture_cube",
        "renderbuffer",
        "depth_renderbuffer",
        "framebuffer",
        "simple_framebuffer",
        "vertex_array",
        "simple_vertex_array",
        "program",
        "compute_shader",
        "query",
        "sampler",
        "scope",
    )
)


def is_live(obj) -> bool:
    """Whether a moderngl object has not been released."""
    mglo = getattr(obj, "mglo", None)
    return mglo is not None and not isinstance(mglo, moderngl.InvalidObject)


class TrackedContext:
    """Wraps `ctx`; `live()` counts the objects made through it and not yet released,
    `release_all()` releases them (newest first: vertex arrays before their buffers)."""

    def __init__(self, ctx: moderngl.Context):
        object.__setattr__(self, "raw", ctx)
        object.__setattr__(self, "_objects", [])
        object.__setattr__(self, "_pruned_at", 64)

    def __getattr__(self, name):
        attr = getattr(self.raw, name)
        if name in MAKERS:

            def make(*args, **kwargs):
                obj = attr(*args, **kwargs)
                self._remember(obj)
                return obj

            return make
        if callable(attr) and name in _PLAIN_METHODS:
            object.__setattr__(self, name, attr)  # later look-ups skip __getattr__
        return attr

    def __setattr__(self, name, value):  # gc_mode, viewport, blend_func, ...
        setattr(self.raw, name, value)

    def _remember(self, obj) -> None:
        objects = self._objects
        objects.append(obj)
        # Passes remade on settings changes release their objects: drop those from the
        # list whenever it has doubled, so that it stays as long as what is live.
        if len(objects) >= self._pruned_at:
            objects[:] = [o for o in objects if is_live(o)]
            object.__setattr__(self, "_pruned_at", max(64, 2 * len(objects)))

    def make_current(self) -> None:
        """Direct moderngl's calls to this context (they go to whichever is current)."""
        self.raw.__enter__()

    def live(self) -> Counter:
        """Live objects made through this context, by type name."""
        return Counter(type(o).__name__ for o in self._objects if is_live(o))

    def release_all(self) -> None:
        for obj in reversed(self._objects):
            if is_live(obj):
                obj.release()
        self._objects.clear()


# Methods safe to cache on the wrapper (bound methods of the context that make nothing).
_PLAIN_METHODS = frozenset(
    (
        "finish",
        "enable",
        "disable",
        "enable_only",
        "clear",
        "memory_barrier",
        "copy_buffer",
        "copy_framebuffer",
    )
)
