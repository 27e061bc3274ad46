"""Attitude laws for the winged-cone hypersonic vehicle of paper 004: IPPDSC-NDO (the paper's improved
prescribed-performance dynamic surface control with adaptive scaling and nonlinear disturbance
observers) and the comparison laws DSC-NDO, PPSMC and PPDSC-NDO.

Never imports mujoco.  ``compute(t, state)`` takes a :class:`HypersonicState` and returns the commanded
surface deflections U = (δe, δa, δr) [rad] (left elevon, right elevon, rudder), clipped to ±20°
(|δ| ≤ 20°, ``sat_range`` telemetry).  The reference is an :class:`AttitudeCommand`.

**Compiled, written once.**  Each equation below is one scalar kernel (``_nominal``: eq 6, 8, 10–11;
``_ppf_*``: eq 13–18 and Algorithm 1; ``_ndo_advance``: eq 26; ``_law_step``: the cascade, eq 30–39),
compiled by numba (:mod:`mjatt.jit`) and run as the plain Python it is written in where numba is
missing: the same bits (``tests/test_hypersonic.py``).  The classes keep their state in arrays and call
the kernels, so one control sample is one compiled call (~12 µs on the development machine, 20–40 × less
than the numpy version it replaced).
The results equal the numpy version's to within what another CPU's SIMD kernels change (the golden
pins: at most 1.7 × their CPU-path floor, against a tolerance of 10 ×): tanh (libm's, not numpy's SIMD
tanh) and the written-out 3 × 3 solves round otherwise.

**Model (eq 4–12).**  θ = (α, β, μ), ω = (q, r, p) (the paper's order), affine form (eq 12)::

    θ̇ = g_s ω + Δ_s,    ω̇ = g_f U + f_f(ω) + Δ_f,    g_f = J⁻¹ g_fδ

g_s is eq 6; f_f is eq 8 (α-, β- and rate-polynomials only: CLa, CDa, Cma, Cmq, CYb, Cnb, Cnp, Cnr,
Clb, Clp, Clr; the zero-deflection parts of the surface polynomials are left to Δ_f, as eq 12 does);
g_fδ is eq 11 with the **per-degree linear coefficients** of the deflection polynomials at δ = 0
(:func:`mjatt.winged_cone_aero.control_jacobian`, × 180/π for radians).  The nominal model evaluates
the polynomials with the law's own ``alpha_scale`` and ``transfer`` (it knows the airframe's
configuration — by default the airframe's, handed over in the state — never the plant's
uncertainty).  The transfer terms follow the configuration: ``site``
+x_cg(·) in pitch and +x_cg Y in yaw, ``eq1`` eq 8 verbatim (−x_cg Y in yaw), ``none`` neither.
Everything else (B_δ g_sδ U, f_s, zero-deflection moments, actuator lag, uncertainty) is Δ_s, Δ_f,
estimated by the NDOs.

**Prescribed performance (eq 13–18)**: ρ(t) = k (ρ0 − ρ∞) e^(−λt) + ρ∞ per channel, −Lρ < e < Uρ,
ε = ½ ln((LU + U x)/(LU − L x)), x = e/ρ, ε̇ = T_d ė + T_c with T_d = (1/(x + L) − 1/(x − U))/(2ρ),
T_c = −T_d e ρ̇/ρ.  Without scaling, an error outside the bound is a "computational singularity": x
is clamped to (−L, U) by 1e-6 (ε ≈ ±7.3, T_d ≈ 5e5/ρ), which drives the surfaces into their limits —
the law is not protected (that is the paper's point); ``ppf_violation`` telemetry marks the samples.

**Adaptive scaling (Algorithm 1; :class:`PrescribedPerformance`).**  ρ0 = l|e0| + ψ1, ρ∞ = ψ2.  Each
sample and channel: Step 1 tests −Lρ < e < Uρ.  Step 2: inside and not locked → k = 1 (restore);
inside and locked → keep k; outside → Step 3.  **Step 3, RECONSTRUCTED** (the printed formulas are
garbled; from Remark 1 — expansion "according to the angle error and angle error change rate", h the
sensitivity, repeated until no violation, proper extent)::

    |ė| ≤ tan ϑ:  k ← k · (1 + tanh(|e|/l))^h                (error rule)
    |ė| > tan ϑ:  k ← k · (1 + |ė| tanh(|e|/l))^h            (error-rate rule)

Step 4 repeats Step 1 → Step 3 until the error is strictly inside (every factor is > 1 when e ≠ 0, so
the loop ends).  The exponent h (not 1/h) is our choice: with 1/h each factor is small (1.09 for
|e| = 0.8, l = 1.1, h = 6), the bound is expanded just enough, the transformed error sits at the edge
of the new PPF (T_d large) and the expansions repeat sample after sample — 152 of them in our
degree-reading large case, against the two the paper reports; with h one expansion covers the error
with room (a factor (1 + tanh(|e|/l))^6, up to 64), as Remark 1's "reasonably cover the error changes"
asks.
Step 5 locks k for T (F2 = 1) from the latest expansion; an expansion during the lock expands further
and restarts it.  After the lock, k returns to 1 "after judging no violation" (Remark 2) — judged
against the *normal* PPF (k = 1): restoring while the error is only inside the expanded one would make
the very next transformation singular (the printed Step 2 does not say which PPF it tests), so k is kept
until the normal PPF covers the error again.  ė is the model estimate g_s ω + Δ̂_s − θ̇_d.  Table 3 prints ϑ = π/2: tan ϑ is
infinite (1.6e16 in floating point), so the error-rate rule never fires with the paper's values.

**NDO (eq 26, 30–31)** per loop: ẑ̇ = (known part) + d̂, d̂̇ = R² (−h1 tanh(ẑ − z) − h2 tanh(d̂/R)),
known part g_s ω (outer, z = θ) and f_f + g_f δ (inner, z = ω, δ the *measured* deflections, so the
actuator lag is not part of Δ_f).  Between samples the NDOs are integrated in ``ndo_substeps`` Euler
sub-steps with z and the known part interpolated linearly between the two samples.

**DSC (eq 32–39).**  S1 = ε (DSC-NDO: S1 = e, T_d = I, T_c = 0), virtual law
ω1 = g_s⁻¹ (θ̇_d − Δ̂_s − T_d⁻¹ T_c − C1 S1) (T_d⁻¹ T_c = −e ρ̇/ρ in closed form), filter τ ω̇_d + ω_d = ω1,
ω_d(0) = ω1(0) (exact zero-order-hold discretisation; ω̇_d = (ω1 − ω_d)/τ), σ = ω_d − ω1, S2 = ω − ω_d::

    U = g_f⁻¹ (−f_f − Δ̂_f + ω̇_d − C2 S2 − (T_d g_s)ᵀ S1 − S2 (S1ᵀ T_d g_s σ) / (‖S2‖² + s2_guard))

*Reconstruction of eq 39*: it prints both "−T_d g_s S1" and "−T_d g_sᵀ S1"; the Lyapunov derivative
(eq 38 → 40) needs one term cancelling S1ᵀ T_d g_s S2, i.e. −(T_d g_s)ᵀ S1 = −g_sᵀ T_d S1, used once.
The σ-term (``sigma_term``) is guarded: ‖S2‖² + ``s2_guard`` in the denominator.

**PPSMC (reconstruction, the paper gives no equations)**: the same PPF and outer law without NDO and
without scaling; inner loop sliding mode on s = S2 = ω − ω_d:
U = g_f⁻¹ (−f_f + ω̇_d − C2 s − (T_d g_s)ᵀ S1 − η sign(s)) — the discontinuous switching term chatters.

**Units** (``units``): the loop quantities (θ, e, ρ, ψ1, ψ2, ω, Δ's, S1, S2) are in radians (default;
the paper's states are in rad) or in degrees (``"deg"``: Table 2 and 3 read in degrees, ρ∞ = 0.8°).
Tables 2–3 are the defaults.

**Eq 51 NDO test**: :func:`ndo_test` (the scalar system of the paper's Fig. 4).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mjatt import jit
from mjatt.controllers.base import DeclaredParams, Param, ParamError, packed_columns, same_reference
from mjatt import winged_cone_aero as aero
from mjatt.hypersonic import HypersonicState

__all__ = ["HypersonicState", "AttitudeCommand", "NominalModel", "PrescribedPerformance", "NDO",
           "IPPDSC_NDO", "PPDSC_NDO", "DSC_NDO", "PPSMC", "LawCases", "ndo_test", "NdoTestResult", "g_s_matrix"]


# ---- the attitude command ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class AttitudeCommand:
    """θ_d(t) = (α_d(t), β, μ): α_d moves from ``alpha_start`` to ``alpha_end`` [rad] along the quintic
    s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ (zero rate and acceleration at both ends) on ``t_start ≤ t ≤ t_start +
    t_ramp``; β_d = ``beta``, μ_d = ``mu`` constant (the paper: 0).  The paper gives no α command: this
    one is ours — by default α_d = 0.10 rad from t = 0 (so the paper's α(0) = 0.14 rad starts with an
    error e0 = 0.04 rad, which sets ρ0 = l|e0| + ψ1 of Algorithm 1), then 0.10 → 0.12 rad over 10–15 s."""

    alpha_start: float = 0.10
    alpha_end: float = 0.12
    t_start: float = 10.0
    t_ramp: float = 5.0
    beta: float = 0.0
    mu: float = 0.0

    def __post_init__(self):
        if not self.t_ramp > 0:
            raise ValueError(f"t_ramp = {self.t_ramp!r}: expected a number > 0")

    def alpha(self, t: float) -> tuple[float, float]:
        """(α_d, α̇_d) at ``t`` [rad], [rad/s]: the ramp."""
        tau = min(max((t - self.t_start) / self.t_ramp, 0.0), 1.0)
        s = tau ** 3 * (10.0 - 15.0 * tau + 6.0 * tau * tau)
        ds = 30.0 * tau * tau * (1.0 - tau) ** 2 / self.t_ramp if 0.0 < tau < 1.0 else 0.0
        da = self.alpha_end - self.alpha_start
        return self.alpha_start + da * s, da * ds

    def attitude(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(θ_d, θ̇_d) at ``t``: two (3,) arrays [rad], [rad/s]."""
        a, a_dot = self.alpha(t)
        return np.array([a, self.beta, self.mu]), np.array([a_dot, 0.0, 0.0])

    __call__ = attitude

    def sample(self, times) -> dict[str, np.ndarray]:
        """{"attitude": (N, 3), "attitude_rate": (N, 3)} (logged as ref_attitude, ref_attitude_rate): the
        values of :meth:`attitude` at each time, to the bit."""
        t = np.asarray(times, float).reshape(-1)
        n = t.shape[0]
        ramp = np.empty((n, 2))
        # alpha()'s τ before the ramp (x < 0) is exactly 0.0 and after it (x > 1) exactly 1.0, the same
        # float at every such time: one call gives each region's value; the times on the ramp (and its
        # ends) are evaluated one by one.  (x: alpha()'s own subtraction and division, IEEE in both.)
        x = (t - self.t_start) / self.t_ramp
        before, after = x < 0.0, x > 1.0
        for region in (before, after):
            if region.any():
                ramp[region] = self.alpha(float(t[region][0]))
        each = ~(before | after)
        ramp[each] = np.array([self.alpha(v) for v in t[each].tolist()]).reshape(-1, 2)
        attitude, rate = np.empty((n, 3)), np.zeros((n, 3))
        attitude[:, 0], attitude[:, 1], attitude[:, 2], rate[:, 0] = ramp[:, 0], self.beta, self.mu, ramp[:, 1]
        return {"attitude": attitude, "attitude_rate": rate}


