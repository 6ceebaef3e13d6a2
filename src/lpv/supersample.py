"""Supersampling (Settings.ssaa = N > 1): render at N x N the resolution, then box-filter
every AOV down to the asked size and tone-map the filtered colour.

A pixel's value is then the mean of N^2 samples on a regular grid inside it, as a path
tracer's box-filtered film averages its random ones: edges and shadow boundaries are
compared like for like."""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from .reference.tonemap import tonemap


def box_filter(image: np.ndarray, n: int) -> np.ndarray:
    """The mean of each n x n block of `image` (H n, W n, C) -> (H, W, C), float32."""
    h, w = image.shape[0] // n, image.shape[1] // n
    if image.shape[:2] != (h * n, w * n):
        raise ValueError(f"image {image.shape[:2]} is not a multiple of {n} per side")
    blocks = np.asarray(image, np.float32).reshape(h, n, w, n, *image.shape[2:])
    return blocks.mean(axis=(1, 3), dtype=np.float64).astype(np.float32)


def render(renderer, scene, camera, aovs, image: bool):
    """Renderer.render for settings.ssaa > 1: the same Frame at the settings' size, its
    AOVs the box-filtered ones of an ssaa-times larger frame, its picture the tone-mapped
    filtered colour; timings gain "downsample" (in "frame" too)."""
    s = renderer.settings
    n = s.ssaa
    wanted = tuple(aovs) + (("color",) if image and "color" not in aovs else ())
    renderer.settings = replace(s, width=s.width * n, height=s.height * n, ssaa=1)
    try:
        frame = renderer.render(scene, camera, aovs=wanted, image=False)
    finally:
        renderer.settings = s
    t0 = time.perf_counter()
    filtered = {name: box_filter(frame.aovs[name], n) for name in wanted}
    picture = tonemap(filtered["color"], frame.info["exposure"]) if image else None
    timings = dict(frame.timings)
    timings["downsample"] = (time.perf_counter() - t0) * 1e3
    timings["frame"] += timings["downsample"]
    return replace(
        frame,
        image=picture,
        aovs={name: filtered[name] for name in aovs},
        timings=timings,
        settings=s,
        info={**frame.info, "ssaa": n},
    )
