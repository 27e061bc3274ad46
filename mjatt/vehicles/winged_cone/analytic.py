"""Independent reference for the winged cone: the 6-DOF equations in flight-path variables, scipy-integrated
(no MuJoCo), with **its own aerodynamics**: the paper's polynomials as coefficient tables
(:mod:`mjatt.vehicles.winged_cone.aero_data`, a transcription separate from the MuJoCo side's
:mod:`~mjatt.vehicles.winged_cone.aero`, which this model never imports) evaluated by one generic
polynomial routine (:func:`polynomial`), its own atmosphere, Table 1 constants and force composition
(:func:`wind_axes_wrench`).  A transcription or composition error on either side, or a changed Table 1
constant, therefore shows up in the cross-check.

State y = (V, γ, χ, α, β, μ, p, q, r, x_N, y_E, H, δe, δa, δr): flat, non-rotating Earth, g(H) down,
no thrust (as eq 1).  With the aerodynamic force written in wind axes (−D, Y, −L) (exactly: the body
force is C_bw (−D, Y, −L)) and the wind axes' attitude R_z(χ) R_y(γ) R_x(μ), Newton's law in the wind
frame gives its angular velocity (p_w, q_w, r_w) and::

    V̇ = (−D − m g sin γ) / m
    q_w = (L − m g cos γ cos μ) / (m V),   r_w = (Y + m g cos γ sin μ) / (m V)
    γ̇ = q_w cos μ − r_w sin μ,            χ̇ = (q_w sin μ + r_w cos μ) / cos γ
    α̇ = q − tan β (p cos α + r sin α) − q_w / cos β
    β̇ = p sin α − r cos α + r_w
    μ̇ = (p cos α + r sin α + sin β q_w) / cos β + χ̇ sin γ
    J' ω̇ = M_cg − ω × J' ω     (FRD; J' = s_J J under the uncertainty's inertia factor)
    ẋ_N = V cos γ cos χ,  ẏ_E = V cos γ sin χ,  Ḣ = V sin γ
    τ_a δ̇ = δ_cmd − δ

(α̇, β̇ from ω_body = C_bw ω_wind + α̇ ŷ_b − β̇ ẑ_stability; these are eq 1 of the paper with its force
terms written out, and the μ̇ equation equals eq 1's.)  M_cg is the moment about the centre of mass
with the transfer computed by hand (r × F for ``"site"``, F = C_bw (−D, Y, −L) with
C_bw = R_y(−α) R_z(β) as active rotations) — MuJoCo gets it from mj_applyFT at the site.

The plant's uncertainty (an object with ``factors(t)`` → dict or None, as the MuJoCo side's case supplies
it) is applied by this module's own rule: forces C = f (C₀ + f_control ΔC), moments
C = f C₀ + f_control ΔC (C₀ at zero deflection, ΔC = C − C₀), ρ and J scaled, an external moment added.

``flight_mode = "frozen"``: V̇ = γ̇ = χ̇ = 0 and q_w = r_w = 0 (the flight path held): the attitude
equations reduce to θ̇ = g_s ω (eq 6) and Euler's equations.

The run mirrors the sampled loop of :mod:`mjatt.runner`: at each ``times[k]`` the controller sees a
:class:`controllers.hypersonic.HypersonicState`, its command is clipped like the adapter's ``limit``
(±δ_max and δ ± rate_limit · τ_a) when ``saturation``, and held with the disturbance row until
``times[k + 1]``; each segment is integrated with DOP853.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mjatt.analytic import hold_step
from mjatt.vehicles.winged_cone import aero_data as P
from mjatt.vehicles.winged_cone.state import HypersonicState

__all__ = ["HypersonicAnalyticResult", "hypersonic_rhs", "simulate_hypersonic", "quat_from_flight", "polynomial",
           "coefficients", "wind_axes_wrench", "density", "speed_of_sound", "gravity", "AnalyticWrench"]

INERTIA = (P.JX, P.JY, P.JZ)
DEG_PER_RAD = 180.0 / math.pi
TRANSFERS = ("site", "eq1", "none")


# ---- atmosphere and gravity (spec: paper 004's flight condition, the source platform's atmosphere) -------
def density(H: float) -> float:
    return P.RHO0 * math.exp(-H / P.H_SCALE)


def speed_of_sound(H: float) -> float:
    return P.SOUND_K * math.sqrt(P.T_20KM + P.LAPSE * (H - 20000.0))


def gravity(H: float) -> float:
    return P.G0 * (P.R_E / (P.R_E + H)) ** 2


# ---- the polynomials as data ----------------------------------------------------------------------------
def _powers(x: float, n: int = 8) -> list:
    out = [1.0]
    for _ in range(n - 1):
        out.append(out[-1] * x)
    return out


def _sum_terms(terms, pa, pm, px) -> float:
    return sum(c * pa[i] * pm[j] * px[k] for c, i, j, k in terms)


def polynomial(terms, A: float, M: float, X: float = 0.0) -> float:
    """Σ c · A^i · M^j · X^k over the table ``terms`` ((c, i, j, k), …) — the one evaluation routine."""
    return _sum_terms(terms, _powers(A), _powers(M), _powers(X))


_ZERO = _powers(0.0)


def coefficients(A: float, M: float, beta: float, le: float, re: float, rud: float, p_hat: float, q_hat: float,
                 r_hat: float) -> dict:
    """{CL, CD, CY, Cl, Cm, Cn} from :data:`aero_data.COMPOSITION`: A = the α argument [deg], deflections
    LE = δe, RE = δa, RUD = δr [deg], β [rad], rates non-dimensional (powers computed once per call)."""
    pa, pm = _powers(A), _powers(M)
    inputs = {None: _ZERO, "LE": _powers(le), "RE": _powers(re), "RUD": _powers(rud)}
    mult = {None: 1.0, "beta": beta, "p_hat": p_hat, "q_hat": q_hat, "r_hat": r_hat}
    return {name: sum(sign * _sum_terms(P.TERMS[poly], pa, pm, inputs[x]) * mult[m] for sign, poly, x, m in parts)
            for name, parts in P.COMPOSITION.items()}


@dataclass(frozen=True)
class AnalyticWrench:
    """Wind-axes forces L, D, Y [N], body (FRD) force and moments about the CoM [N m], q̄ [Pa], Mach."""

    L: float
    D: float
    Y: float
    force_body: np.ndarray
    moment_cg: np.ndarray
    qbar: float
    mach: float


def _rot(axis: int, angle: float) -> np.ndarray:
    """Active rotation by ``angle`` about body axis ``axis`` (0 x, 1 y, 2 z)."""
    c, s = math.cos(angle), math.sin(angle)
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    R = np.eye(3)
    R[i, i], R[i, j], R[j, i], R[j, j] = c, -s, s, c
    return R


def wind_to_body(alpha: float, beta: float) -> np.ndarray:
    """C_bw = R_y(−α) R_z(β): the wind x axis (the airspeed) lands on (cos α cos β, sin β, sin α cos β)."""
    return _rot(1, -alpha) @ _rot(2, beta)


def wind_axes_wrench(alpha, beta, V, H, pqr, deflection, *, alpha_scale: float, transfer: str, x_cg: float,
                     factors: dict | None = None) -> AnalyticWrench:
    """The aerodynamic wrench at (α, β [rad], V [m/s], H [m], (p, q, r) [rad/s], (δe, δa, δr) [rad])."""
    rho = density(H) * (factors["rho"] if factors else 1.0)
    qbar = 0.5 * rho * V * V
    mach = V / speed_of_sound(H)
    p, q, r = pqr
    A = alpha_scale * alpha
    rates = (p * P.B_REF / (2.0 * V), q * P.C_REF / (2.0 * V), r * P.B_REF / (2.0 * V))
    le, re, rud = (DEG_PER_RAD * d for d in deflection)
    c = coefficients(A, mach, beta, le, re, rud, *rates)
    if factors:
        z = coefficients(A, mach, beta, 0.0, 0.0, 0.0, *rates)
        fc = factors["control"]
        c = {k: (factors[k] * (z[k] + fc * (c[k] - z[k])) if k in ("CL", "CD", "CY")
                 else factors[k] * z[k] + fc * (c[k] - z[k])) for k in c}
    qs = qbar * P.S_REF
    L, D, Y = c["CL"] * qs, c["CD"] * qs, c["CY"] * qs
    force = wind_to_body(alpha, beta) @ np.array([-D, Y, -L])
    moment = np.array([c["Cl"] * qs * P.B_REF, c["Cm"] * qs * P.C_REF, c["Cn"] * qs * P.B_REF])
    if transfer == "site":      # the force acts x_cg ahead of the CoM
        moment = moment + np.cross([x_cg, 0.0, 0.0], force)
    elif transfer == "eq1":     # eq 1's terms: m + x_cg (D sin α + L cos α), n − x_cg Y
        moment = moment + np.array([0.0, x_cg * (D * math.sin(alpha) + L * math.cos(alpha)), -x_cg * Y])
    elif transfer != "none":
        raise ValueError(f"transfer = {transfer!r}: expected one of {', '.join(TRANSFERS)}")
    if factors:
        moment = moment + np.asarray(factors["moment"], float)
    return AnalyticWrench(L, D, Y, force, moment, qbar, mach)


def quat_from_flight(alpha, beta, mu, gamma, chi) -> np.ndarray:
    """MuJoCo's quaternion (w-first, FLU body → world z up) for the flight-path attitude, without MuJoCo:
    R_nb = R_z(χ) R_y(γ) R_x(μ) C_bwᵀ (FRD → NED), conjugated by diag(1, −1, −1) on both sides."""
    T = np.diag([1.0, -1.0, -1.0])
    R = T @ (_rot(2, chi) @ _rot(1, gamma) @ _rot(0, mu) @ wind_to_body(alpha, beta).T) @ T
    tr = R[0, 0] + R[1, 1] + R[2, 2]
    if tr > 0:
        s = 2.0 * math.sqrt(1.0 + tr)
        q = [0.25 * s, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s]
    else:
        i = int(np.argmax(np.diag(R)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * math.sqrt(1.0 + R[i, i] - R[j, j] - R[k, k])
        q = [0.0] * 4
        q[0] = (R[k, j] - R[j, k]) / s
        q[1 + i] = 0.25 * s
        q[1 + j] = (R[j, i] + R[i, j]) / s
        q[1 + k] = (R[k, i] + R[i, k]) / s
    q = np.array(q)
    return q if q[0] >= 0 else -q


@dataclass
class HypersonicAnalyticResult:
    """Samples at the control instants (N + 1 rows)."""

    times: np.ndarray
    attitude: np.ndarray    # (α, β, μ) [rad]
    rates: np.ndarray       # (q, r, p) [rad/s]
    flight: np.ndarray      # (V, γ, χ, H)
    pos: np.ndarray         # (x_N, y_E, H) [m]
    deflection: np.ndarray  # actual (δe, δa, δr) [rad]
    command: np.ndarray     # held command after the clips [rad]
    nfev: int = 0


def hypersonic_rhs(*, alpha_scale: float = DEG_PER_RAD, transfer: str = "site", x_cg: float = P.X_CG,
                   uncertainty=None, flight_mode: str = "free", mass: float = P.MASS, inertia=INERTIA, tau_a=0.02):
    """f(t, y, cmd, moment) for the 15-state model; ``moment`` = external (l, m, n) [N m], FRD."""
    if flight_mode not in ("free", "frozen"):
        raise ValueError(f"flight_mode = {flight_mode!r}: expected 'free' or 'frozen'")
    if transfer not in TRANSFERS:
        raise ValueError(f"transfer = {transfer!r}: expected one of {', '.join(TRANSFERS)}")
    frozen = flight_mode == "frozen"
    Jx0, Jy0, Jz0 = (float(v) for v in inertia)
    inv_tau = 1.0 / np.broadcast_to(np.asarray(tau_a, float), (3,))

    def f(t, y, cmd, moment):
        V, gam, chi, al, be, mu, p, q, r = y[:9]
        H = y[11]
        defl = y[12:15]
        fac = None if uncertainty is None else uncertainty.factors(t)
        w = wind_axes_wrench(al, be, V, H, (p, q, r), defl, alpha_scale=alpha_scale, transfer=transfer, x_cg=x_cg,
                             factors=fac)
        sJ = 1.0 if fac is None else fac["J"]
        Jx, Jy, Jz = sJ * Jx0, sJ * Jy0, sJ * Jz0
        ml, mm, mn = w.moment_cg[0] + moment[0], w.moment_cg[1] + moment[1], w.moment_cg[2] + moment[2]
        sa, ca, sb, cb = math.sin(al), math.cos(al), math.sin(be), math.cos(be)
        sg, cg, sm, cm = math.sin(gam), math.cos(gam), math.sin(mu), math.cos(mu)
        if frozen:
            V_dot = gam_dot = chi_dot = qw = rw = 0.0
        else:   # eq 1's force equations: wind-axes force (−D, Y, −L) plus gravity g(H) down
            g = gravity(H)
            V_dot = (-w.D - mass * g * sg) / mass
            qw = (w.L - mass * g * cg * cm) / (mass * V)
            rw = (w.Y + mass * g * cg * sm) / (mass * V)
            gam_dot = qw * cm - rw * sm
            chi_dot = (qw * sm + rw * cm) / cg
        pc = p * ca + r * sa
        al_dot = q - math.tan(be) * pc - qw / cb
        be_dot = p * sa - r * ca + rw
        mu_dot = (pc + sb * qw) / cb + chi_dot * sg
        p_dot = ((Jy - Jz) * q * r + ml) / Jx
        q_dot = ((Jz - Jx) * p * r + mm) / Jy
        r_dot = ((Jx - Jy) * p * q + mn) / Jz
        out = np.empty(15)
        out[:9] = (V_dot, gam_dot, chi_dot, al_dot, be_dot, mu_dot, p_dot, q_dot, r_dot)
        out[9:12] = (V * cg * math.cos(chi), V * cg * math.sin(chi), V * sg)
        out[12:15] = (cmd - defl) * inv_tau
        return out

    return f


def simulate_hypersonic(controller, times, *, attitude=(0.14, 0.0, 0.0), rates=(0.0, 0.0, 0.0),
                        speed: float = P.V_TRIM, altitude: float = P.H_TRIM, gamma: float = 0.0, chi: float = 0.0,
                        deflection=(0.0, 0.0, 0.0), alpha_scale: float = DEG_PER_RAD, transfer: str = "site",
                        x_cg: float = P.X_CG, airframe=None, uncertainty=None, flight_mode: str = "free",
                        mass: float = P.MASS, inertia=INERTIA, tau_a=0.02,
                        rate_limit: float = P.RATE_LIMIT, delta_max: float = math.radians(P.DELTA_MAX_DEG),
                        saturation: bool = True, moment_disturbance=None, rtol: float = 1e-11,
                        atol: float = 1e-12) -> HypersonicAnalyticResult:
    """Integrate the flight-path 6-DOF with ``controller`` sampled at ``times`` (zero-order hold).

    ``rates`` are (q, r, p) (the paper's order, as the scenario's [initial]); ``moment_disturbance``
    (N + 1, 3) body moments (l, m, n) [N m], row k held over [times[k], times[k+1]).  ``alpha_scale``,
    ``transfer``, ``x_cg`` configure this model's aerodynamics; ``airframe`` is what the controller's state
    carries as its airframe configuration (the law's nominal model; None: the law's default); mass and
    inertia default to Table 1.
    """
    times = np.asarray(times, float)
    n = len(times) - 1
    if n < 1 or np.any(np.diff(times) <= 0):
        raise ValueError("times must be increasing with at least 2 entries")
    rhs = hypersonic_rhs(alpha_scale=alpha_scale, transfer=transfer, x_cg=x_cg, uncertainty=uncertainty,
                         flight_mode=flight_mode, mass=mass, inertia=inertia, tau_a=tau_a)
    if hasattr(controller, "reset"):
        controller.reset()
    dist = np.zeros((n + 1, 3)) if moment_disturbance is None else np.asarray(moment_disturbance, float)
    q0, r0, p0 = rates
    y = np.array([speed, gamma, chi, attitude[0], attitude[1], attitude[2], p0, q0, r0, 0.0, 0.0, altitude,
                  *deflection], dtype=float)
    win = rate_limit * np.broadcast_to(np.asarray(tau_a, float), (3,))
    out = np.zeros((n + 1, 15))
    cmd_log = np.zeros((n + 1, 3))
    nfev = 0
    for k in range(n + 1):
        out[k] = y
        V, gam, ch, al, be, mu, p, q, r = y[:9]
        st = HypersonicState(times[k], np.array([al, be, mu]), np.array([q, r, p]), V, gam, ch, y[11],
                             y[12:15].copy(), quat_from_flight(al, be, mu, gam, ch), airframe)
        cmd = np.asarray(controller.compute(times[k], st), float)
        if saturation:
            cmd = np.clip(np.clip(cmd, y[12:15] - win, y[12:15] + win), -delta_max, delta_max)
        cmd_log[k] = cmd
        if k == n:
            break
        y, used = hold_step(rhs, times[k], times[k + 1], y, (cmd, dist[k]), rtol, atol)
        nfev += used
    return HypersonicAnalyticResult(times, out[:, 3:6], out[:, [7, 8, 6]], out[:, [0, 1, 2, 11]], out[:, 9:12],
                                    out[:, 12:15], cmd_log, nfev)
