"""The satellite's metric set (paper 000, the thesis's performance indices and eq 37), built from the
generic indices of :mod:`mjatt.metrics`.

The run and ``mjatt inspect`` call the same :func:`satellite_metrics` on the same arrays, so their
numbers agree to the last bit.
"""

from __future__ import annotations

import numpy as np

from mjatt.metrics import control_effort, ise, itae, peak_torque, reaching_time, settling_time

__all__ = ["METRIC_DOCS", "compute_all", "satellite_metrics"]

#: metric name → (definition, unit), shown by ``mjatt run`` / ``inspect`` and in reports
METRIC_DOCS = {
    "itae_omega": ("∫ t Σ|ω_e,i| dt, trapezoidal", "rad"),
    "itae_q": ("∫ t Σ|q_e,i| dt, trapezoidal", "s²"),
    "ise_omega": ("∫ Σ ω_e,i² dt, trapezoidal", "rad²/s"),
    "control_effort": ("∫ Σ T_i² dt, T the held (limited) torque command", "N² m² s"),
    "peak_torque": ("max |T_i| of the torque command", "N m"),
    "settling_time": ("time to stay inside the settling band (see scenario [metrics])", "s"),
    "final_error_angle": ("attitude-error angle at the end of the run", "deg"),
    "reaching_time": ("first time max|S_i| ≤ reach_tol · max|S_i(0)|", "s"),
}


def compute_all(t: np.ndarray, signals: dict[str, np.ndarray], config: dict) -> dict[str, float]:
    """Every index from the logged signals.

    ``signals`` needs ``omega_error`` (N, 3), ``q_e`` (N, 3), ``error_angle`` (N,), ``torque_cmd`` (N, 3)
    and optionally ``sliding`` (N, 3); ``config`` is the scenario's ``[metrics]`` table.
    """
    w_e = signals["omega_error"]
    q_e = signals["q_e"]
    u = signals["torque_cmd"]
    settle_signal = (signals["error_angle"] if config["settling_signal"] == "error_angle"
                     else np.linalg.norm(w_e, axis=1))
    out = {
        "itae_omega": itae(t, w_e),
        "itae_q": itae(t, q_e),
        "ise_omega": ise(t, w_e),
        "control_effort": control_effort(t, u),
        "peak_torque": peak_torque(u),
        "settling_time": settling_time(t, settle_signal, config["settling_band"], config["settling_mode"]),
        "final_error_angle": float(np.degrees(signals["error_angle"][-1])),
    }
    if "sliding" in signals:
        out["reaching_time"] = reaching_time(t, signals["sliding"], config["reach_tol"])
    return out


def satellite_metrics(t: np.ndarray, signals: dict[str, np.ndarray], scenario: dict) -> dict[str, float]:
    """:func:`compute_all` with the scenario's ``[metrics]`` table (``scenario`` is the resolved table)."""
    return compute_all(t, signals, scenario["metrics"])
