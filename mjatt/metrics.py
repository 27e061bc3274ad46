"""Performance indices, each defined exactly (thesis slides "Performance Indices", eq 37): the generic
building blocks; each vehicle's metric set is in its folder (e.g. :mod:`mjatt.vehicles.satellite.metrics`).

All functions take the logged control-rate samples: times ``t`` (N,) [s] and signals (N, k).  The run
and ``mjatt inspect`` call the same vehicle metrics function on the same arrays, so their numbers agree to
the last bit.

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
    "itae", "ise", "control_effort", "settling_time", "peak_torque", "reaching_time",
]


def _trapz(t: np.ndarray, y: np.ndarray) -> float:
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t)))


def itae(t: np.ndarray, e: np.ndarray) -> float:
    """ITAE = ∫ t Σ_i |e_i(t)| dt (trapezoidal)."""
    return _trapz(t, t * np.abs(e).sum(axis=1))


def ise(t: np.ndarray, e: np.ndarray) -> float:
    """ISE = ∫ Σ_i e_i(t)² dt (trapezoidal)."""
    return _trapz(t, (e * e).sum(axis=1))


def control_effort(t: np.ndarray, u: np.ndarray) -> float:
    """Control effort = ∫ Σ_i T_i(t)² dt for the held command: Σ_k Σ_i T_k,i² (t_{k+1} − t_k)."""
    return float(np.sum((u[:-1] * u[:-1]).sum(axis=1) * np.diff(t)))


def peak_torque(u: np.ndarray) -> float:
    """max_k max_i |T_k,i| [N m]."""
    return float(np.max(np.abs(u)))


def settling_time(t: np.ndarray, y: np.ndarray, band: float = 0.02, mode: str = "relative") -> float:
    """Time after which ``y`` stays inside the band for the rest of the record [s].

    ``y`` is a non-negative scalar signal (default: the attitude-error angle).  The threshold is
    ``band · y[0]`` (``mode="relative"``, the "2 % criterion") or ``band`` itself (``"absolute"``).
    With j the last sample above the threshold, the settling time is the linear-interpolated instant
    between t_j and t_{j+1} where y crosses the threshold; 0 if y never leaves the band; NaN if the last
    sample is still outside (not settled within the record).
    """
    y = np.asarray(y, float)
    thr = band * y[0] if mode == "relative" else band
    outside = np.nonzero(y > thr)[0]
    if outside.size == 0:
        return 0.0
    j = int(outside[-1])
    if j == len(y) - 1:
        return math.nan
    y0, y1 = y[j], y[j + 1]
    frac = (y0 - thr) / (y0 - y1) if y0 != y1 else 0.0
    return float(t[j] + frac * (t[j + 1] - t[j]))


def reaching_time(t: np.ndarray, s: np.ndarray, tol: float = 0.02) -> float:
    """First time the sliding variable reaches the surface: min t_k with max_i |S_k,i| ≤ tol · max_i |S_0,i|.

    NaN if it never does within the record.
    """
    mag = np.max(np.abs(s), axis=1)
    hit = np.nonzero(mag <= tol * mag[0])[0]
    return float(t[hit[0]]) if hit.size else math.nan
