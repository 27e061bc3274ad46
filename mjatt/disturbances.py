"""External disturbance torques on the vehicle, body frame [N m].

Every disturbance is evaluated at the control instants and held over the control period (zero-order
hold), in MuJoCo and in the analytic models alike, so both see exactly the same input.

Two kinds:

* **time-only** (``sample(times, rng) -> (N, 3)``), tabulated once before the run:
  ``constant`` (``torque`` on ``start ≤ t < stop``), ``noise`` (seeded Gaussian per axis, ``sigma``,
  redrawn every ``hold`` s — our reconstruction of the thesis's "random noise"), ``sinusoid``
  (``bias + amplitude · sin(frequency · t + phase)``, frequency in rad/s);
  ``band_limited_white_noise`` (paper 001: power P, sample time T_s, σ = sqrt(P/T_s) —
  :mod:`mjatt.quad_disturbance`);
* **state-dependent** (``torque(t, quat) -> (3,)``, after ``bind(J)`` with the plant's J):
  ``gravity_gradient`` — T_gg = 3 n² ĉ × (J ĉ) with ĉ the body-frame unit vector to the Earth's centre
  on a circular orbit of rate n (paper 003).

``DISTURBANCES`` maps a scenario's ``type`` to (class, key schema, required keys); window edges and
noise hold times must fall on control instants (the scenario loader checks ``GRID_KEYS``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from mjatt.rotations import to_matrix

__all__ = ["ConstantTorque", "NoiseTorque", "SinusoidTorque", "GravityGradient", "DISTURBANCES", "GRID_KEYS",
           "sample_all", "split"]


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


_WINDOW = {"start": ("nonneg", 0.0), "stop": ("pos", math.inf)}
#: type → (class, {key: (kind, default)}, required keys)
DISTURBANCES = {
    "constant": (ConstantTorque, {"torque": ("vec3", None), **_WINDOW}, ("torque",)),
    "noise": (NoiseTorque, {"sigma": ("vec3nonneg", None), "hold": ("pos", None), **_WINDOW}, ("sigma", "hold")),
    "sinusoid": (SinusoidTorque, {"amplitude": ("vec3", None), "frequency": ("vec3nonneg", [1.0, 1.0, 1.0]),
                                  "phase": ("vec3", [0.0, 0.0, 0.0]), "bias": ("vec3", [0.0, 0.0, 0.0]), **_WINDOW},
                 ("amplitude",)),
    "gravity_gradient": (GravityGradient, {"orbit_rate": ("pos", 1.1314e-3), "nadir": ("vec3", [0.0, 0.0, -1.0]),
                                           "orbit_normal": ("vec3", [0.0, 1.0, 0.0]), **_WINDOW}, ()),
}
#: keys that must fall on control instants
GRID_KEYS = ("start", "stop", "hold")


def split(disturbances) -> tuple[list, list]:
    """(time-only, state-dependent) disturbances."""
    timed = [d for d in disturbances if hasattr(d, "sample")]
    return timed, [d for d in disturbances if not hasattr(d, "sample")]


def sample_all(disturbances, times: np.ndarray, seed: int) -> np.ndarray:
    """Sum of the time-only disturbances at ``times`` → (N, 3).  Disturbance i draws from its own
    stream ``default_rng([seed, i])`` (i counts all disturbances of the scenario), so adding one never
    changes another's noise.  State-dependent ones are skipped (the loop evaluates them)."""
    total = np.zeros((len(times), 3))
    for i, dist in enumerate(disturbances):
        if hasattr(dist, "sample"):
            total += dist.sample(times, np.random.default_rng([seed, i]))
    return total


# paper 001's moment noise lives with the quadrotor (it imports NoiseTorque from here, hence at the end)
from mjatt.quad_disturbance import BandLimitedWhiteNoise  # noqa: E402

DISTURBANCES["band_limited_white_noise"] = (
    BandLimitedWhiteNoise,
    {"power": ("vec3nonneg", [1e-9, 1e-9, 1e-9]), "sample_time": ("pos", 0.01), **_WINDOW}, ())
GRID_KEYS = GRID_KEYS + ("sample_time",)
