"""The Crazyflie's tracking indices (paper 001), each defined exactly; the run and ``mjatt inspect`` call
the same :func:`quad_metrics` on the same arrays."""

from __future__ import annotations

import numpy as np

__all__ = ["QUAD_METRIC_DOCS", "quad_metrics", "crazyflie_metrics"]


def _rms(x) -> float:
    return float(np.sqrt(np.mean(np.square(x)))) if np.size(x) else float("nan")


#: metric → (definition, unit), for tables
QUAD_METRIC_DOCS = {
    "rms_pos_error": ("RMS over the samples of ‖p − p_d‖", "m"),
    "max_pos_error": ("max over the samples of ‖p − p_d‖", "m"),
    **{f"rms_{a}": (f"RMS of the {a} position error", "m") for a in "xyz"},
    **{f"max_{a}": (f"max |{a} position error|", "m") for a in "xyz"},
    "rms_tilt_deg": ("RMS angle between body z and world z", "deg"),
    "rms_yaw_error_deg": ("RMS of ψ − ψ_d (wrapped)", "deg"),
    "thrust_effort": ("∫ Σ f_i² dt of the held rotor-thrust command", "N² s"),
    "torque_effort": ("∫ (U2² + U3² + U4²) dt of the commanded moments", "N² m² s"),
    **{f"time_saturated_{k}": (f"time with the law's '{k}' saturation active", "s")
       for k in ("angle", "u1", "torque", "rotor")},
}


def quad_metrics(t: np.ndarray, signals: dict, config: dict | None = None) -> dict[str, float]:
    """Tracking indices, each exactly:

    * ``rms_pos_error``, ``max_pos_error``: RMS and max over the samples of ‖p − p_d‖ (3-D) [m];
    * ``rms_x/y/z``, ``max_x/y/z``: the same per world axis [m];
    * ``rms_tilt_deg``: RMS of the tilt (angle between body z and world z) [deg];
      ``rms_yaw_error_deg``: RMS of ψ − ψ_d (wrapped) [deg];
    * ``thrust_effort``: ∫ Σ f_i² dt of the held thrust command [N² s] (zero-order hold);
      ``torque_effort``: ∫ (U2² + U3² + U4²) dt of the moments the command asks for [N² m² s];
    * ``time_saturated_<flag>``: seconds with any component of the law's saturation flag
      ``sat_<flag>`` active (zero-order hold; laws report them as telemetry).
    """
    e = signals["pos_error"]
    dt = np.diff(t)
    f = signals["thrust_cmd"]
    U = signals["wrench_cmd"]
    out = {
        "rms_pos_error": _rms(np.linalg.norm(e, axis=1)),
        "max_pos_error": float(np.max(np.linalg.norm(e, axis=1))),
    }
    for i, ax in enumerate("xyz"):
        out[f"rms_{ax}"] = _rms(e[:, i])
        out[f"max_{ax}"] = float(np.max(np.abs(e[:, i])))
    out["rms_tilt_deg"] = _rms(np.degrees(signals["tilt"]))
    out["rms_yaw_error_deg"] = _rms(np.degrees(signals["yaw_error"]))
    out["thrust_effort"] = float(np.sum((f[:-1] ** 2).sum(axis=1) * dt))
    out["torque_effort"] = float(np.sum((U[:-1, 1:] ** 2).sum(axis=1) * dt))
    for name, arr in signals.items():
        if name.startswith("sat_"):
            active = np.any(np.nan_to_num(np.atleast_2d(arr.T).T) != 0, axis=1)[:-1]
            out[f"time_saturated_{name[4:]}"] = float(np.sum(dt[active]))
    return out


def crazyflie_metrics(t: np.ndarray, signals: dict, scenario: dict) -> dict[str, float]:
    """:func:`quad_metrics` (it needs nothing from the scenario)."""
    return quad_metrics(t, signals)
