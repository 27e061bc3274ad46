"""External disturbance torques on the vehicle, body frame [N m].

Every disturbance is evaluated at the control instants and held over the control period (zero-order
hold), in MuJoCo and in the analytic models alike, so both see exactly the same input.

Two kinds:

* **time-only** (``sample(times, rng) -> (N, 3)``), tabulated once before the run:
  ``constant`` (``torque`` on ``start ≤ t < stop``), ``noise`` (seeded Gaussian per axis, ``sigma``,
  redrawn every ``hold`` s — our reconstruction of the thesis's "random noise"), ``sinusoid``
  (``bias + amplitude · sin(frequency · t + phase)``, frequency in rad/s);
  ``band_limited_white_noise`` (paper 001: power P, sample time T_s, σ = sqrt(P/T_s) —
  :mod:`mjatt.disturbances.band_limited`);
* **state-dependent** (``torque(t, quat) -> (3,)``, after ``bind(J)`` with the plant's J):
  ``gravity_gradient`` — T_gg = 3 n² ĉ × (J ĉ) with ĉ the body-frame unit vector to the Earth's centre
  on a circular orbit of rate n (paper 003).

``DISTURBANCES`` maps a scenario's ``type`` to (class, key schema, required keys); window edges and
noise hold times must fall on control instants (the scenario loader checks ``GRID_KEYS``).
"""

from __future__ import annotations

import math

import numpy as np

from mjatt.disturbances.band_limited import BandLimitedWhiteNoise
from mjatt.disturbances.torques import ConstantTorque, GravityGradient, NoiseTorque, SinusoidTorque

__all__ = ["ConstantTorque", "NoiseTorque", "SinusoidTorque", "GravityGradient", "BandLimitedWhiteNoise",
           "DISTURBANCES", "GRID_KEYS", "sample_all", "split"]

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
    # paper 001's moment noise (Simulink's band-limited white noise: σ = sqrt(P / T_s))
    "band_limited_white_noise": (BandLimitedWhiteNoise, {"power": ("vec3nonneg", [1e-9, 1e-9, 1e-9]),
                                                         "sample_time": ("pos", 0.01), **_WINDOW}, ()),
}
#: keys that must fall on control instants
GRID_KEYS = ("start", "stop", "hold", "sample_time")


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

