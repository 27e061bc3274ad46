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

**Implementation.**  Each equation above is written once, as a scalar numba kernel (:func:`_outer` eq 15–18,
:func:`_inner` eq 21–23, :func:`_smc` eq 10–14, :func:`_pd`; plain Python without numba, the same bits), and
:func:`_law_rows` evaluates one law on every case of a batch in one call: a single run is the batch of one,
and a batch of cases with their own gains and J (``CASE_AXIS``, :meth:`_EulerLaw.stack`) evaluates them once
per control period, each case's integrals its own.  The kernels use scalar libm arithmetic only (no numpy
SIMD kernels or BLAS, which pick other roundings per CPU and array length).
"""

from __future__ import annotations

import math

import numpy as np

from mjatt import euler, jit
from mjatt.controllers.base import DeclaredParams, Param, ParamError
from mjatt.euler import DEFAULT_MARGIN, check_yaw, euler_rates, quat_to_euler
from mjatt.spacecraft import AttitudeState, ConstantAttitude

__all__ = ["DualLoopISMC", "EulerSMC", "EulerRatePD", "PAPER_INERTIA", "cross", "euler_reference", "inertia_matrix",
           "inner_loop", "outer_loop", "switch"]

#: nominal J diagonal of our reconstruction of paper 002's section 4 [kg m²] (RECONSTRUCTION, ours)
PAPER_INERTIA = (20.0, 17.0, 15.0)


# ---- the equations, once: scalar kernels compiled by numba (mjatt.jit; plain Python without numba) ---------
# Every law below evaluates these on each case of an (N, ...) batch (one call per control period for all
# cases, :func:`_law_rows`); a single run is the batch of one.  Vectors are 3-tuples of floats: the same IEEE
# operations compiled and in Python, whatever the CPU (no numpy SIMD kernels, no BLAS).
jit.drop_stale(euler.__file__)
jit.drop_stale(__file__, euler.__file__)


# mjatt.euler's scalar forms (the very functions of its one-sample paths), compiled
_euler_of, _wrap, _rates = (jit.njit(f) for f in (euler.quat_to_euler_scalar, euler.wrap_scalar,
                                                  euler.euler_rates_scalar))
_body, _body_dot = jit.njit(euler.body_rates_scalar), jit.njit(euler.body_rates_dot_scalar)


@jit.njit
def _cross(a, b):
    return a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]


@jit.njit
def _times(J, v):
    """J v for J a flat row-major 3×3."""
    return (J[0] * v[0] + J[1] * v[1] + J[2] * v[2], J[3] * v[0] + J[4] * v[1] + J[5] * v[2],
            J[6] * v[0] + J[7] * v[1] + J[8] * v[2])


@jit.njit
def _sat(s, delta):
    """sat(s/Δ); sgn(s) for Δ = 0 (NaN stays NaN)."""
    if delta == 0.0:
        return 1.0 if s > 0.0 else (-1.0 if s < 0.0 else s)
    x = s / delta
    return -1.0 if x < -1.0 else (1.0 if x > 1.0 else x)


@jit.njit
def _gyro_plus(J, w, h, x):
    """ω × (J ω + h) + J x: the laws' model cancellation plus the commanded angular acceleration."""
    Jw = _times(J, w)
    g = _cross(w, (Jw[0] + h[0], Jw[1] + h[1], Jw[2] + h[2]))
    Jx = _times(J, x)
    return g[0] + Jx[0], g[1] + Jx[1], g[2] + Jx[2]