# ---- compiled arithmetic ------------------------------------------------------------------------------------
# Every equation below is written once, as a scalar kernel compiled by numba (mjatt.jit; plain Python without
# numba).  The classes (NominalModel, PrescribedPerformance, NDO, the laws) hold their state in arrays and
# call these kernels, so the law a single run and a batch evaluate is this code, and one control sample
# is one compiled call (_law_step) instead of ~150 small numpy operations.
jit.drop_stale(__file__, aero.__file__)
_AJ = jit.aero_functions()
_parts, _control_derivatives = _AJ["_parts"], _AJ["_control_derivatives"]
_mach, _dynamic_pressure = _AJ["mach"], _AJ["dynamic_pressure"]
_DEG, _SPAN, _CHORD, _AREA = aero.DEG, aero.SPAN, aero.CHORD, aero.AREA
_INF = math.inf


@jit.njit
def _g_s(alpha, beta, out):
    """Eq 6 into ``out`` (3, 3): θ̇ = g_s ω (+ Δ_s), ω = (q, r, p)."""
    sa, ca, tb, sb = math.sin(alpha), math.cos(alpha), math.tan(beta), 1.0 / math.cos(beta)
    out[0, 0], out[0, 1], out[0, 2] = 1.0, -sa * tb, -ca * tb
    out[1, 0], out[1, 1], out[1, 2] = 0.0, -ca, sa
    out[2, 0], out[2, 1], out[2, 2] = 0.0, sa * sb, ca * sb


@jit.njit
def _nominal(alpha, beta, V, H, q, r, p, nom, g_s, f_f, g_f):
    """Eq 6, 8, 10–11 (:class:`NominalModel`) into ``g_s`` (3, 3), ``f_f`` (3,), ``g_f`` (3, 3); ``nom`` =
    (alpha_scale, pitch transfer sign, yaw transfer sign, x_cg, Jx, Jy, Jz)."""
    scale, pitch, yaw, x, Jx, Jy, Jz = nom[0], nom[1], nom[2], nom[3], nom[4], nom[5], nom[6]
    M = _mach(V, H)
    qs = _dynamic_pressure(V, H) * _AREA
    A = scale * alpha
    (CLa, _1, _2, CDa, _3, _4, _5, CYb, _6, _7, _8, Clb, _9, _10, _11, Clp, Clr, Cma, _12, _13, _14, Cmq, Cnb,
     _15, _16, _17, Cnp, Cnr) = _parts(A, M, 0.0, 0.0, 0.0)
    sa, ca = math.sin(alpha), math.cos(alpha)
    half_v = 0.5 / V
    b, cbar = _SPAN, _CHORD
    f_f[0] = (Jz - Jx) / Jy * p * r + (qs * cbar * (Cma + Cmq * q * cbar * half_v)
                                       + pitch * x * qs * (CDa * sa + CLa * ca)) / Jy
    f_f[1] = (Jx - Jy) / Jz * p * q + (qs * b * (Cnb * beta + Cnp * p * b * half_v + Cnr * r * b * half_v)
                                       + yaw * x * qs * CYb * beta) / Jz
    f_f[2] = (Jy - Jz) / Jx * q * r + qs * b * (Clb * beta + Clp * p * b * half_v + Clr * r * b * half_v) / Jx
    # eq 11 with the per-degree linear coefficients of the deflection polynomials (× 180/π: per radian)
    cl_e, cd_e, cy_e, croll_e, cm_e, cn_e, cd_r, cy_r, cl_r, cn_r = _control_derivatives(A, M)
    CL, CD, CY = (cl_e, cl_e, 0.0), (cd_e, cd_e, cd_r), (-cy_e, cy_e, cy_r)
    Cl, Cm, Cn = (-croll_e, croll_e, cl_r), (cm_e, cm_e, 0.0), (-cn_e, cn_e, cn_r)
    qd, px, yx = qs * _DEG, pitch * x, yaw * x
    for j in range(3):
        g_f[0, j] = qd * ((cbar * Cm[j] + px * (CD[j] * sa + CL[j] * ca)) / Jy)
        g_f[1, j] = qd * ((b * Cn[j] + yx * CY[j]) / Jz)
        g_f[2, j] = qd * (b * Cl[j] / Jx)
    _g_s(alpha, beta, g_s)


