"""What a spacecraft attitude law and the satellite adapter share: the typed state a law reads and the
constant attitude reference.  Pure numpy: the laws (``mjatt.controllers``) and the vehicles
(``mjatt.vehicles``) both import this module, and neither imports the other for it.

All vectors are numpy arrays in SI units; quaternions are w-first and map body → world; rates are body-frame.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["AttitudeState", "ConstantAttitude"]


@dataclass(slots=True)
class AttitudeState:
    """What an attitude controller may read at a sample instant.

    Attributes:
        t: simulation time [s].
        quat: attitude q_s, (4,) w-first, body → world.
        omega: body rate ω_s, (3,) [rad/s], body frame.
        h_w: absolute wheel spin momentum h_w, (3,) [N m s], body frame (thesis eq 9): the bus-frame sum
            Σ a_i h_i over the N wheels (for the thesis's three wheels on the bus axes, their momenta), the
            vector the gyroscopic term ω × (J ω + h_w) needs.
    """

    t: float
    quat: np.ndarray
    omega: np.ndarray
    h_w: np.ndarray


@dataclass(frozen=True, slots=True)
class ConstantAttitude:
    """A constant attitude reference: q_r (w-first, unit) and ω_r [rad/s, body frame]."""

    quat: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)
    omega: tuple[float, float, float] = (0.0, 0.0, 0.0)
    _arrays: tuple = field(init=False, repr=False, compare=False)

    def __post_init__(self):  # built once: a law calls the reference at every control sample
        q, w = np.asarray(self.quat, dtype=float), np.asarray(self.omega, dtype=float)
        q.flags.writeable = w.flags.writeable = False
        object.__setattr__(self, "_arrays", (q, w))

    def __call__(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(q_r, ω_r) at time ``t`` (read-only arrays)."""
        return self._arrays

    def sample(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(q_r, ω_r) at every time in ``times``: arrays (N, 4) and (N, 3)."""
        n = len(times)
        return np.tile(np.asarray(self.quat, float), (n, 1)), np.tile(np.asarray(self.omega, float), (n, 1))
