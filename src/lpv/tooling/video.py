"""Writing an animation: an MP4 or GIF file through imageio, or numbered PNG files.

    write_sequence("anim.mp4", 24.0, images)  # images: (H, W, 3) uint8 each, top row first

`images` may be a generator that renders each frame when asked, so frames are written as
they come and never held together. MP4 and GIF go to a temporary name, renamed once the last
frame is in (an interrupted run leaves no half-written file); numbered PNGs one by one.
"""

from __future__ import annotations

from pathlib import Path

from .. import output
from ..errors import InputError


def check_target(path) -> str:
    """'mp4', 'gif' or 'png' (a printf pattern such as frames/%04d.png); anything else is
    an InputError naming what is accepted."""
    path = str(path)
    suffix = Path(path).suffix.lower()
    if suffix in (".mp4", ".gif"):
        return suffix[1:]
    if suffix == ".png":
        try:
            names = {path % 0, path % 1}
        except (TypeError, ValueError):
            names = set()
        if len(names) == 2:
            return "png"
    raise InputError(
        f"an animation goes to a .mp4 or .gif file or to numbered PNGs such as "
        f"frames/%04d.png, not {path}"
    )


def write_sequence(path, fps: float, images) -> int:
    """Write every image of `images` as one frame, `fps` frames per second; returns the
    number of frames written."""
    kind = check_target(path)
    if kind == "png":
        count = 0
        for count, image in enumerate(images, 1):  # noqa: B007 (returned)
            output.save_png(str(path) % (count - 1), image)
        return count
    counted = []
    output.write_atomically(Path(path), lambda tmp: counted.append(_movie(tmp, kind, fps, images)))
    return counted[0]


def _movie(target: str, kind: str, fps: float, images) -> int:
    import imageio.v2 as imageio  # only animations need it

    if kind == "mp4":
        # H.264 through imageio-ffmpeg's own ffmpeg. Its yuv420p wants even sides: odd ones
        # are padded up to a multiple of macro_block_size.
        writer = imageio.get_writer(
            target, format="FFMPEG", fps=fps, codec="libx264", quality=8, macro_block_size=2
        )
    else:
        # Pillow's GIF: duration per frame in ms (stored in 1/100 s); loop 0 repeats for ever.
        writer = imageio.get_writer(target, format="GIF", mode="I", duration=1000.0 / fps, loop=0)
    count = 0
    try:
        for count, image in enumerate(images, 1):  # noqa: B007 (returned)
            writer.append_data(image)
    finally:
        writer.close()
    return count
