"""The comparison figure: the report's method (settings.gi's), reference, direct only, both
indirect images, error map. Scores are noise-corrected NRMSE."""

from __future__ import annotations

import numpy as np

from ..reference.tonemap import tonemap


def save_figure(path, report: dict, images: dict) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ref = images["reference"]
    # One exposure for all totals and one for all indirect images, from the reference.
    scale = 1.0 / max(np.percentile(ref["color"], 99), 1e-12)
    indirect_scale = 1.0 / max(np.percentile(ref["indirect"], 99), 1e-12)
    s, method = report["scores"], report["method"]
    ours, floor = images[method], report["noise_floor"]
    error = np.abs(ours["color"] - ref["color"]).mean(axis=-1)
    panels = [
        (
            tonemap(ours["color"], scale),
            (f"{method}  NRMSE {s[method]['nrmse_total']:.3f}  FLIP {s[method]['flip_total']:.3f}"),
        ),
        (
            tonemap(ref["color"], scale),
            (
                f"Mitsuba path tracer, {report['reference_settings']['spp']} spp "
                f"(noise {floor['total']:.3f})"
            ),
        ),
        (
            tonemap(images["direct_only"]["color"], scale),
            f"direct only  NRMSE {s['direct_only']['nrmse_total']:.3f}",
        ),
        (
            tonemap(ours["indirect"], indirect_scale),
            f"{method} indirect  NRMSE {s[method].get('nrmse_indirect', float('nan')):.3f}",
        ),
        (tonemap(ref["indirect"], indirect_scale), "reference indirect"),
        (error / max(error.max(), 1e-12), f"|{method} - reference| (mean RGB)"),
    ]
    fig, axes = plt.subplots(2, 3, figsize=(12, 8.4))
    for ax, (img, title) in zip(axes.flat, panels):
        ax.imshow(img, cmap="magma" if img.ndim == 2 else None, interpolation="nearest")
        ax.set_title(title, fontsize=9)
        ax.axis("off")
    fig.suptitle(
        f"{report['scene']}: {method}, {report['lpv_settings']['grid']}^3, "
        f"{report['lpv_settings']['iterations']} steps vs path-traced reference "
        f"({report['reference_settings']['bounces']} bounce)"
    )
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
