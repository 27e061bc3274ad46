"""A small progress bar on stderr for long runs: silent when stderr is not a terminal, and silent
for the first ``delay`` seconds so that short runs print nothing."""

from __future__ import annotations

import sys
import time

__all__ = ["Progress"]


class Progress:
    def __init__(self, total: float, label: str = "", enabled: bool | None = None, delay: float = 2.0,
                 stream=None):
        self.stream = stream or sys.stderr
        self.enabled = self.stream.isatty() if enabled is None else enabled
        self.total = total
        self.label = label
        self.delay = delay
        self.start = time.perf_counter()
        self.shown = False

    def update(self, done: float, unit: str = "s sim") -> None:
        if not self.enabled:
            return
        elapsed = time.perf_counter() - self.start
        if elapsed < self.delay and done < self.total:
            return
        frac = min(1.0, done / self.total) if self.total else 1.0
        eta = elapsed * (1 - frac) / frac if frac > 0 else float("nan")
        bar = "#" * int(30 * frac)
        self.stream.write(f"\r{self.label} [{bar:<30}] {100 * frac:5.1f}% {done:g}/{self.total:g} {unit}"
                          f"  {elapsed:5.1f} s elapsed, ETA {eta:5.1f} s ")
        self.stream.flush()
        self.shown = True

    def close(self) -> None:
        if self.shown:
            self.stream.write("\n")
            self.stream.flush()