@jit.njit
def _outer(theta, th_d, th_d_dot, th_d_ddot, int_e, w, c1, k1):
    """Outer loop, eq 15–18: (e, s1, ω_c, ω̇_c).  e = Θ − Θ_d wrapped, s1 = e + C1∫e,
    ω_c = R⁻¹ v with v = Θ̇_d − C1 e − k1 s1, and ω̇_c = (d/dt R⁻¹) v + R⁻¹ v̇ along Θ̇ = R(Θ) ω."""
    phi, psi = theta[0], theta[1]
    e = (_wrap(theta[0] - th_d[0]), _wrap(theta[1] - th_d[1]), _wrap(theta[2] - th_d[2]))
    s1 = (e[0] + c1[0] * int_e[0], e[1] + c1[1] * int_e[1], e[2] + c1[2] * int_e[2])
    v = (th_d_dot[0] - c1[0] * e[0] - k1[0] * s1[0], th_d_dot[1] - c1[1] * e[1] - k1[1] * s1[1],
         th_d_dot[2] - c1[2] * e[2] - k1[2] * s1[2])
    w_c = _body(phi, psi, v)
    th_dot = _rates(phi, psi, w)
    e_dot = (th_dot[0] - th_d_dot[0], th_dot[1] - th_d_dot[1], th_dot[2] - th_d_dot[2])
    s1_dot = (e_dot[0] + c1[0] * e[0], e_dot[1] + c1[1] * e[1], e_dot[2] + c1[2] * e[2])
    v_dot = (th_d_ddot[0] - c1[0] * e_dot[0] - k1[0] * s1_dot[0], th_d_ddot[1] - c1[1] * e_dot[1] - k1[1] * s1_dot[1],
             th_d_ddot[2] - c1[2] * e_dot[2] - k1[2] * s1_dot[2])
    a, b = _body_dot(phi, psi, th_dot[0], th_dot[1], v), _body(phi, psi, v_dot)
    return e, s1, w_c, (a[0] + b[0], a[1] + b[1], a[2] + b[2])


@jit.njit
def _inner(w, h, w_c, w_c_dot, int_w, J, c2, k2, eta, delta):
    """Inner loop, eq 21–23: (ω̃, s2, u), s2 = ω̃ + C2∫ω̃,
    u = ω×(Jω + h_w) + J(ω̇_c − C2 ω̃ − k2 s2 − η sat(s2/Δ))."""
    w_t = (w[0] - w_c[0], w[1] - w_c[1], w[2] - w_c[2])
    s2 = (w_t[0] + c2[0] * int_w[0], w_t[1] + c2[1] * int_w[1], w_t[2] + c2[2] * int_w[2])
    x = (w_c_dot[0] - c2[0] * w_t[0] - k2[0] * s2[0] - eta[0] * _sat(s2[0], delta),
         w_c_dot[1] - c2[1] * w_t[1] - k2[1] * s2[1] - eta[1] * _sat(s2[1], delta),
         w_c_dot[2] - c2[2] * w_t[2] - k2[2] * s2[2] - eta[2] * _sat(s2[2], delta))
    return w_t, s2, _gyro_plus(J, w, h, x)


@jit.njit
def _smc(theta, th_d, th_d_dot, th_d_ddot, w, h, J, lam, k, eta, delta):
    """Section 3.1, eq 10–14: (s, e, u), s = ė + Λe,
    u = ω×(Jω + h_w) + J[(d/dt R⁻¹) Θ̇ + R⁻¹(Θ̈_d − Λė − K s − η sat(s/Δ))]."""
    phi, psi = theta[0], theta[1]
    e = (_wrap(theta[0] - th_d[0]), _wrap(theta[1] - th_d[1]), _wrap(theta[2] - th_d[2]))
    th_dot = _rates(phi, psi, w)
    e_dot = (th_dot[0] - th_d_dot[0], th_dot[1] - th_d_dot[1], th_dot[2] - th_d_dot[2])
    s = (e_dot[0] + lam[0] * e[0], e_dot[1] + lam[1] * e[1], e_dot[2] + lam[2] * e[2])
    x = (th_d_ddot[0] - lam[0] * e_dot[0] - k[0] * s[0] - eta[0] * _sat(s[0], delta),
         th_d_ddot[1] - lam[1] * e_dot[1] - k[1] * s[1] - eta[1] * _sat(s[1], delta),
         th_d_ddot[2] - lam[2] * e_dot[2] - k[2] * s[2] - eta[2] * _sat(s[2], delta))
    a, b = _body_dot(phi, psi, th_dot[0], th_dot[1], th_dot), _body(phi, psi, x)
    return s, e, _gyro_plus(J, w, h, (a[0] + b[0], a[1] + b[1], a[2] + b[2]))


