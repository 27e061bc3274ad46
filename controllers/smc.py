"""Sliding-mode laws of the thesis (paper 000, Chakrabarti 2019), eq 21–36, re-derived with consistent signs.

Plant (eq 11), designing for the body torque T and neglecting the wheel lag (T_c ≈ T)::

    J ω̇ = −ω × (J ω + h_w) + T + T_d

Errors (eq 16): q_er = q_s⁻¹ ⊗ q_r (short way), q_e its vector part, ω_e = ω_r − ω_s.  For a constant
reference (ω̇_r = 0, the thesis's case)::

    q̇_e = ½ Q_e ω_e,   Q_e = w_er I − [q_e×]          (mjatt.rotations.error_kinematics)
    ω̇_e = −ω̇ = −J⁻¹ (T − ω × (J ω + h_w) + T_d)

**Derivation, integer order (PD-SMC, eq 21–30).**  S = 2 K_P q_e + K_D ω_e (eq 21), so

    Ṡ = K_P Q_e ω_e − K_D J⁻¹ (T − ω × (J ω + h_w) + T_d).

Choosing T = ω × (J ω + h_w) + J K_D⁻¹ (K_P Q_e ω_e + R(S)) gives Ṡ = −R(S) − K_D J⁻¹ T_d:

* PD-SMC (eq 26–27): the switching torque is K sw(S) *outside* the J K_D⁻¹ factor, as printed
  (K is a torque, 0.72167 N m in Table 2): Ṡ = −K_D J⁻¹ K sw(S), and S_i Ṡ_i = −(K_D,i/J_i) K |S_i| < 0
  off the surface for sw = sgn.  sw = sat(S/φ) is the boundary-layer variant (eq 28).
* power-rate reaching law (eq 29–30): R(S) = K_m |S|^α sgn(S), so Ṡ = −K_m |S|^α sgn(S) exactly.

**Derivation, fractional order (PD^β-SMC, eq 31–36).**  S = 2 K_P q_e + K_D D^β ω_e.  For 0 < β < 1, d/dt ᶜD^β ω_e = D^β ω̇_e (Riemann–Liouville), so Ṡ = −R(S) requires
D^β ω̇_e = −K_D⁻¹ (K_P Q_e ω_e + R(S)); applying I^β = D^(−β) to both sides,

    T = ω × (J ω + h_w) + D^(−β) [ J K_D⁻¹ K_P Q_e ω_e + R_f(S) ]

with R_f = K_f sw(S) for PD^β-SMC (eq 33–34, K_f a torque, outside J K_D⁻¹ as printed) and
R_f = J K_D⁻¹ K_mf |S|^α sgn(S) for the reaching-law version (eq 35–36).  D^(−β) is linear and the
gains are constant, so one operator acts on the sum.  Both operators are streaming Grünwald–Letnikov
with full memory (:mod:`controllers.fractional`).

**Caputo or Grünwald–Letnikov for D^β ω_e (default: GL, ``caputo = false``).**  The thesis says
Caputo, but with β = 0.001 Caputo gives D^β ω_e ≈ ω_e − ω_e(0), so on the surface
2 K_P q_e + K_D (ω_e − ω_e(0)) = 0 the attitude settles at q_e ≈ K_D ω_e(0) / (2 K_P) — about 50° off
from the thesis state (measured: ``mjatt run satellite-pd --controller pd_beta_smc --set
controller.caputo=true`` ends 49° away).  GL (≈ ω_e itself) converges and reproduces the thesis's
numbers: effort 278 vs Table 3's 284.8, reaching time 22.2 s vs 23.3 s.  So the thesis's results
were evidently computed with the GL (or RL) operator; ``caputo = true`` is kept to show the
difference.  (For 0 < β < 1 the derivation above holds for both: the extra Caputo term
−ω_e(0) t^(−β)/Γ(1−β) is a known function of time.)

**Departures from the printed text** (thesis, paper 000):

* eq 23, 26, 27, 30, 32–34, 36 print ``ω_e × (J ω_e + h_w)`` and minus signs on the Q_e and switching
  terms.  With the thesis's own eq 11 and 16 the reaching condition needs the switching term with the
  sign of +S, the Q_e term with +, and the gyroscopic term in the measured ω: ω × (J ω + h_w).  We keep
  the printed structure (which factors multiply which term) and the Table 2 gains.
* eq 24–25 print Q_e = q_e4 I + [q_e×]; with eq 16 and ω_e = ω_r − ω_s it is q_e4 I − [q_e×].
* J in the law is the controller's nominal inertia (parameter ``inertia``), not the plant's — so the
  +40 % / +60 % inertia cases test robustness as the thesis intends.  By default it is the diagonal of the
  J the vehicle's model file compiles to (``FROM_MODEL``; the shipped satellite: exactly Table 1's
  diag(50, 75, 100)), before any ``[plant]`` change; products of inertia are left out (the law is
  written for a diagonal J).
"""

