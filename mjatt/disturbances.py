"""External disturbance torques, body frame [N m], as piecewise-constant signals.

Each disturbance is sampled at the control instants and held over the control period (zero-order
hold), so MuJoCo and the analytic model see exactly the same input.  Window edges and noise hold
times must therefore fall on control instants; the scenario loader checks that.

* ``constant``: ``torque`` on ``start ≤ t < stop``.
* ``noise``: seeded Gaussian torque, independent per axis, standard deviation ``sigma``, redrawn
  every ``hold`` seconds on ``start ≤ t < stop``.  This is **our reconstruction** of the thesis's
  "random noise" of case 2 (no amplitude is printed).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["ConstantTorque", "NoiseTorque", "sample_all"]


@dataclass(frozen=True)
class ConstantTorque:
    torque: tuple[float, float, float]
    start: float = 0.0
    stop: float = math.inf

    def sample(self, times: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        on = (times >= self.start) & (times < self.stop)
        return on[:, None] * np.asarray(self.torque, float)[None, :]


@dataclass(frozen=True)
class NoiseTorque:
    sigma: tuple[float, float, float]
    hold: float
    start: float = 0.0
    stop: float = math.inf

    def sample(self, times: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        on = (times >= self.start) & (times < self.stop)
        out = np.zeros((len(times), 3))
        if not on.any():
            return out
        # index of the hold interval each sample falls in; +1e-9 guards k*h/h rounding to k-1
        k = np.floor((times[on] - self.start) / self.hold + 1e-9).astype(np.int64)
        draws = rng.standard_normal((int(k.max()) + 1, 3)) * np.asarray(self.sigma, float)
        out[on] = draws[k]
        return out


def sample_all(disturbances, times: np.ndarray, seed: int) -> np.ndarray:
    """Sum of all disturbances at ``times`` → (N, 3).  Disturbance i draws from its own stream
    ``default_rng([seed, i])``, so adding one never changes another's noise."""
    total = np.zeros((len(times), 3))
    for i, dist in enumerate(disturbances):
        total += dist.sample(times, np.random.default_rng([seed, i]))
    return total
