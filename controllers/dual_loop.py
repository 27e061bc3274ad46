"""Euler-angle tracking laws of paper 002 (Fang & Wen, PLOS ONE 20(7) e0328622, 2025): the dual-loop
integral sliding mode law, the single-loop SMC of its section 3.1 and the PD comparison law.

The paper's equations were lost in extraction; the laws below are our reconstruction (structure from
the surviving text of paper 002, signs derived here and checked in tests/test_dual_loop.py).

**Design plant** (paper eq 1–3, 6)::

    J ω̇ = −S(ω) J ω + u + d,   S(ω) = [ω×]          ω body rate [rad/s], u body torque [N m]
    Θ̇ = R(Θ) ω                                       (eq 4–5, :mod:`mjatt.euler`)

Θ = (φ roll, ψ yaw, θ pitch), rotation order pitch → yaw → roll; e = Θ − Θ_d (wrapped to [−π, π)).
mjatt's satellite carries reaction wheels, so its plant is J ω̇ = −ω × (J ω + h_w) + T_c + T_d: with
``wheel_momentum = true`` (default) the laws cancel ω × (J ω + h_w), the gyroscopic term of the plant they
fly on; on the paper's wheel-less plant h_w = 0 and this is the printed S(ω) J ω.  **Departure (ours).**

**Dual-loop ISMC** (:class:`DualLoopISMC`, paper eq 15–25).  Outer loop (eq 15–18)::

    s1 = e + C1 ∫e,    ω_c = R(Θ)⁻¹ (Θ̇_d − C1 e − k1 s1)

so that ω = ω_c gives Θ̇ = Θ̇_d − C1 e − k1 s1, i.e. ṡ1 = ė + C1 e = −k1 s1 (e has poles −C1 and −k1).
ω_c is smooth, as eq 18 requires.  Inner loop (eq 21–23) on ω̃ = ω − ω_c::

    s2 = ω̃ + C2 ∫ω̃,
    ṡ2 = ω̇ − ω̇_c + C2 ω̃ = J⁻¹(−S(ω)Jω + u + d) − ω̇_c + C2 ω̃,
    u  = S(ω) J ω + J (ω̇_c − C2 ω̃ − k2 s2 − η sat(s2/Δ))
    ⇒ ṡ2 = −k2 s2 − η sat(s2/Δ) + J⁻¹ d,

which reaches and stays in the layer |s2| ≤ Δ when η ≥ ‖J⁻¹ d‖∞ (the text: "switching function replaced
by a saturation function", boundary Δ, gain 1/Δ).  **ω̇_c is analytic** (no filter): with Θ̇ = R(Θ) ω
from the measured ω, ė = Θ̇ − Θ̇_d, ṡ1 = ė + C1 e and v = Θ̇_d − C1 e − k1 s1,
ω̇_c = (d/dt R⁻¹) v + R⁻¹ (Θ̈_d − C1 ė − k1 ṡ1) (:func:`outer_loop`; tests check it against finite
differences).  **Integrals** ∫e and ∫ω̃ are accumulated at the control samples with the **trapezoid
rule** over the actual sample spacing, starting from 0 at the first call (so s1(0) = e(0),
s2(0) = ω̃(0)).

**Single-loop SMC** (:class:`EulerSMC`, section 3.1, eq 10–14)::

    s = ė + Λ e,     Θ̈ = R (ω̇ − (d/dt R⁻¹) Θ̇)   (from R R⁻¹ = I)
    u = S(ω) J ω + J [(d/dt R⁻¹) Θ̇ + R⁻¹ (Θ̈_d − Λ ė − K s − η sat(s/Δ))]
    ⇒ ṡ = −K s − η sat(s/Δ) + R J⁻¹ d.

The paper's eq 12 has a switching term; the linear term K s and the boundary layer are ours (K = 0 and
Δ = 0 give the plain sgn law).

**PD comparison law** (:class:`EulerRatePD`).  The paper compares with "PD control [46]" and prints no
formula.  A PD on the Euler error applied straight as body torque, u = −Kp e − Kd ė (``form = "euler"``),
is wrong-axis feedback: at Θ = 0, R⁻¹ = [[1, 0, 0], [0, 0, 1], [0, 1, 0]] — the yaw error e₂ is a rotation
about body z (axis 3), the pitch error e₃ one about body y — so the yaw torque goes to the pitch axis and
vice versa, and it diverges (measured: ``mjatt run dual-loop-pd --set controller.form=euler`` stops at
t = 0.77 s with |ω| beyond 5 rad/s).  The default ``form = "rate"`` maps the errors to the body
frame first::

    u = −Kp R(Θ)⁻¹ e − Kd (ω − R(Θ)⁻¹ Θ̇_d)

(no model, no feedforward), which completes the same run (``mjatt run dual-loop-pd``).

J in every law is the controller's nominal inertia (``inertia`` diagonal, ``inertia_products`` =
(J23, J13, J12)), not the plant's.  References with :meth:`euler` (``euler_cosine``) give Θ_d, Θ̇_d, Θ̈_d
exactly; any other reference is read as Θ_d = Θ(q_r), Θ̇_d = R(Θ_d) ω_r, Θ̈_d = 0 (exact for a constant
reference only).  Near ψ = ±90° every law raises :class:`mjatt.euler.EulerSingularityError`.
"""

