"""`lpv compare`: our renderer against Mitsuba's path tracer on the same scene and camera,
with two cheap baselines, so the report says how much of the gap the LPV closes."""
from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np

from ..bench import settings_record
from ..renderer import Renderer
from ..scene.model import Scene
from ..settings import Settings
from . import metrics


def ambient_radiance(scene: Scene, vpl_flux: np.ndarray, albedo: np.ndarray) -> np.ndarray:
    """The constant-ambient baseline, from light power and albedo alone (nothing fitted):
    the first bounce reflects the VPLs' total flux Phi [W]; spread evenly over all surfaces
    of area A it is the irradiance Phi / A, which a diffuse surface of albedo a turns into
    the radiance a/pi * Phi / A."""
    return albedo / math.pi * (np.asarray(vpl_flux) / scene.surface_area())


def _scores(test: dict, ref: dict) -> dict:
    out = {"nrmse_total": metrics.nrmse(test["color"], ref["color"]),
           "flip_total": metrics.flip(test["color"], ref["color"])[0]}
    if ref["indirect"].mean() > 0:
        out["nrmse_indirect"] = metrics.nrmse(test["indirect"], ref["indirect"])
    return out


def run_compare(scene: Scene, settings: Settings, spp: int, bounces: int = 1, seed: int = 0,
                renderer: Renderer | None = None, progress: bool = True,
                reference: dict | None = None) -> tuple[dict, dict]:
    """Render the LPV, the RSM gather, both baselines and the reference (or take the given
    `reference` AOVs, as `lpv reference` saved them); return the JSON report and the images
    (name -> dict of AOVs) for the figure."""
    from .mitsuba import reference_aovs

    renderer = renderer or Renderer(settings)
    names = ("color", "direct", "indirect", "albedo", "normal", "position")
    renderer.settings = settings
    lpv_frame = renderer.render(scene, aovs=names, image=False)
    lpv_frame = renderer.render(scene, aovs=names, image=False)  # timed without compilation
    flux = renderer.vpl_flux(lpv_frame)
    # Glossy reflections on vs off, where the scene has glossy materials.
    glossy_scene = any(not m.diffuse for m in scene.materials)
    no_glossy_frame = None
    if glossy_scene and settings.glossy:
        renderer.settings = replace(settings, glossy=False)
        no_glossy_frame = renderer.render(scene, aovs=names, image=False)
    renderer.settings = replace(settings, gi="rsm-gather")
    gather_frame = renderer.render(scene, aovs=names, image=False)
    renderer.settings = settings

    t0 = time.perf_counter()
    ref = reference if reference is not None else reference_aovs(
        scene, scene.camera, settings.width, settings.height, spp, bounces=bounces, seed=seed,
        progress=progress)
    ref_seconds = time.perf_counter() - t0

    direct = lpv_frame.aovs["direct"]
    ambient = ambient_radiance(scene, flux, lpv_frame.aovs["albedo"])
    images = {
        "lpv": lpv_frame.aovs,
        "rsm_gather": gather_frame.aovs,
        "direct_only": {"color": direct, "indirect": np.zeros_like(direct)},
        "ambient": {"color": direct + ambient, "indirect": ambient},
        "reference": ref,
    }
    methods = ["lpv", "rsm_gather", "direct_only", "ambient"]
    if no_glossy_frame is not None:
        images["lpv_no_glossy"] = no_glossy_frame.aovs
        methods.insert(1, "lpv_no_glossy")
    masks = metrics.region_masks(lpv_frame.aovs["position"], scene.regions)
    ours, theirs = (metrics.region_means(images[k]["indirect"], masks) for k in ("lpv", "reference"))
    report = {
        "scene": scene.name,
        "size": [settings.width, settings.height],
        "lpv_settings": {**settings_record(settings, len(lpv_frame.grids)),
                         "glossy": settings.glossy and glossy_scene},
        "reference_settings": {"spp": spp, "bounces": bounces, "seed": seed,
                               "integrator": "path", "max_depth": 2 + bounces},
        "times": {"lpv_frame_ms": lpv_frame.timings["frame"],
                  "rsm_gather_frame_ms": gather_frame.timings["frame"],
                  "reference_s": ref_seconds},
        "renderer": lpv_frame.info["renderer"],
        "scores": {k: _scores(images[k], ref) for k in methods},
        "regions": {name: {"lpv": ours[name], "reference": theirs[name],
                           "ratio": ours[name] / theirs[name] if theirs[name] > 0 else None}
                    for name in masks},
        "vpl_flux_w": [float(x) for x in flux],
    }
    base, lpv_score = report["scores"]["direct_only"]["nrmse_total"], report["scores"]["lpv"]["nrmse_total"]
    report["gap_closed_vs_direct_only"] = (base - lpv_score) / base if base > 0 else None
    return report, images
