"""Benchmark: median per-pass and whole-frame times over several frames of one scene."""

from __future__ import annotations

import platform
import statistics

from ..cascades import nested_steps
from ..renderer import Renderer
from ..scene.model import Scene
from ..settings import Settings


def settings_record(settings: Settings, cascades: int) -> dict:
    """The settings a frame ran with, as bench and comparison reports record them;
    `cascades` is how many light volumes the frame used (1: one volume, nested in none, so
    its nested_iterations are None)."""
    return {
        "grid": settings.grid,
        "iterations": settings.steps,
        "nested_iterations": nested_steps(settings.steps, cascades),
        "rsm": settings.rsm,
        "shadow_map": settings.shadow_map,
        "shadow_cascades": settings.shadow_cascades,
        "gi": settings.gi,
        "occlusion": settings.occlusion,
        "damping": settings.damping,
        "bounces": settings.bounces,
        "glossy": settings.glossy,
        "cascades": cascades,
        "snap": settings.snap,
        "ssaa": settings.ssaa,
    }


def run_bench(
    scene: Scene, settings: Settings, frames: int, renderer: Renderer | None = None
) -> dict:
    """Render one warm-up frame (shader compilation, uploads), then `frames` timed ones."""
    renderer = renderer or Renderer(settings)
    renderer.settings = settings
    warm = renderer.render(scene, image=True, aovs=())
    compiled, uploads = warm.info["programs_compiled"], warm.info["uploads"]
    samples = [renderer.render(scene, image=True, aovs=()) for _ in range(frames)]
    last = samples[-1]
    passes = list(last.timings)
    return {
        "scene": scene.name,
        "settings": {
            "width": settings.width,
            "height": settings.height,
            **settings_record(settings, len(last.grids)),
        },
        "frames": frames,
        "median_ms": {p: statistics.median(f.timings[p] for f in samples) for p in passes},
        "warmup_ms": warm.timings["frame"],
        "timing_method": last.info["timing"],
        "renderer": last.info["renderer"],
        "host": platform.node(),
        "programs_compiled_after_warmup": last.info["programs_compiled"] - compiled,
        "uploads_after_warmup": last.info["uploads"] - uploads,
        "memory_bytes": renderer.memory_bytes(),
        "triangles": sum(m.triangle_count for m in scene.meshes),
        "vpls": settings.rsm**2 * last.info["lights"],  # per cascade; a point light has 6 RSMs
        "point_lights": last.info["point_lights"],
    }
