"""Open-loop body-torque profile, for cross-checks and actuator tests (no feedback).

    T_i(t) = bias_i + amplitude_i · sin(2π frequency_i · t + phase_i)

The profile ignores the state; it exists so that MuJoCo and the analytic model can be compared with
the loop open (``mjatt crosscheck``).
"""

from __future__ import annotations

import numpy as np

from mjatt.controllers.base import DeclaredParams, Param

__all__ = ["OpenLoopTorque"]


class OpenLoopTorque(DeclaredParams):
    """Sinusoid-plus-bias body torque per axis [N m]."""

    TELEMETRY: dict[str, int] = {}  # no extra signals
    PARAMS = {
        "amplitude": Param("vec3", (0.02, -0.015, 0.01), "sinusoid amplitude [N m]"),
        "frequency": Param("vec3", (0.05, 0.08, 0.13), "sinusoid frequency [Hz]", low=0.0),
        "phase": Param("vec3", (0.0, 0.5, 1.0), "sinusoid phase [rad]"),
        "bias": Param("vec3", (0.0, 0.0, 0.0), "constant torque [N m]"),
    }

    def __init__(self, reference=None, **params):
        self._init_params(params)
        self.reference = reference  # unused: open loop
        self.telemetry: dict[str, np.ndarray] = {}

    def reset(self) -> None:
        """No internal state."""

    def compute(self, t: float, state) -> np.ndarray:
        return self.bias + self.amplitude * np.sin(2.0 * np.pi * self.frequency * t + self.phase)