@jit.njit
def _pd(theta, th_d, th_d_dot, w, kp, kd, euler_form):
    """(e, u): the rate form u = −Kp R⁻¹ e − Kd (ω − R⁻¹ Θ̇_d), or the naive u = −Kp e − Kd ė."""
    phi, psi = theta[0], theta[1]
    e = (_wrap(theta[0] - th_d[0]), _wrap(theta[1] - th_d[1]), _wrap(theta[2] - th_d[2]))
    if euler_form:
        r = _rates(phi, psi, w)
        d = (r[0] - th_d_dot[0], r[1] - th_d_dot[1], r[2] - th_d_dot[2])
        return e, (-kp[0] * e[0] - kd[0] * d[0], -kp[1] * e[1] - kd[1] * d[1], -kp[2] * e[2] - kd[2] * d[2])
    a, b = _body(phi, psi, e), _body(phi, psi, th_d_dot)
    return e, (-kp[0] * a[0] - kd[0] * (w[0] - b[0]), -kp[1] * a[1] - kd[1] * (w[1] - b[1]),
               -kp[2] * a[2] - kd[2] * (w[2] - b[2]))


@jit.njit
def _trapezoid(mem, at, t, x):
    """∫x dt by the trapezoid rule over the sample instants, 0 at the first sample; ``mem[at:at + 8]`` =
    (∫ (3), the last x (3), the last t, started)."""
    if mem[at + 7] != 0.0:
        for a in range(3):
            mem[at + a] = mem[at + a] + 0.5 * (t - mem[at + 6]) * (mem[at + 3 + a] + x[a])
    for a in range(3):
        mem[at + 3 + a] = x[a]
    mem[at + 6], mem[at + 7] = t, 1.0
    return mem[at], mem[at + 1], mem[at + 2]


# a law's parameter row (_EulerLaw._row): gains G0..G4 (3 each), Δ, J (9, row-major), h_w used, margin, form
_G = (0, 3, 6, 9, 12)
_DELTA, _J, _WHEEL, _MARGIN, _FORM, _NPAR = 15, 16, 25, 26, 27, 28
_NMEM = 16                       # the dual loop's two trapezoids (8 each)
_ISMC, _SMC, _PD = 0, 1, 2       # :func:`_law_rows`'s kinds
_NTEL = 21                       # 6 signals of 3, then the dual loop's ω̇_c


@jit.njit
def _law_rows(kind, t, quat, omega, h_w, th_d, th_d_dot, th_d_ddot, par, mem, running, u, tel, code, yaw):
    """One control sample of every running case i: its law (``kind``) on row i of the states, the shared
    command (Θ_d, Θ̇_d, Θ̈_d) and row i of the parameters ``par`` and memory ``mem``; ``u[i]`` the torque,
    ``tel[i]`` the telemetry (kind's order), ``code[i]`` 0, or 1 / 2 (quaternion, singularity: ``yaw[i]``)."""
    td, tdd, tddd = (th_d[0], th_d[1], th_d[2]), (th_d_dot[0], th_d_dot[1], th_d_dot[2]), \
        (th_d_ddot[0], th_d_ddot[1], th_d_ddot[2])
    for i in range(quat.shape[0]):
        code[i] = 0
        if not running[i]:
            continue
        p = par[i]
        phi, psi, th, c = _euler_of(quat[i, 0], quat[i, 1], quat[i, 2], quat[i, 3], p[_MARGIN])
        if c != 0:
            code[i], yaw[i] = c, psi
            continue
        theta, w = (phi, psi, th), (omega[i, 0], omega[i, 1], omega[i, 2])
        h = (h_w[i, 0], h_w[i, 1], h_w[i, 2]) if p[_WHEEL] != 0.0 else (0.0, 0.0, 0.0)
        g0, g1, g2 = (p[0], p[1], p[2]), (p[3], p[4], p[5]), (p[6], p[7], p[8])
        g3, g4 = (p[9], p[10], p[11]), (p[12], p[13], p[14])
        J = p[_J:_J + 9]
        if kind == _ISMC:
            e0 = (_wrap(phi - td[0]), _wrap(psi - td[1]), _wrap(th - td[2]))
            int_e = _trapezoid(mem[i], 0, t, e0)
            e, s1, w_c, w_c_dot = _outer(theta, td, tdd, tddd, int_e, w, g0, g1)
            int_w = _trapezoid(mem[i], 8, t, (w[0] - w_c[0], w[1] - w_c[1], w[2] - w_c[2]))
            _, s2, out = _inner(w, h, w_c, w_c_dot, int_w, J, g2, g3, g4, p[_DELTA])
            sig = (w_c, s1, s2, theta, td, e)
            for a in range(3):
                tel[i, 18 + a] = w_c_dot[a]  # ω̇_c (the law's omega_c_dot)
        elif kind == _SMC:
            s, e, out = _smc(theta, td, tdd, tddd, w, h, J, g0, g1, g4, p[_DELTA])
            sig = (s, theta, td, e, e, e)
        else:
            e, out = _pd(theta, td, tdd, w, g0, g1, p[_FORM] != 0.0)
            sig = (theta, td, e, e, e, e)
        for a in range(3):
            u[i, a] = out[a]
        for r in range(6):
            for a in range(3):
                tel[i, 3 * r + a] = sig[r][a]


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


