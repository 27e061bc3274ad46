"""Fractional PD^β law of the thesis (paper 000), eq 19–20.

    T = 2 K_P q_e + K_D D^(β−1) ω_e                                    (eq 20)

per axis, with K_P, K_D the PD gains of eq 18 (K_D = Kp_i Kd_i) and β = (0.7439, 0.8120, 0.6632).
β − 1 ∈ (−1, 0): D^(β−1) is the fractional *integral* I^(1−β), for which Riemann–Liouville, Caputo
and Grünwald–Letnikov coincide.  Because ω_e ≈ θ̇_e, K_D I^(1−β) ω_e ≈ K_D ᶜD^β θ_e — the frequency-domain
design's G_c = Kp (1 + Kd s^β) (eq 19), which is why the thesis says "Caputo".

Operator choice (``method``), which the indices depend on (a slow power-law tail):

* ``"gl"`` (default): streaming Grünwald–Letnikov, ``memory`` seconds of history (0 = the full run;
  short memory does not converge for integrals: the truncated tail of an integral's kernel never decays).
* ``"oustaloup"``: the recursive approximation of s^(β−1) on ``band`` [rad/s], N = ``order``,
  bilinear-discretised second-order sections — a fixed cost per step, valid inside the band only.

Departure from the printed text: none in structure; the short-way error (see controllers/pd.py).
"""

from __future__ import annotations

import math

import numpy as np

from mjatt.controllers.base import DeclaredParams, Param
from mjatt.controllers.fractional import GrunwaldLetnikov, Oustaloup
from mjatt.controllers.pd import THESIS_KD, THESIS_KP
from mjatt.rotations import attitude_error
from mjatt.spacecraft import AttitudeState, ConstantAttitude

__all__ = ["PDBeta", "THESIS_BETA"]

#: Thesis β per axis (frequency-domain isodamping design)
THESIS_BETA = (0.7439, 0.8120, 0.6632)


class PDBeta(DeclaredParams):
    """Thesis eq 20: ``T = 2 K_P q_e + K_D D^(β−1) ω_e`` (body torque, N m)."""

    TELEMETRY = {"frac_omega": 3}  # D^(β−1) ω_e
    SAMPLED = True
    PARAMS = {
        "kp": Param("vec3", THESIS_KP, "K_P diagonal [N m]", low=0.0),
        "kd": Param("vec3", THESIS_KD, "K_D diagonal (= Kp_i Kd_i)", low=0.0),
        "beta": Param("vec3", THESIS_BETA, "fractional order β per axis, 0 < β ≤ 1", low=0.0, high=1.0,
                      strict_low=True),
        "method": Param("str", "gl", "fractional operator: 'gl' (Grünwald–Letnikov) or 'oustaloup'",
                        choices=("gl", "oustaloup")),
        "memory": Param("float", 0.0, "GL memory [s], 0 = full run", low=0.0),
        "band": Param("vec2", (1e-3, 10.0), "Oustaloup band [ω_b, ω_h] rad/s", low=0.0, strict_low=True),
        "order": Param("int", 5, "Oustaloup N (2N+1 pole/zero pairs)", low=1),
    }

    def __init__(self, reference=None, sample_time: float | None = None, **params):
        self._init_params(params)
        if sample_time is None or sample_time <= 0:
            raise ValueError("PDBeta needs sample_time > 0 (the control period) for D^(β−1)")
        self.reference = reference if reference is not None else ConstantAttitude()
        self.sample_time = sample_time
        mem = None if self.memory == 0.0 else max(1, int(math.ceil(self.memory / sample_time)))
        if self.method == "gl":
            self._ops = [GrunwaldLetnikov(b - 1.0, sample_time, 1, memory=mem) for b in self.beta]
        else:
            lo, hi = self.band
            self._ops = [Oustaloup(b - 1.0, lo, hi, self.order, h=sample_time, n_channels=1) for b in self.beta]
        self.telemetry: dict[str, np.ndarray] = {}

    def reset(self) -> None:
        for op in self._ops:
            op.reset()
        self.telemetry = {}

    def compute(self, t: float, state: AttitudeState) -> np.ndarray:
        q_r, w_r = self.reference(t)
        q_e = attitude_error(state.quat, q_r)[1:]
        w_e = w_r - state.omega
        frac = np.array([op.update(w_e[i:i + 1])[0] for i, op in enumerate(self._ops)])
        self.telemetry = {"frac_omega": frac}
        return 2.0 * self.kp * q_e + self.kd * frac