@jit.njit
def _matvec(A, x, out, transpose=False):
    """out = A x (or Aᵀ x) for 3 × 3 A."""
    for i in range(3):
        if transpose:
            out[i] = A[0, i] * x[0] + A[1, i] * x[1] + A[2, i] * x[2]
        else:
            out[i] = A[i, 0] * x[0] + A[i, 1] * x[1] + A[i, 2] * x[2]


@jit.njit
def _solve3(A, b, x):
    """x = A⁻¹ b for 3 × 3 ``A`` by Gaussian elimination with partial pivoting (LAPACK's getrf/getrs for
    this size; written out so that NaN propagates, as numpy's solve lets it, where numba's raises).
    Returns False when a pivot is exactly zero (a singular ``A``, which numpy's solve refuses)."""
    a00, a01, a02, a10, a11, a12, a20, a21, a22 = A[0, 0], A[0, 1], A[0, 2], A[1, 0], A[1, 1], A[1, 2], \
        A[2, 0], A[2, 1], A[2, 2]
    b0, b1, b2 = b[0], b[1], b[2]
    # column 0: the largest |a_i0| is the pivot
    if abs(a10) > abs(a00) and abs(a10) >= abs(a20):
        a00, a01, a02, b0, a10, a11, a12, b1 = a10, a11, a12, b1, a00, a01, a02, b0
    elif abs(a20) > abs(a00) and abs(a20) > abs(a10):
        a00, a01, a02, b0, a20, a21, a22, b2 = a20, a21, a22, b2, a00, a01, a02, b0
    if a00 == 0.0:
        return False
    f1, f2 = a10 / a00, a20 / a00
    a11, a12, b1 = a11 - f1 * a01, a12 - f1 * a02, b1 - f1 * b0
    a21, a22, b2 = a21 - f2 * a01, a22 - f2 * a02, b2 - f2 * b0
    if abs(a21) > abs(a11):   # column 1
        a11, a12, b1, a21, a22, b2 = a21, a22, b2, a11, a12, b1
    if a11 == 0.0:
        return False
    f = a21 / a11
    a22, b2 = a22 - f * a12, b2 - f * b1
    if a22 == 0.0:
        return False
    x[2] = b2 / a22
    x[1] = (b1 - a12 * x[2]) / a11
    x[0] = (b0 - a01 * x[1] - a02 * x[2]) / a00
    return True


# PPF parameters, packed: (L, U, λ, l, ψ1, ψ2, T, h, tan ϑ, scaling)
PP_L, PP_U, PP_LAM, PP_SMALL_L, PP_PSI1, PP_PSI2, PP_LOCK, PP_H, PP_TAN, PP_SCALING = range(10)
NPP = 10


@jit.njit
def _ppf_rho(t, pp, rho0, k, rho, rho_dot):
    """Eq 13 per channel with k held: ρ = k (ρ0 − ρ∞) e^(−λt) + ρ∞, ρ̇ = −λ k (ρ0 − ρ∞) e^(−λt)."""
    lam, psi2 = pp[PP_LAM], pp[PP_PSI2]
    for i in range(rho0.size):
        decay = (rho0[i] - psi2) * math.exp(-lam * t)
        rho[i] = k[i] * decay + psi2
        rho_dot[i] = -lam * k[i] * decay


@jit.njit
def _ppf_start(e0, pp, rho0, k, locked_until):
    """Algorithm 1's initialisation: k = 1, ρ0 = l|e0| + ψ1 (ρ∞ = ψ2); False when some ρ0 ≤ ψ2."""
    ok = True
    for i in range(e0.size):
        rho0[i] = pp[PP_SMALL_L] * abs(e0[i]) + pp[PP_PSI1]
        k[i], locked_until[i] = 1.0, -_INF
        ok = ok and rho0[i] > pp[PP_PSI2]
    return ok


@jit.njit
def _ppf_factor(e, e_dot, pp):
    """One Step-3 expansion factor (> 1 for e ≠ 0): (1 + tanh(|e|/l))^h, or (1 + |ė| tanh(|e|/l))^h when
    |ė| > tan ϑ."""
    g = math.tanh(abs(e) / pp[PP_SMALL_L])
    base = 1.0 + g if abs(e_dot) <= pp[PP_TAN] else 1.0 + abs(e_dot) * g
    return base ** pp[PP_H]


@jit.njit
def _ppf_update(t, e, e_dot, pp, rho0, k, locked_until, event):
    """Algorithm 1 Steps 1–5 at time t (the module docstring's reconstruction): ``k`` and ``locked_until``
    updated in place, ``event`` per channel +1 (expanded), −1 (restored) or 0.  Returns −1, or the channel
    whose expansion could not cover its error (|e| ≫ ρ with the transient term died out)."""
    L, U, lam, psi2 = pp[PP_L], pp[PP_U], pp[PP_LAM], pp[PP_PSI2]
    for i in range(e.size):
        event[i] = 0.0
        decay = (rho0[i] - psi2) * math.exp(-lam * t)
        rho = k[i] * decay + psi2
        locked = t < locked_until[i]
        if -L * rho < e[i] < U * rho:                       # Step 1: no violation
            if not locked and k[i] != 1.0:                  # Step 2, F1 = F2 = 0: restore …
                rho1 = (rho0[i] - psi2) * math.exp(-lam * t) + psi2
                if -L * rho1 < e[i] < U * rho1:             # … when the normal PPF covers the error
                    k[i] = 1.0
                    event[i] = -1.0
            continue
        if pp[PP_SCALING] == 0.0:
            continue
        kk = k[i]
        f = _ppf_factor(e[i], e_dot[i], pp)
        covered = False
        for _ in range(100_000):                            # Step 3 ↔ Step 4 until no violation
            kk *= f
            rho = kk * decay + psi2
            if -L * rho < e[i] < U * rho:
                covered = True
                break
        if not covered:
            return i
        k[i] = kk
        locked_until[i] = t + pp[PP_LOCK]                   # Step 5: lock for T (restarted)
        event[i] = 1.0
    return -1


_CLAMP = 1e-6   # x is clamped into (−L, U) by this fraction (the unprotected "computational singularity")


