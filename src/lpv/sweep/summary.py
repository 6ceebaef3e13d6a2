"""The sweep's summary: every job's row as CSV and Markdown, and a figure of error against
frame time per method (Settings.gi), one panel per scene."""
from __future__ import annotations

import csv
import io
import json
from pathlib import Path

from .. import output
from .jobs import RESULT, describe
from .spec import DEFAULT, SETTINGS_FIELDS

SCORES = ("nrmse_total", "nrmse_indirect", "flip_total")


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
        record["swept"] = {k: job.settings.get(k, DEFAULT) for k in job.swept if k in SETTINGS_FIELDS}
        records.append(record)
    return records


def _rows(records: list[dict]) -> tuple[list[str], list[dict]]:
    swept = list(dict.fromkeys(k for r in records for k in r["swept"]))
    with_ref = any(r.get("reference") for r in records)
    columns = (["scene", "camera", "frame"] + swept + (["reference_bounces"] if with_ref else [])
               + ["status", "frame_ms"]
               + (["timed_frame_ms", *SCORES, "regions"] if with_ref else [])
               + ["error", "key"])
    rows = []
    for r in records:
        scores = r.get("scores") or {}
        row = {"scene": r.get("scene_name") or Path(r["scene"]).name, "camera": r["camera"],
               "frame": "" if r["frame"] is None else r["frame"], **r["swept"],
               "reference_bounces": (r.get("reference") or {}).get("bounces", ""),
               "status": r["status"], "frame_ms": _num(r.get("frame_ms")),
               "timed_frame_ms": _num(r.get("timed_frame_ms")),
               **{k: _num(scores.get(k), 4) for k in SCORES},
               "regions": _regions(r.get("regions") or {}),
               "error": r.get("error", ""), "key": r["key"]}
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
    lines += ["| " + " | ".join(str(row[c]).replace("|", "\\|") for c in columns) + " |"
              for row in rows]
    output.write_atomically(out / "summary.md", lambda tmp: Path(tmp).write_text("\n".join(lines) + "\n"))
    scored = [r for r in records if r.get("scores")]
    if scored:
        try:
            import matplotlib
        except ImportError:
            return  # the table has the numbers; the figure needs lpv[compare] or lpv[cluster]
        matplotlib.use("Agg")
        output.write_atomically(out / "summary.png", lambda tmp: _figure(tmp, scored))


def _figure(path, records: list[dict]) -> None:
    """NRMSE of the total image against the timed frame, a marker per method (gi mode),
    each point labelled with its settings; one panel per scene."""
    import matplotlib.pyplot as plt

    scenes = list(dict.fromkeys(r.get("scene_name", r["scene"]) for r in records))
    cols = min(3, len(scenes))
    rows = -(-len(scenes) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.4 * rows), squeeze=False)
    markers = dict(zip(("lpv", "rsm-gather", "none"), "os^"))
    for ax, scene in zip(axes.flat, scenes):
        mine = [r for r in records if r.get("scene_name", r["scene"]) == scene]
        for method in dict.fromkeys(r["settings"].get("gi", "lpv") for r in mine):
            pts = [r for r in mine if r["settings"].get("gi", "lpv") == method]
            x = [r.get("timed_frame_ms", r["frame_ms"]) for r in pts]
            y = [r["scores"]["nrmse_total"] for r in pts]
            ax.scatter(x, y, marker=markers.get(method, "D"), label=method)
            for xi, yi, r in zip(x, y, pts):
                ax.annotate(r["label"], (xi, yi), fontsize=5, xytext=(2, 2),
                            textcoords="offset points")
        ax.set_title(scene)
        ax.set_xlabel("frame time [ms]")
        ax.set_ylabel("NRMSE total vs reference")
        ax.legend(fontsize=7)
    for ax in list(axes.flat)[len(scenes):]:
        ax.set_visible(False)
    fig.tight_layout()
    fig.savefig(path, format="png", dpi=130)
    plt.close(fig)
