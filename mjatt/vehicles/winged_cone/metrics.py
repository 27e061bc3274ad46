"""The winged cone's indices (paper 004), each defined in :data:`HYPERSONIC_METRIC_DOCS`; the run and
``mjatt inspect`` use the same :class:`WingedConeMetrics` (a batch feeds it window by window: the same bits)."""

from __future__ import annotations

import math
import warnings

import numpy as np

from mjatt.metrics import HeldTime, MetricStream, Peak, Rms, Sum
from mjatt.vehicles.winged_cone import aero

__all__ = ["HYPERSONIC_METRIC_DOCS", "HypersonicMetrics", "WingedConeMetrics", "hypersonic_metrics", "winged_cone_metrics"]

CHANNELS = ("alpha", "beta", "mu")


#: metric → (definition, unit)
HYPERSONIC_METRIC_DOCS = {
    **{f"rms_{c}": (f"RMS of the {c} tracking error over the run", "rad") for c in CHANNELS},
    **{f"max_{c}": (f"max |{c} error| over the run", "rad") for c in CHANNELS},
    **{f"max_{c}_window": (f"max |{c} error| inside the uncertainty window", "rad") for c in CHANNELS},
    "rms_alpha_window": ("RMS of the α error inside the uncertainty window", "rad"),
    "overshoot_alpha": ("initial transient (t < ramp start or window start): max excursion of e_α past 0, "
                        "against the sign of e_α(0)", "rad"),
    "overshoot_alpha_pct": ("overshoot_alpha / |e_α(0)|", "%"),
    "settling_alpha": ("initial transient: last time |e_α| > band · |e_α(0)| (band = settling_band)", "s"),
    "max_alpha_ramp": ("max |e_α| while the command ramps (and 2 s after), before the window", "rad"),
    "max_alpha_pre_window": ("max |e_α| from 5 s to the window start (can the law hold the command at all?)", "rad"),
    **{f"tv_{s}": (f"total variation Σ|Δδ| of the actual {s} deflection", "rad") for s in ("de", "da", "dr")},
    **{f"chatter_{s}": (f"sign reversals of Δδ per second of the actual {s} deflection (|Δδ| > 1e-7 rad)", "1/s")
       for s in ("de", "da", "dr")},
    "time_saturated": ("time with any surface at its ±20° limit in the law's command", "s"),
    "time_rate_limited": ("time with the adapter's rate clip active", "s"),
    "ppf_violations": ("samples with the error outside the PPF (any channel) after the law's update", "-"),
    "ppf_worst_margin": ("min over samples and channels of (bound − |e|)/bound (< 0: violated)", "-"),
    "scaling_expansions": ("number of PPF expansions (all channels)", "-"),
    "end_time": ("last sample time", "s"),
}


