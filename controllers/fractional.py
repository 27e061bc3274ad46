"""Streaming fractional operators for the PD^β laws of the thesis (paper 000, eq 20 and 31–36).

The PD^β law (eq 20) needs D^(β−1) ω_e with β − 1 ∈ (−1, 0): a fractional *integral* of order
1 − β.  The PD^β-SMC laws (eq 31–36) need D^β ω_e with β = 0.001 and ω_e(0) ≠ 0, where Caputo and
Grünwald–Letnikov differ by ω_e(0) t^(−β)/Γ(1−β) ≈ ω_e(0); the thesis says Caputo
(the PD^β-SMC docstring in :mod:`mjatt.controllers.smc` explains why GL is the default).

Two operators, both vector-valued (``n_channels`` independent channels, e.g. the three body axes) and
streaming (one ``update(f_k)`` per control sample of fixed step h, ``reset()`` before a run):

* :class:`GrunwaldLetnikov` — the GL sum, exact in structure (a power-law memory), first order in h;
  any real order, so D^(−γ) (integrals) as well as derivatives; optional Caputo correction.
* :class:`Oustaloup` — the recursive band-limited approximation of s^r, |r| < 1, discretised
  (bilinear) as a cascade of second-order sections; fixed cost per step, but only valid inside its band.
"""

from __future__ import annotations

import numpy as np

__all__ = ["GrunwaldLetnikov", "Oustaloup", "gl_weights", "OUSTALOUP_MAX_NYQUIST_FRACTION"]

#: Oustaloup: the upper band edge ω_h must not exceed this fraction of the Nyquist frequency π/h.
OUSTALOUP_MAX_NYQUIST_FRACTION = 0.5


def gl_weights(order: float, n: int) -> np.ndarray:
    """The first ``n`` GL weights w_j = (−1)^j C(order, j):  w_0 = 1, w_j = (1 − (order+1)/j) w_{j−1}."""
    w = np.ones(n)
    if n > 1:
        w[1:] = np.cumprod(1.0 - (order + 1.0) / np.arange(1, n))
    return w


def _channels(f_k, n: int) -> np.ndarray:
    x = np.asarray(f_k, dtype=float)
    if x.shape != (n,):
        raise ValueError(f"f_k must have shape ({n},) (one value per channel), got {x.shape}")
    return x


