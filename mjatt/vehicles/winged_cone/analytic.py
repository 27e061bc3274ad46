"""Independent reference for the winged cone: the 6-DOF equations in flight-path variables, scipy-integrated
(no MuJoCo), with the same aerodynamics (:func:`mjatt.vehicles.winged_cone.aero.aero_wrench`).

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
with the transfer computed by hand (r × F for ``"site"``) — MuJoCo gets it from mj_applyFT at the site.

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
from mjatt.vehicles.winged_cone.state import HypersonicState
from mjatt.vehicles.winged_cone import aero

__all__ = ["HypersonicAnalyticResult", "hypersonic_rhs", "simulate_hypersonic", "quat_from_flight"]


def quat_from_flight(alpha, beta, mu, gamma, chi) -> np.ndarray:
    """MuJoCo's quaternion (w-first, FLU body → world) for the flight-path attitude, without MuJoCo."""
    T = aero.T_FLU
    R = T @ aero.attitude_from_flight(alpha, beta, mu, gamma, chi) @ T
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


def hypersonic_rhs(config: aero.AeroConfig, uncertainty: aero.Uncertainty, *, flight_mode: str = "free",
                   mass: float = aero.MASS, inertia=aero.INERTIA_FRD, tau_a=0.02):
    """f(t, y, cmd, moment) for the 15-state model; ``moment`` = external (l, m, n) [N m], FRD."""
    if flight_mode not in ("free", "frozen"):
        raise ValueError(f"flight_mode = {flight_mode!r}: expected 'free' or 'frozen'")
    frozen = flight_mode == "frozen"
    Jx0, Jy0, Jz0 = (float(v) for v in inertia)
    inv_tau = 1.0 / np.broadcast_to(np.asarray(tau_a, float), (3,))

    def f(t, y, cmd, moment):
        V, gam, chi, al, be, mu, p, q, r = y[:9]
        H = y[11]
        defl = y[12:15]
        fac = uncertainty.factors(t)
        w = aero.aero_wrench(al, be, V, H, (p, q, r), defl, config, fac)
        sJ = 1.0 if fac is None else fac["J"]
        Jx, Jy, Jz = sJ * Jx0, sJ * Jy0, sJ * Jz0
        ml, mm, mn = w.moment_cg[0] + moment[0], w.moment_cg[1] + moment[1], w.moment_cg[2] + moment[2]
        sa, ca, sb, cb = math.sin(al), math.cos(al), math.sin(be), math.cos(be)
        sg, cg, sm, cm = math.sin(gam), math.cos(gam), math.sin(mu), math.cos(mu)
        if frozen:
            V_dot = gam_dot = chi_dot = qw = rw = 0.0
        else:
            g = aero.gravity(H)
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
                        speed: float = aero.V0, altitude: float = aero.H0, gamma: float = 0.0, chi: float = 0.0,
                        deflection=(0.0, 0.0, 0.0), config: aero.AeroConfig = aero.PHYSICAL,
                        uncertainty: aero.Uncertainty = aero.NO_UNCERTAINTY, flight_mode: str = "free",
                        mass: float = aero.MASS, inertia=aero.INERTIA_FRD, tau_a=0.02,
                        rate_limit: float = aero.RATE_LIMIT, delta_max: float = aero.DELTA_MAX,
                        saturation: bool = True, moment_disturbance=None, rtol: float = 1e-11,
                        atol: float = 1e-12) -> HypersonicAnalyticResult:
    """Integrate the flight-path 6-DOF with ``controller`` sampled at ``times`` (zero-order hold).

    ``rates`` are (q, r, p) (the paper's order, as the scenario's [initial]); ``moment_disturbance``
    (N + 1, 3) body moments (l, m, n) [N m], row k held over [times[k], times[k+1]).
    """
    times = np.asarray(times, float)
    n = len(times) - 1
    if n < 1 or np.any(np.diff(times) <= 0):
        raise ValueError("times must be increasing with at least 2 entries")
    rhs = hypersonic_rhs(config, uncertainty, flight_mode=flight_mode, mass=mass, inertia=inertia, tau_a=tau_a)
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
                             y[12:15].copy(), quat_from_flight(al, be, mu, gam, ch), config)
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