from __future__ import annotations

import numpy as np

from mjatt.controllers.base import DeclaredParams, Param, ParamError
from mjatt.euler import (DEFAULT_MARGIN, body_rates_matrix, body_rates_matrix_dot, euler_rates, quat_to_euler,
                         wrap_angle)
from mjatt.spacecraft import AttitudeState, ConstantAttitude

__all__ = ["DualLoopISMC", "EulerSMC", "EulerRatePD", "PAPER_INERTIA", "cross", "euler_reference", "inertia_matrix",
           "inner_loop", "outer_loop", "switch"]

#: nominal J diagonal of our reconstruction of paper 002's section 4 [kg m²] (RECONSTRUCTION, ours)
PAPER_INERTIA = (20.0, 17.0, 15.0)


def cross(a, b) -> np.ndarray:
    """a × b for two 3-vectors (scalar arithmetic; np.cross costs ~10x more per call)."""
    a1, a2, a3 = a
    b1, b2, b3 = b
    return np.array((a2 * b3 - a3 * b2, a3 * b1 - a1 * b3, a1 * b2 - a2 * b1))


def switch(s: np.ndarray, delta: float) -> np.ndarray:
    """sat(s/Δ) component-wise; sgn(s) for Δ = 0."""
    return np.sign(s) if delta == 0.0 else np.clip(s / delta, -1.0, 1.0)


def inertia_matrix(diag, products=(0.0, 0.0, 0.0)) -> np.ndarray:
    """3×3 J from its diagonal (J11, J22, J33) and products (J23, J13, J12); raises ParamError unless
    symmetric positive definite."""
    j23, j13, j12 = products
    J = np.diag(np.asarray(diag, float))
    J[1, 2] = J[2, 1] = j23
    J[0, 2] = J[2, 0] = j13
    J[0, 1] = J[1, 0] = j12
    if np.linalg.eigvalsh(J).min() <= 0.0:
        raise ParamError(f"inertia {J.tolist()} (inertia + inertia_products) is not positive definite")
    return J


def euler_reference(reference, t: float, margin: float = DEFAULT_MARGIN):
    """(Θ_d, Θ̇_d, Θ̈_d) at ``t`` from a reference: its ``euler(t)`` if it has one, else from (q_r, ω_r)
    with Θ̈_d = 0 (exact for constant references only)."""
    if hasattr(reference, "euler"):
        th, th_dot, th_ddot = reference.euler(t)
        return np.asarray(th, float), np.asarray(th_dot, float), np.asarray(th_ddot, float)
    q_r, w_r = reference(t)
    th = quat_to_euler(q_r, margin)
    return th, euler_rates(th, w_r, margin), np.zeros(3)


def outer_loop(theta, theta_d, theta_d_dot, theta_d_ddot, int_e, omega, c1, k1, margin: float = DEFAULT_MARGIN):
    """Outer loop (eq 15–18): (e, s1, ω_c, ω̇_c) from Θ, the command, ∫e and the measured ω.

    e = Θ − Θ_d (wrapped), s1 = e + C1 ∫e, ω_c = R⁻¹(Θ̇_d − C1 e − k1 s1), and ω̇_c analytically along
    Θ̇ = R(Θ) ω.
    """
    e = wrap_angle(theta - theta_d)
    s1 = e + c1 * int_e
    M = body_rates_matrix(theta)
    v = theta_d_dot - c1 * e - k1 * s1
    omega_c = M @ v
    theta_dot = euler_rates(theta, omega, margin)
    e_dot = theta_dot - theta_d_dot
    s1_dot = e_dot + c1 * e
    v_dot = theta_d_ddot - c1 * e_dot - k1 * s1_dot
    omega_c_dot = body_rates_matrix_dot(theta, theta_dot) @ v + M @ v_dot
    return e, s1, omega_c, omega_c_dot


