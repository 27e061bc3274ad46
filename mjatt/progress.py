"""Progress on stderr for long work.

* :class:`Progress` — a bar for one run, redrawn in place: only on a terminal, and silent for the first
  ``delay`` seconds so that short runs print nothing.
* :class:`CountProgress` — a bar counting a sweep's cases: done/total, throughput (cases/min, this run)
  and ETA, redrawn in place; only on a terminal.
* :class:`Heartbeat` — for the long commands (``crosscheck``, ``compare``, ``sweep``) when stderr is
  *not* a terminal (a pipe, a log file, CI): one plain line every ``every`` seconds, with the elapsed
  time and the latest :func:`status` (which run is going, how far).  A bar drawn with ``\\r`` is
  unreadable in a log; a command silent for minutes looks hung.
* :func:`watch_start` / :func:`slow_start` — a run's set-up and first sample are where numba compiles a
  vehicle's kernels on their first use after an install or an update (~10 s for the Crazyflie's law, ~30 s
  for the winged cone); when they take longer than :data:`SLOW_START` seconds with numba loaded, one line
  on stderr says so (once per process) instead of a silent pause.
"""

from __future__ import annotations

import contextlib
import math
import os
import sys
import threading
import time

__all__ = ["CountProgress", "Heartbeat", "Progress", "slow_start", "status", "watch_start"]

#: what the work is doing now, for the heartbeat line (set by :func:`status`; a str, replaced whole)
_status = ""


#: seconds a run's start may take before :func:`watch_start` says numba is compiling
SLOW_START = 3.0
#: what it says (once per process)
COMPILING = ("mjatt: numba is compiling this vehicle's kernels (their first use since this install or update; "
             "they are cached, later runs start at once) ...")
_compiling_said = threading.Event()


def watch_start(after: float = SLOW_START) -> threading.Timer:
    """Watch a run's start (its set-up, its first sample): if it still runs after ``after`` seconds and numba
    is loaded (so compiling is what takes the time), :data:`COMPILING` goes to stderr, once per process.
    ``cancel()`` the returned timer when the step is done (a warm cache loads in well under a second)."""
    def say() -> None:
        if "numba" in sys.modules and not _compiling_said.is_set():
            _compiling_said.set()
            print(COMPILING, file=sys.stderr, flush=True)

    timer = threading.Timer(after, say)
    timer.daemon = True
    if not _compiling_said.is_set():
        timer.start()
    return timer


@contextlib.contextmanager
def slow_start(after: float = SLOW_START):
    """:func:`watch_start` around a block."""
    timer = watch_start(after)
    try:
        yield
    finally:
        timer.cancel()


def status(text: str) -> None:
    """Say what the work is doing now (shown by a running :class:`Heartbeat`; costs one assignment)."""
    global _status
    _status = text


class _InPlace:
    """A line redrawn in place with ``\\r``: ``close`` ends it with a newline once it was drawn."""

    stream = None
    shown = False

    def close(self) -> None:
        if self.shown:
            self.stream.write("\n")
            self.stream.flush()


class Progress(_InPlace):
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
        status(f"{self.label}: {done:g}/{self.total:g} {unit}")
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


class CountProgress(_InPlace):
    """A sweep's progress on stderr, counted in cases (``done`` of the ``total`` finished before this run):
    done/total, throughput (cases/min, this run) and ETA; only on a terminal unless ``enabled``.  Every
    update also sets :func:`status` (the heartbeat's line)."""

    def __init__(self, total: int, done: int, enabled: bool | None, stream=None):
        self.stream = stream or sys.stderr
        self.enabled = self.stream.isatty() if enabled is None else enabled
        self.total, self.done0 = total, done
        self.start = time.perf_counter()
        self.last = 0.0
        self.shown = False

    def update(self, done: int, failed: int, force: bool = False) -> None:
        status(f"{done}/{self.total} cases" + (f", {failed} failed" if failed else ""))  # the heartbeat's line
        if not self.enabled:
            return
        now = time.perf_counter()
        if not force and now - self.last < 0.2 and done < self.total:
            return
        self.last = now
        elapsed = now - self.start
        new = done - self.done0
        rate = 60.0 * new / elapsed if elapsed > 0 and new else 0.0
        eta = (self.total - done) / (rate / 60.0) if rate else float("nan")
        frac = done / self.total if self.total else 1.0
        bar = "#" * int(30 * frac)
        eta_s = "--" if math.isnan(eta) else (f"{eta / 60:.0f}m{eta % 60:02.0f}s" if eta >= 60 else f"{eta:.0f}s")
        fail = f", {failed} failed" if failed else ""
        self.stream.write(f"\rsweep [{bar:<30}] {done}/{self.total} cases  {rate:6.1f} cases/min  "
                          f"ETA {eta_s}{fail}   ")
        self.stream.flush()
        self.shown = True


class Heartbeat:
    """A context manager: while it is open, a background thread writes ``mjatt LABEL: N s elapsed — STATUS``
    every ``every`` seconds to ``stream`` (default stderr).

    Args:
        label: the command, e.g. ``"crosscheck satellite"``.
        every: seconds between lines (default: ``$MJATT_PROGRESS_EVERY``, else 5).
        enabled: None — only when the stream is not a terminal (a terminal has the bars); True/False force it.
    """

    def __init__(self, label: str, every: float | None = None, enabled: bool | None = None, stream=None):
        self.label = label
        self.stream = stream or sys.stderr
        self.every = float(os.environ.get("MJATT_PROGRESS_EVERY", 5.0)) if every is None else every
        isatty = getattr(self.stream, "isatty", lambda: False)()
        self.enabled = (not isatty) if enabled is None else enabled
        self._stop = threading.Event()
        self._thread = None

    def __enter__(self) -> Heartbeat:
        status("")
        if self.enabled and self.every > 0:
            self.start = time.perf_counter()
            self._thread = threading.Thread(target=self._beat, name="mjatt-heartbeat", daemon=True)
            self._thread.start()
        return self

    def _beat(self) -> None:
        while not self._stop.wait(self.every):
            now = _status
            try:
                self.stream.write(f"mjatt {self.label}: {time.perf_counter() - self.start:.0f} s elapsed"
                                  + (f" — {now}" if now else "") + "\n")
                self.stream.flush()
            except (OSError, ValueError):  # the reader went away: stop beating, the work goes on
                return

    def __exit__(self, *exc) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join()
