"""Performance indices, each defined exactly (thesis slides "Performance Indices", eq 37): the generic
building blocks; each vehicle's metric set is in its folder (e.g. :mod:`mjatt.vehicles.satellite.metrics`).

Every index is **accumulated as the run goes**: its accumulator (:class:`Trapezoid`, :class:`Held`,
:class:`Rms`, :class:`Peak`, :class:`Settling`, :class:`Reaching`) is fed the control-rate samples in
consecutive chunks, so a batch of cases folds each window of samples in and lets it go (a sweep's
memory does not grow with run length).  The value does not depend on how the run was cut into chunks,
to the last bit: sums are numpy's pairwise sum over fixed blocks of :data:`BLOCK` terms counted from the
run's first, and the blocks' sums are added exactly rounded (``math.fsum``); maxima, first and last
crossings do not depend on the order.  The functions below (``itae(t, e)``, ...) are the same
accumulators fed one chunk, so a run, a batch of runs and ``mjatt inspect`` (which recomputes the
metrics from a recording's samples) give the same bits.

Integration rules:

* indices of the *state* (ω_e, q_e) use the trapezoidal rule over the samples;
* the control effort uses the zero-order hold the command actually has: ``Σ_k |T_k|² (t_{k+1} − t_k)``
  over the first N−1 samples (exact for the held command).

Errors: ``ω_e = ω_r − ω_s`` (rad/s) and ``q_e`` the vector part of the short-way error quaternion
(thesis eq 16).  Axes are **summed** in every integral index, as in eq 37.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "trapezoid", "itae", "ise", "control_effort", "settling_time", "peak_torque", "reaching_time",
    "BLOCK", "Sum", "Trapezoid", "Held", "HeldTime", "Rms", "Peak", "Settling", "Reaching", "MetricStream",
]

#: terms per block of a :class:`Sum` (pairwise inside a block, exactly rounded across blocks)
BLOCK = 1024

_EMPTY = np.empty(0)


class Sum:
    """Σ of a run's terms fed in consecutive chunks, with the same bits however the run is chunked: numpy's
    pairwise sum over blocks of :data:`BLOCK` terms counted from the first term, the blocks' sums added
    exactly rounded (``math.fsum``; plain addition where that overflows or meets inf − inf, as ``np.sum``)."""

    __slots__ = ("_blocks", "_pending")

    def __init__(self):
        self._blocks: list[float] = []
        self._pending = _EMPTY

    def add(self, terms) -> None:
        terms = np.asarray(terms, float).ravel()
        if self._pending.size:
            terms = np.concatenate((self._pending, terms))
        full = terms.size - terms.size % BLOCK
        for s in range(0, full, BLOCK):
            self._blocks.append(float(np.sum(terms[s:s + BLOCK])))
        self._pending = np.array(terms[full:])

    def value(self) -> float:
        parts = [*self._blocks, float(np.sum(self._pending))]
        try:
            return math.fsum(parts)
        except (OverflowError, ValueError):  # a diverged run's inf (or inf − inf): what np.sum gives
            return float(np.sum(parts))


class _Intervals:
    """Σ of terms over the intervals between consecutive samples fed so far (the interval between the
    last sample of one chunk and the first of the next included): ``_terms(t, y)`` of a chunk's samples."""

    __slots__ = ("sum", "_t", "_y")

    def __init__(self):
        self.sum, self._t, self._y = Sum(), None, None

    def add(self, t: np.ndarray, y: np.ndarray) -> None:
        if self._t is not None:
            t, y = np.concatenate(([self._t], t)), np.concatenate(([self._y], y))
        self.sum.add(self._terms(t, y))
        self._t, self._y = t[-1], y[-1]

    def value(self) -> float:
        return self.sum.value()


class Trapezoid(_Intervals):
    """∫ y dt by the trapezoidal rule over the samples fed so far."""

    __slots__ = ()

    @staticmethod
    def _terms(t, y):
        return 0.5 * (y[1:] + y[:-1]) * np.diff(t)


class Held(_Intervals):
    """∫ y dt of a signal held between samples (zero-order hold): Σ_k y_k (t_{k+1} − t_k) over every sample
    but the last."""

    __slots__ = ()

    @staticmethod
    def _terms(t, y):
        return y[:-1] * np.diff(t)


class HeldTime(_Intervals):
    """Time a held flag is on: Σ (t_{k+1} − t_k) over the samples k (but the last) where it is."""

    __slots__ = ()

    @staticmethod
    def _terms(t, on):
        return np.diff(t)[on[:-1]]


class Rms:
    """√(mean x²) over the samples fed so far (NaN before any)."""

    __slots__ = ("sum", "n")

    def __init__(self):
        self.sum, self.n = Sum(), 0

    def add(self, x: np.ndarray) -> None:
        self.sum.add(np.square(x))
        self.n += np.size(x)

    def value(self) -> float:
        return math.sqrt(self.sum.value() / self.n) if self.n else math.nan


class Peak:
    """max x over the samples fed so far (NaN propagates, as ``np.max``; NaN before any)."""

    __slots__ = ("_max",)

    def __init__(self):
        self._max = None

    def add(self, x: np.ndarray) -> None:
        if np.size(x):
            m = np.max(x)
            self._max = m if self._max is None else np.maximum(self._max, m)

    def merge(self, other: "Peak") -> None:
        """Fold in the samples ``other`` has seen (its maximum), as if they had been fed here."""
        if other._max is not None:
            self._max = other._max if self._max is None else np.maximum(self._max, other._max)

    def clear(self) -> None:
        """Forget every sample fed so far."""
        self._max = None

    def value(self) -> float:
        return math.nan if self._max is None else float(self._max)


