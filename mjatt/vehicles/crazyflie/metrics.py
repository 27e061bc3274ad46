"""The Crazyflie's tracking indices (paper 001), each defined exactly; the run and ``mjatt inspect`` call
the same :class:`QuadMetrics` (a batch feeds it window by window: the same bits)."""

from __future__ import annotations

import numpy as np

from mjatt.metrics import Held, HeldTime, MetricStream, Peak, Rms

__all__ = ["QUAD_METRIC_DOCS", "QuadMetrics", "quad_metrics", "crazyflie_metrics"]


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


class QuadMetrics(MetricStream):
    """The tracking indices of :data:`QUAD_METRIC_DOCS`, accumulated over consecutive chunks of a run's
    samples, each exactly:

    * ``rms_pos_error``, ``max_pos_error``: RMS and max over the samples of ‖p − p_d‖ (3-D) [m];
    * ``rms_x/y/z``, ``max_x/y/z``: the same per world axis [m];
    * ``rms_tilt_deg``: RMS of the tilt (angle between body z and world z) [deg];
      ``rms_yaw_error_deg``: RMS of ψ − ψ_d (wrapped) [deg];
    * ``thrust_effort``: ∫ Σ f_i² dt of the held thrust command [N² s] (zero-order hold);
      ``torque_effort``: ∫ (U2² + U3² + U4²) dt of the moments the command asks for [N² m² s];
    * ``time_saturated_<flag>``: seconds with any component of the law's saturation flag
      ``sat_<flag>`` active (zero-order hold; laws report them as telemetry).
    """

    def __init__(self, scenario: dict | None = None):
        super().__init__(scenario or {})
        self.rms_norm, self.max_norm = Rms(), Peak()
        self.rms_axis, self.max_axis = [Rms() for _ in "xyz"], [Peak() for _ in "xyz"]
        self.tilt, self.yaw = Rms(), Rms()
        self.thrust, self.torque = Held(), Held()
        self.saturated: dict[str, HeldTime] = {}

    def update(self, t: np.ndarray, signals: dict) -> None:
        if not len(t):
            return
        e = signals["pos_error"]
        norm = np.linalg.norm(e, axis=1)
        self.rms_norm.add(norm)
        self.max_norm.add(norm)
        for i in range(3):
            self.rms_axis[i].add(e[:, i])
            self.max_axis[i].add(np.abs(e[:, i]))
        self.tilt.add(np.degrees(signals["tilt"]))
        self.yaw.add(np.degrees(signals["yaw_error"]))
        f, U = signals["thrust_cmd"], signals["wrench_cmd"]
        self.thrust.add(t, (f ** 2).sum(axis=1))
        self.torque.add(t, (U[:, 1:] ** 2).sum(axis=1))
        for name in signals:  # (by name: a batch's window makes only the signals read contiguous)
            if name.startswith("sat_"):
                on = np.any(np.nan_to_num(np.atleast_2d(signals[name].T).T) != 0, axis=1)
                self.saturated.setdefault(name[4:], HeldTime()).add(t, on)

    def result(self) -> dict[str, float]:
        out = {"rms_pos_error": self.rms_norm.value(), "max_pos_error": self.max_norm.value()}
        for i, ax in enumerate("xyz"):
            out[f"rms_{ax}"] = self.rms_axis[i].value()
            out[f"max_{ax}"] = self.max_axis[i].value()
        out["rms_tilt_deg"] = self.tilt.value()
        out["rms_yaw_error_deg"] = self.yaw.value()
        out["thrust_effort"] = self.thrust.value()
        out["torque_effort"] = self.torque.value()
        for flag, acc in self.saturated.items():
            out[f"time_saturated_{flag}"] = acc.value()
        return out


def quad_metrics(t: np.ndarray, signals: dict, config: dict | None = None) -> dict[str, float]:
    """:class:`QuadMetrics` of a whole run's samples."""
    return QuadMetrics.of(t, signals, config or {})


def crazyflie_metrics(t: np.ndarray, signals: dict, scenario: dict) -> dict[str, float]:
    """:class:`QuadMetrics` (it needs nothing from the scenario)."""
    return QuadMetrics.of(t, signals, scenario)
