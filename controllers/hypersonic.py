"""Attitude laws for the winged-cone hypersonic vehicle of paper 004: IPPDSC-NDO (the paper's improved
prescribed-performance dynamic surface control with adaptive scaling and nonlinear disturbance
observers) and the comparison laws DSC-NDO, PPSMC and PPDSC-NDO.

Pure numpy; never imports mujoco.  ``compute(t, state)`` takes a :class:`HypersonicState` and returns
the commanded surface deflections U = (δe, δa, δr) [rad] (left elevon, right elevon, rudder), clipped
to ±20° (|δ| ≤ 20°, ``sat_range`` telemetry).  The reference is an :class:`AttitudeCommand`.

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

from mjatt.controllers.base import DeclaredParams, Param, ParamError
from mjatt import winged_cone_aero as aero
from mjatt.hypersonic import HypersonicState

__all__ = ["HypersonicState", "AttitudeCommand", "NominalModel", "PrescribedPerformance", "NDO",
           "IPPDSC_NDO", "PPDSC_NDO", "DSC_NDO", "PPSMC", "ndo_test", "NdoTestResult", "g_s_matrix"]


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

    def attitude(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(θ_d, θ̇_d) at ``t``: two (3,) arrays [rad], [rad/s]."""
        tau = min(max((t - self.t_start) / self.t_ramp, 0.0), 1.0)
        s = tau ** 3 * (10.0 - 15.0 * tau + 6.0 * tau * tau)
        ds = 30.0 * tau * tau * (1.0 - tau) ** 2 / self.t_ramp if 0.0 < tau < 1.0 else 0.0
        da = self.alpha_end - self.alpha_start
        return (np.array([self.alpha_start + da * s, self.beta, self.mu]), np.array([da * ds, 0.0, 0.0]))

    __call__ = attitude

    def sample(self, times) -> dict[str, np.ndarray]:
        """{"attitude": (N, 3), "attitude_rate": (N, 3)} (logged as ref_attitude, ref_attitude_rate)."""
        rows = [self.attitude(float(t)) for t in np.asarray(times, float)]
        return {"attitude": np.array([r[0] for r in rows]).reshape(-1, 3),
                "attitude_rate": np.array([r[1] for r in rows]).reshape(-1, 3)}


# ---- the nominal model -------------------------------------------------------------------------------------
def g_s_matrix(alpha: float, beta: float) -> np.ndarray:
    """Eq 6: θ̇ = g_s ω (+ Δ_s), ω = (q, r, p)."""
    sa, ca, tb, sb = math.sin(alpha), math.cos(alpha), math.tan(beta), 1.0 / math.cos(beta)
    return np.array([[1.0, -sa * tb, -ca * tb],
                     [0.0, -ca, sa],
                     [0.0, sa * sb, ca * sb]])


class NominalModel:
    """f_f (eq 8), g_f = J⁻¹ g_fδ (eq 10–11, per radian of deflection) and g_s (eq 6) at a state."""

    def __init__(self, alpha_scale: float = aero.PHYSICAL_ALPHA_SCALE, transfer: str = "site",
                 x_cg: float = aero.X_CG, inertia=aero.INERTIA_FRD):
        if transfer not in aero.TRANSFER_MODES:
            raise ParamError(f"transfer = {transfer!r} is not allowed: expected one of "
                             + ", ".join(repr(t) for t in aero.TRANSFER_MODES))
        self.alpha_scale, self.transfer, self.x_cg = float(alpha_scale), transfer, float(x_cg)
        self.Jx, self.Jy, self.Jz = (float(v) for v in inertia)
        self._pitch = 0.0 if transfer == "none" else 1.0   # sign of the pitch transfer term
        self._yaw = {"site": 1.0, "eq1": -1.0, "none": 0.0}[transfer]

    def evaluate(self, alpha: float, beta: float, V: float, H: float, rates) -> tuple:
        """(g_s, f_f, g_f) at (α, β, V, H, ω = (q, r, p))."""
        q, r, p = float(rates[0]), float(rates[1]), float(rates[2])
        M = aero.mach(V, H)
        qs = aero.dynamic_pressure(V, H) * aero.AREA
        A = self.alpha_scale * alpha
        c = aero.coefficient_parts(A, M)
        sa, ca = math.sin(alpha), math.cos(alpha)
        half_v = 0.5 / V
        x, b, cbar = self.x_cg, aero.SPAN, aero.CHORD
        Jx, Jy, Jz = self.Jx, self.Jy, self.Jz
        f_q = (Jz - Jx) / Jy * p * r + (qs * cbar * (c["Cma"] + c["Cmq"] * q * cbar * half_v)
                                        + self._pitch * x * qs * (c["CDa"] * sa + c["CLa"] * ca)) / Jy
        f_r = (Jx - Jy) / Jz * p * q + (qs * b * (c["Cnb"] * beta + c["Cnp"] * p * b * half_v
                                                  + c["Cnr"] * r * b * half_v)
                                        + self._yaw * x * qs * c["CYb"] * beta) / Jz
        f_p = (Jy - Jz) / Jx * q * r + qs * b * (c["Clb"] * beta + c["Clp"] * p * b * half_v
                                                 + c["Clr"] * r * b * half_v) / Jx
        jac = aero.control_jacobian(A, M)
        g_q = cbar * jac["Cm"] + self._pitch * x * (jac["CD"] * sa + jac["CL"] * ca)
        g_r = b * jac["Cn"] + self._yaw * x * jac["CY"]
        g_p = b * jac["Cl"]
        g_f = (qs * aero.DEG) * np.array([g_q / Jy, g_r / Jz, g_p / Jx])
        return g_s_matrix(alpha, beta), np.array([f_q, f_r, f_p]), g_f