from __future__ import annotations

import numpy as np

from mjatt.controllers.base import DeclaredParams, Param
from mjatt.controllers.fractional import GrunwaldLetnikov
from mjatt.rotations import attitude_error, error_kinematics_times
from mjatt.spacecraft import AttitudeState, ConstantAttitude

__all__ = ["PDSMC", "PDSMCPowerRate", "PDBetaSMC", "PDBetaSMCPowerRate", "THESIS_INERTIA", "switch"]

#: nominal J diagonal of thesis Table 1 [kg m²]
THESIS_INERTIA = (50.0, 75.0, 100.0)


def switch(s: np.ndarray, phi) -> np.ndarray:
    """sgn(S) for φ = 0, else the boundary-layer sat(S/φ) of eq 28 (component-wise); ``phi`` may be a
    batch's (N, 1) column, one φ per case."""
    if np.ndim(phi) == 0:
        return np.sign(s) if phi == 0.0 else np.clip(s / phi, -1.0, 1.0)
    with np.errstate(divide="ignore", invalid="ignore"):  # the φ = 0 rows take sgn(S)
        return np.where(phi == 0.0, np.sign(s), np.clip(s / phi, -1.0, 1.0))


class _SlidingMode(DeclaredParams):
    """Shared skeleton: errors, gyroscopic term, sliding variable; subclasses supply the reaching term."""

    TELEMETRY = {"sliding": 3}
    #: parameters the vehicle's compiled model supplies unless the scenario sets them: the nominal J is the
    #: model's (bus and wheels about the centre of mass, without the spin inertia h_w carries)
    FROM_MODEL = {"inertia": "inertia_diagonal"}
    SAMPLED = False  # True: needs sample_time (fractional memories)
    FRACTIONAL = False

    def __init__(self, reference=None, sample_time: float | None = None, **params):
        self._init_params(params)
        self.reference = reference if reference is not None else ConstantAttitude()
        self.sample_time = sample_time
        self.telemetry: dict[str, np.ndarray] = {}
        if self.FRACTIONAL:
            if sample_time is None or sample_time <= 0:
                raise ValueError(f"{type(self).__name__} needs sample_time > 0 (the control period) "
                                 "for its fractional operators")
            self._d_beta = GrunwaldLetnikov(self.beta, sample_time, 3, caputo=self.caputo)
            self._i_beta = GrunwaldLetnikov(-self.beta, sample_time, 3)
        self.reset()

    def reset(self) -> None:
        self.telemetry = {}
        self._k = 0
        if self.FRACTIONAL:
            self._d_beta.reset()
            self._i_beta.reset()

    def _check_sampling(self, t: float) -> None:
        if self.FRACTIONAL and abs(t - self._k * self.sample_time) > 1e-9 * max(1.0, t):
            raise ValueError(f"{type(self).__name__} built for sample_time {self.sample_time:g} s was called "
                             f"at t = {t:g} s (call {self._k}); fractional memories need uniform sampling")
        self._k += 1

    def compute(self, t: float, state: AttitudeState) -> np.ndarray:
        """One state (arrays (3,), (4,)) or, for the integer-order laws (``CASE_AXIS``), a batch's (N, ...)."""
        self._check_sampling(t)
        q_r, w_r = self.reference(t)
        q_er = attitude_error(state.quat, q_r)
        q_e = q_er[..., 1:]
        w_e = w_r - state.omega
        J = self.inertia
        gyro = np.cross(state.omega, J * state.omega + state.h_w)
        rate = self._d_beta.update(w_e) if self.FRACTIONAL else w_e
        s = 2.0 * self.kp * q_e + self.kd * rate  # eq 21 / eq 31
        self.telemetry = {"sliding": s}
        q_term = (J * self.kp / self.kd) * error_kinematics_times(q_er, w_e)  # J K_D⁻¹ K_P Q_e ω_e
        inner = q_term + self._reaching(s)
        return gyro + (self._i_beta.update(inner) if self.FRACTIONAL else inner)

    def _reaching(self, s: np.ndarray) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError


_COMMON = {
    "inertia": Param("vec3", THESIS_INERTIA, "nominal J diagonal used by the law [kg m²] (default: the model's J, "
                     "thesis Table 1 for the shipped satellite)", low=0.0, strict_low=True),
}
_FRACTIONAL = {
    "caputo": Param("bool", False, "D^β ω_e in S as Caputo (true) or Grünwald–Letnikov (false, default); "
                    "with β → 0 Caputo ≈ ω_e − ω_e(0), which moves the surface's equilibrium off zero error"),
}


