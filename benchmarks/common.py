"""What the benchmark scripts share: their command line and the writing of their report."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from lpv.settings import parse_size


def frame_arguments(
    frames: int, size: str | None = "640x360", frames_help: str | None = None
) -> argparse.ArgumentParser:
    """A parser with --frames (timed frames, default `frames`), --size (WIDTHxHEIGHT, unless
    `size` is None) and --out (the JSON report); scripts add their own before parsing, and
    read the size with image_size()."""
    parser = argparse.ArgumentParser()
    parser.add_argument("--frames", type=int, default=frames, help=frames_help)
    if size is not None:
        parser.add_argument("--size", default=size)
    parser.add_argument("--out", default=None, help="JSON file (default: print only)")
    return parser


def image_size(args) -> tuple[int, int]:
    return parse_size(args.size)


def write_report(path, report) -> None:
    """The report as indented JSON at `path` (its folder made), if a path was given."""
    if path:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        Path(path).write_text(json.dumps(report, indent=2) + "\n")
