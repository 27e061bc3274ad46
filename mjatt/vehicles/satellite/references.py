"""The satellite's attitude references: what the laws track and what the errors are measured against.

A reference is an object with ``__call__(t) -> (q_r, ω_r)`` (w-first quaternion, body-frame rate of the
reference frame [rad/s]) and ``sample(times) -> (Q_r (N, 4), W_r (N, 3))``.  Laws that track something
else as well (e.g. Euler angles) may read extra methods of their reference.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mjatt.euler import DEFAULT_MARGIN, body_rates, euler_to_quat
from mjatt.errors import EulerSingularityError
from mjatt.vehicles.satellite.state import ConstantAttitude

__all__ = ["REFERENCES", "ConstantAttitude", "EulerCosine"]


@dataclass(frozen=True)
class EulerCosine:
    """Cosine Euler-angle command of paper 002 (Fang & Wen 2025, section 4):
    Θ_d(t) = offset + amplitude ⊙ cos(frequency ⊙ t + phase), Θ = (φ roll, ψ yaw, θ pitch) [rad]
    (:mod:`mjatt.euler`: rotation order pitch → yaw → roll), frequency in rad/s.

    :meth:`euler` gives (Θ_d, Θ̇_d, Θ̈_d) for the Euler-angle laws; ``__call__``/``sample`` give the
    quaternion q_r = q(Θ_d) (w-first, body → world) and the reference frame's body-frame rate
    ω_r = R(Θ_d)⁻¹ Θ̇_d for the quaternion metrics and the recording.  Refuses (EulerSingularityError)
    a command whose yaw |offset_ψ| + |amplitude_ψ| comes within ``margin`` of ±90°.
    """

    amplitude: tuple[float, float, float] = (0.5, 0.5, 0.5)
    frequency: tuple[float, float, float] = (1.0, 1.0, 1.0)
    phase: tuple[float, float, float] = (0.0, 0.0, 0.0)
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    margin: float = DEFAULT_MARGIN

    def __post_init__(self):
        worst = abs(self.offset[1]) + abs(self.amplitude[1])
        if worst >= 0.5 * np.pi - self.margin:
            raise EulerSingularityError(
                f"euler_cosine reference: yaw command reaches |psi| = {np.degrees(worst):.3f} deg, within "
                f"{np.degrees(self.margin):g} deg of the +-90 deg singularity of the roll/yaw/pitch angles")

    def euler(self, t):
        """(Θ_d, Θ̇_d, Θ̈_d) at ``t`` (a number → three (3,) arrays; (N,) times → three (N, 3) arrays)."""
        a, w = np.asarray(self.amplitude, float), np.asarray(self.frequency, float)
        if np.ndim(t) == 0:
            arg = w * float(t) + np.asarray(self.phase, float)
            c = np.cos(arg)
            return np.asarray(self.offset, float) + a * c, -a * w * np.sin(arg), -a * w * w * c
        t = np.asarray(t, dtype=float)
        arg = w * t[..., None] + np.asarray(self.phase, float)
        c, s = np.cos(arg), np.sin(arg)
        return np.asarray(self.offset, float) + a * c, -a * w * s, -a * w * w * c

    def __call__(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(q_r, ω_r) at time ``t``."""
        th, th_dot, _ = self.euler(t)
        return euler_to_quat(th), body_rates(th, th_dot)

    def sample(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(q_r, ω_r) at every time in ``times``: arrays (N, 4) and (N, 3)."""
        th, th_dot, _ = self.euler(np.asarray(times, dtype=float))
        return euler_to_quat(th), body_rates(th, th_dot)


#: type → (class, {key: (kind, default)}, required keys)
REFERENCES = {
    "constant": (ConstantAttitude, {"quat": ("quat", [1.0, 0.0, 0.0, 0.0]), "omega": ("vec3", [0.0, 0.0, 0.0])}, ()),
    "euler_cosine": (EulerCosine, {"amplitude": ("vec3", None), "frequency": ("vec3nonneg", [1.0, 1.0, 1.0]),
                                   "phase": ("vec3", [0.0, 0.0, 0.0]), "offset": ("vec3", [0.0, 0.0, 0.0])},
                     ("amplitude",)),
}
