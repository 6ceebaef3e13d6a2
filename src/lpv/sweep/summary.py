"""The sweep's summary: every job's row as CSV and Markdown, and a figure of error against
frame time per method (Settings.gi), one panel per scene."""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

from .. import output
from ..settings import Settings
from .jobs import RESULT, describe

SCORES = ("nrmse_total", "nrmse_indirect", "flip_total")

DEFAULT_GI = Settings().gi  # a spec that sets no gi renders with it


def collect(out: Path, keyed) -> list[dict]:
    """The record of every (job, key): result.json of a finished job, failed/<key>.json of
    a failed one, else status "not run" (an interrupted sweep)."""
    records = []
    for job, key in keyed:
        done, failed = out / "jobs" / key / RESULT, out / "failed" / f"{key}.json"
        if done.is_file():
            record = json.loads(done.read_text())
        elif failed.is_file():
            record = json.loads(failed.read_text())
        else:
            record = {**describe(job, key), "status": "not run"}
        # The label from the spec as it is now (a finished job's record keeps its own).
        record["swept"], record["label"] = job.swept_values(), job.label
        records.append(record)
    return records


def _rows(records: list[dict]) -> tuple[list[str], list[dict]]:
    swept = list(dict.fromkeys(k for r in records for k in r["swept"]))
    with_ref = any(r.get("reference") for r in records)
    columns = (
        ["scene", "camera", "frame"]
        + swept
        + (["reference_bounces"] if with_ref else [])
        + ["status", "frame_ms"]
        + (["timed_frame_ms", *SCORES, "regions"] if with_ref else [])
        + ["error", "key"]
    )
    rows = []
    for r in records:
        scores = r.get("scores") or {}
        row = {
            "scene": r.get("scene_name") or Path(r["scene"]).name,
            "camera": r["camera"],
            "frame": "" if r["frame"] is None else r["frame"],
            **r["swept"],
            "reference_bounces": (r.get("reference") or {}).get("bounces", ""),
            "status": r["status"],
            "frame_ms": _num(r.get("frame_ms")),
            "timed_frame_ms": _num(r.get("timed_frame_ms")),
            **{k: _num(scores.get(k), 4) for k in SCORES},
            "regions": _regions(r.get("regions") or {}),
            "error": r.get("error", ""),
            "key": r["key"],
        }
        rows.append({c: row.get(c, "") for c in columns})
    return columns, rows


def _regions(ratios: dict) -> str:
    """Mean indirect per region, LPV over reference ("-": the reference has none there)."""
    return ", ".join(f"{k} {'-' if v is None else f'{v:.3g}'}" for k, v in ratios.items())


def _num(value, digits: int = 1) -> str:
    return "" if value is None else f"{value:.{digits}f}"


def write_summary(out: Path, records: list[dict]) -> None:
    """OUT/summary.csv, summary.md and, where a job has scores and matplotlib is
    installed, summary.png."""
    columns, rows = _rows(records)
    text = io.StringIO()
    writer = csv.DictWriter(text, columns, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    output.write_atomically(out / "summary.csv", lambda tmp: Path(tmp).write_text(text.getvalue()))
    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    lines += [
        "| " + " | ".join(str(row[c]).replace("|", "\\|") for c in columns) + " |" for row in rows
    ]
    output.write_atomically(
        out / "summary.md", lambda tmp: Path(tmp).write_text("\n".join(lines) + "\n")
    )
    scored = [r for r in records if r.get("scores")]
    if scored:
        try:
            import matplotlib
        except ImportError:
            return  # the table has the numbers; the figure needs lpv[compare] or lpv[cluster]
        matplotlib.use("Agg")
        output.write_atomically(out / "summary.png", lambda tmp: _figure(tmp, scored))


def _figure(path, records: list[dict]) -> None:
    """NRMSE of the total image against the timed frame, one panel per scene: a marker per
    method (gi mode), a colour per settings row, the rows named in one legend below."""
    import matplotlib.pyplot as plt

    scenes = list(dict.fromkeys(r.get("scene_name", r["scene"]) for r in records))
    labels = list(dict.fromkeys(r["label"] for r in records))
    colours = plt.get_cmap("tab10" if len(labels) <= 10 else "tab20")
    colour = {label: colours(i % colours.N) for i, label in enumerate(labels)}
    methods = list(dict.fromkeys(r["settings"].get("gi", DEFAULT_GI) for r in records))
    marker = {m: "osD^v<>p*h"[i % 10] for i, m in enumerate(methods)}
    cols = min(3, len(scenes))
    rows = -(-len(scenes) // cols)
    legend_in = 0.25 + 0.17 * -(-(len(labels) + len(methods)) // 2)
    fig, axes = plt.subplots(
        rows, cols, figsize=(4.2 * cols, 3.2 * rows + legend_in), squeeze=False
    )
    for ax, scene in zip(axes.flat, scenes):
        for r in (r for r in records if r.get("scene_name", r["scene"]) == scene):
            ax.scatter(
                r.get("timed_frame_ms", r["frame_ms"]),
                r["scores"]["nrmse_total"],
                color=colour[r["label"]],
                marker=marker[r["settings"].get("gi", DEFAULT_GI)],
                edgecolors="black",
                linewidths=0.4,
            )
        ax.set_title(scene, fontsize=10)
        ax.set_xlabel("frame time [ms]", fontsize=8)
        ax.set_ylabel("NRMSE total vs reference", fontsize=8)
        ax.tick_params(labelsize=7)
    for ax in list(axes.flat)[len(scenes) :]:
        ax.set_visible(False)
    handles = [
        plt.Line2D([], [], color=colour[label], marker="o", linestyle="", label=label)
        for label in labels
    ]
    handles += [
        plt.Line2D([], [], color="grey", marker=marker[m], linestyle="", label=f"gi {m}")
        for m in methods
    ]
    fig.legend(handles=handles, loc="lower center", ncol=2, fontsize=7, frameon=False)
    fig.tight_layout(rect=(0, legend_in / fig.get_figheight(), 1, 1))
    fig.savefig(path, format="png", dpi=130)
    plt.close(fig)