class HypersonicMetrics(MetricStream):
    """The indices of :data:`HYPERSONIC_METRIC_DOCS`, accumulated over consecutive chunks of a run's
    samples (rad, s).  ``window``: the uncertainty window (t0, t1) [s]; ``band``: the settling band.

    The initial transient is the samples before the command first ramps (``ref_attitude_rate`` ≠ 0) and
    before the window: a prefix of the run.  The ramp's samples are those from the first ramping sample,
    before the window, at most 2 s after the last ramping sample: a sample after the last ramping one
    seen so far is held back (its max within 2 s of it, and beyond) until the next ramping sample
    confirms it or the run ends.
    """

    def __init__(self, scenario: dict | None = None, window=(20.0, 30.0), band: float = 0.02):
        super().__init__(scenario or {})
        self.w0, self.w1 = window
        self.band = band
        self.t_first = self.t_last = None
        self.rms, self.max = [Rms() for _ in CHANNELS], [Peak() for _ in CHANNELS]
        self.max_window, self.rms_alpha_window = [Peak() for _ in CHANNELS], Rms()
        # the initial transient (a prefix of the run)
        self.e0, self.in_transient, self.n_transient = None, True, 0
        self.overshoot, self.settle_t, self.last_transient_outside = Peak(), None, False
        # the ramp
        self.t_ramp0 = self.t_ramp1 = None
        self.ramp, self.held_within, self.held_beyond = Peak(), Peak(), Peak()
        self.pre_window = Peak()
        # the surfaces
        self.tv = [Sum() for _ in range(3)]
        self.last_deflection = None
        self.reversals, self.last_sign, self.n_moves = [0, 0, 0], [None] * 3, [0, 0, 0]
        self.saturated, self.rate_limited = HeldTime(), HeldTime()
        self.has_sat = self.has_rate = False
        # the prescribed performance funnel
        self.has_ppf, self.ppf_finite, self.last_upper_finite = False, True, None
        self.violations, self.margin, self.expansions = 0, math.nan, 0
        self.has_violation = self.has_events = False

    def update(self, t: np.ndarray, signals: dict) -> None:
        if not len(t):
            return
        e = signals["attitude_error"]
        if self.t_first is None:
            self.t_first, self.e0 = float(t[0]), float(e[0, 0])
        self.t_last = float(t[-1])
        inwin = (t >= self.w0) & (t <= self.w1)
        for i in range(3):
            self.rms[i].add(e[:, i])
            self.max[i].add(np.abs(e[:, i]))
            self.max_window[i].add(np.abs(e[inwin, i]))
        self.rms_alpha_window.add(e[inwin, 0])
        a = np.abs(e[:, 0])
        moving = np.flatnonzero(signals["ref_attitude_rate"][:, 0] != 0.0)
        if self.t_ramp0 is None and moving.size:
            self.t_ramp0 = float(t[moving[0]])
        self._transient(t, e[:, 0], moving)
        self._ramp(t, a, moving)
        self.pre_window.add(a[(t >= 5.0) & (t < self.w0)])
        self._surfaces(t, signals)
        self._ppf(e, signals)

    def _transient(self, t, ea, moving) -> None:
        if not self.in_transient:
            return
        end = min(self.t_ramp0 if self.t_ramp0 is not None else np.inf, self.w0)
        transient = t < end
        m = int(np.count_nonzero(transient))
        if m < len(t):
            self.in_transient = False
        if not m or self.e0 == 0.0:
            self.n_transient += m
            return
        ea = ea[:m]  # the transient is a prefix
        self.n_transient += m
        self.overshoot.add(-math.copysign(1.0, self.e0) * ea)
        idx = np.nonzero(np.abs(ea) > self.band * abs(self.e0))[0]
        if idx.size:
            self.settle_t = float(t[idx[-1]])
        self.last_transient_outside = bool(idx.size) and idx[-1] == m - 1

    def _ramp(self, t, a, moving) -> None:
        if self.t_ramp0 is None:
            return
        candidate = (t >= self.t_ramp0) & (t < self.w0)
        start = 0
        if moving.size:  # every sample up to the last ramping one is in the ramp (and any held back)
            last = int(moving[-1])
            self.t_ramp1 = float(t[last])
            self.ramp.add(a[:last + 1][candidate[:last + 1]])
            for held in (self.held_within, self.held_beyond):
                self.ramp.merge(held)
                held.clear()
            start = last + 1
        rest_t, rest_a = t[start:][candidate[start:]], a[start:][candidate[start:]]
        within = rest_t <= self.t_ramp1 + 2.0
        self.held_within.add(rest_a[within])
        self.held_beyond.add(rest_a[~within])

    def _surfaces(self, t, signals) -> None:
        d = signals["deflection"]
        if self.last_deflection is not None:
            d = np.concatenate((self.last_deflection[None], d))
        self.last_deflection = d[-1].copy()
        step = np.diff(d, axis=0)
        for i in range(3):
            self.tv[i].add(np.abs(step[:, i]))
            nz = step[:, i][np.abs(step[:, i]) > 1e-7]
            if nz.size:
                sign = np.sign(nz)
                if self.last_sign[i] is not None:
                    sign = np.concatenate(([self.last_sign[i]], sign))
                self.reversals[i] += int(np.sum(np.diff(sign) != 0))
                self.last_sign[i] = sign[-1]
                self.n_moves[i] += nz.size
        sat = signals.get("sat_range")
        if sat is not None:
            self.has_sat = True
            self.saturated.add(t, np.any(np.nan_to_num(sat) != 0, axis=1))
        dem, cmd = signals.get("deflection_demand"), signals.get("deflection_cmd")
        if dem is not None and cmd is not None:
            self.has_rate = True
            clipped = np.clip(dem, -aero.DELTA_MAX, aero.DELTA_MAX)
            self.rate_limited.add(t, np.any(np.abs(cmd - clipped) > 1e-12, axis=1))

    def _ppf(self, e, signals) -> None:
        up, lo = signals.get("ppf_upper"), signals.get("ppf_lower")
        if up is None:
            return
        self.has_ppf = True
        finite = np.all(np.isfinite(up), axis=1)
        # the funnel must be finite at every sample but the last
        if self.last_upper_finite is False or not np.all(finite[:-1]):
            self.ppf_finite = False
        self.last_upper_finite = bool(finite[-1])
        viol = signals.get("ppf_violation")
        if viol is not None:
            self.has_violation = True
            self.violations += int(np.sum(np.any(np.nan_to_num(viol) != 0, axis=1)))
        bound = np.where(e >= 0, up, -lo)
        with np.errstate(all="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # an all-NaN chunk: its minimum is NaN
            self.margin = float(np.fmin(self.margin, np.nanmin((bound - np.abs(e)) / bound)))
        ev = signals.get("scaling_event")
        if ev is not None:
            self.has_events = True
            self.expansions += int(np.sum(np.nan_to_num(ev) > 0))

    def result(self) -> dict[str, float]:
        nan = math.nan
        out: dict[str, float] = {"end_time": self.t_last}
        for i, c in enumerate(CHANNELS):
            out[f"rms_{c}"] = self.rms[i].value()
            out[f"max_{c}"] = self.max[i].value()
            out[f"max_{c}_window"] = self.max_window[i].value()
        out["rms_alpha_window"] = self.rms_alpha_window.value()
        if self.e0 != 0.0 and self.n_transient > 1:
            out["overshoot_alpha"] = max(self.overshoot.value(), 0.0)
            out["overshoot_alpha_pct"] = 100.0 * out["overshoot_alpha"] / abs(self.e0)
            out["settling_alpha"] = (nan if self.last_transient_outside  # not settled before the transient ends
                                     else self.settle_t if self.settle_t is not None else 0.0)
        else:
            out["overshoot_alpha"] = out["overshoot_alpha_pct"] = out["settling_alpha"] = nan
        ramp = Peak()
        for part in (self.ramp, self.held_within):
            ramp.merge(part)
        out["max_alpha_ramp"] = ramp.value()
        out["max_alpha_pre_window"] = self.pre_window.value()
        dur = self.t_last - self.t_first if self.t_last != self.t_first else nan
        for i, s in enumerate(("de", "da", "dr")):
            out[f"tv_{s}"] = self.tv[i].value()
            out[f"chatter_{s}"] = float(self.reversals[i] / dur) if self.n_moves[i] > 1 else 0.0
        if self.has_sat:
            out["time_saturated"] = self.saturated.value()
        if self.has_rate:
            out["time_rate_limited"] = self.rate_limited.value()
        if self.has_ppf and self.ppf_finite:
            out["ppf_violations"] = float(self.violations) if self.has_violation else 0.0
            out["ppf_worst_margin"] = self.margin
            out["scaling_expansions"] = float(self.expansions) if self.has_events else 0.0
        return out


def hypersonic_metrics(t: np.ndarray, signals: dict, window=(20.0, 30.0), band: float = 0.02) -> dict[str, float]:
    """The indices of :data:`HYPERSONIC_METRIC_DOCS` from a whole run's signals (:class:`HypersonicMetrics`)."""
    stream = HypersonicMetrics(None, window, band)
    stream.update(t, signals)
    return stream.result()


class WingedConeMetrics(HypersonicMetrics):
    """:class:`HypersonicMetrics` with the scenario's uncertainty window ([plant]) and ``settling_band``."""

    def __init__(self, scenario: dict):
        plant = {**scenario.get("initial", {}), **scenario.get("plant", {})}  # older recordings: keys in [initial]
        window = (float(plant.get("uncertainty_start", 20.0)), float(plant.get("uncertainty_stop", 30.0)))
        super().__init__(scenario, window, scenario.get("metrics", {}).get("settling_band", 0.02))


def winged_cone_metrics(t: np.ndarray, signals: dict, scenario: dict) -> dict[str, float]:
    """:func:`hypersonic_metrics` with the scenario's uncertainty window ([plant]) and ``settling_band``."""
    return WingedConeMetrics.of(t, signals, scenario)