@jit.njit
def _ppf_transform(t, e, pp, rho0, k, eps, Td, TcTd, x, violated, rho, rho_dot):
    """Eq 15–18 per channel: x = e/ρ (clamped into (−L, U)), ε = ½ ln((LU + U x)/(LU − L x)),
    T_d = (1/(x + L) − 1/(x − U))/(2ρ), T_d⁻¹ T_c = −e ρ̇/ρ; ``violated`` where x ∉ (−L, U); ρ, ρ̇ too."""
    L, U = pp[PP_L], pp[PP_U]
    _ppf_rho(t, pp, rho0, k, rho, rho_dot)
    lo, hi = -L * (1.0 - _CLAMP), U * (1.0 - _CLAMP)
    for i in range(e.size):
        xi = e[i] / rho[i]
        violated[i] = 1.0 if (xi <= -L or xi >= U) else 0.0
        if xi < lo:
            xi = lo
        elif xi > hi:
            xi = hi
        x[i] = xi
        eps[i] = 0.5 * math.log((L * U + U * xi) / (L * U - L * xi))
        Td[i] = (1.0 / (xi + L) - 1.0 / (xi - U)) / (2.0 * rho[i])
        TcTd[i] = -e[i] * rho_dot[i] / rho[i]


@jit.njit
def _ndo_advance(dt, z0, z1, known0, known1, z_hat, d_hat, R, R2h1, R2h2, substeps):
    """Eq 26 over dt, element-wise, in place: ẑ̇ = known + d̂, d̂̇ = R² (−h1 tanh(ẑ − z) − h2 tanh(d̂/R)),
    with z and the known part interpolated linearly from (z0, known0) to (z1, known1); explicit Euler
    sub-steps."""
    h = dt / substeps
    for i in range(z_hat.size):
        zh, dh = z_hat[i], d_hat[i]
        dz, dk = (z1[i] - z0[i]) / substeps, (known1[i] - known0[i]) * (h / substeps)
        z, kh = z0[i], known0[i] * h
        inv_R, a1, a2 = 1.0 / R[i], R2h1[i] * h, R2h2[i] * h
        for _ in range(substeps):
            zh, dh = zh + kh + h * dh, dh - a1 * math.tanh(zh - z) - a2 * math.tanh(dh * inv_R)
            z = z + dz
            kh = kh + dk
        z_hat[i], d_hat[i] = zh, dh


# ---- the nominal model -------------------------------------------------------------------------------------
def g_s_matrix(alpha: float, beta: float) -> np.ndarray:
    """Eq 6: θ̇ = g_s ω (+ Δ_s), ω = (q, r, p)."""
    out = np.empty((3, 3))
    _g_s(float(alpha), float(beta), out)
    return out


class NominalModel:
    """f_f (eq 8), g_f = J⁻¹ g_fδ (eq 10–11, per radian of deflection) and g_s (eq 6) at a state."""

    def __init__(self, alpha_scale: float = aero.PHYSICAL_ALPHA_SCALE, transfer: str = "site",
                 x_cg: float = aero.X_CG, inertia=aero.INERTIA_FRD):
        if transfer not in aero.TRANSFER_MODES:
            raise ParamError(f"transfer = {transfer!r} is not allowed: expected one of "
                             + ", ".join(repr(t) for t in aero.TRANSFER_MODES))
        self.alpha_scale, self.transfer, self.x_cg = float(alpha_scale), transfer, float(x_cg)
        self.Jx, self.Jy, self.Jz = (float(v) for v in inertia)
        pitch = 0.0 if transfer == "none" else 1.0   # sign of the pitch transfer term
        yaw = {"site": 1.0, "eq1": -1.0, "none": 0.0}[transfer]
        #: what the kernel reads: (alpha_scale, pitch sign, yaw sign, x_cg, Jx, Jy, Jz)
        self.packed = np.array([self.alpha_scale, pitch, yaw, self.x_cg, self.Jx, self.Jy, self.Jz])

    def evaluate(self, alpha: float, beta: float, V: float, H: float, rates) -> tuple:
        """(g_s, f_f, g_f) at (α, β, V, H, ω = (q, r, p))."""
        g_s, f_f, g_f = np.empty((3, 3)), np.empty(3), np.empty((3, 3))
        _nominal(float(alpha), float(beta), float(V), float(H), float(rates[0]), float(rates[1]), float(rates[2]),
                 self.packed, g_s, f_f, g_f)
        return g_s, f_f, g_f


