"""Would 3-band SH (9 coefficients) pay in the gathered volume? A numpy prototype.

    python benchmarks/prototype_sh_bands.py [SCENE ...] [--size 256] [--rsm 64] [--spp 1024]

For each scene: one GPU frame (`--gi gathered`, one volume fitted to the scene) gives the
G-buffer, the RSM and the geometry volume. reference/gather.py then gathers the cells the
lookup reads from that RSM's record tree, through that geometry volume, once with the
2-band basis the renderer uses and once with 3 bands; both are read as shade.glsl reads
them (half a cell along the normal, damped, the clamped-cosine lobe of as many bands) and
scored against the Mitsuba reference (noise-corrected, both halves from LPV_CACHE). The
GPU's own 2-band indirect image at the same settings is scored beside them: the 2-band prototype
must agree with it, or the comparison says nothing. Results: docs/gathered_volume.md,
"Three SH bands".
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

import lpv
from lpv import sh
from lpv.compare.metrics import nrmse_corrected
from lpv.compare.mitsuba import reference_halves
from lpv.gi.gathering import LOOKUP_OFFSET
from lpv.gpu.passes.geometry import occluder_axes
from lpv.reference import gather as oracle
from lpv.reference.lookup import AHEAD, irradiance

OFFSET = LOOKUP_OFFSET[2]  # the 2-band lookup the GPU frame uses


def _read(texture, channels=4) -> np.ndarray:
    dtype = {"f4": np.float32, "f2": np.float16, "f1": np.uint8}[texture.dtype]
    w, h = texture.size[:2]
    return np.frombuffer(texture.read(), dtype).reshape(h, w, channels).astype(np.float64)


def _lookup_cells(grid, points, normals, offset=OFFSET) -> np.ndarray:
    """Every cell the trilinear lookup (and its damping, just ahead along n) touches."""
    h = grid.cell_size
    p = points + offset * h * normals
    cells = []
    for q in (p, p + AHEAD * h * normals):
        t = np.floor(grid.to_texture(q) * grid.n - 0.5).astype(int)
        for corner in np.ndindex(2, 2, 2):
            cells.append(np.clip(t + np.asarray(corner), 0, grid.n - 1))
    return np.unique(np.concatenate(cells), axis=0)


def run(name: str, size: int, rsm: int, spp: int, variants) -> dict:
    scene = lpv.load_scene(name)
    settings = lpv.Settings(width=size, height=size, rsm=rsm, cascades=0, gi="gathered", sh_bands=2)
    with lpv.Renderer(settings) as renderer:
        frame = renderer.render(scene, aovs=("indirect", "albedo", "normal", "position"))
        (cascade,) = renderer.cascades()
        grid, maps = cascade["grid"], renderer.textures()["rsm"][: frame.info["lights"]]
        axes = occluder_axes(cascade["geometry"])
        levels = [
            oracle.build_levels(_read(t.flux)[..., :3], _read(t.normal), _read(t.position))
            for t in maps
        ]
    aovs = frame.aovs
    surface = np.abs(aovs["position"]).sum(-1) > 0
    points, normals = aovs["position"][surface], aovs["normal"][surface]
    normals = normals / np.linalg.norm(normals, axis=1, keepdims=True)
    cells = np.unique(
        np.concatenate([_lookup_cells(grid, points, normals, o) for o, _ in variants]), axis=0
    )
    pair = reference_halves(scene, scene.camera, size, size, spp, progress=False)
    out = {"scene": name, "cells": len(cells), "gpu": nrmse_corrected(
        aovs["indirect"], pair.a["indirect"], pair.b["indirect"])}  # fmt: skip
    for bands, basis in ((2, sh.basis), (3, sh.basis3)):
        t0 = time.perf_counter()
        volume = np.zeros((grid.n,) * 3 + (3, bands * bands))
        for chunk in np.array_split(cells, max(1, len(cells) // 256)):
            gathered = oracle.gather_cells(grid, chunk, levels, (axes, axes, grid), basis)
            volume[chunk[:, 0], chunk[:, 1], chunk[:, 2]] = gathered
        out[f"bands{bands}_s"] = time.perf_counter() - t0
        for offset, damping in variants:
            image = np.zeros_like(aovs["indirect"])
            # shade.glsl's lookup (reference/lookup.py reads the 4 or 9 coefficients given)
            lookup = points + offset * grid.cell_size * normals
            e = irradiance(volume, grid, lookup, normals, damping)
            image[surface] = aovs["albedo"][surface] / math.pi * e
            key = f"bands{bands} offset {offset:g}" + ("" if damping else " undamped")
            out[key] = nrmse_corrected(image, pair.a["indirect"], pair.b["indirect"])
            if (offset, damping) == (OFFSET, True):  # the renderer's lookup
                out[f"bands{bands}_gpu_diff"] = float(
                    np.abs(image - aovs["indirect"]).mean() / aovs["indirect"].mean()
                )
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("scenes", nargs="*", default=["cornell", "sunroom"])
    parser.add_argument("--size", type=int, default=256)
    parser.add_argument("--rsm", type=int, default=64)
    parser.add_argument("--spp", type=int, default=1024)
    parser.add_argument("--offsets", type=float, nargs="*", default=[OFFSET])
    parser.add_argument("--undamped", action="store_true", help="also score without damping")
    args = parser.parse_args()
    variants = [(o, d) for o in sorted({OFFSET, *args.offsets}) for d in (True, False)]
    variants = [v for v in variants if v[1] or args.undamped]
    for name in args.scenes:
        r = run(name, args.size, args.rsm, args.spp, variants)
        print(
            f"{name}: indirect NRMSE (noise-corrected) of the GPU frame {r['gpu']:.3f}; "
            f"{r['cells']} cells gathered in numpy, 2 bands {r['bands2_s']:.0f} s, "
            f"3 bands {r['bands3_s']:.0f} s; 2-band prototype vs GPU: mean |diff| / mean "
            f"{r['bands2_gpu_diff']:.4f}"
        )
        for key in sorted(k for k in r if k.startswith("bands") and " offset" in k):
            print(f"  {key:<32} {r[key]:.3f}")


if __name__ == "__main__":
    main()
