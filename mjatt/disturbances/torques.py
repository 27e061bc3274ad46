"""The disturbance torques of papers 000 and 003: constant, seeded noise, sinusoid (time-only) and the
gravity gradient (state-dependent); see :mod:`mjatt.disturbances` for the two kinds."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from mjatt.rotations import to_matrix

__all__ = ["ConstantTorque", "NoiseTorque", "SinusoidTorque", "GravityGradient"]


@dataclass
class _Window:
    start: float = 0.0
    stop: float = math.inf

    def on(self, times):
        return (times >= self.start) & (times < self.stop)


@dataclass
class ConstantTorque(_Window):
    torque: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def sample(self, times: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        return self.on(times)[:, None] * np.asarray(self.torque, float)[None, :]


@dataclass
class NoiseTorque(_Window):
    sigma: tuple[float, float, float] = (0.0, 0.0, 0.0)
    hold: float = 0.1

    def sample(self, times: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        on = self.on(times)
        out = np.zeros((len(times), 3))
        if not on.any():
            return out
        # index of the hold interval each sample falls in; +1e-9 guards k*h/h rounding to k-1
        k = np.floor((times[on] - self.start) / self.hold + 1e-9).astype(np.int64)
        draws = rng.standard_normal((int(k.max()) + 1, 3)) * np.asarray(self.sigma, float)
        out[on] = draws[k]
        return out


@dataclass
class SinusoidTorque(_Window):
    amplitude: tuple[float, float, float] = (0.0, 0.0, 0.0)
    frequency: tuple[float, float, float] = (1.0, 1.0, 1.0)  # rad/s
    phase: tuple[float, float, float] = (0.0, 0.0, 0.0)      # rad
    bias: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def sample(self, times: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        t = times[:, None]
        value = np.asarray(self.bias) + np.asarray(self.amplitude) * np.sin(np.asarray(self.frequency) * t
                                                                             + np.asarray(self.phase))
        return self.on(times)[:, None] * value


@dataclass
class GravityGradient(_Window):
    """T_gg = 3 n² ĉ × (J ĉ), ĉ = R(q)ᵀ ĉ_world(t): the nadir in the body frame.

    The orbit is circular with rate ``orbit_rate`` n [rad/s] (1.1314e-3 at 400 km); at t = 0 the nadir
    points along ``nadir`` (world frame) and the orbit turns about ``orbit_normal``, so
    ĉ_world(t) = cos(nt) ĉ₀ + sin(nt) (h × ĉ₀).  J is the plant's (:meth:`bind`).
    """

    orbit_rate: float = 1.1314e-3
    nadir: tuple[float, float, float] = (0.0, 0.0, -1.0)
    orbit_normal: tuple[float, float, float] = (0.0, 1.0, 0.0)
    J: np.ndarray | None = field(default=None, repr=False)

    def bind(self, J: np.ndarray) -> "GravityGradient":
        c0 = np.asarray(self.nadir, float)
        h = np.asarray(self.orbit_normal, float)
        c0, h = c0 / np.linalg.norm(c0), h / np.linalg.norm(h)
        if abs(c0 @ h) > 1e-9:
            raise ValueError("gravity_gradient: nadir and orbit_normal must be perpendicular")
        self._c0, self._c1 = c0, np.cross(h, c0)
        self.J = np.asarray(J, float)
        return self

    def torque(self, t: float, quat: np.ndarray) -> np.ndarray:
        if not (self.start <= t < self.stop):
            return np.zeros(3)
        nt = self.orbit_rate * t
        c = to_matrix(quat).T @ (math.cos(nt) * self._c0 + math.sin(nt) * self._c1)
        return 3.0 * self.orbit_rate ** 2 * np.cross(c, self.J @ c)