def inner_loop(omega, h_w, omega_c, omega_c_dot, int_w, J, c2, k2, eta, delta):
    """Inner loop (eq 21–23): (ω̃, s2, u) with u = ω×(Jω + h_w) + J(ω̇_c − C2 ω̃ − k2 s2 − η sat(s2/Δ))."""
    w_t = omega - omega_c
    s2 = w_t + c2 * int_w
    gyro = cross(omega, J @ omega + h_w)
    u = gyro + J @ (omega_c_dot - c2 * w_t - k2 * s2 - eta * switch(s2, delta))
    return w_t, s2, u


class _Trapezoid:
    """∫x dt over the sample instants by the trapezoid rule, 0 at the first sample."""

    def __init__(self):
        self.reset()

    def reset(self):
        self.value = np.zeros(3)
        self._t = None
        self._x = None

    def update(self, t: float, x: np.ndarray) -> np.ndarray:
        if self._t is not None:
            self.value = self.value + 0.5 * (t - self._t) * (self._x + x)
        self._t, self._x = t, np.array(x, float)
        return self.value


_MODEL = {
    "inertia": Param("vec3", PAPER_INERTIA, "nominal J diagonal used by the law [kg m²] (reconstruction: "
                     "diag(20, 17, 15))", low=0.0, strict_low=True),
    "inertia_products": Param("vec3", 0.0, "nominal products of inertia (J23, J13, J12) [kg m²]"),
    "wheel_momentum": Param("bool", True, "cancel ω × (J ω + h_w) (true, the reaction-wheel plant) or the "
                            "paper's ω × J ω (false)"),
    "singularity_margin": Param("float", DEFAULT_MARGIN, "refuse |ψ| within this of 90° [rad]", low=0.0,
                                high=0.5),
}
_EULER_TELEMETRY = {"euler": 3, "euler_ref": 3, "euler_error": 3}


class _EulerLaw(DeclaredParams):
    """Shared skeleton: parameters, nominal J, reference, Euler angles of the state."""

    TELEMETRY: dict[str, int] = dict(_EULER_TELEMETRY)
    USES_MODEL = True

    def __init__(self, reference=None, **params):
        self._init_params(params)
        self.reference = reference if reference is not None else ConstantAttitude()
        if self.USES_MODEL:
            self.J = inertia_matrix(self.inertia, self.inertia_products)
        self.telemetry: dict[str, np.ndarray] = {}
        self.reset()

    def reset(self) -> None:
        self.telemetry = {}

    def _angles(self, t: float, state: AttitudeState):
        theta = quat_to_euler(state.quat, self.singularity_margin)
        th_d, th_d_dot, th_d_ddot = euler_reference(self.reference, t, self.singularity_margin)
        return theta, th_d, th_d_dot, th_d_ddot

    def _h(self, state: AttitudeState) -> np.ndarray:
        return state.h_w if self.wheel_momentum else np.zeros(3)


class DualLoopISMC(_EulerLaw):
    """Dual-loop integral SMC (eq 15–25): outer s1 = e + C1∫e, ω_c = R⁻¹(Θ̇_d − C1 e − k1 s1); inner
    s2 = ω̃ + C2∫ω̃, u = ω×(Jω + h_w) + J(ω̇_c − C2 ω̃ − k2 s2 − η sat(s2/Δ)).  ω̇_c analytic, integrals by
    the trapezoid rule.  Defaults (C1 = 2, k1 = 3, C2 = 10, k2 = 20, η = 1, Δ = 0.05) — RECONSTRUCTION (ours): the
    paper's Table 1 values were lost; these follow its rule that the inner loop is the faster one."""

    TELEMETRY = {"omega_c": 3, "s1": 3, "s2": 3, **_EULER_TELEMETRY}
    PARAMS = {
        "c1": Param("vec3", 2.0, "outer integral gain C1 of s1 = e + C1∫e [1/s]", low=0.0),
        "k1": Param("vec3", 3.0, "outer gain k1 of ω_c [1/s]", low=0.0),
        "c2": Param("vec3", 10.0, "inner integral gain C2 of s2 = ω̃ + C2∫ω̃ [1/s]", low=0.0),
        "k2": Param("vec3", 20.0, "inner linear reaching gain k2 [1/s] (inner loop faster: k2 ≫ k1)", low=0.0),
        "eta": Param("vec3", 1.0, "inner switching gain η [rad/s²], η ≥ ‖J⁻¹d‖∞", low=0.0),
        "delta": Param("float", 0.05, "boundary layer Δ of sat(s2/Δ) [rad/s]; 0 = sgn", low=0.0),
        **_MODEL,
    }

    def reset(self) -> None:
        super().reset()
        self._int_e = _Trapezoid()
        self._int_w = _Trapezoid()

    def compute(self, t: float, state: AttitudeState) -> np.ndarray:
        theta, th_d, th_d_dot, th_d_ddot = self._angles(t, state)
        e = wrap_angle(theta - th_d)
        int_e = self._int_e.update(t, e)
        e, s1, w_c, w_c_dot = outer_loop(theta, th_d, th_d_dot, th_d_ddot, int_e, state.omega, self.c1, self.k1,
                                         self.singularity_margin)
        int_w = self._int_w.update(t, state.omega - w_c)
        _, s2, u = inner_loop(state.omega, self._h(state), w_c, w_c_dot, int_w, self.J, self.c2, self.k2,
                              self.eta, self.delta)
        self.omega_c_dot = w_c_dot
        self.telemetry = {"omega_c": w_c, "s1": s1, "s2": s2, "euler": theta, "euler_ref": th_d, "euler_error": e}
        return u