def _vec(x) -> tuple:
    return tuple(float(v) for v in np.broadcast_to(np.asarray(x, float), (3,)))


def cross(a, b) -> np.ndarray:
    """a × b for two 3-vectors (the laws' own arithmetic)."""
    return np.array(_cross(_vec(a), _vec(b)))


def switch(s, delta: float) -> np.ndarray:
    """sat(s/Δ) component-wise; sgn(s) for Δ = 0."""
    s = np.asarray(s, float)
    return np.array([_sat(float(v), float(delta)) for v in s.reshape(-1)]).reshape(s.shape)


def outer_loop(theta, theta_d, theta_d_dot, theta_d_ddot, int_e, omega, c1, k1, margin: float = DEFAULT_MARGIN):
    """Outer loop (eq 15–18): (e, s1, ω_c, ω̇_c) from Θ, the command, ∫e and the measured ω (the laws'
    :func:`_outer`).  e = Θ − Θ_d (wrapped), s1 = e + C1 ∫e, ω_c = R⁻¹(Θ̇_d − C1 e − k1 s1), and ω̇_c
    analytically along Θ̇ = R(Θ) ω.  Raises near ψ = ±90°."""
    theta = _vec(theta)
    check_yaw(theta[1], margin)
    out = _outer(theta, _vec(theta_d), _vec(theta_d_dot), _vec(theta_d_ddot), _vec(int_e), _vec(omega), _vec(c1),
                 _vec(k1))
    return tuple(np.array(v) for v in out)