class GrunwaldLetnikov:
    """Streaming Grünwald–Letnikov operator D^order, per channel:

        D^α f(t_k) ≈ h^(−α) Σ_{j=0..m} w_j f(t_{k−j}),   w_0 = 1,  w_j = (1 − (α+1)/j) w_{j−1}

    with m = k (full memory, ``memory=None``) or m = min(k, ``memory``) (short memory: ``memory`` past
    samples kept besides the current one).  Samples before t_0 count as zero.  The error is first order
    in h (D^0.5 of f = t at t = 1: −1.41e-3 at h = 1e-2).

    * ``order > 0``: a derivative.  ``order < 0``: the fractional integral I^(−order); for integrals the
      Riemann–Liouville, Caputo and GL operators are the same, so ``caputo`` has no effect there.
    * ``caputo=True`` (0 < order ≤ 1): the Caputo derivative, computed as GL applied to (f − f(t_0)).
      This is the exact initial-value correction  ᶜD^α f = D^α f − f(0) t^(−α)/Γ(1−α), with the
      subtracted term taken in the same discretisation (so a constant input gives exactly 0).
      Orders above 1 would need more Taylor terms and are refused with ``caputo=True``.
    * The short-memory principle does not converge for integrals (truncation error grows like
      L^|α|): for D^(β−1) use full memory, or a memory of 50–100 s, and report which.

    Storage (the choice, and why): full memory keeps a preallocated history array filled *backwards*
    (sample k in row M−1−k), so the newest k+1 samples are always the contiguous tail rows aligned with
    w_0..w_k — the sum is one BLAS ``w[:k+1] @ hist[-(k+1):]`` with no copy, no reversal, no Python loop
    over taps.  When the run outlives ``max_samples`` the array doubles (amortised O(1) per sample).
    Short memory uses a double-written ring buffer of 2(m+1) rows (each sample stored at p and p+m+1,
    p = −k mod (m+1)), which again gives a contiguous, correctly ordered window ``buf[p:p+m+1]``.

    Cost per step: one (m+1)-by-``n_channels`` dot product, i.e. (m+1)·n_channels multiply-adds
    (full memory: m = k, so a 200 s run at h = 10 ms, 20 001 samples × 3 channels, is ≈ 6e4 flops at the
    last step).  Memory: (m+1) weights + (m+1)·n_channels history doubles, twice the history for the
    ring; full memory holds capacity ≥ samples so far — ≈ 0.64 MB for ``max_samples=20001`` × 3,
    up to 2× that if it had to grow by doubling.  Measured (numpy 2.4, timeit): ≈ 12–17 µs per update at
    20 000 samples × 3 channels; a whole 20 001-sample full-memory run ≈ 0.13 s.
    """

    def __init__(self, order: float, h: float, n_channels: int = 3, memory: int | None = None,
                 caputo: bool = False, max_samples: int = 1024):
        order = float(order)
        if not np.isfinite(order):
            raise ValueError(f"order must be a finite number, got {order!r}")
        if not (np.isfinite(h) and h > 0):
            raise ValueError(f"h must be a positive step [s], got {h!r}")
        if int(n_channels) != n_channels or n_channels < 1:
            raise ValueError(f"n_channels must be a positive integer, got {n_channels!r}")
        if memory is not None and (int(memory) != memory or memory < 0):
            raise ValueError(f"memory must be None (full) or a number of past samples >= 0, got {memory!r}")
        if caputo and order > 1.0:
            raise ValueError(f"caputo=True supports order <= 1 (got order = {order:g})")
        if int(max_samples) != max_samples or max_samples < 1:
            raise ValueError(f"max_samples must be a positive integer, got {max_samples!r}")
        self.order, self.h, self.n_channels = order, float(h), int(n_channels)
        self.memory = None if memory is None else int(memory)
        # Caputo correction only matters for derivatives; for integrals RL = Caputo = GL.
        self.caputo = bool(caputo) and order > 0.0
        self._scale = self.h ** (-order)
        rows = int(max_samples) if self.memory is None else 2 * (self.memory + 1)
        size = int(max_samples) if self.memory is None else self.memory + 1
        self._w = self._scale * gl_weights(order, size)  # h^-α folded into the weights, once
        self._buf = np.zeros((rows, self.n_channels))
        self.reset()

    def reset(self) -> None:
        """Forget all past samples (and the Caputo reference value f(t_0))."""
        self._buf[:] = 0.0
        self._k = 0
        self._f0 = None

    @property
    def n_samples(self) -> int:
        """Samples seen since the last reset."""
        return self._k

    def update(self, f_k) -> np.ndarray:
        """Take f(t_k) (shape (n_channels,)) and return D^order f at t_k (a new array)."""
        x = _channels(f_k, self.n_channels)
        if self.caputo:
            if self._f0 is None:
                self._f0 = x.copy()
            x = x - self._f0
        k = self._k
        self._k = k + 1
        if self.memory is None:
            rows = self._buf.shape[0]
            if k == rows:  # grow: double, old samples keep their place relative to the tail
                buf = np.zeros((2 * rows, self.n_channels))
                buf[rows:] = self._buf
                self._buf = buf
                self._w = self._scale * gl_weights(self.order, 2 * rows)
                rows *= 2
            self._buf[rows - 1 - k] = x
            n = k + 1
            return self._w[:n] @ self._buf[rows - n:]
        size = self.memory + 1
        p = (-k) % size
        self._buf[p] = x
        self._buf[p + size] = x
        return self._w @ self._buf[p:p + size]


