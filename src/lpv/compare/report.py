"""`lpv compare`: our renderer against Mitsuba's path tracer on the same scene and camera,
every GI method side by side with two cheap baselines, so the report says how much of the
gap each method closes.

Scores are noise-corrected NRMSE (metrics.nrmse_corrected) against a reference rendered as
two independent halves: they measure the renderer, not the reference's noise, which the
report gives beside them (noise_floor)."""

from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np

from ..renderer import Renderer
from ..scene.model import Scene
from ..settings import GI_MODES, Settings
from ..tooling.bench import settings_record
from . import metrics

PARTS = ("total", "indirect", "direct")
_AOV_OF = {"total": "color", "indirect": "indirect", "direct": "direct"}
_FRAME_AOVS = ("color", "direct", "indirect", "albedo", "normal", "position")


def method_key(gi: str) -> str:
    """The report's name for a GI mode: 'rsm-gather' -> 'rsm_gather'."""
    return gi.replace("-", "_")


def gi_methods() -> tuple[str, ...]:
    """Every GI mode that computes indirect light (all of settings.GI_MODES but none)."""
    return tuple(gi for gi in GI_MODES if gi != "none")


def ambient_radiance(scene: Scene, vpl_flux: np.ndarray, albedo: np.ndarray) -> np.ndarray:
    """The constant-ambient baseline, from light power and albedo alone (nothing fitted):
    the first bounce reflects the VPLs' total flux Phi [W]; spread evenly over all surfaces
    of area A it is the irradiance Phi / A, which a diffuse surface of albedo a turns into
    the radiance a/pi * Phi / A."""
    return albedo / math.pi * (np.asarray(vpl_flux) / scene.surface_area())


def noise_floors(pair) -> dict:
    """The reference's own NRMSE per part (metrics.noise_floor), None where it is black."""
    out = {}
    for part in PARTS:
        aov = _AOV_OF[part]
        out[part] = (
            metrics.noise_floor(pair.a[aov], pair.b[aov]) if pair.mean[aov].mean() > 0 else None
        )
    return out


def scores(test: dict, pair) -> dict:
    """nrmse_<part>: noise-corrected NRMSE of total (color), indirect and direct against the
    reference pair (a part whose reference is black is left out); nrmse_total_uncorrected:
    against the halves' mean, noise and all; flip_total: FLIP against the mean."""
    out = {}
    for part in PARTS:
        aov = _AOV_OF[part]
        if pair.mean[aov].mean() > 0:
            out[f"nrmse_{part}"] = metrics.nrmse_corrected(test[aov], pair.a[aov], pair.b[aov])
    out["nrmse_total_uncorrected"] = metrics.nrmse(test["color"], pair.mean["color"])
    out["flip_total"] = metrics.flip(test["color"], pair.mean["color"])[0]
    return out


def _render_timed(renderer: Renderer, scene: Scene, settings: Settings):
    """The second of two frames: its time is without shader compilation and uploads."""
    renderer.settings = settings
    renderer.render(scene, aovs=_FRAME_AOVS, image=False)
    return renderer.render(scene, aovs=_FRAME_AOVS, image=False)


