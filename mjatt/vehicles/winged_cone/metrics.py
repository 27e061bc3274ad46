"""The winged cone's indices (paper 004), each defined in :data:`HYPERSONIC_METRIC_DOCS`; the run and
``mjatt inspect`` call the same :func:`winged_cone_metrics` on the same arrays."""

from __future__ import annotations

import math

import numpy as np

from mjatt.vehicles.winged_cone import aero

__all__ = ["HYPERSONIC_METRIC_DOCS", "hypersonic_metrics", "winged_cone_metrics"]

CHANNELS = ("alpha", "beta", "mu")


def _rms(x) -> float:
    return float(np.sqrt(np.mean(np.square(x)))) if np.size(x) else float("nan")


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


def hypersonic_metrics(t: np.ndarray, signals: dict, window=(20.0, 30.0), band: float = 0.02) -> dict[str, float]:
    """The indices of :data:`HYPERSONIC_METRIC_DOCS` from a run's signals (rad, s)."""
    e = signals["attitude_error"]
    nan = float("nan")
    out: dict[str, float] = {"end_time": float(t[-1])}
    w0, w1 = window
    inwin = (t >= w0) & (t <= w1)
    for i, c in enumerate(CHANNELS):
        out[f"rms_{c}"] = _rms(e[:, i])
        out[f"max_{c}"] = float(np.max(np.abs(e[:, i])))
        out[f"max_{c}_window"] = float(np.max(np.abs(e[inwin, i]))) if inwin.any() else nan
    out["rms_alpha_window"] = _rms(e[inwin, 0]) if inwin.any() else nan
    rate = signals["ref_attitude_rate"][:, 0]
    moving = np.nonzero(rate != 0.0)[0]
    t_ramp0 = float(t[moving[0]]) if moving.size else np.inf
    t_ramp1 = float(t[moving[-1]]) if moving.size else np.inf
    transient = t < min(t_ramp0, w0)
    e0 = float(e[0, 0])
    if e0 != 0.0 and transient.sum() > 1:
        ea = e[transient, 0]
        out["overshoot_alpha"] = max(float(np.max(-math.copysign(1.0, e0) * ea)), 0.0)
        out["overshoot_alpha_pct"] = 100.0 * out["overshoot_alpha"] / abs(e0)
        idx = np.nonzero(np.abs(ea) > band * abs(e0))[0]
        out["settling_alpha"] = float(t[transient][idx[-1]]) if idx.size else 0.0
        if idx.size and idx[-1] == len(ea) - 1:
            out["settling_alpha"] = nan  # not settled before the transient window ends
    else:
        out["overshoot_alpha"] = out["overshoot_alpha_pct"] = out["settling_alpha"] = nan
    ramp = (t >= t_ramp0) & (t <= t_ramp1 + 2.0) & (t < w0)
    out["max_alpha_ramp"] = float(np.max(np.abs(e[ramp, 0]))) if ramp.any() else nan
    pre = (t >= 5.0) & (t < w0)
    out["max_alpha_pre_window"] = float(np.max(np.abs(e[pre, 0]))) if pre.any() else nan
    d = np.diff(signals["deflection"], axis=0)
    dur = float(t[-1] - t[0]) if len(t) > 1 else nan
    for i, s in enumerate(("de", "da", "dr")):
        out[f"tv_{s}"] = float(np.sum(np.abs(d[:, i])))
        nz = d[:, i][np.abs(d[:, i]) > 1e-7]
        out[f"chatter_{s}"] = float(np.sum(np.diff(np.sign(nz)) != 0) / dur) if nz.size > 1 else 0.0
    dt = np.diff(t)
    sat = signals.get("sat_range")
    if sat is not None:
        active = np.any(np.nan_to_num(sat) != 0, axis=1)[:-1]
        out["time_saturated"] = float(np.sum(dt[active]))
    dem, cmd = signals.get("deflection_demand"), signals.get("deflection_cmd")
    if dem is not None and cmd is not None:
        clipped = np.clip(dem, -aero.DELTA_MAX, aero.DELTA_MAX)
        active = np.any(np.abs(cmd - clipped) > 1e-12, axis=1)[:-1]
        out["time_rate_limited"] = float(np.sum(dt[active]))
    up, lo = signals.get("ppf_upper"), signals.get("ppf_lower")
    if up is not None and np.all(np.isfinite(up[:-1])):
        viol = signals.get("ppf_violation")
        out["ppf_violations"] = float(np.sum(np.any(np.nan_to_num(viol) != 0, axis=1))) if viol is not None else 0.0
        bound = np.where(e >= 0, up, -lo)
        margin = (bound - np.abs(e)) / bound
        out["ppf_worst_margin"] = float(np.nanmin(margin))
        ev = signals.get("scaling_event")
        out["scaling_expansions"] = float(np.sum(np.nan_to_num(ev) > 0)) if ev is not None else 0.0
    return out


def winged_cone_metrics(t: np.ndarray, signals: dict, scenario: dict) -> dict[str, float]:
    """:func:`hypersonic_metrics` with the scenario's uncertainty window ([plant]) and ``settling_band``."""
    plant = {**scenario.get("initial", {}), **scenario.get("plant", {})}  # older recordings: keys in [initial]
    window = (float(plant.get("uncertainty_start", 20.0)), float(plant.get("uncertainty_stop", 30.0)))
    return hypersonic_metrics(t, signals, window, scenario.get("metrics", {}).get("settling_band", 0.02))
