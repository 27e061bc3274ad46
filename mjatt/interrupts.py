"""SIGINT and SIGTERM during a run: stop between samples, never in the middle of a chunk write.

A run holds :func:`handled` around its loop: SIGINT (Ctrl-C) and SIGTERM raise
:class:`~mjatt.errors.Interrupted` (a KeyboardInterrupt carrying the signal) at the next Python
instruction, like Ctrl-C always did — except inside a :func:`deferred` block (a chunk being written and
flushed, the recording being closed), where the signal is held and raised when the block ends, so a
chunk is on disk whole or not at all.  Once one signal has stopped the run, further ones (a second
Ctrl-C while the file is being closed) are absorbed: the run closes its recording, then the first
signal's exception reaches the caller (the CLI exits 128 + the signal: 130 for SIGINT, 143 for SIGTERM).

Handlers are installed only in the main thread of the main process, and only over Python's defaults: a
handler someone else installed (an embedding application, a Ray worker) or an ignored signal (a sweep's
pool workers ignore Ctrl-C) stays as it is.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import signal
import threading

from mjatt.errors import Interrupted

__all__ = ["handled", "deferred"]

_SIGNALS = (signal.SIGINT, signal.SIGTERM)


class _Guard:
    def __init__(self):
        self.depth = 0        # nested handled() blocks
        self.defer = 0        # nested deferred() blocks
        self.pending = 0      # a signal held while deferred (0: none)
        self.stopping = False  # an Interrupted has been raised: absorb the rest
        self.saved: dict = {}

    def handle(self, signum, frame):
        if self.stopping:
            return
        if self.defer:
            self.pending = self.pending or signum
            return
        self.stopping = True
        raise Interrupted(signum)

    def raise_pending(self):
        if self.pending and not self.defer and not self.stopping:
            signum, self.pending = self.pending, 0
            self.stopping = True
            raise Interrupted(signum)


_guard = _Guard()


def _ours_to_take(signum) -> bool:
    prev = signal.getsignal(signum)
    return prev is (signal.default_int_handler if signum == signal.SIGINT else signal.SIG_DFL)


@contextlib.contextmanager
def handled():
    """SIGINT/SIGTERM raise :class:`Interrupted` inside the block (re-entrant; see the module docstring)."""
    g = _guard
    outermost = g.depth == 0
    if outermost:
        g.pending, g.stopping, g.saved = 0, False, {}
        if threading.current_thread() is threading.main_thread() and multiprocessing.parent_process() is None:
            for s in _SIGNALS:
                if _ours_to_take(s):
                    g.saved[s] = signal.getsignal(s)
                    signal.signal(s, g.handle)
    g.depth += 1
    try:
        yield g
        if outermost:
            g.raise_pending()  # a signal held by the last deferred block (e.g. while closing the file)
    finally:
        g.depth -= 1
        if outermost:
            for s, prev in g.saved.items():
                signal.signal(s, prev)
            g.saved = {}


@contextlib.contextmanager
def deferred():
    """A signal arriving inside the block is held and raised as :class:`Interrupted` when it ends."""
    with handled() as g:
        g.defer += 1
        try:
            yield
        finally:
            g.defer -= 1
        g.raise_pending()
