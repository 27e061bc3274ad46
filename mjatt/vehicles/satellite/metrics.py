"""The satellite's metric set (paper 000, the thesis's performance indices and eq 37), built from the
generic indices of :mod:`mjatt.metrics`.

The run, a batch (fed window by window) and ``mjatt inspect`` use the same :class:`SatelliteMetrics`,
whose value does not depend on how the samples were chunked, so their numbers agree to the last bit.
"""

from __future__ import annotations

import math

import numpy as np

from mjatt.metrics import Held, MetricStream, Peak, Reaching, Settling, Trapezoid

__all__ = ["METRIC_DOCS", "SatelliteMetrics", "compute_all", "satellite_metrics"]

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


class SatelliteMetrics(MetricStream):
    """The indices of :data:`METRIC_DOCS`, accumulated over consecutive chunks of a run's samples.

    ``signals`` needs ``omega_error`` (m, 3), ``q_e`` (m, 3), ``error_angle`` (m,), ``torque_cmd`` (m, 3)
    and optionally ``sliding`` (m, 3); the scenario's ``[metrics]`` table sets the settling band, its mode
    and signal, and the reaching tolerance.
    """

    def __init__(self, scenario: dict):
        super().__init__(scenario)
        config = scenario["metrics"]
        self.by_rate = config["settling_signal"] != "error_angle"
        self.itae_omega, self.itae_q, self.ise_omega = Trapezoid(), Trapezoid(), Trapezoid()
        self.effort, self.peak = Held(), Peak()
        self.settling = Settling(config["settling_band"], config["settling_mode"])
        self.reaching = Reaching(config["reach_tol"])
        self.sliding = False
        self.last_angle = math.nan

    def update(self, t: np.ndarray, signals: dict) -> None:
        if not len(t):
            return
        w_e, q_e, u = signals["omega_error"], signals["q_e"], signals["torque_cmd"]
        angle = signals["error_angle"]
        self.itae_omega.add(t, t * np.abs(w_e).sum(axis=1))
        self.itae_q.add(t, t * np.abs(q_e).sum(axis=1))
        self.ise_omega.add(t, (w_e * w_e).sum(axis=1))
        self.effort.add(t, (u * u).sum(axis=1))
        self.peak.add(np.abs(u))
        self.settling.add(t, np.linalg.norm(w_e, axis=1) if self.by_rate else angle)
        self.last_angle = float(np.degrees(angle[-1]))
        if "sliding" in signals:
            self.sliding = True
            self.reaching.add(t, signals["sliding"])

    def result(self) -> dict[str, float]:
        out = {
            "itae_omega": self.itae_omega.value(),
            "itae_q": self.itae_q.value(),
            "ise_omega": self.ise_omega.value(),
            "control_effort": self.effort.value(),
            "peak_torque": self.peak.value(),
            "settling_time": self.settling.value(),
            "final_error_angle": self.last_angle,
        }
        if self.sliding:
            out["reaching_time"] = self.reaching.value()
        return out


def compute_all(t: np.ndarray, signals: dict[str, np.ndarray], config: dict) -> dict[str, float]:
    """Every index from the logged signals of a whole run (:class:`SatelliteMetrics` fed them at once);
    ``config`` is the scenario's ``[metrics]`` table."""
    return SatelliteMetrics.of(t, signals, {"metrics": config})


def satellite_metrics(t: np.ndarray, signals: dict[str, np.ndarray], scenario: dict) -> dict[str, float]:
    """The run's indices (``scenario`` is the resolved table: its ``[metrics]`` sets the bands)."""
    return SatelliteMetrics.of(t, signals, scenario)