class Oustaloup:
    """Oustaloup recursive approximation of s^r on [ω_b, ω_h], streamed as a discrete SOS filter:

        s^r ≈ K Π_{k=−N..N} (s + ω'_k)/(s + ω_k),   K = ω_h^r,
        ω'_k = ω_b (ω_h/ω_b)^((k+N+(1−r)/2)/(2N+1)),   ω_k = ω_b (ω_h/ω_b)^((k+N+(1+r)/2)/(2N+1))

    (order 2N+1; negative r gives a fractional integral).  N = 5 on [1e-3, 1e3] is 0.000 dB / −0.01°
    at 1 rad/s and ≈ 2.7° off at the band edges: keep the band a decade beyond the frequencies of
    interest and ω_b below 1/(10 T_run).  Outside the band it is *not* s^r (flat gains ω_b^r, ω_h^r).

    Discretisation: ``scipy.signal.bilinear_zpk`` (optionally prewarped at ``prewarp`` rad/s) →
    ``zpk2sos`` → ``sosfilt`` with per-channel state, zero initial state.  The filter is never
    expanded to a transfer-function polynomial: with poles spread over six decades that is numerically
    broken (gain off ×33 at 1 rad/s for dt = 2 ms).  ω_h must be at most
    ``OUSTALOUP_MAX_NYQUIST_FRACTION`` · π/h, since the bilinear map crushes frequencies near Nyquist.

    Cost per step: N+1 second-order sections per channel (≈ 5(N+1)·n_channels multiply-adds, one
    ``sosfilt`` call); memory 2(N+1)·n_channels state doubles.  Measured (timeit): ≈ 27 µs per
    update for N = 5, 3 channels — all of it ``sosfilt`` call overhead, independent of the run length.
    """

    def __init__(self, order: float, w_low: float, w_high: float, n: int = 5, *, h: float,
                 n_channels: int = 3, prewarp: float | None = None):
        order = float(order)
        if not (np.isfinite(order) and abs(order) < 1.0):
            raise ValueError(f"order must satisfy |order| < 1 for Oustaloup, got {order!r}")
        if not (np.isfinite(h) and h > 0):
            raise ValueError(f"h must be a positive step [s], got {h!r}")
        if not (np.isfinite(w_low) and w_low > 0):
            raise ValueError(f"w_low must be a positive frequency [rad/s], got {w_low!r}")
        if not (np.isfinite(w_high) and w_high > w_low):
            raise ValueError(f"w_high must be greater than w_low = {w_low:g} rad/s, got {w_high!r}")
        w_max = OUSTALOUP_MAX_NYQUIST_FRACTION * np.pi / h
        if w_high > w_max:
            raise ValueError(f"w_high = {w_high:g} rad/s is too close to Nyquist pi/h = {np.pi / h:g}; "
                             f"use w_high <= {w_max:g} or a smaller h")
        if int(n) != n or n < 0:
            raise ValueError(f"n must be an integer >= 0 (filter order 2n+1), got {n!r}")
        if int(n_channels) != n_channels or n_channels < 1:
            raise ValueError(f"n_channels must be a positive integer, got {n_channels!r}")
        if prewarp is not None and not (np.isfinite(prewarp) and 0 < prewarp < np.pi / h):
            raise ValueError(f"prewarp must be None or a frequency in (0, pi/h) rad/s, got {prewarp!r}")
        self.order, self.w_low, self.w_high, self.n = order, float(w_low), float(w_high), int(n)
        self.h, self.n_channels, self.prewarp = float(h), int(n_channels), prewarp

        k = np.arange(-self.n, self.n + 1)
        span, m = self.w_high / self.w_low, 2 * self.n + 1
        wz = self.w_low * span ** ((k + self.n + (1 - order) / 2) / m)  # zeros at −ω'_k
        wp = self.w_low * span ** ((k + self.n + (1 + order) / 2) / m)  # poles at −ω_k
        #: continuous zeros, poles, gain (s-plane)
        self.zpk_continuous = (-wz, -wp, self.w_high ** order)
        # bilinear s = 2 fs (z−1)/(z+1); prewarping at ω_c uses fs = ω_c / (2 tan(ω_c h/2)).
        fs = 1.0 / h if prewarp is None else prewarp / (2.0 * np.tan(prewarp * h / 2.0))
        from scipy import signal  # here, not at import: scipy.signal takes ~1 s to import, most runs never need it

        zd, pd, kd = signal.bilinear_zpk(*self.zpk_continuous, fs)
        #: the discrete filter as second-order sections
        self.sos = signal.zpk2sos(zd, pd, kd)
        self._sosfilt = signal.sosfilt
        self.reset()

    def reset(self) -> None:
        """Zero the filter state of every channel."""
        self._zi = np.zeros((self.sos.shape[0], self.n_channels, 2))

    def update(self, f_k) -> np.ndarray:
        """Take f(t_k) (shape (n_channels,)) and return the filter output ≈ D^order f at t_k."""
        x = _channels(f_k, self.n_channels)
        y, self._zi = self._sosfilt(self.sos, x[:, None], axis=-1, zi=self._zi)
        return y[:, 0]

    def frequency_response(self, w) -> tuple[np.ndarray, np.ndarray]:
        """(continuous, discrete) complex responses at ``w`` [rad/s]: K Π (jω + ω'_k)/(jω + ω_k) and the
        SOS filter at z = e^(jωh).  Compare with (jω)^order."""
        w = np.atleast_1d(np.asarray(w, dtype=float))
        z, p, kc = self.zpk_continuous
        s = 1j * w[:, None]
        h_cont = kc * np.prod((s - z) / (s - p), axis=1)
        from scipy import signal

        _, h_disc = signal.freqz_sos(self.sos, worN=w * self.h)
        return h_cont, h_disc

