"""The moment disturbance of paper 001: band-limited white noise on d_φ, d_θ, d_ψ (eq 2), Simulink semantics.

The paper: "moment disturbances are the band limited white noise with the power 1e-9".  Simulink's
Band-Limited White Noise block with noise power P and sample time T_s outputs a zero-mean Gaussian
sequence held for T_s with **variance P / T_s**, i.e. σ = sqrt(P / T_s) per axis, so that the held
sequence approximates continuous white noise of power spectral density P (the response of a loop much
slower than T_s does not depend on T_s).  The paper gives no T_s; we default to **T_s = 0.01 s**
(10 control steps at 1 ms), which with P = 1e-9 N² m² s gives

    σ = sqrt(1e-9 / 0.01) = 3.162e-4 N m      (T_s = 0.001 s: 1.0e-3 N m;  T_s = 0.1 s: 1.0e-4 N m)

— comparable to the ±1e-3 N m torque limit of Table II: for the Crazyflie's I_x = 1.66e-5 kg m² the
angular-acceleration PSD is P/I_x² ≈ 3.6 (rad/s²)²/Hz.  Axes are independent, seeded, body frame.

:class:`BandLimitedWhiteNoise` has the ``sample(times, rng) -> (N, 3)`` interface of the time-only
disturbances of :mod:`mjatt.disturbances` and draws exactly what a :class:`mjatt.disturbances.NoiseTorque`
with ``sigma = sqrt(P/T_s)``, ``hold = T_s`` draws from the same generator (it delegates to it), so it
can go into ``sample_all`` and a scenario's disturbance table unchanged: the scenario loader may register
it as ``type = "band_limited_white_noise"`` with keys ``power`` (vec3 ≥ 0, N² m² s) and ``sample_time``
(> 0, a multiple of the control period), or simply translate it to ``type = "noise"``
(:meth:`BandLimitedWhiteNoise.to_noise_torque`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mjatt.disturbances.torques import NoiseTorque

__all__ = ["BandLimitedWhiteNoise", "simulink_sigma", "PAPER_POWER", "DEFAULT_SAMPLE_TIME"]

#: noise power of the paper's moment disturbance [N² m² s], per axis
PAPER_POWER = 1e-9
#: our choice of the Simulink block's sample time [s] (the paper gives none)
DEFAULT_SAMPLE_TIME = 0.01


def simulink_sigma(power, sample_time: float) -> np.ndarray:
    """σ = sqrt(P / T_s) of Simulink's Band-Limited White Noise (per component)."""
    if not sample_time > 0:
        raise ValueError(f"sample_time = {sample_time!r} must be > 0")
    p = np.asarray(power, float)
    if np.any(p < 0):
        raise ValueError(f"power = {power!r} must be >= 0")
    return np.sqrt(p / sample_time)


@dataclass
class BandLimitedWhiteNoise:
    """Zero-order-held Gaussian moment noise, variance P/T_s per axis, redrawn every T_s from ``start``."""

    power: tuple[float, float, float] = (PAPER_POWER, PAPER_POWER, PAPER_POWER)
    sample_time: float = DEFAULT_SAMPLE_TIME
    start: float = 0.0
    stop: float = math.inf

    def __post_init__(self):
        self.power = tuple(np.broadcast_to(np.asarray(self.power, float), (3,)).tolist())
        simulink_sigma(self.power, self.sample_time)  # validates

    @property
    def sigma(self) -> np.ndarray:
        """σ per axis [N m]."""
        return simulink_sigma(self.power, self.sample_time)

    def to_noise_torque(self) -> NoiseTorque:
        """The equivalent :class:`mjatt.disturbances.NoiseTorque` (same draws for the same generator)."""
        return NoiseTorque(start=self.start, stop=self.stop, sigma=tuple(self.sigma.tolist()), hold=self.sample_time)

    def sample(self, times: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Body moments (N, 3) [N m] at ``times`` (held over each T_s)."""
        return self.to_noise_torque().sample(np.asarray(times, float), rng)

    def draw(self, times: np.ndarray, seed: int) -> np.ndarray:
        """:meth:`sample` with a fresh ``default_rng(seed)``."""
        return self.sample(times, np.random.default_rng(seed))
