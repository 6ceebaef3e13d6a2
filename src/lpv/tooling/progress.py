"""A one-line progress bar on stderr, for long runs (references, animations, sweeps)."""

from __future__ import annotations

import sys
import time


class Progress:
    """Shown only once the work has taken more than a second, so quick runs stay quiet."""

    def __init__(self, total: int, enabled: bool, label: str):
        self.total, self.enabled, self.label = total, enabled, label
        self.done, self.shown, self.width = 0, False, 0
        self.start = time.perf_counter()

    def step(self, status: str = ""):
        self.done += 1
        self.show(status)

    def show(self, status: str = ""):
        """Redraw the bar, with `status` after the count (e.g. how many are running)."""
        if self.enabled and time.perf_counter() - self.start > 1.0:
            filled = round(30 * self.done / max(self.total, 1))
            line = f"{self.label} [{'#' * filled}{'.' * (30 - filled)}] {self.done}/{self.total}"
            line += f" {status}" if status else ""
            # Padded to the longest line so far, so that a shorter status leaves no tail.
            self.width = max(self.width, len(line))
            print(f"\r{line.ljust(self.width)}", end="", file=sys.stderr, flush=True)
            self.shown = True

    def close(self):
        if self.shown:
            print(file=sys.stderr, flush=True)