# ---- prescribed performance with adaptive scaling (Algorithm 1) -------------------------------------------
class PrescribedPerformance:
    """Eq 13–18 per channel, with the adaptive scaling of Algorithm 1 (``scaling``) as reconstructed in
    the module docstring.  ``update`` runs Steps 1–5 at a sample; ``transform`` gives ε, T_d, T_c."""

    CLAMP = _CLAMP

    def __init__(self, L=1.0, U=1.0, lam=0.1, l=1.1, psi1=1.0, psi2=0.8, lock_time=2.0, h=6.0,
                 theta=math.pi / 2, scaling=True, n=3):
        self.L, self.U, self.lam, self.l = float(L), float(U), float(lam), float(l)
        self.psi1, self.psi2, self.lock_time, self.h = float(psi1), float(psi2), float(lock_time), float(h)
        self.tan_theta = math.tan(theta)
        self.scaling, self.n = bool(scaling), n
        #: what the kernels read (PP_* order)
        self.packed = np.array([self.L, self.U, self.lam, self.l, self.psi1, self.psi2, self.lock_time, self.h,
                                self.tan_theta, float(self.scaling)])
        self.rho0 = np.full(n, np.nan)
        self.k = np.ones(n)
        self.locked_until = np.full(n, -np.inf)
        self.events: list[tuple[float, int, str, float]] = []  # (t, channel, "expand"|"restore", k)

    def start(self, e0) -> None:
        """Initialisation: k = 1, ρ0 = l|e0| + ψ1, ρ∞ = ψ2."""
        self.events = []
        if not _ppf_start(np.asarray(e0, float).reshape(self.n), self.packed, self.rho0, self.k, self.locked_until):
            raise ParamError(f"rho0 = l|e0| + psi1 must exceed rho_inf = psi2 = {self.psi2:g}")

    def rho(self, t: float, k=None) -> tuple[np.ndarray, np.ndarray]:
        """(ρ, ρ̇) at t with the current (or given) k (k held: ρ̇ has no jump terms)."""
        k = self.k if k is None else np.broadcast_to(np.asarray(k, float), (self.n,)).copy()
        rho, rho_dot = np.empty(self.n), np.empty(self.n)
        _ppf_rho(float(t), self.packed, self.rho0, k, rho, rho_dot)
        return rho, rho_dot

    def inside(self, t: float, e, k=None) -> np.ndarray:
        rho, _ = self.rho(t, k)
        return (-self.L * rho < e) & (e < self.U * rho)

    def factor(self, e: float, e_dot: float) -> float:
        """One Step-3 expansion factor (> 1 for e ≠ 0)."""
        return _ppf_factor(float(e), float(e_dot), self.packed)

    def update(self, t: float, e, e_dot) -> np.ndarray:
        """Algorithm 1 Steps 1–5 at time t; returns per channel +1 (expanded), −1 (restored) or 0."""
        e = np.asarray(e, float).reshape(self.n)
        event = np.zeros(self.n)
        bad = _ppf_update(float(t), e, np.asarray(e_dot, float).reshape(self.n), self.packed, self.rho0, self.k,
                          self.locked_until, event)
        if bad >= 0:
            raise ArithmeticError(f"PPF expansion could not cover e = {e[bad]:g} at t = {t:g}")
        self.events += _events(t, event, self.k)
        return event

    def transform(self, t: float, e) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(ε, T_d diagonal, T_d⁻¹ T_c, x, violated) of eq 15–18 with x clamped into (−L, U)."""
        e = np.asarray(e, float).reshape(self.n)
        eps, Td, TcTd, x, violated, rho, rho_dot = (np.empty(self.n) for _ in range(7))
        _ppf_transform(float(t), e, self.packed, self.rho0, self.k, eps, Td, TcTd, x, violated, rho, rho_dot)
        return eps, Td, TcTd, x, violated.astype(bool)


def _events(t: float, event: np.ndarray, k: np.ndarray) -> list:
    return [(t, i, "expand" if ev > 0 else "restore", float(k[i])) for i, ev in enumerate(event) if ev != 0.0]


# ---- nonlinear disturbance observer (eq 26) -----------------------------------------------------------------
class NDO:
    """ẑ̇ = known + d̂, d̂̇ = R² (−h1 tanh(ẑ − z) − h2 tanh(d̂ / R)) (vector, element-wise; R, h1, h2 may be
    vectors: the laws run the outer and inner observers as one 6-vector)."""

    def __init__(self, R, h1, h2):
        self.R, self.h1, self.h2 = (np.asarray(v, dtype=float) for v in (R, h1, h2))
        self._R2h1, self._R2h2 = self.R ** 2 * self.h1, self.R ** 2 * self.h2
        self.z_hat = None
        self.d_hat = None

    def reset(self, z0) -> None:
        self.z_hat = np.array(z0, dtype=float).reshape(-1)
        self.d_hat = np.zeros_like(self.z_hat)
        self._packed = [np.ascontiguousarray(np.broadcast_to(v, self.z_hat.shape), dtype=float)
                        for v in (self.R, self._R2h1, self._R2h2)]

    def advance(self, dt: float, z0, z1, known0, known1, substeps: int = 4) -> None:
        """Integrate over dt with z and the known part interpolated linearly from (z0, known0) to
        (z1, known1); explicit Euler sub-steps."""
        n = self.z_hat.size
        z0, z1, known0, known1 = (np.broadcast_to(np.asarray(v, float), (n,)).copy() for v in (z0, z1, known0, known1))
        _ndo_advance(float(dt), z0, z1, known0, known1, self.z_hat, self.d_hat, *self._packed, int(substeps))


# ---- the laws -----------------------------------------------------------------------------------------------
# A law's parameters, packed (P_*), and its memory per case (M_*: the previous sample, the NDO estimates, the
# PPF's ρ0, k and lock, the DSC filter state ω_d); _law_step reads and updates them.
P_C1, P_C2, P_ETA = 0, 3, 6
P_TAU, P_K, P_DMAX, P_CROSS, P_SIGMA, P_GUARD, P_SUB, P_TS, P_USE_PPF, P_USE_NDO, P_SMC = range(9, 20)
P_R, P_R2H1, P_R2H2, P_PP = 20, 26, 32, 38
NPAR = P_PP + NPP
M_FIRST, M_TP, M_ZP, M_KP, M_ZH, M_DH, M_RHO0, M_K, M_LOCK, M_WD = 0, 1, 2, 8, 14, 20, 26, 29, 32, 35
NMEM = 38
#: _law_step's return codes besides 0 (ok); 10 + i: channel i's PPF expansion could not cover its error
BAD_RHO0, BAD_SINGULAR = 1, 2
BAD_EXPANSION = 10
# rows of the telemetry array, in _HypersonicLaw.TELEMETRY's order
(T_ERR, T_EPS, T_UPPER, T_LOWER, T_K, T_VIOL, T_EVENT, T_NDO_S, T_NDO_F, T_WD, T_S2, T_U, T_SAT) = range(13)


# the scratch of one _law_step (one allocation per call): g_s and g_f (3 × 3 each), then slots of three
# values, one per vector (z and known, six values each, take two slots)
(_V_FF, _V_TH, _V_OM, _V_THD, _V_THDD, _V_Z, _V_Z_, _V_KN, _V_KN_, _V_E, _V_S1, _V_TD, _V_TCTD, _V_EDOT, _V_X,
 _V_RHO, _V_RHOD, _V_RHS, _V_OM1, _V_ODD, _V_SIG, _V_S2, _V_V, _V_W, _V_TDS1, _V_IN, _V_U) = range(27)
_NSCRATCH = 18 + 3 * 27


@jit.njit
def _slot(scratch, k, n=3):
    """Slot ``k`` of a _law_step scratch (``n = 6``: it and the next)."""
    return scratch[18 + 3 * k:18 + 3 * k + n]


@jit.njit
def _law_step(t, attitude, rates, V, H, deflection, th_d, th_d_dot, par, nom, mem, cmd, tel):
    """One sample of the cascade (nominal model → PPF → outer virtual law + filter → inner law → U), the
    memory ``mem`` (M_*) updated; the command into ``cmd`` (3,), the telemetry into ``tel`` (13, 3).
    Returns 0, :data:`BAD_RHO0`, :data:`BAD_SINGULAR` or :data:`BAD_EXPANSION` + channel.

    The vectors are written channel by channel into one scratch array (one allocation per call instead of
    one per vector expression): the same operations in the same order as the vector forms they replace."""
    K = par[P_K]
    first = mem[M_FIRST] != 0.0
    scratch = np.empty(_NSCRATCH)
    g_s, g_f = scratch[:9].reshape((3, 3)), scratch[9:18].reshape((3, 3))
    f_f = _slot(scratch, _V_FF)
    _nominal(attitude[0], attitude[1], V, H, rates[0], rates[1], rates[2], nom, g_s, f_f, g_f)
    theta, omega, thd, thd_dot = _slot(scratch, _V_TH), _slot(scratch, _V_OM), _slot(scratch, _V_THD), \
        _slot(scratch, _V_THDD)
    for i in range(3):
        f_f[i] = K * f_f[i]
        for j in range(3):
            g_f[i, j] = K * g_f[i, j]
        theta[i], omega[i], thd[i], thd_dot[i] = K * attitude[i], K * rates[i], K * th_d[i], K * th_d_dot[i]
    # (θ, ω) and the known parts (g_s ω, f_f + g_f δ)
    z, known = _slot(scratch, _V_Z, 6), _slot(scratch, _V_KN, 6)
    _matvec(g_s, omega, known[:3])
    _matvec(g_f, deflection, known[3:])
    for i in range(3):
        z[i], z[3 + i] = theta[i], omega[i]
        known[3 + i] = f_f[i] + known[3 + i]
    zh, dh = mem[M_ZH:M_ZH + 6], mem[M_DH:M_DH + 6]
    if par[P_USE_NDO] != 0.0:        # eq 26, 30–31: the outer (θ) and inner (ω) observers as one 6-vector
        if first:
            zh[:] = z
            dh[:] = 0.0
        else:
            _ndo_advance(t - mem[M_TP], mem[M_ZP:M_ZP + 6], z, mem[M_KP:M_KP + 6], known, zh, dh,
                         par[P_R:P_R + 6], par[P_R2H1:P_R2H1 + 6], par[P_R2H2:P_R2H2 + 6], int(par[P_SUB]))
    else:
        dh[:] = 0.0
    d_s, d_f = dh[:3], dh[3:]
    mem[M_TP] = t
    mem[M_ZP:M_ZP + 6] = z
    mem[M_KP:M_KP + 6] = known

    e = _slot(scratch, _V_E)
    for i in range(3):
        e[i] = theta[i] - thd[i]
        tel[T_ERR, i] = e[i] / K
    S1, Td, TcTd = _slot(scratch, _V_S1), _slot(scratch, _V_TD), _slot(scratch, _V_TCTD)
    Td[:] = 1.0
    TcTd[:] = 0.0
    tel[T_EVENT] = 0.0
    tel[T_VIOL] = 0.0
    rho0, k, lock = mem[M_RHO0:M_RHO0 + 3], mem[M_K:M_K + 3], mem[M_LOCK:M_LOCK + 3]
    if par[P_USE_PPF] != 0.0:        # eq 13–18, Algorithm 1
        pp = par[P_PP:P_PP + NPP]
        if first and not _ppf_start(e, pp, rho0, k, lock):
            return BAD_RHO0
        e_dot = _slot(scratch, _V_EDOT)
        for i in range(3):
            e_dot[i] = known[i] + d_s[i] - thd_dot[i]
        bad = _ppf_update(t, e, e_dot, pp, rho0, k, lock, tel[T_EVENT])
        if bad >= 0:
            return BAD_EXPANSION + bad
        x, rho, rho_dot = _slot(scratch, _V_X), _slot(scratch, _V_RHO), _slot(scratch, _V_RHOD)
        _ppf_transform(t, e, pp, rho0, k, S1, Td, TcTd, x, tel[T_VIOL], rho, rho_dot)
        for i in range(3):
            tel[T_UPPER, i] = pp[PP_U] * rho[i] / K
            tel[T_LOWER, i] = -pp[PP_L] * rho[i] / K
            tel[T_K, i] = k[i]
    else:                            # DSC-NDO: S1 = e, T_d = I, T_c = 0
        S1[:] = e
        tel[T_UPPER] = np.nan
        tel[T_LOWER] = np.nan
        tel[T_K] = 1.0
    tel[T_EPS] = S1

    c1, c2 = par[P_C1:P_C1 + 3], par[P_C2:P_C2 + 3]
    rhs, omega1 = _slot(scratch, _V_RHS), _slot(scratch, _V_OM1)
    for i in range(3):
        rhs[i] = thd_dot[i] - d_s[i] - TcTd[i] - c1[i] * S1[i]
    if not _solve3(g_s, rhs, omega1):                                            # eq 33
        return BAD_SINGULAR
    omega_d = mem[M_WD:M_WD + 3]
    if first:
        omega_d[:] = omega1                                                      # ω_d(0) = ω1(0)
    tau = par[P_TAU]
    omega_d_dot, sigma = _slot(scratch, _V_ODD), _slot(scratch, _V_SIG)
    S2, v = _slot(scratch, _V_S2), _slot(scratch, _V_V)
    for i in range(3):
        omega_d_dot[i] = (omega1[i] - omega_d[i]) / tau                          # eq 34
        sigma[i] = omega_d[i] - omega1[i]                                        # eq 35
        S2[i] = omega[i] - omega_d[i]
        v[i] = -f_f[i] + omega_d_dot[i] - c2[i] * S2[i]
    w = _slot(scratch, _V_W)
    if par[P_CROSS] != 0.0:
        TdS1 = _slot(scratch, _V_TDS1)
        for i in range(3):
            TdS1[i] = Td[i] * S1[i]
        _matvec(g_s, TdS1, w, True)
        for i in range(3):
            v[i] -= w[i]                                                         # −(T_d g_s)ᵀ S1
    if par[P_SMC] != 0.0:            # PPSMC: −η sign(s), s = S2
        eta = par[P_ETA:P_ETA + 3]
        for i in range(3):
            v[i] -= eta[i] * (1.0 if S2[i] > 0.0 else (-1.0 if S2[i] < 0.0 else S2[i] * 0.0))
    else:                            # −Δ̂_f and the guarded σ-term S2 (S1ᵀ T_d g_s σ)/(‖S2‖² + guard)
        inner = _slot(scratch, _V_IN)
        inner[:] = d_f
        if par[P_SIGMA] != 0.0:
            _matvec(g_s, sigma, w)
            s = S1[0] * (Td[0] * w[0]) + S1[1] * (Td[1] * w[1]) + S1[2] * (Td[2] * w[2])
            den = S2[0] * S2[0] + S2[1] * S2[1] + S2[2] * S2[2] + par[P_GUARD]
            for i in range(3):
                inner[i] += S2[i] * s / den
        for i in range(3):
            v[i] -= inner[i]
    u = _slot(scratch, _V_U)
    if not _solve3(g_f, v, u):                                                   # eq 39
        return BAD_SINGULAR
    for i in range(3):
        tel[T_NDO_S, i] = d_s[i] / K
        tel[T_NDO_F, i] = d_f[i] / K
        tel[T_WD, i] = omega_d[i] / K
        tel[T_S2, i] = S2[i] / K
        tel[T_U, i] = u[i]
    # the exact zero-order-hold step of the filter to the next sample
    a = math.exp(-par[P_TS] / tau)
    for i in range(3):
        omega_d[i] = omega1[i] + (omega_d[i] - omega1[i]) * a
    lim = par[P_DMAX]
    for i in range(3):
        tel[T_SAT, i] = 1.0 if u[i] > lim else (-1.0 if u[i] < -lim else 0.0)
        cmd[i] = lim if u[i] > lim else (-lim if u[i] < -lim else u[i])
    mem[M_FIRST] = 0.0
    return 0


@jit.njit
def _law_steps(t, attitude, rates, V, H, deflection, th_d, th_d_dot, par, nom, mem, running, cmd, tel, codes):
    """:func:`_law_step` for each running case of a batch (row i of every (N, ...) argument: the same call,
    on the same numbers, as a single run's); a stopped case's command and telemetry are NaN, its memory kept."""
    for i in range(attitude.shape[0]):
        if running[i]:
            codes[i] = _law_step(t, attitude[i], rates[i], V[i], H[i], deflection[i], th_d, th_d_dot, par[i],
                                 nom[i], mem[i], cmd[i], tel[i])
        else:
            codes[i] = 0
            cmd[i] = np.nan
            tel[i] = np.nan


# ---- the laws' parameters ------------------------------------------------------------------------------
_COMMON = {
    "c1": Param("vec3", (2.0, 2.0, 2.0), "C1, outer-loop gain [1/s] (Table 2)", low=0.0, strict_low=True),
    "c2": Param("vec3", (1.0, 1.0, 1.0), "C2, inner-loop gain [1/s] (Table 2)", low=0.0, strict_low=True),
    "tau": Param("float", 0.005, "DSC first-order filter time constant τ [s] (Table 2)", low=0.0, strict_low=True),
    "units": Param("str", "rad", "units of the loop quantities and of Tables 2-3: 'rad' or 'deg'",
                   choices=("rad", "deg")),
    "alpha_scale": Param("float", 0.0, "nominal model: polynomial α argument per rad (57.2958 physical, 5 the "
                         "authors' platform; 0: the airframe's, from the state)", low=0.0),
    "transfer": Param("str", "airframe", "nominal model's transfer terms: 'site', 'eq1', 'none' or 'airframe' "
                      "(the airframe's, from the state)", choices=aero.TRANSFER_MODES + ("airframe",)),
    "delta_max": Param("float", aero.DELTA_MAX, "surface deflection limit [rad] (20°)", low=0.0, strict_low=True),
    "cross_term": Param("bool", True, "include the −(T_d g_s)ᵀ S1 cross term of eq 39"),
}
_NDO = {
    "r_s": Param("float", 60.0, "outer NDO R_s (Table 2)", low=0.0, strict_low=True),
    "h_s1": Param("float", 1.0, "outer NDO h_s1 (Table 2)", low=0.0, strict_low=True),
    "h_s2": Param("float", 0.8, "outer NDO h_s2 (Table 2)", low=0.0),
    "r_f": Param("float", 60.0, "inner NDO R_f (Table 2)", low=0.0, strict_low=True),
    "h_f1": Param("float", 1.0, "inner NDO h_f1 (Table 2)", low=0.0, strict_low=True),
    "h_f2": Param("float", 0.8, "inner NDO h_f2 (Table 2)", low=0.0),
    "ndo_substeps": Param("int", 4, "Euler sub-steps of the NDOs per sample", low=1),
}
_PPF = {
    "ppf_L": Param("float", 1.0, "L, lower overshoot coefficient (Table 3)", low=0.0, strict_low=True, high=1.0),
    "ppf_U": Param("float", 1.0, "U, upper overshoot coefficient (Table 3)", low=0.0, strict_low=True, high=1.0),
    "lam": Param("float", 0.1, "λ, PPF decay rate [1/s] (Table 3)", low=0.0),
    "l": Param("float", 1.1, "l: ρ0 = l|e0| + ψ1, and tanh(|e|/l) in the expansion (Table 3)", low=0.0,
               strict_low=True),
    "psi1": Param("float", 1.0, "ψ1 [units] (Table 3)", low=0.0, strict_low=True),
    "psi2": Param("float", 0.8, "ψ2 = ρ∞ [units] (Table 3)", low=0.0, strict_low=True),
}
_SCALING = {
    "lock_time": Param("float", 2.0, "T, lock time of an expansion [s] (Table 3)", low=0.0),
    "h": Param("float", 6.0, "sensitivity h of the expansion (Table 3)", low=0.0, strict_low=True),
    "theta": Param("float", math.pi / 2, "ϑ, error-trend angle [rad] (Table 3: π/2, tan ϑ = ∞)", low=0.0),
}
_SIGMA = {
    "sigma_term": Param("bool", True, "include the σ-term S1ᵀ(T_d g_s σ) S2/‖S2‖² of eq 39"),
    "s2_guard": Param("float", 1e-4, "guard added to ‖S2‖² in the σ-term [units²/s²]", low=0.0, strict_low=True),
}


class _HypersonicLaw(DeclaredParams):
    """Shared cascade: nominal model → (PPF) → outer virtual law + filter → inner law → U (:func:`_law_step`).

    The parameters are packed for the kernel at :meth:`reset` (the runner resets a law before each run)."""

    VEHICLE = "winged_cone"
    SAMPLED = True
    CASE_AXIS = True   # a batch's cases: one call of _law_steps per period (see stack)
    USE_PPF = True
    SCALING = False
    USE_NDO = True
    INNER = "dsc"
    TELEMETRY = {"theta_error": 3, "epsilon": 3, "ppf_upper": 3, "ppf_lower": 3, "ppf_k": 3, "ppf_violation": 3,
                 "scaling_event": 3, "ndo_outer": 3, "ndo_inner": 3, "omega_d": 3, "S2": 3, "u_demand": 3,
                 "sat_range": 3}
    telemetry_columns = packed_columns(TELEMETRY)  # of telemetry_packed: the rows of _law_step's telemetry

    def __init__(self, reference=None, sample_time: float | None = None, **params):
        self._init_params(params)
        self.reference = reference if reference is not None else AttitudeCommand()
        if sample_time is None or not sample_time > 0:
            raise ParamError(f"{type(self).__name__} needs the control period (sample_time > 0)")
        self.sample_time = float(sample_time)
        self.model = None
        self.telemetry: dict[str, np.ndarray] = {}
        self.reset()

    @property
    def K(self) -> float:
        """The loop quantities' unit: 1 (rad) or π/180 … per radian (``units = "deg"``: degrees)."""
        return aero.DEG if self.units == "deg" else 1.0

    def nominal_model(self, airframe: aero.AeroConfig | None) -> NominalModel:
        """The law's :class:`NominalModel`: its own alpha_scale/transfer, else the airframe's."""
        air = airframe if airframe is not None else aero.PHYSICAL
        scale = self.alpha_scale if self.alpha_scale > 0 else air.alpha_scale
        transfer = self.transfer if self.transfer != "airframe" else air.transfer
        m = self.model
        if m is None or m.alpha_scale != scale or m.transfer != transfer:
            m = self.model = NominalModel(scale, transfer, air.x_cg)
        return m

    def _packed_params(self) -> np.ndarray:
        """The parameters in :func:`_law_step`'s layout (P_*)."""
        par = np.zeros(NPAR)
        par[P_C1:P_C1 + 3], par[P_C2:P_C2 + 3] = self.c1, self.c2
        par[P_ETA:P_ETA + 3] = getattr(self, "eta", 0.0)
        par[P_TAU], par[P_K], par[P_DMAX], par[P_TS] = self.tau, self.K, self.delta_max, self.sample_time
        par[P_CROSS], par[P_SIGMA] = float(self.cross_term), float(getattr(self, "sigma_term", False))
        par[P_GUARD] = getattr(self, "s2_guard", 0.0)
        par[P_USE_PPF], par[P_USE_NDO], par[P_SMC] = float(self.USE_PPF), float(self.USE_NDO), float(self.INNER == "smc")
        if self.USE_NDO:
            ndo = NDO([self.r_s] * 3 + [self.r_f] * 3, [self.h_s1] * 3 + [self.h_f1] * 3,
                      [self.h_s2] * 3 + [self.h_f2] * 3)
            par[P_SUB] = self.ndo_substeps
            par[P_R:P_R + 6], par[P_R2H1:P_R2H1 + 6], par[P_R2H2:P_R2H2 + 6] = ndo.R, ndo._R2h1, ndo._R2h2
        if self.USE_PPF:
            extra = dict(lock_time=self.lock_time, h=self.h, theta=self.theta) if self.SCALING else {}
            par[P_PP:P_PP + NPP] = PrescribedPerformance(self.ppf_L, self.ppf_U, self.lam, self.l, self.psi1,
                                                         self.psi2, scaling=self.SCALING, **extra).packed
        return par

    def reset(self) -> None:
        self.telemetry, self.telemetry_packed = {}, None
        self._par = self._packed_params()
        self._mem = np.zeros(NMEM)
        self._mem[M_FIRST] = 1.0

    def compute(self, t: float, state: HypersonicState) -> np.ndarray:
        th_d, th_d_dot = self.reference.attitude(t)
        cmd, tel = np.empty(3), np.empty((13, 3))
        vec = np.ascontiguousarray
        code = _law_step(float(t), vec(state.attitude, float), vec(state.rates, float), float(state.V),
                         float(state.H), vec(state.deflection, float), vec(th_d, float), vec(th_d_dot, float),
                         self._par, self.nominal_model(state.airframe).packed, self._mem, cmd, tel)
        if code:
            raise self._error(code, t, tel)
        self.telemetry, self.telemetry_packed = dict(zip(self.TELEMETRY, tel)), tel.reshape(-1)
        return cmd

    def _error(self, code: int, t: float, tel: np.ndarray) -> Exception:
        """The exception of :func:`_law_step`'s return ``code`` (``tel``: that sample's telemetry)."""
        if code == BAD_RHO0:
            return ParamError(f"rho0 = l|e0| + psi1 must exceed rho_inf = psi2 = {self.psi2:g}")
        if code == BAD_SINGULAR:
            return np.linalg.LinAlgError("Singular matrix")
        e = tel[T_ERR, code - BAD_EXPANSION] * self.K
        return ArithmeticError(f"PPF expansion could not cover e = {e:g} at t = {t:g}")

    @classmethod
    def stack(cls, laws: list) -> "LawCases | None":
        """The laws of a batch's cases (instances of this class, just reset, following one reference) as one
        :class:`LawCases`, or None when they cannot share one evaluation."""
        if not laws or any(type(law) is not cls for law in laws) or not same_reference(laws):
            return None
        return LawCases(laws)


class LawCases:
    """The winged-cone laws of N cases evaluated together: each case's packed parameters and memory are
    row i of (N, ...) arrays, and one call of :func:`_law_steps` per sample runs every case's
    :func:`_law_step` (bit-identical to the case alone).  The batch's lane keeps :attr:`running` (the cases
    still running) up to date; a case whose law fails appears in :attr:`failed` (case → exception) and the
    others go on."""

    def __init__(self, laws: list):
        self.laws = list(laws)
        first = self.laws[0]
        self.reference, self.TELEMETRY, self.telemetry_columns = first.reference, first.TELEMETRY, first.telemetry_columns
        self.telemetry_packed = None
        self._par = np.array([law._par for law in self.laws])
        self._mem = np.array([law._mem for law in self.laws])
        self.running = np.ones(len(self.laws), dtype=np.bool_)
        self.failed: dict[int, Exception] = {}
        self.telemetry: dict[str, np.ndarray] = {}
        self._airframes, self._nom = None, None

    def _nominal(self, airframes) -> np.ndarray:
        """(N, 7): each case's nominal model (its law's own configuration, else its airframe's)."""
        if airframes is not self._airframes:
            self._nom = np.array([law.nominal_model(a).packed for law, a in zip(self.laws, airframes)])
            self._airframes = airframes
        return self._nom

    def compute(self, t: float, state: HypersonicState) -> np.ndarray:
        """(N, 3) commands from a batch's state: (N, 3) attitude, rates and deflection, (N,) V and H, the
        cases' airframes as a list."""
        th_d, th_d_dot = self.reference.attitude(t)
        n = len(self.laws)
        cmd, tel, codes = np.empty((n, 3)), np.empty((n, 13, 3)), np.zeros(n, dtype=np.int64)
        vec = np.ascontiguousarray
        _law_steps(float(t), vec(state.attitude, float), vec(state.rates, float), vec(state.V, float),
                   vec(state.H, float), vec(state.deflection, float), vec(th_d, float), vec(th_d_dot, float),
                   self._par, self._nominal(state.airframe), self._mem, self.running, cmd, tel, codes)
        self.failed = {int(i): self.laws[i]._error(int(codes[i]), t, tel[i]) for i in np.flatnonzero(codes)}
        self.telemetry = dict(zip(self.TELEMETRY, tel.transpose(1, 0, 2)))
        self.telemetry_packed = tel.reshape(n, -1)
        return cmd


class IPPDSC_NDO(_HypersonicLaw):
    """IPPDSC-NDO: prescribed-performance DSC with the adaptive scaling of Algorithm 1 and both NDOs
    (paper 004, eq 13–18, 26, 30–39, Algorithm 1 with Step 3 reconstructed)."""

    SCALING = True
    PARAMS = {**_COMMON, **_NDO, **_PPF, **_SCALING, **_SIGMA}


class PPDSC_NDO(_HypersonicLaw):
    """PPDSC-NDO: the same law with a fixed PPF (k ≡ 1, no adaptive scaling) (paper 004, Fig. 7)."""

    PARAMS = {**_COMMON, **_NDO, **_PPF, **_SIGMA}


class DSC_NDO(_HypersonicLaw):
    """DSC-NDO: dynamic surface control with both NDOs, no prescribed performance (S1 = e)."""

    USE_PPF = False
    PARAMS = {**_COMMON, **_NDO, **_SIGMA}


class PPSMC(_HypersonicLaw):
    """PPSMC (reconstruction): the fixed PPF outer law without NDO, sliding-mode inner loop
    U = g_f⁻¹(−f_f + ω̇_d − C2 s − (T_d g_s)ᵀ S1 − η sign(s)), s = ω − ω_d."""

    USE_NDO = False
    INNER = "smc"
    PARAMS = {**_COMMON, **_PPF,
              "eta": Param("vec3", (0.5, 0.5, 0.5), "switching gain η [units/s²]", low=0.0)}


# ---- eq 51: the NDO test ------------------------------------------------------------------------------------
@dataclass
class NdoTestResult:
    """Samples of the eq 51 test (Fig. 4): z, z_d, d, d̂, u at ``t``."""

    t: np.ndarray
    z: np.ndarray
    z_d: np.ndarray
    d: np.ndarray
    d_hat: np.ndarray
    u: np.ndarray

    @property
    def estimation_error(self) -> np.ndarray:
        return self.d_hat - self.d


def ndo_test(duration: float = 20.0, dt: float = 1e-3, Q: float = 60.0, h1: float = 1.0, h2: float = 0.8,
             z0: float = 0.0, substeps: int = 4) -> NdoTestResult:
    """Eq 51: ż = f(z) + g u + d, f = z² + z + 2 sin z + 1, g = 10, z_d = sin t,
    u = g⁻¹(−10 (z − z_d) − f − d̂ + ż_d), d = 0.1 (sin 0.5t + sin t + sin 1.5t + sin 2t), NDO eq 26 with
    Q = 60, h1 = 1, h2 = 0.8.  The plant is integrated exactly enough (RK4 at dt/substeps with u held),
    the NDO by :class:`NDO` at the sample period dt (the same discretisation the laws use)."""
    n = int(round(duration / dt))
    f = lambda z: z * z + z + 2.0 * math.sin(z) + 1.0  # noqa: E731
    g = 10.0
    dist = lambda t: 0.1 * aero.disturbance_wave(t)     # noqa: E731
    obs = NDO(Q, h1, h2)
    obs.reset([z0])
    z = z0
    out = np.zeros((n + 1, 6))
    prev = None
    for k in range(n + 1):
        t = k * dt
        if prev is not None:
            obs.advance(dt, np.array([prev[0]]), np.array([z]), np.array([prev[1]]),
                        np.array([f(z) + g * prev[2]]), substeps)
        d_hat = float(obs.d_hat[0])
        u = (-10.0 * (z - math.sin(t)) - f(z) - d_hat + math.cos(t)) / g
        out[k] = (t, z, math.sin(t), dist(t), d_hat, u)
        prev = (z, f(z) + g * u, u)
        if k == n:
            break
        h = dt / substeps
        for j in range(substeps):   # RK4 of the plant with u held
            s = t + j * h
            k1 = f(z) + g * u + dist(s)
            k2 = f(z + 0.5 * h * k1) + g * u + dist(s + 0.5 * h)
            k3 = f(z + 0.5 * h * k2) + g * u + dist(s + 0.5 * h)
            k4 = f(z + h * k3) + g * u + dist(s + h)
            z += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    return NdoTestResult(out[:, 0], out[:, 1], out[:, 2], out[:, 3], out[:, 4], out[:, 5])
