"""A one-line progress bar on stderr, for long runs (references, animations)."""
from __future__ import annotations

import sys
import time


class Progress:
    """Shown only once the work has taken more than a second, so quick runs stay quiet."""

    def __init__(self, total: int, enabled: bool, label: str):
        self.total, self.enabled, self.label = total, enabled, label
        self.done, self.shown = 0, False
        self.start = time.perf_counter()

    def step(self):
        self.done += 1
        if self.enabled and time.perf_counter() - self.start > 1.0:
            filled = round(30 * self.done / self.total)
            print(f"\r{self.label} [{'#' * filled}{'.' * (30 - filled)}] {self.done}/{self.total}",
                  end="", file=sys.stderr, flush=True)
            self.shown = True

    def close(self):
        if self.shown:
            print(file=sys.stderr, flush=True)