def inner_loop(omega, h_w, omega_c, omega_c_dot, int_w, J, c2, k2, eta, delta):
    """Inner loop (eq 21–23): (ω̃, s2, u) with u = ω×(Jω + h_w) + J(ω̇_c − C2 ω̃ − k2 s2 − η sat(s2/Δ))
    (the laws' :func:`_inner`)."""
    J = tuple(float(v) for v in np.asarray(J, float).reshape(9))
    out = _inner(_vec(omega), _vec(h_w), _vec(omega_c), _vec(omega_c_dot), _vec(int_w), J, _vec(c2), _vec(k2),
                 _vec(eta), float(delta))
    return tuple(np.array(v) for v in out)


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
    """Shared skeleton: parameters, nominal J, reference; ``compute`` evaluates :func:`_law_rows` on one state
    or a batch's (N, ...) states (``CASE_AXIS``; :meth:`stack` stacks the cases' parameter rows, each with
    its own J).  A case whose attitude is near ψ = ±90° (or not a rotation) raises alone, or in a batch is
    named in :attr:`failed` while the others go on."""

    TELEMETRY: dict[str, int] = dict(_EULER_TELEMETRY)
    USES_MODEL = True
    CASE_AXIS = True
    KIND = _PD
    GAINS: tuple[str, ...] = ()      # the parameters in the row's gain slots G0, G1, ... (None: unused)

    def __init__(self, reference=None, **params):
        self._init_params(params)
        self.reference = reference if reference is not None else ConstantAttitude()
        if self.USES_MODEL:
            self.J = inertia_matrix(self.inertia, self.inertia_products)
        self.telemetry: dict[str, np.ndarray] = {}
        self._par = self._row()[None, :]
        self.failed: dict[int, Exception] = {}
        self.running = None
        self.reset()

    def _row(self) -> np.ndarray:
        """This law's parameter row of :func:`_law_rows`."""
        row = np.zeros(_NPAR)
        for slot, name in zip(_G, self.GAINS):
            if name is not None:
                row[slot:slot + 3] = np.broadcast_to(np.asarray(getattr(self, name), float), (3,))
        row[_DELTA] = float(getattr(self, "delta", 0.0))
        if self.USES_MODEL:
            row[_J:_J + 9] = self.J.reshape(9)
            row[_WHEEL] = 1.0 if self.wheel_momentum else 0.0
        row[_MARGIN] = self.singularity_margin
        row[_FORM] = 1.0 if getattr(self, "form", "rate") == "euler" else 0.0
        return row

    @classmethod
    def stack(cls, laws: list):
        """The cases' laws as one over the case axis: their parameter rows stacked (each case's own gains and
        J), or None (case by case) where they differ in their reference or singularity margin (the shared
        command is checked against one margin)."""
        if len({x.singularity_margin for x in laws}) > 1:
            return None
        law = super().stack(laws)
        if law is not None:
            law._par = np.stack([x._row() for x in laws])
            law.reset()
        return law

    def reset(self) -> None:
        self.telemetry = {}
        self._mem = np.zeros((self._par.shape[0], _NMEM))
        self._code, self._yaw = np.zeros(self._par.shape[0], np.int64), np.zeros(self._par.shape[0])
        self._live = np.ones(self._par.shape[0], np.bool_)

    def compute(self, t: float, state: AttitudeState) -> np.ndarray:
        th_d, th_d_dot, th_d_ddot = euler_reference(self.reference, t, float(self._par[0, _MARGIN]))
        one = np.ndim(state.quat) == 1
        if one:
            quat = np.asarray(state.quat, float).reshape(1, 4)
            omega, h_w = np.asarray(state.omega, float).reshape(1, 3), np.asarray(state.h_w, float).reshape(1, 3)
        else:
            quat, omega, h_w = state.quat, state.omega, state.h_w
        n = quat.shape[0]
        if n != self._par.shape[0]:
            raise ValueError(f"{type(self).__name__}: {n} states for a law of {self._par.shape[0]} case(s) (a batch's "
                             "laws over the case axis come from stack())")
        running = self.running if self.running is not None and not one else self._live
        u, tel = np.full((n, 3), np.nan), np.full((n, _NTEL), np.nan)  # NaN rows: the cases not evaluated
        _law_rows(self.KIND, float(t), quat, omega, h_w, th_d, th_d_dot, th_d_ddot, self._par, self._mem, running,
                  u, tel, self._code, self._yaw)
        self.failed = {} if not self._code.any() else {
            int(i): self._error(int(self._code[i]), float(self._yaw[i]), float(self._par[i, _MARGIN]))
            for i in np.flatnonzero(self._code)}
        if one and self.failed:
            raise self.failed[0]
        rows = tel[0] if one else tel
        self.telemetry = {name: rows[..., 3 * r:3 * r + 3] for r, name in enumerate(self.TELEMETRY)}
        self._after(rows)
        return u[0] if one else u

    def _after(self, rows) -> None:
        """What a law keeps of its telemetry rows besides :attr:`telemetry`."""

    @staticmethod
    def _error(code: int, psi: float, margin: float) -> Exception:
        if code == 1:
            return ValueError("quat_to_euler: a zero or non-finite quaternion has no orientation")
        try:
            check_yaw(psi, margin)
        except Exception as e:  # noqa: BLE001  (the exception a single run raises, to be raised or kept)
            return e
        return RuntimeError(f"dual-loop law: code {code} at psi = {psi!r}")  # pragma: no cover - not reached