class EulerSMC(_EulerLaw):
    """Single-loop SMC of section 3.1 (eq 10–14): s = ė + Λe,
    u = ω×(Jω + h_w) + J[(d/dt R⁻¹)Θ̇ + R⁻¹(Θ̈_d − Λė − K s − η sat(s/Δ))].  Defaults (RECONSTRUCTION,
    ours): Λ = 3, K = 2 (the same nominal error poles −2, −3 as the dual-loop outer loop), η = 1,
    Δ = 0.05 (as the inner loop)."""

    TELEMETRY = {"sliding": 3, **_EULER_TELEMETRY}
    PARAMS = {
        "lam": Param("vec3", 3.0, "Λ of s = ė + Λe [1/s]", low=0.0),
        "k": Param("vec3", 2.0, "linear reaching gain K [1/s] (ours; 0 = the plain switching law)", low=0.0),
        "eta": Param("vec3", 1.0, "switching gain η [rad/s²]", low=0.0),
        "delta": Param("float", 0.05, "boundary layer Δ of sat(s/Δ) [rad/s]; 0 = sgn", low=0.0),
        **_MODEL,
    }

    def compute(self, t: float, state: AttitudeState) -> np.ndarray:
        theta, th_d, th_d_dot, th_d_ddot = self._angles(t, state)
        e = wrap_angle(theta - th_d)
        theta_dot = euler_rates(theta, state.omega, self.singularity_margin)
        e_dot = theta_dot - th_d_dot
        s = e_dot + self.lam * e
        M = body_rates_matrix(theta)
        w_dot = body_rates_matrix_dot(theta, theta_dot) @ theta_dot + M @ (
            th_d_ddot - self.lam * e_dot - self.k * s - self.eta * switch(s, self.delta))
        gyro = cross(state.omega, self.J @ state.omega + self._h(state))
        self.telemetry = {"sliding": s, "euler": theta, "euler_ref": th_d, "euler_error": e}
        return gyro + self.J @ w_dot


class EulerRatePD(_EulerLaw):
    """PD comparison law.  ``form = "rate"`` (default): u = −Kp R(Θ)⁻¹ e − Kd (ω − R(Θ)⁻¹ Θ̇_d);
    ``form = "euler"``: u = −Kp e − Kd ė straight as body torque (wrong axes; kept to show that it fails).
    Defaults Kp = 200 N m/rad, Kd = 100 N m s/rad (RECONSTRUCTION, ours: the paper prints no PD gains;
    with these the rate form is stable on dual-loop-pd)."""

    USES_MODEL = False
    PARAMS = {
        "kp": Param("vec3", 200.0, "proportional gain Kp [N m/rad]", low=0.0),
        "kd": Param("vec3", 100.0, "derivative gain Kd [N m s/rad]", low=0.0),
        "form": Param("str", "rate", "'rate' (errors mapped to body axes by R⁻¹) or 'euler' (naive)",
                      choices=("rate", "euler")),
        "singularity_margin": _MODEL["singularity_margin"],
    }

    def compute(self, t: float, state: AttitudeState) -> np.ndarray:
        theta, th_d, th_d_dot, _ = self._angles(t, state)
        e = wrap_angle(theta - th_d)
        self.telemetry = {"euler": theta, "euler_ref": th_d, "euler_error": e}
        if self.form == "euler":
            e_dot = euler_rates(theta, state.omega, self.singularity_margin) - th_d_dot
            return -self.kp * e - self.kd * e_dot
        M = body_rates_matrix(theta)
        return -self.kp * (M @ e) - self.kd * (state.omega - M @ th_d_dot)

