"""Quaternion PD law of the thesis (paper 000, Chakrabarti 2019), eq 18.

    T = 2 K_P q_e + K_D ω_e                                            (eq 18)

with q_e the vector part of q_er = q_s⁻¹ ⊗ q_r (eq 16), ω_e = ω_r − ω_s, and T the desired body
torque.  K_P = diag(Kp_i); K_D = diag(Kp_i · Kd_i) — the thesis's per-axis PD G_c = Kp (1 + Kd s)
(eq 17) written with the products:
K_P = diag(16.6086, 20.9914, 43.3096), K_D = diag(99.0545, 149.493, 196.867).

Departure from the printed text: q_er is taken with a non-negative scalar part (short-way error,
see :func:`mjatt.rotations.attitude_error`).  The thesis does not say; from its initial state
(q_er scalar part +0.5) the two readings agree.
"""

from __future__ import annotations

import numpy as np

from mjatt.controllers.base import DeclaredParams, Param
from mjatt.rotations import attitude_error_parts, components
from mjatt.spacecraft import AttitudeState, ConstantAttitude

__all__ = ["QuaternionPD", "THESIS_KP", "THESIS_KD", "eq18"]

#: Thesis PD gains (frequency-domain design, slide "PD Controller"), per axis x, y, z.
THESIS_KP = (16.6086, 20.9914, 43.3096)
#: K_D = Kp_i · Kd_i [N m s / rad].
THESIS_KD = (99.0545, 149.493, 196.867)


class QuaternionPD(DeclaredParams):
    """Thesis eq 18: ``T = 2 K_P q_e + K_D ω_e`` (body torque, N m)."""

    TELEMETRY: dict[str, int] = {}  # no extra signals
    CASE_AXIS = True  # compute() takes one state or a batch's (N, ...) states; see DeclaredParams.stack
    PARAMS = {
        "kp": Param("vec3", THESIS_KP, "K_P diagonal [N m] (the thesis's Kp_i)", low=0.0),
        "kd": Param("vec3", THESIS_KD, "K_D diagonal [N m s/rad] (= Kp_i Kd_i of eq 17)", low=0.0),
    }

    def __init__(self, reference=None, **params):
        self._init_params(params)
        self.reference = reference if reference is not None else ConstantAttitude()
        self.telemetry: dict[str, np.ndarray] = {}

    def reset(self) -> None:
        """PD has no internal state."""

    def compute(self, t: float, state: AttitudeState) -> np.ndarray:
        q_r, w_r = self.reference(t)
        _, *q_e = attitude_error_parts(state.quat, q_r)  # eq 16, short way: q_e its vector part
        w_s = components(state.omega)
        torque = eq18(components(self.kp), components(self.kd), q_e, components(w_r), w_s)
        return np.array(torque) if type(w_s) is list else np.stack(torque, axis=-1)


def eq18(kp, kd, q_e, w_r, w_s) -> tuple:
    """Eq 18 per axis, ``T_i = 2 K_P,i q_e,i + K_D,i (ω_r,i − ω_s,i)``, on components: Python floats for one
    sample, columns over a batch's case axis, and compiled (the satellite's compiled loop of periods) —
    the same IEEE operations in every form (on 3-arrays too)."""
    return (2.0 * kp[0] * q_e[0] + kd[0] * (w_r[0] - w_s[0]),
            2.0 * kp[1] * q_e[1] + kd[1] * (w_r[1] - w_s[1]),
            2.0 * kp[2] * q_e[2] + kd[2] * (w_r[2] - w_s[2]))