def run_compare(
    scene: Scene,
    settings: Settings,
    spp: int,
    bounces: int = 1,
    seed: int = 0,
    renderer: Renderer | None = None,
    progress: bool = True,
    reference=None,
) -> tuple[dict, dict]:
    """Render every GI method (settings.gi's first: the report's `method`), both
    baselines and the reference (spp in two halves), or take `reference`, a
    mitsuba.ReferencePair as `lpv reference` saved it; return the JSON report and the
    images (name -> dict of AOVs; "reference": the halves' mean) for the figure."""
    from .mitsuba import reference_halves

    renderer = renderer or Renderer(settings)
    primary = settings.gi if settings.gi != "none" else "lpv"
    frames = {method_key(primary): _render_timed(renderer, scene, replace(settings, gi=primary))}
    main = frames[method_key(primary)]
    flux = renderer.vpl_flux(main)  # of the frame just rendered
    # Glossy reflections on vs off, where the scene has glossy materials.
    glossy_scene = any(not m.diffuse for m in scene.materials)
    if glossy_scene and settings.glossy:
        frames[f"{method_key(primary)}_no_glossy"] = _render_timed(
            renderer, scene, replace(settings, gi=primary, glossy=False)
        )
    for gi in gi_methods():
        if gi != primary:
            frames[method_key(gi)] = _render_timed(renderer, scene, replace(settings, gi=gi))
    renderer.settings = settings

    t0 = time.perf_counter()
    pair = (
        reference
        if reference is not None
        else reference_halves(
            scene,
            scene.camera,
            settings.width,
            settings.height,
            spp,
            bounces=bounces,
            seed=seed,
            progress=progress,
        )
    )
    ref_seconds = time.perf_counter() - t0

    direct = main.aovs["direct"]
    ambient = ambient_radiance(scene, flux, main.aovs["albedo"])
    images = {name: frame.aovs for name, frame in frames.items()}
    images["direct_only"] = {"color": direct, "direct": direct, "indirect": np.zeros_like(direct)}
    images["ambient"] = {"color": direct + ambient, "direct": direct, "indirect": ambient}
    methods = list(images)
    images["reference"] = pair.mean
    masks = metrics.region_masks(main.aovs["position"], scene.regions)
    ours, theirs = (
        metrics.region_means(images[k]["indirect"], masks)
        for k in (method_key(primary), "reference")
    )
    report = {
        "scene": scene.name,
        "size": [settings.width, settings.height],
        "method": method_key(primary),
        "lpv_settings": {
            **settings_record(settings, len(main.grids)),
            "glossy": settings.glossy and glossy_scene,
        },
        "reference_settings": {
            "spp": spp,
            "halves": [spp // 2, spp // 2],
            "seeds": [2 * seed, 2 * seed + 1],
            "bounces": bounces,
            "seed": seed,
            "integrator": "path",
            "max_depth": 2 + bounces,
        },
        "times": {
            **{f"{name}_frame_ms": frame.timings["frame"] for name, frame in frames.items()},
            "reference_s": ref_seconds,
        },
        "renderer": main.info["renderer"],
        "metric": "noise-corrected NRMSE: sqrt(max(0, MSE(test, ref) - MSE(a, b) / 4)) / mean(ref)",
        "noise_floor": noise_floors(pair),
        "scores": {k: scores(images[k], pair) for k in methods},
        "regions": {
            name: {
                "lpv": ours[name],
                "reference": theirs[name],
                "ratio": ours[name] / theirs[name] if theirs[name] > 0 else None,
            }
            for name in masks
        },
        "vpl_flux_w": [float(x) for x in flux],
    }
    base = report["scores"]["direct_only"]["nrmse_total"]
    score = report["scores"][method_key(primary)]["nrmse_total"]
    report["gap_closed_vs_direct_only"] = (base - score) / base if base > 0 else None
    return report, images


def score_lines(report: dict) -> list[str]:
    """The printed table: a line per method, corrected NRMSE per part and FLIP, and the
    reference's noise floor per part in the same columns."""

    def cell(value):
        return f"{value:7.4f}" if value is not None else "      -"

    name = report["scene"]
    lines = [f"{name} {'':16s}   total indirect  direct    flip   (noise-corrected NRMSE)"]
    for method, s in report["scores"].items():
        lines.append(
            f"{name} {method:16s} "
            + " ".join(cell(s.get(f"nrmse_{p}")) for p in PARTS)
            + f" {s['flip_total']:7.4f}"
        )
    floor = report["noise_floor"]
    spp = report["reference_settings"]["spp"]
    lines.append(
        f"{name} {'noise floor':16s} "
        + " ".join(cell(floor[p]) for p in PARTS)
        + f"   (reference {spp // 2} + {spp // 2} spp)"
    )
    return lines
