"""MuJoCo's C library for mjatt's compiled loops: ``mj_step`` callable from numba, and mjData's ``time``.

A compiled loop (numba) steps the physics by calling MuJoCo's C ``mj_step`` itself, by its address in
the library the Python bindings loaded (``dlopen`` of the same file returns that one copy, so callbacks
and every other global are shared), with the model's and data's addresses (``MjModel._address``).  It
steps the same C function on the same data as ``mujoco.mj_step``: the same bits
(tests/test_compiled_loop.py).

``mjData.time`` is a scalar of the C struct, not a numpy array: :func:`time_view` finds its byte offset
once per process (two probe values written to ``d.time``, the one aligned double that follows both) and
gives a (1,) float64 array over it, which compiled code reads like any other array.
"""

from __future__ import annotations

import ctypes
import functools
from pathlib import Path

import mujoco
import numpy as np

from mjatt.errors import CallbackError

__all__ = ["mj_step_address", "time_address", "time_view"]

_PATTERNS = ("libmujoco.so*", "libmujoco*.dylib", "mujoco.dll")


@functools.cache
def _library() -> ctypes.CDLL | None:
    """The MuJoCo shared library beside the bindings, or None where it is not found (no compiled loop)."""
    here = Path(mujoco.__file__).parent
    for pattern in _PATTERNS:
        for path in sorted(here.glob(pattern)):
            try:
                return ctypes.CDLL(str(path))
            except OSError:
                continue
    return None


@functools.cache
def mj_step_address() -> int | None:
    """The address of MuJoCo's C ``mj_step(const mjModel *m, mjData *d)``, for compiled code to call
    (:func:`mjatt.jit.call_c2`); None without the library."""
    lib = _library()
    return None if lib is None else ctypes.cast(lib.mj_step, ctypes.c_void_p).value


_time_offset: list[int] = []


def _find_time_offset(d: mujoco.MjData) -> int:
    """Byte offset of ``time`` in the mjData struct, found by writing two distinct probe values to
    ``d.time`` and looking for the aligned double that follows both (searched in growing prefixes of the
    struct, so nothing beyond it is read once found); cached per process, checked at every use."""
    old = d.time
    probes = (1.2345678901234567e-301, -7.654321098765432e-299)
    try:
        size = 4096
        while size <= (1 << 22):
            hits = None
            for pv in probes:
                d.time = pv
                raw = np.frombuffer(ctypes.string_at(d._address, size), dtype=np.float64)
                found = set(np.flatnonzero(raw == pv).tolist())
                hits = found if hits is None else hits & found
            if len(hits) == 1:
                return 8 * hits.pop()
            size *= 2
    finally:
        d.time = old
    raise CallbackError("could not locate mjData.time in memory for mjatt's compiled code")


def time_address(d: mujoco.MjData) -> int:
    """The address of ``d->time`` (checked on this data: the cached offset holds for it)."""
    if not _time_offset:
        _time_offset.append(_find_time_offset(d))
    addr = d._address + _time_offset[0]
    old = d.time
    try:
        for pv in (old + 0.5, old):
            d.time = pv
            if ctypes.c_double.from_address(addr).value != pv:
                raise CallbackError("mjData.time is not where mjatt's compiled code expects it")
    finally:
        d.time = old
    return addr


def time_view(d: mujoco.MjData) -> np.ndarray:
    """A (1,) float64 array over ``d->time`` (valid while ``d`` lives: keep ``d`` referenced)."""
    return np.ctypeslib.as_array((ctypes.c_double * 1).from_address(time_address(d)))