class PDSMC(_SlidingMode):
    """PD sliding mode, eq 21–28: S = 2 K_P q_e + K_D ω_e,
    T = ω×(Jω+h_w) + J K_D⁻¹ K_P Q_e ω_e + K sw(S); sw = sgn (φ = 0) or sat(S/φ) (eq 28).
    Defaults: thesis Table 2 (K_P = 2.3997, K_D = 12.452, K = 0.72167)."""

    CASE_AXIS = True  # a batch evaluates its cases' laws once per period (DeclaredParams.stack)
    PARAMS = {
        "kp": Param("vec3", 2.3997, "K_P of S (Table 2)", low=0.0),
        "kd": Param("vec3", 12.452, "K_D of S (Table 2)", low=0.0, strict_low=True),
        "k": Param("float", 0.72167, "switching gain K [N m] (Table 2)", low=0.0),
        "phi": Param("float", 0.0, "boundary-layer thickness φ of sat(S/φ), 0 = sgn (eq 28)", low=0.0),
        **_COMMON,
    }

    def _reaching(self, s):
        return self.k * switch(s, self.phi)


class PDSMCPowerRate(_SlidingMode):
    """PD-SMC with the power-rate reaching law, eq 29–30: Ṡ = −K_m |S|^α sgn(S),
    T = ω×(Jω+h_w) + J K_D⁻¹ (K_P Q_e ω_e + K_m |S|^α sgn S).
    Defaults: Table 2 (K_P = 2.5338, K_D = 10.3046, K_m = 0.21542), α = 0.5."""

    CASE_AXIS = True  # a batch evaluates its cases' laws once per period, when they share α (see stack)
    PARAMS = {
        "kp": Param("vec3", 2.5338, "K_P of S (Table 2)", low=0.0),
        "kd": Param("vec3", 10.3046, "K_D of S (Table 2)", low=0.0, strict_low=True),
        "km": Param("vec3", 0.21542, "reaching gain K_m (Table 2)", low=0.0),
        "alpha": Param("float", 0.5, "power α, 0 < α < 1 (thesis: 0.5)", low=0.0, high=1.0, strict_low=True),
        **_COMMON,
    }

    def _reaching(self, s):
        return (self.inertia / self.kd) * self.km * np.abs(s) ** self.alpha * np.sign(s)

    @classmethod
    def stack(cls, laws: list):
        """:meth:`DeclaredParams.stack`, for cases of one α only: numpy raises to one scalar power by its
        own kernels (α = 0.5: a square root), to a column of powers by pow(), whose last bit may differ."""
        if any(x.alpha != laws[0].alpha for x in laws[1:]):
            return None
        return super().stack(laws)


class PDBetaSMC(_SlidingMode):
    """PD^β sliding mode, eq 31–34: S = 2 K_P q_e + K_D ᶜD^β ω_e,
    T = ω×(Jω+h_w) + D^(−β)[J K_D⁻¹ K_P Q_e ω_e + K_f sw(S)].
    Defaults: Table 2 (K_P = 2.3811, K_D = 22.6834, β = 0.001, K_f = 0.6837)."""

    SAMPLED = FRACTIONAL = True
    PARAMS = {
        "kp": Param("vec3", 2.3811, "K_P of S (Table 2)", low=0.0),
        "kd": Param("vec3", 22.6834, "K_D of S (Table 2)", low=0.0, strict_low=True),
        "beta": Param("float", 0.001, "fractional order β of D^β (Table 2)", low=0.0, high=1.0, strict_low=True),
        "kf": Param("float", 0.6837, "switching gain K_f [N m] (Table 2)", low=0.0),
        "phi": Param("float", 0.0, "boundary-layer thickness φ of sat(S/φ), 0 = sgn (eq 28)", low=0.0),
        **_COMMON, **_FRACTIONAL,
    }

    def _reaching(self, s):
        return self.kf * switch(s, self.phi)


class PDBetaSMCPowerRate(_SlidingMode):
    """PD^β-SMC with the power-rate reaching law, eq 35–36: Ṡ = −K_mf |S|^α sgn(S),
    T = ω×(Jω+h_w) + D^(−β)[J K_D⁻¹ (K_P Q_e ω_e + K_mf |S|^α sgn S)].
    Defaults: Table 2 (K_P = 2.2807, K_D = 25.074, β = 0.001, K_mf = 0.5374), α = 0.5."""

    SAMPLED = FRACTIONAL = True
    PARAMS = {
        "kp": Param("vec3", 2.2807, "K_P of S (Table 2)", low=0.0),
        "kd": Param("vec3", 25.074, "K_D of S (Table 2)", low=0.0, strict_low=True),
        "beta": Param("float", 0.001, "fractional order β of D^β (Table 2)", low=0.0, high=1.0, strict_low=True),
        "kmf": Param("vec3", 0.5374, "reaching gain K_mf (Table 2)", low=0.0),
        "alpha": Param("float", 0.5, "power α, 0 < α < 1 (thesis: 0.5)", low=0.0, high=1.0, strict_low=True),
        **_COMMON, **_FRACTIONAL,
    }

    def _reaching(self, s):
        return (self.inertia / self.kd) * self.kmf * np.abs(s) ** self.alpha * np.sign(s)
