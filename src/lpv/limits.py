"""Settings checked against what the driver allows, before anything is allocated: image
and map sides against GL_MAX_TEXTURE_SIZE, GL_MAX_RENDERBUFFER_SIZE and the viewport's
largest size; the volumes against GL_MAX_3D_TEXTURE_SIZE; the GPU memory a frame needs
(an estimate from the settings) against what the driver says is free
(GL_NVX_gpu_memory_info, GL_ATI_meminfo) or, on a CPU rasteriser, the host's available
memory. Each failure is one InputError line saying which limit and what to use instead."""

from __future__ import annotations

import ctypes
import ctypes.util

import numpy as np

from .errors import InputError
from .gpu.passes import edge_resolve
from .notices import warn

# Bytes per pixel of the frame-sized targets: G-buffer (position, normal f4; albedo f2;
# material 2 x u8; depth), direct f4, shading (colour, indirect, glossy f4), tone-mapped
# u8, the lamps' surfels f4 and slack for the driver's own copies.
_PER_PIXEL = 16 + 16 + 8 + 2 + 4 + 16 + 48 + 4 + 16 + 16
_PER_RSM_TEXEL = 3 * 16 + 8 + 4  # flux, normal, position f4, albedo f2, depth
_PER_SHADOW_TEXEL = 4


def driver_limits(ctx) -> dict:
    info = ctx.info
    viewport = info.get("GL_MAX_VIEWPORT_DIMS") or (16384, 16384)
    return {
        "texture": int(info.get("GL_MAX_TEXTURE_SIZE") or 16384),
        "renderbuffer": int(info.get("GL_MAX_RENDERBUFFER_SIZE") or 16384),
        "viewport": (int(viewport[0]), int(viewport[1])),
        "texture3d": int(info.get("GL_MAX_3D_TEXTURE_SIZE") or 2048),
    }


def _has_volumes(settings) -> bool:
    """Whether settings.gi's method fills SH volumes (lpv.gi)."""
    from .gi import METHODS

    return METHODS[settings.gi].volume


def frame_bytes(settings, views: int = 1, cascades: int = 4) -> int:
    """An estimate of the GPU memory a frame of `settings` needs [bytes]: the frame-sized
    targets, one RSM and shadow map per light view (and RSMs per cascade), the volumes."""
    s = settings
    edges = edge_resolve.BYTES_PER_PIXEL if s.edge_aa else 0  # edge antialiasing's
    total = (_PER_PIXEL + edges) * s.width * s.height
    total += views * (_PER_SHADOW_TEXEL * s.shadow_map**2 + cascades * _PER_RSM_TEXEL * s.rsm**2)
    from .gi import METHODS  # each method's volumes (lpv.gi)

    total += METHODS[s.gi].volume_bytes(s, cascades)
    return int(total)


def check_settings(ctx, settings, views: int = 1, cascades: int = 4) -> None:
    s, lim = settings, driver_limits(ctx)
    side = min(lim["texture"], lim["renderbuffer"])
    width_max, height_max = min(side, lim["viewport"][0]), min(side, lim["viewport"][1])
    if s.width > width_max or s.height > height_max:
        raise InputError(
            f"size {s.width}x{s.height} is larger than this OpenGL allows "
            f"({width_max}x{height_max}: GL_MAX_TEXTURE_SIZE, "
            f"GL_MAX_RENDERBUFFER_SIZE, GL_MAX_VIEWPORT_DIMS)"
        )
    for name, value in (("rsm", s.rsm), ("shadow map", s.shadow_map)):
        if value > side:
            raise InputError(
                f"{name} {value} is larger than this OpenGL's largest texture "
                f"({side}, GL_MAX_TEXTURE_SIZE)"
            )
    if _has_volumes(s) and s.grid * max(cascades, 1) > lim["texture3d"]:
        raise InputError(
            f"grid {s.grid} with {cascades} cascades needs 3D textures "
            f"{s.grid * cascades} deep, this OpenGL allows {lim['texture3d']} "
            f"(GL_MAX_3D_TEXTURE_SIZE): use a smaller --grid or --cascades"
        )
    need, free = frame_bytes(s, views, cascades), free_memory(ctx)
    if free is not None and need > free:
        raise InputError(
            f"these settings need about {need / 2**30:.1f} GiB of GPU memory, "
            f"{free / 2**30:.1f} GiB is free: use a smaller --size, --grid, "
            f"--rsm or --shadow-map"
        )


def free_memory(ctx) -> int | None:
    """Free GPU memory [bytes] as the driver says; on a CPU rasteriser (llvmpipe), the
    host's available memory; None where neither is known."""
    from .gpu.context import is_software

    if is_software(ctx):
        try:
            with open("/proc/meminfo") as f:
                for line in f:
                    if line.startswith("MemAvailable:"):
                        return int(line.split()[1]) * 1024
        except (OSError, ValueError, IndexError):
            return None
        return None
    extensions = ctx.extensions
    query = (
        0x9049
        if "GL_NVX_gpu_memory_info" in extensions  # CURRENT_AVAILABLE_VIDMEM
        else 0x87FB
        if "GL_ATI_meminfo" in extensions
        else None
    )  # VBO_FREE_MEMORY
    if query is None:
        return None
    try:
        lib = ctypes.CDLL(ctypes.util.find_library("GL") or "libGL.so.1")
        out = (ctypes.c_int * 4)()
        lib.glGetIntegerv(ctypes.c_uint(query), out)
    except (OSError, AttributeError):
        return None
    return int(out[0]) * 1024 if out[0] > 0 else None  # both report KiB


def fit_texture(image: np.ndarray, max_side: int, label: str) -> np.ndarray:
    """`image` (H, W[, C]) with each side at most `max_side` (GL_MAX_TEXTURE_SIZE): every
    k-th texel, k the smallest integer that fits, with one warning line."""
    h, w = image.shape[:2]
    if max(h, w) <= max_side:
        return image
    k = -(-max(h, w) // max_side)
    warn(
        f"texture {label} is {w}x{h}, larger than this OpenGL's {max_side} "
        f"(GL_MAX_TEXTURE_SIZE): downscaled by {k}",
        cause=("texture size", label),
    )
    return np.ascontiguousarray(image[::k, ::k])