class DualLoopISMC(_EulerLaw):
    """Dual-loop integral SMC (eq 15–25): outer s1 = e + C1∫e, ω_c = R⁻¹(Θ̇_d − C1 e − k1 s1); inner
    s2 = ω̃ + C2∫ω̃, u = ω×(Jω + h_w) + J(ω̇_c − C2 ω̃ − k2 s2 − η sat(s2/Δ)).  ω̇_c analytic, integrals by
    the trapezoid rule (per case).  Defaults (C1 = 2, k1 = 3, C2 = 10, k2 = 20, η = 1, Δ = 0.05) —
    RECONSTRUCTION (ours): the paper's Table 1 values were lost; these follow its rule that the inner loop
    is the faster one."""

    TELEMETRY = {"omega_c": 3, "s1": 3, "s2": 3, **_EULER_TELEMETRY}
    KIND = _ISMC
    GAINS = ("c1", "k1", "c2", "k2", "eta")
    PARAMS = {
        "c1": Param("vec3", 2.0, "outer integral gain C1 of s1 = e + C1∫e [1/s]", low=0.0),
        "k1": Param("vec3", 3.0, "outer gain k1 of ω_c [1/s]", low=0.0),
        "c2": Param("vec3", 10.0, "inner integral gain C2 of s2 = ω̃ + C2∫ω̃ [1/s]", low=0.0),
        "k2": Param("vec3", 20.0, "inner linear reaching gain k2 [1/s] (inner loop faster: k2 ≫ k1)", low=0.0),
        "eta": Param("vec3", 1.0, "inner switching gain η [rad/s²], η ≥ ‖J⁻¹d‖∞", low=0.0),
        "delta": Param("float", 0.05, "boundary layer Δ of sat(s2/Δ) [rad/s]; 0 = sgn", low=0.0),
        **_MODEL,
    }

    def _after(self, rows) -> None:
        self.omega_c_dot = rows[..., 18:21]


class EulerSMC(_EulerLaw):
    """Single-loop SMC of section 3.1 (eq 10–14): s = ė + Λe,
    u = ω×(Jω + h_w) + J[(d/dt R⁻¹)Θ̇ + R⁻¹(Θ̈_d − Λė − K s − η sat(s/Δ))].  Defaults (RECONSTRUCTION,
    ours): Λ = 3, K = 2 (the same nominal error poles −2, −3 as the dual-loop outer loop), η = 1,
    Δ = 0.05 (as the inner loop)."""

    TELEMETRY = {"sliding": 3, **_EULER_TELEMETRY}
    KIND = _SMC
    GAINS = ("lam", "k", None, None, "eta")
    PARAMS = {
        "lam": Param("vec3", 3.0, "Λ of s = ė + Λe [1/s]", low=0.0),
        "k": Param("vec3", 2.0, "linear reaching gain K [1/s] (ours; 0 = the plain switching law)", low=0.0),
        "eta": Param("vec3", 1.0, "switching gain η [rad/s²]", low=0.0),
        "delta": Param("float", 0.05, "boundary layer Δ of sat(s/Δ) [rad/s]; 0 = sgn", low=0.0),
        **_MODEL,
    }


class EulerRatePD(_EulerLaw):
    """PD comparison law.  ``form = "rate"`` (default): u = −Kp R(Θ)⁻¹ e − Kd (ω − R(Θ)⁻¹ Θ̇_d);
    ``form = "euler"``: u = −Kp e − Kd ė straight as body torque (wrong axes; kept to show that it fails).
    Defaults Kp = 200 N m/rad, Kd = 100 N m s/rad (RECONSTRUCTION, ours: the paper prints no PD gains;
    with these the rate form is stable on dual-loop-pd)."""

    USES_MODEL = False
    KIND = _PD
    GAINS = ("kp", "kd")
    PARAMS = {
        "kp": Param("vec3", 200.0, "proportional gain Kp [N m/rad]", low=0.0),
        "kd": Param("vec3", 100.0, "derivative gain Kd [N m s/rad]", low=0.0),
        "form": Param("str", "rate", "'rate' (errors mapped to body axes by R⁻¹) or 'euler' (naive)",
                      choices=("rate", "euler")),
        "singularity_margin": _MODEL["singularity_margin"],
    }