# ---- prescribed performance with adaptive scaling (Algorithm 1) -------------------------------------------
class PrescribedPerformance:
    """Eq 13–18 per channel, with the adaptive scaling of Algorithm 1 (``scaling``) as reconstructed in
    the module docstring.  ``update`` runs Steps 1–5 at a sample; ``transform`` gives ε, T_d, T_c."""

    CLAMP = 1e-6

    def __init__(self, L=1.0, U=1.0, lam=0.1, l=1.1, psi1=1.0, psi2=0.8, lock_time=2.0, h=6.0,
                 theta=math.pi / 2, scaling=True, n=3):
        self.L, self.U, self.lam, self.l = float(L), float(U), float(lam), float(l)
        self.psi1, self.psi2, self.lock_time, self.h = float(psi1), float(psi2), float(lock_time), float(h)
        self.tan_theta = math.tan(theta)
        self.scaling, self.n = bool(scaling), n
        self.rho0 = np.full(n, np.nan)
        self.k = np.ones(n)
        self.locked_until = np.full(n, -np.inf)
        self.events: list[tuple[float, int, str, float]] = []  # (t, channel, "expand"|"restore", k)

    def start(self, e0) -> None:
        """Initialisation: k = 1, ρ0 = l|e0| + ψ1, ρ∞ = ψ2."""
        self.rho0 = self.l * np.abs(np.asarray(e0, float)) + self.psi1
        if np.any(self.rho0 <= self.psi2):
            raise ParamError(f"rho0 = l|e0| + psi1 must exceed rho_inf = psi2 = {self.psi2:g}")
        self.k = np.ones(self.n)
        self.locked_until = np.full(self.n, -np.inf)
        self.events = []

    def rho(self, t: float, k=None) -> tuple[np.ndarray, np.ndarray]:
        """(ρ, ρ̇) at t with the current (or given) k (k held: ρ̇ has no jump terms)."""
        k = self.k if k is None else k
        decay = (self.rho0 - self.psi2) * math.exp(-self.lam * t)
        return k * decay + self.psi2, -self.lam * k * decay

    def inside(self, t: float, e, k=None) -> np.ndarray:
        rho, _ = self.rho(t, k)
        return (-self.L * rho < e) & (e < self.U * rho)

    def factor(self, e: float, e_dot: float) -> float:
        """One Step-3 expansion factor (> 1 for e ≠ 0)."""
        g = math.tanh(abs(e) / self.l)
        base = 1.0 + g if abs(e_dot) <= self.tan_theta else 1.0 + abs(e_dot) * g
        return base ** self.h

    def update(self, t: float, e, e_dot) -> np.ndarray:
        """Algorithm 1 Steps 1–5 at time t; returns per channel +1 (expanded), −1 (restored) or 0."""
        e = np.asarray(e, float)
        event = np.zeros(self.n)
        ok = self.inside(t, e)
        for i in range(self.n):
            locked = t < self.locked_until[i]
            if ok[i]:
                if not locked and self.k[i] != 1.0:      # Step 2, F1 = F2 = 0: restore …
                    rho1 = (self.rho0[i] - self.psi2) * math.exp(-self.lam * t) + self.psi2
                    if -self.L * rho1 < e[i] < self.U * rho1:   # … when the normal PPF covers the error
                        self.k[i] = 1.0
                        event[i] = -1.0
                        self.events.append((t, i, "restore", 1.0))
                continue
            if not self.scaling:
                continue
            decay = (self.rho0[i] - self.psi2) * math.exp(-self.lam * t)
            k = self.k[i]
            f = self.factor(e[i], e_dot[i])
            for _ in range(100_000):                      # Step 3 ↔ Step 4 until no violation
                k *= f
                rho = k * decay + self.psi2
                if -self.L * rho < e[i] < self.U * rho:
                    break
            else:  # pragma: no cover - needs |e| ≫ ρ with decay ~ 0 (the transient term has died out)
                raise ArithmeticError(f"PPF expansion could not cover e = {e[i]:g} at t = {t:g}")
            self.k[i] = k
            self.locked_until[i] = t + self.lock_time     # Step 5: lock for T (restarted)
            event[i] = 1.0
            self.events.append((t, i, "expand", k))
        return event

    def transform(self, t: float, e) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(ε, T_d diagonal, T_d⁻¹ T_c, x, violated) of eq 15–18 with x clamped into (−L, U)."""
        e = np.asarray(e, float)
        rho, rho_dot = self.rho(t)
        x = e / rho
        L, U = self.L, self.U
        violated = (x <= -L) | (x >= U)
        x = np.clip(x, -L * (1.0 - self.CLAMP), U * (1.0 - self.CLAMP))
        eps = 0.5 * np.log((L * U + U * x) / (L * U - L * x))
        Td = (1.0 / (x + L) - 1.0 / (x - U)) / (2.0 * rho)
        Tc_over_Td = -e * rho_dot / rho                   # T_d⁻¹ T_c
        return eps, Td, Tc_over_Td, x, violated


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
        self.z_hat = np.array(z0, dtype=float)
        self.d_hat = np.zeros_like(self.z_hat)

    def advance(self, dt: float, z0, z1, known0, known1, substeps: int = 4) -> None:
        """Integrate over dt with z and the known part interpolated linearly from (z0, known0) to
        (z1, known1); explicit Euler sub-steps."""
        h = dt / substeps
        zh, dh = self.z_hat, self.d_hat
        dz_step, dk_step = (z1 - z0) / substeps, (known1 - known0) * (h / substeps)
        z, kh = z0, known0 * h
        inv_R, a1, a2 = 1.0 / self.R, self._R2h1 * h, self._R2h2 * h
        for _ in range(substeps):
            zh, dh = zh + kh + h * dh, dh - a1 * np.tanh(zh - z) - a2 * np.tanh(dh * inv_R)
            z = z + dz_step
            kh = kh + dk_step
        self.z_hat, self.d_hat = zh, dh


# ---- the laws -----------------------------------------------------------------------------------------------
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
    """Shared cascade: nominal model → (PPF) → outer virtual law + filter → inner law → U."""

    VEHICLE = "winged_cone"
    SAMPLED = True
    USE_PPF = True
    SCALING = False
    USE_NDO = True
    INNER = "dsc"
    TELEMETRY = {"theta_error": 3, "epsilon": 3, "ppf_upper": 3, "ppf_lower": 3, "ppf_k": 3, "ppf_violation": 3,
                 "scaling_event": 3, "ndo_outer": 3, "ndo_inner": 3, "omega_d": 3, "S2": 3, "u_demand": 3,
                 "sat_range": 3}

    def __init__(self, reference=None, sample_time: float | None = None, **params):
        self._init_params(params)
        self.reference = reference if reference is not None else AttitudeCommand()
        if sample_time is None or not sample_time > 0:
            raise ParamError(f"{type(self).__name__} needs the control period (sample_time > 0)")
        self.sample_time = float(sample_time)
        self.K = aero.DEG if self.units == "deg" else 1.0
        self.model = None
        self.telemetry: dict[str, np.ndarray] = {}
        self.reset()

    def nominal_model(self, airframe: aero.AeroConfig | None) -> NominalModel:
        """The law's :class:`NominalModel`: its own alpha_scale/transfer, else the airframe's."""
        air = airframe if airframe is not None else aero.PHYSICAL
        scale = self.alpha_scale if self.alpha_scale > 0 else air.alpha_scale
        transfer = self.transfer if self.transfer != "airframe" else air.transfer
        m = self.model
        if m is None or m.alpha_scale != scale or m.transfer != transfer:
            m = self.model = NominalModel(scale, transfer, air.x_cg)
        return m

    def _make_ppf(self) -> PrescribedPerformance | None:
        if not self.USE_PPF:
            return None
        extra = dict(lock_time=self.lock_time, h=self.h, theta=self.theta) if self.SCALING else {}
        return PrescribedPerformance(self.ppf_L, self.ppf_U, self.lam, self.l, self.psi1, self.psi2,
                                     scaling=self.SCALING, **extra)

    def reset(self) -> None:
        self.telemetry = {}
        self.ppf = self._make_ppf()
        self.ndo = NDO([self.r_s] * 3 + [self.r_f] * 3, [self.h_s1] * 3 + [self.h_f1] * 3,
                       [self.h_s2] * 3 + [self.h_f2] * 3) if self.USE_NDO else None
        self._prev = None
        self._omega_d = None

    def compute(self, t: float, state: HypersonicState) -> np.ndarray:
        K = self.K
        alpha, beta = float(state.attitude[0]), float(state.attitude[1])
        g_s, f_f, g_f = self.nominal_model(state.airframe).evaluate(alpha, beta, state.V, state.H, state.rates)
        theta = K * np.asarray(state.attitude, float)
        omega = K * np.asarray(state.rates, float)
        f_f, g_f = K * f_f, K * g_f
        th_d, th_d_dot = self.reference.attitude(t)
        th_d, th_d_dot = K * th_d, K * th_d_dot
        known_s = g_s @ omega
        known_f = f_f + g_f @ np.asarray(state.deflection, float)
        first = self._prev is None
        z = np.concatenate((theta, omega))
        known = np.concatenate((known_s, known_f))
        if self.USE_NDO:   # the outer (θ) and inner (ω) observers as one 6-vector
            if first:
                self.ndo.reset(z)
            else:
                tp, zp, kp = self._prev
                self.ndo.advance(t - tp, zp, z, kp, known, self.ndo_substeps)
            d_s, d_f = self.ndo.d_hat[:3], self.ndo.d_hat[3:]
        else:
            d_s = d_f = np.zeros(3)
        self._prev = (t, z, known)

        e = theta - th_d
        event = np.zeros(3)
        if self.ppf is not None:
            if first:
                self.ppf.start(e)
            e_dot = known_s + d_s - th_d_dot
            event = self.ppf.update(t, e, e_dot)
            S1, Td, TcTd, _x, violated = self.ppf.transform(t, e)
            rho, _ = self.ppf.rho(t)
        else:
            S1, Td, TcTd, violated = e, np.ones(3), np.zeros(3), np.zeros(3, bool)
            rho = np.full(3, np.nan)

        omega1 = np.linalg.solve(g_s, th_d_dot - d_s - TcTd - self.c1 * S1)          # eq 33
        if self._omega_d is None:
            self._omega_d = omega1.copy()                                           # ω_d(0) = ω1(0)
        omega_d = self._omega_d
        omega_d_dot = (omega1 - omega_d) / self.tau                                 # eq 34
        sigma = omega_d - omega1                                                    # eq 35
        S2 = omega - omega_d
        v = -f_f + omega_d_dot - self.c2 * S2
        if self.cross_term:
            v -= g_s.T @ (Td * S1)                                                  # −(T_d g_s)ᵀ S1
        v -= self._inner(S1, S2, Td, g_s, sigma, d_f)
        u = np.linalg.solve(g_f, v)                                                 # eq 39
        # exact ZOH step of the filter to the next sample
        a = math.exp(-self.sample_time / self.tau)
        self._omega_d = omega1 + (omega_d - omega1) * a
        lim = self.delta_max
        sat = np.where(u > lim, 1.0, np.where(u < -lim, -1.0, 0.0))
        cmd = np.clip(u, -lim, lim)
        self.telemetry = {
            "theta_error": e / K, "epsilon": S1, "ppf_upper": self.ppf_U * rho / K if self.ppf else rho,
            "ppf_lower": -self.ppf_L * rho / K if self.ppf else rho,
            "ppf_k": self.ppf.k.copy() if self.ppf else np.ones(3), "ppf_violation": violated.astype(float),
            "scaling_event": event, "ndo_outer": d_s / K, "ndo_inner": d_f / K, "omega_d": omega_d / K,
            "S2": S2 / K, "u_demand": u, "sat_range": sat,
        }
        return cmd

    def _inner(self, S1, S2, Td, g_s, sigma, d_f) -> np.ndarray:
        """The law-specific inner terms (subtracted from v)."""
        out = d_f.copy()
        if self.sigma_term:
            out += S2 * (S1 @ (Td * (g_s @ sigma))) / (S2 @ S2 + self.s2_guard)
        return out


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

    def _inner(self, S1, S2, Td, g_s, sigma, d_f) -> np.ndarray:
        return self.eta * np.sign(S2)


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