class Settling:
    """Time after which ``y`` stays inside the band for the rest of the record [s].

    ``y`` is a non-negative scalar signal (default: the attitude-error angle).  The threshold is
    ``band · y[0]`` (``mode="relative"``, the "2 % criterion") or ``band`` itself (``"absolute"``).
    With j the last sample above the threshold, the settling time is the linear-interpolated instant
    between t_j and t_{j+1} where y crosses the threshold; 0 if y never leaves the band; NaN if the last
    sample is still outside (not settled within the record).
    """

    __slots__ = ("band", "mode", "thr", "_j", "_after")

    def __init__(self, band: float = 0.02, mode: str = "relative"):
        self.band, self.mode, self.thr = band, mode, None
        self._j = self._after = None  # (t, y) of the last sample above the threshold and of the one after

    def add(self, t: np.ndarray, y: np.ndarray) -> None:
        y = np.asarray(y, float)
        if not y.size:
            return
        if self.thr is None:
            self.thr = self.band * y[0] if self.mode == "relative" else self.band
        if self._j is not None and self._after is None:
            self._after = (t[0], y[0])
        outside = np.nonzero(y > self.thr)[0]
        if outside.size:
            j = int(outside[-1])
            self._j = (t[j], y[j])
            self._after = (t[j + 1], y[j + 1]) if j + 1 < len(y) else None

    def value(self) -> float:
        if self._j is None:
            return 0.0
        if self._after is None:
            return math.nan
        (t0, y0), (t1, y1) = self._j, self._after
        frac = (y0 - self.thr) / (y0 - y1) if y0 != y1 else 0.0
        return float(t0 + frac * (t1 - t0))


class Reaching:
    """First time the sliding variable reaches the surface: min t_k with max_i |S_k,i| ≤ tol · max_i |S_0,i|
    (NaN if it never does within the record)."""

    __slots__ = ("tol", "_bound", "_hit")

    def __init__(self, tol: float = 0.02):
        self.tol, self._bound, self._hit = tol, None, None

    def add(self, t: np.ndarray, s: np.ndarray) -> None:
        if self._hit is not None or not len(t):
            return
        mag = np.max(np.abs(s), axis=1)
        if self._bound is None:
            self._bound = self.tol * mag[0]
        hit = np.nonzero(mag <= self._bound)[0]
        if hit.size:
            self._hit = float(t[hit[0]])

    def value(self) -> float:
        return math.nan if self._hit is None else self._hit


class MetricStream:
    """A vehicle's metric set, accumulated: ``update(times, signals)`` with consecutive chunks of a run's
    samples (``signals``: name → (m, ...) rows, as a run logs them), then ``result()`` → {name: value}.
    A vehicle's metrics function is its stream fed the whole run at once (:meth:`of`)."""

    def __init__(self, scenario: dict):
        self.scenario = scenario

    def update(self, t: np.ndarray, signals: dict) -> None:
        raise NotImplementedError

    def result(self) -> dict[str, float]:
        raise NotImplementedError

    @classmethod
    def of(cls, t: np.ndarray, signals: dict, scenario: dict) -> dict[str, float]:
        """The metrics of one whole run's samples (what ``mjatt inspect`` recomputes)."""
        stream = cls(scenario)
        stream.update(t, signals)
        return stream.result()


def trapezoid(t: np.ndarray, y: np.ndarray) -> float:
    """∫ y dt by the trapezoidal rule over the whole record (:class:`Trapezoid` fed it at once)."""
    acc = Trapezoid()
    acc.add(t, y)
    return acc.value()


def itae(t: np.ndarray, e: np.ndarray) -> float:
    """ITAE = ∫ t Σ_i |e_i(t)| dt (trapezoidal)."""
    return trapezoid(t, t * np.abs(e).sum(axis=1))


def ise(t: np.ndarray, e: np.ndarray) -> float:
    """ISE = ∫ Σ_i e_i(t)² dt (trapezoidal)."""
    return trapezoid(t, (e * e).sum(axis=1))


def control_effort(t: np.ndarray, u: np.ndarray) -> float:
    """Control effort = ∫ Σ_i T_i(t)² dt for the held command: Σ_k Σ_i T_k,i² (t_{k+1} − t_k)."""
    acc = Held()
    acc.add(t, (u * u).sum(axis=1))
    return acc.value()


def peak_torque(u: np.ndarray) -> float:
    """max_k max_i |T_k,i| [N m]."""
    return float(np.max(np.abs(u)))


def settling_time(t: np.ndarray, y: np.ndarray, band: float = 0.02, mode: str = "relative") -> float:
    """:class:`Settling` of the whole record ``y`` (see there)."""
    acc = Settling(band, mode)
    acc.add(t, y)
    return acc.value()


def reaching_time(t: np.ndarray, s: np.ndarray, tol: float = 0.02) -> float:
    """:class:`Reaching` of the whole record ``s`` (see there)."""
    acc = Reaching(tol)
    acc.add(t, s)
    return acc.value()
