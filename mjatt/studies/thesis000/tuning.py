"""Frequency-domain PD / PD^β design of the thesis (paper 000, Chakrabarti 2019, slides "Linear
Controller", "PD Controller", "PD^β Controller"; eq 13–20).

numpy / scipy only: importing this module loads no simulator.

Plant and specifications
------------------------
Per axis the design plant is the quaternion-output, wheel-lagged double integrator::

    G_i(s) = 1 / (2 J_i s² (τ_w s + 1)),      J = diag(50, 75, 100) kg m²,  τ_w = 0.1 s

(our reading of the thesis's plant, the one that reproduces its gains; ``1/(J s²)`` doubles the loop gain and without the lag the isodamping
condition has no solution).  The thesis's three frequency-domain specifications are::

    Arg[G(jω_gc) G_c(jω_gc)] + π < φ_m                       (eq 13, φ_m an *upper* limit)
    |G(jω_gc) G_c(jω_gc)| = 1                                 (eq 14)
    d Arg[G(jω) G_c(jω)] / dω |_(ω = ω_gc) = 0                (eq 15, isodamping)

with ω_gc = 1 rad/s, φ_m = 80°, and the controllers::

    G_c(s)  = K_p (1 + K_d s)                                 (eq 17, PD)
    G_cf(s) = K_p (1 + K_d s^β)                               (eq 19, PD^β)

The laws run in the time domain use K_P = K_p and K_D = K_p K_d, the product (eq 18, 20;
:mod:`controllers.pd`).

What reproduces and what does not
---------------------------------
* **PD, eq 13–14.**  Eq 14 fixes K_p for any K_d (``K_p = 1 / (|G| √(1 + (K_d ω_gc)²))``), so the
  feasible set is a one-parameter curve in K_d, bounded above by eq 13 (``K_d ω_gc < tan A``,
  ``A = φ_m − π − ∠G(jω_gc)``; here ``tan A = 13.33``) and below by closed-loop stability
  (``K_d > τ_w``).  Control effort falls monotonically along that curve as K_d grows
  (:func:`pd_control_effort`), so the thesis's stated problem has its optimum on the phase bound:
  ``K_d = tan(A)/ω_gc``, phase margin exactly φ_m, K_p = 7.517 / 11.275 / 15.033.  **That is not
  the thesis's design.**  The thesis's gains have K_d = K_D/K_P = 5.964 / 7.122 / 4.546, phase
  margins 74.8° / 76.3° / 71.9° (eq 13 inactive, 3.7–8.1° of slack), i.e. a point strictly inside the
  feasible curve that eq 13–14 do not single out.  Taking the thesis's K_d as given, eq 14 gives
  K_p = 16.619 / 20.962 / 43.186 (thesis 16.6086 / 20.9914 / 43.3096, within 0.29 %): that checks
  the plant reading |G(jω_gc)|, it does not derive K_d.  :func:`design_satellite` does both
  (``kd="thesis"``, the default, or ``kd="optimal"``).
* **PD^β, eq 15 with the PD's K_p, K_d kept.**  β from the exact isodamping condition comes out
  0.7440 / 0.8119 / 0.6627 (thesis 0.7439 / 0.8120 / 0.6632).  β depends on K_d only, not on K_p.
  The printed "tan B" forms of the thesis's PD^β constraints assume Arg G_cf = A (eq 13 active);
  they do not hold at the thesis's gains and give β ≈ 0.86 / 0.87 / 0.85 instead.

All gains are for the design loop ``G · G_c``.  Linearised, eq 18 (``T = 2 K_P q_e + K_D ω_e``, with
``ω = 2 q̇``) applies ``2 G_c`` to the same plant, so the loop it actually closes has twice the
design gain; :func:`design_pd` reports that loop's crossover and phase margin as ``eq18_*``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy import linalg
from scipy.optimize import brentq

__all__ = [
    "THESIS_BETA",
    "THESIS_J",
    "THESIS_KP",
    "THESIS_K_D",
    "THESIS_PHASE_MARGIN_DEG",
    "THESIS_TAU_W",
    "THESIS_W_GC",
    "AxisPlant",
    "design_pd",
    "design_pdbeta",
    "design_satellite",
    "format_design",
    "isodamping_slope",
    "loop_margins",
    "pd_control_effort",
    "pd_response",
    "pdbeta_response",
    "satellite_axis_plant",
]

#: Thesis Table 1: bus inertia diag [kg m²] and reaction-wheel time constant [s].
THESIS_J = (50.0, 75.0, 100.0)
THESIS_TAU_W = 0.1
#: Thesis specifications (slide "PD Controller", ref [39]).
THESIS_W_GC = 1.0
THESIS_PHASE_MARGIN_DEG = 80.0
#: Thesis PD gains (slide "Simulation Results / PD Controller"); the same as controllers.pd.
THESIS_KP = (16.6086, 20.9914, 43.3096)
#: K_D = K_p K_d [N m s/rad].
THESIS_K_D = (99.0545, 149.493, 196.867)
#: Thesis PD^β orders (slide "Simulation Results / PD^β Controller").
THESIS_BETA = (0.7439, 0.8120, 0.6632)

_AXES = ("x", "y", "z")


# --------------------------------------------------------------------------------------------
# argument checks


def _positive(name: str, value) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a positive number, got {value!r}") from None
    if not math.isfinite(v) or v <= 0.0:
        raise ValueError(f"{name} must be a positive finite number, got {value!r}")
    return v


def _nonnegative(name: str, value) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a non-negative number, got {value!r}") from None
    if not math.isfinite(v) or v < 0.0:
        raise ValueError(f"{name} must be a non-negative finite number, got {value!r}")
    return v


def _phase_margin(value) -> float:
    v = _positive("phase_margin_deg", value)
    if v >= 180.0:
        raise ValueError(f"phase_margin_deg must lie in (0, 180) degrees, got {value!r}")
    return v


# --------------------------------------------------------------------------------------------
# plant and controllers


@dataclass(frozen=True)
class AxisPlant:
    """One satellite axis, ``G(s) = 1 / (2 J s² (τ_w s + 1))`` (quaternion output, wheel lag).

    Call it with a complex ``s`` (scalar or array) for ``G(s)``; ``num`` / ``den`` are the
    polynomial coefficients, highest power first (``numpy.polyval`` order).
    """

    J: float
    tau_w: float

    @property
    def num(self) -> tuple[float, ...]:
        return (1.0,)

    @property
    def den(self) -> tuple[float, ...]:
        if self.tau_w == 0.0:
            return (2.0 * self.J, 0.0, 0.0)
        return (2.0 * self.J * self.tau_w, 2.0 * self.J, 0.0, 0.0)

    def __call__(self, s):
        return np.polyval(self.num, s) / np.polyval(self.den, s)

    def magnitude(self, w):
        """``|G(jω)| = 1 / (2 J ω² √(1 + τ_w² ω²))``."""
        w = np.asarray(w, dtype=float)
        return 1.0 / (2.0 * self.J * w**2 * np.sqrt(1.0 + (self.tau_w * w) ** 2))

    def phase(self, w):
        """Unwrapped ``∠G(jω) = −π − atan(τ_w ω)`` [rad]."""
        return -np.pi - np.arctan(self.tau_w * np.asarray(w, dtype=float))

    def phase_slope(self, w):
        """``d∠G(jω)/dω = Re[N'(jω)/N(jω) − D'(jω)/D(jω)]`` [rad s/rad] (= −τ_w/(1 + τ_w²ω²))."""
        s = 1j * np.asarray(w, dtype=float)
        n, d = np.poly1d(self.num), np.poly1d(self.den)
        return np.real(n.deriv()(s) / n(s) - d.deriv()(s) / d(s))


def satellite_axis_plant(J_i: float, tau_w: float = THESIS_TAU_W) -> AxisPlant:
    """Design plant of one satellite axis.

    Parameters
    ----------
    J_i : float
        Principal inertia of the axis [kg m²], > 0.
    tau_w : float, optional
        Reaction-wheel time constant [s], >= 0 (0 drops the lag).

    Returns
    -------
    AxisPlant
        Callable ``G(s) = 1 / (2 J_i s² (τ_w s + 1))`` with ``num``, ``den``, ``magnitude(ω)``,
        ``phase(ω)`` (unwrapped) and ``phase_slope(ω)``.

    Raises
    ------
    ValueError
        If ``J_i`` is not positive or ``tau_w`` is negative.

    Notes
    -----
    Linearised at rest, eq 11 gives ``J_i ω̇_i = T_c,i``, ``q̇_i = ω_i / 2`` and the wheel lag
    ``T_c = T / (τ_w s + 1)`` (eq 10), hence ``q_i / T_i = 1 / (2 J_i s² (τ_w s + 1))``.
    """
    return AxisPlant(_positive("J_i", J_i), _nonnegative("tau_w", tau_w))


def pd_response(kp: float, kd: float, w):
    """Frequency response of the PD of eq 17, ``G_c(jω) = K_p (1 + K_d jω)``."""
    return kp * (1.0 + 1j * kd * np.asarray(w, dtype=float))


def pdbeta_response(kp: float, kd: float, beta: float, w):
    """Frequency response of the PD^β of eq 19, ``G_cf(jω) = K_p (1 + K_d (jω)^β)``.

    ``(jω)^β = ω^β e^(jβπ/2)`` for ω > 0 (principal branch).
    """
    w = np.asarray(w, dtype=float)
    return kp * (1.0 + kd * w**beta * np.exp(0.5j * np.pi * beta))


# --------------------------------------------------------------------------------------------
# numerical margins of an open loop


def loop_margins(L, w_lo: float = 1e-3, w_hi: float = 1e3, points_per_decade: int = 400) -> dict:
    """Gain crossover and phase margin of an open loop, computed numerically from ``L(jω)``.

    Parameters
    ----------
    L : callable
        ``L(w) -> complex ndarray``, the open-loop frequency response at real ``w`` [rad/s].
    w_lo, w_hi : float, optional
        Search band [rad/s]; ``|L|`` must cross 1 inside it.
    points_per_decade : int, optional
        Density of the log grid used to bracket the crossover and to unwrap the phase.

    Returns
    -------
    dict
        ``w_gc`` (the lowest frequency with ``|L(jω)| = 1``, refined by ``brentq`` on
        ``log|L|``), ``phase_deg`` (unwrapped ``Arg L(jω_gc)``), ``phase_margin_deg``
        (``180 + phase_deg``) and ``crossings`` (how many times ``|L|`` crosses 1 in the band).

    Raises
    ------
    ValueError
        If ``|L|`` does not cross 1 inside ``[w_lo, w_hi]``.

    Notes
    -----
    The phase is ``numpy.unwrap`` of ``angle L`` along the grid, anchored at ``w_lo`` in
    ``(−3π/2, π/2]`` (right for loops of type 0, 1 and 2, such as these).
    """
    n = max(2, int(points_per_decade * math.log10(w_hi / w_lo)) + 1)
    grid = np.logspace(math.log10(w_lo), math.log10(w_hi), n)
    logmag = np.log(np.abs(L(grid)))
    idx = np.flatnonzero(np.sign(logmag[:-1]) != np.sign(logmag[1:]))
    if idx.size == 0:
        raise ValueError(f"|L(jω)| does not cross 1 between {w_lo:g} and {w_hi:g} rad/s")
    i = int(idx[0])
    w_c = brentq(lambda w: float(np.log(np.abs(L(np.array([w])))[0])), grid[i], grid[i + 1],
                 xtol=1e-14, rtol=1e-14)
    path = np.append(grid[: i + 1], w_c)
    ang = np.angle(L(path))
    if ang[0] > 0.5 * np.pi:
        ang[0] -= 2.0 * np.pi
    ph = np.unwrap(ang)
    ph += ang[0] - ph[0]
    phase = float(ph[-1])
    return {"w_gc": float(w_c), "phase_deg": math.degrees(phase),
            "phase_margin_deg": 180.0 + math.degrees(phase), "crossings": int(idx.size)}


# --------------------------------------------------------------------------------------------
# PD (eq 13, 14, 17)


def design_pd(J_i: float, tau_w: float = THESIS_TAU_W, w_gc: float = THESIS_W_GC,
              phase_margin_deg: float = THESIS_PHASE_MARGIN_DEG, *, kd: float | None = None) -> dict:
    """PD gains of eq 17 from the thesis's frequency-domain problem (slide "PD Controller").

    The thesis poses, per axis::

        minimise    ‖u(t)‖₂²
        subject to  K_d ω_gc − tan(A) < 0                                  (eq 13)
                    |G(jω_gc)| K_p √(1 + (K_d ω_gc)²) − 1 = 0              (eq 14)
        with        A = φ_m − π − ∠G(jω_gc)

    The exact conditions are used: eq 13 as ``π + ∠G(jω_gc) + atan(K_d ω_gc) < φ_m`` (the same as
    ``K_d ω_gc < tan A`` for 0 < A < π/2), eq 14 solved for K_p::

        K_p = 1 / (|G(jω_gc)| √(1 + (K_d ω_gc)²))

    **Which constraint is active.**  Eq 14 is an equality and always active, so K_p follows from
    K_d and the feasible set is the curve ``K_d ∈ (K_d,min, K_d,max)`` with
    ``K_d,max = tan(A)/ω_gc`` (eq 13) and ``K_d,min = tan(−π − ∠G(jω_gc))/ω_gc`` (= τ_w here: a
    positive phase margin; it is also the Routh condition of the closed loop).  On that curve
    ``|G_c(jω_gc)| = 1/|G(jω_gc)|`` is fixed and the lead angle ``θ = atan(K_d ω_gc)`` trades K_p
    (``∝ cos θ``) for K_D (``∝ sin θ``).  A larger θ slows the closed loop's attitude mode
    (≈ −K_p/K_D = −ω_gc cot θ) while keeping the rate damping, so less torque is spent:
    :func:`pd_control_effort` falls monotonically in K_d over the whole curve (also checked with
    eq 11 integrated from the thesis's initial state, with and without the 1 N m clip).  The
    minimiser is therefore the supremum ``K_d = K_d,max``: **eq 13 active**, phase margin = φ_m.
    (Eq 13 is strict, so this is the boundary point of the feasible set.)  That point is *not*
    the thesis's design — see the module docstring; pass the thesis's K_d as ``kd`` to evaluate
    its design instead.

    Parameters
    ----------
    J_i : float
        Axis inertia [kg m²], > 0.
    tau_w : float, optional
        Wheel time constant [s], >= 0.
    w_gc : float, optional
        Required gain-crossover frequency ω_gc [rad/s], > 0.
    phase_margin_deg : float, optional
        φ_m [deg], the upper limit of eq 13, in (0, 180).
    kd : float, optional
        Fix K_d [s] instead of minimising the effort (then only eq 14 is solved, and eq 13 is
        checked).  Must lie in ``(K_d,min, K_d,max]``.

    Returns
    -------
    dict
        ``kp``, ``kd``, ``K_D`` (= kp·kd), ``kd_min``, ``kd_max`` (None if eq 13 gives no bound),
        ``A_deg``, ``plant_gain`` (|G(jω_gc)|), ``plant_phase_deg`` (∠G(jω_gc)),
        ``active_constraints`` (names of the active ones), ``achieved_w_gc`` and
        ``achieved_phase_margin_deg`` (numerical, :func:`loop_margins` of ``G·G_c``),
        ``phase_slack_deg`` (φ_m − achieved margin), ``closed_loop_poles_max_real`` (of
        ``1 + G G_c``), and ``eq18_w_gc`` / ``eq18_phase_margin_deg`` (the loop ``2 G G_c``
        that eq 18 closes).  Plain floats, strings and lists (JSON-serialisable).

    Raises
    ------
    ValueError
        On a non-positive ``J_i``, ``w_gc``, a negative ``tau_w``, ``phase_margin_deg`` outside
        (0, 180), ``kd`` outside the feasible range, or ``kd=None`` when eq 13 gives no upper bound (A >= 90°, the effort then
        has no minimiser).
    """
    plant = satellite_axis_plant(J_i, tau_w)
    w_gc = _positive("w_gc", w_gc)
    pm = math.radians(_phase_margin(phase_margin_deg))
    gmag = float(plant.magnitude(w_gc))
    gph = float(plant.phase(w_gc))
    A = pm - math.pi - gph
    lag = -math.pi - gph  # phase the lead must make up for a zero margin; in [0, π/2)
    kd_min = math.tan(lag) / w_gc  # A = φ_m + lag > lag, so (kd_min, kd_max) is never empty
    kd_max = math.tan(A) / w_gc if A < 0.5 * math.pi else math.inf

    if kd is None:
        if not math.isfinite(kd_max):
            raise ValueError(
                f"with phase_margin_deg={phase_margin_deg!r} eq 13 bounds nothing (A = "
                f"{math.degrees(A):.4g}° >= 90°): the control effort falls without limit as K_d "
                "grows, so there is no optimum; pass kd explicitly")
        kd_v = kd_max
        active = ["eq14 gain crossover", "eq13 phase margin"]
    else:
        kd_v = _positive("kd", kd)
        if not kd_v > kd_min:
            raise ValueError(f"kd={kd!r} gives a non-positive phase margin (unstable loop): "
                             f"need kd > {kd_min:.6g}")
        if kd_v > kd_max * (1.0 + 1e-12):
            raise ValueError(f"kd={kd!r} violates the phase-margin constraint (eq 13, "
                             f"phase_margin_deg={phase_margin_deg!r}): need kd < {kd_max:.6g}")
        active = ["eq14 gain crossover"]
        if abs(kd_v - kd_max) <= 1e-9 * kd_max:
            active.append("eq13 phase margin")

    kp = 1.0 / (gmag * math.sqrt(1.0 + (kd_v * w_gc) ** 2))

    m = loop_margins(lambda w: plant(1j * w) * pd_response(kp, kd_v, w),
                     w_lo=1e-3 * w_gc, w_hi=1e3 * w_gc)
    m18 = loop_margins(lambda w: 2.0 * plant(1j * w) * pd_response(kp, kd_v, w),
                       w_lo=1e-3 * w_gc, w_hi=1e3 * w_gc)
    char = np.polyadd(plant.den, np.polymul(plant.num, [kp * kd_v, kp]))
    poles = np.roots(char)
    return {
        "kp": float(kp),
        "kd": float(kd_v),
        "K_D": float(kp * kd_v),
        "kd_min": float(kd_min),
        "kd_max": float(kd_max) if math.isfinite(kd_max) else None,
        "A_deg": math.degrees(A),
        "plant_gain": gmag,
        "plant_phase_deg": math.degrees(gph),
        "active_constraints": active,
        "achieved_w_gc": m["w_gc"],
        "achieved_phase_margin_deg": m["phase_margin_deg"],
        "phase_slack_deg": math.degrees(pm) - m["phase_margin_deg"],
        "closed_loop_poles_max_real": float(np.max(poles.real)),
        "eq18_w_gc": m18["w_gc"],
        "eq18_phase_margin_deg": m18["phase_margin_deg"],
    }


def pd_control_effort(J_i: float, tau_w: float, kp: float, kd: float, q0: float = -0.5,
                      w0: float = 0.0) -> float:
    """Control effort ``∫₀^∞ T(t)² dt`` of one axis of the linearised eq-18 loop.

    The closed loop is ``q̇ = ω/2``, ``J ω̇ = T_c``, ``τ_w Ṫ_c = −T_c + T`` (eq 10; ``T_c = T`` when
    τ_w = 0) and ``T = −(2 K_p q + K_p K_d ω)`` (eq 18 regulating to rest), from ``q(0) = q0``,
    ``ω(0) = w0``, ``T_c(0) = 0``.  The integral is ``x₀ᵀ P x₀`` with P from the Lyapunov equation
    ``Aᵀ P + P A = −Cᵀ C``.  Defaults: the thesis's initial error quaternion component, −0.5.

    Parameters
    ----------
    J_i, tau_w, kp, kd : float
        Axis inertia [kg m²], wheel lag [s], K_p, K_d (K_D = kp·kd).
    q0, w0 : float, optional
        Initial quaternion vector component and body rate [rad/s].

    Returns
    -------
    float
        The effort [N² m² s]; ``inf`` if the closed loop is not asymptotically stable.
    """
    J_i = _positive("J_i", J_i)
    tau_w = _nonnegative("tau_w", tau_w)
    kp, kd = _positive("kp", kp), _positive("kd", kd)
    KD = kp * kd
    if tau_w > 0.0:
        A = np.array([[0.0, 0.5, 0.0], [0.0, 0.0, 1.0 / J_i],
                      [-2.0 * kp / tau_w, -KD / tau_w, -1.0 / tau_w]])
        C = np.array([[-2.0 * kp, -KD, 0.0]])
        x0 = np.array([q0, w0, 0.0])
    else:
        A = np.array([[0.0, 0.5], [-2.0 * kp / J_i, -KD / J_i]])
        C = np.array([[-2.0 * kp, -KD]])
        x0 = np.array([q0, w0])
    if np.max(np.linalg.eigvals(A).real) >= 0.0:
        return math.inf
    P = linalg.solve_continuous_lyapunov(A.T, -C.T @ C)
    return float(x0 @ P @ x0)


# --------------------------------------------------------------------------------------------
# PD^β (eq 15, 19)


def isodamping_slope(J_i: float, tau_w: float, kd: float, beta: float,
                     w: float = THESIS_W_GC) -> float:
    """``d Arg[G(jω) G_cf(jω)]/dω`` at ω for the PD^β of eq 19 (the left side of eq 15).

    Analytic::

        d∠G/dω    = Re[N'(jω)/N(jω) − D'(jω)/D(jω)]         (= −τ_w / (1 + τ_w² ω²))
        d∠G_cf/dω = Im[K_d β j^β ω^(β−1) / (1 + K_d (jω)^β)]
                  = K_d β ω^(β−1) sin(βπ/2) / (1 + 2 K_d ω^β cos(βπ/2) + K_d² ω^(2β))

    K_p drops out (a gain does not change a phase).

    Returns
    -------
    float
        The slope [rad per rad/s].
    """
    plant = satellite_axis_plant(J_i, tau_w)
    return float(_slope(plant, _positive("kd", kd), float(beta), _positive("w", w)))


def _slope(plant: AxisPlant, kd: float, beta, w: float):
    """Vectorised in beta: the body of :func:`isodamping_slope`."""
    jb = np.exp(0.5j * np.pi * np.asarray(beta, dtype=float))
    dc = np.imag(kd * beta * jb * w ** (beta - 1.0) / (1.0 + kd * jb * w**beta))
    return plant.phase_slope(w) + dc


def _printed_isodamping(plant: AxisPlant, kd: float, beta, w: float, A: float):
    """The thesis's printed PD^β isodamping form (valid only if eq 13 is active)."""
    B = 0.5 * (1.0 - beta) * np.pi + A
    return (plant.phase_slope(w)
            + kd * beta * w ** (beta - 1.0) * np.cos(B) ** 2 / np.cos(0.5 * (1.0 - beta) * np.pi))


def _roots(f, lo: float, hi: float, n: int = 4000) -> list[float]:
    """All sign changes of the vectorised ``f`` on an n-point grid of [lo, hi], refined."""
    b = np.linspace(lo, hi, n)
    v = f(b)
    return [float(brentq(lambda x: float(f(x)), b[i], b[i + 1], xtol=1e-15, rtol=1e-15))
            for i in range(n - 1) if np.sign(v[i]) != np.sign(v[i + 1])]


def design_pdbeta(J_i: float, tau_w: float, kp: float, kd: float, w_gc: float = THESIS_W_GC,
                  phase_margin_deg: float = THESIS_PHASE_MARGIN_DEG, *,
                  full_output: bool = False):
    """Fractional order β of the PD^β (eq 19) from the exact isodamping condition (eq 15).

    The thesis's full PD^β problem (slide "PD^β Controller") is, per axis, over (K_p, K_d, β)::

        minimise    ‖u(t)‖₂²
        subject to  eq 13, printed as  K_d ω_gc^β + sin((1−β)π/2) − cos((1−β)π/2) tan B < 0
                    eq 14, printed as  |G| K_p √((1 + K_d ω_gc^β cos(βπ/2))² + (K_d ω_gc^β sin(βπ/2))²) = 1
                    eq 15, printed as  d∠G/dω + K_d β ω_gc^(β−1) / (cos((1−β)π/2) (1 + tan² B)) = 0
        with        B = (1−β)π/2 + A,  A = φ_m − π − ∠G(jω_gc)

    The tan-B forms substitute ``Arg G_cf(jω_gc) = A``, i.e. assume eq 13 active; at the thesis's
    gains it is not (returned as ``beta_printed_form`` for comparison).  This function reproduces
    the part the thesis's results show: its PD^β table keeps the PD's K_p and K_D (16.608 / 20.99
    / 43.309, 99.05 / 149.5 / 196.8) and adds β, so K_p, K_d are fixed and β solves the exact
    eq 15::

        d∠G/dω|_ω_gc + K_d β ω_gc^(β−1) sin(βπ/2) / (1 + 2 K_d ω_gc^β cos(βπ/2) + K_d² ω_gc^(2β)) = 0

    for β in (0, 1) (scipy.optimize.brentq on the analytic derivative,
    :func:`isodamping_slope`).  Only K_d enters, so re-solving K_p from eq 14 for the PD^β
    (``kp_eq14`` in the info) would not move β either: both readings give the same β, and only
    "K_p kept" matches the thesis's printed K_p.  With K_p kept, eq 14 no longer holds exactly for
    the PD^β (``achieved_w_gc`` a little above ω_gc).

    At β → 1 the controller's phase slope at ω_gc is ``K_d/(1 + K_d²ω_gc²)``, so a root in (0, 1)
    exists when that exceeds the plant's ``τ_w/(1 + τ_w²ω_gc²)`` — ``τ_w < K_d < 1/(τ_w ω_gc²)`` for
    this plant.  Without the lag (τ_w = 0) there is none.

    Parameters
    ----------
    J_i, tau_w : float
        Axis inertia [kg m²] (> 0) and wheel lag [s] (>= 0).
    kp, kd : float
        The PD's K_p and K_d (K_D = kp·kd), both > 0.
    w_gc : float, optional
        ω_gc [rad/s].
    phase_margin_deg : float, optional
        φ_m [deg], for the printed-form comparison and the eq-13 check in the info.
    full_output : bool, optional
        Also return an info dict.

    Returns
    -------
    beta : float
        The order in (0, 1); if several roots exist, the largest (nearest the integer PD).
    info : dict, only if ``full_output``
        ``roots``, ``slope_at_beta`` (analytic eq-15 residual), ``slope_numeric`` (central
        difference of the unwrapped open-loop phase), ``achieved_w_gc`` and
        ``achieved_phase_margin_deg`` of ``G·G_cf`` with ``kp`` kept, ``eq13_satisfied``,
        ``kp_eq14`` (the K_p that would satisfy eq 14 for this β), ``beta_printed_form`` (root of
        the printed tan-B isodamping form, or None).

    Raises
    ------
    ValueError
        On bad arguments, or when eq 15 has no root in (0, 1).
    """
    plant = satellite_axis_plant(J_i, tau_w)
    kp, kd = _positive("kp", kp), _positive("kd", kd)
    w_gc = _positive("w_gc", w_gc)
    pm = math.radians(_phase_margin(phase_margin_deg))

    f = lambda b: _slope(plant, kd, b, w_gc)
    roots = _roots(f, 1e-9, 1.0 - 1e-12)
    if not roots:
        bound = (f"; for this plant it needs {float(tau_w):g} < kd < {1.0 / (tau_w * w_gc**2):.6g}"
                 if tau_w > 0 else "; without the wheel lag (tau_w = 0) it never has one")
        raise ValueError(f"isodamping (eq 15) has no solution for beta in (0, 1) with kd={kd!r}, "
                         f"w_gc={w_gc!r}{bound}")
    beta = max(roots)
    if not full_output:
        return beta

    L = lambda w: plant(1j * w) * pdbeta_response(kp, kd, beta, w)
    m = loop_margins(L, w_lo=1e-3 * w_gc, w_hi=1e3 * w_gc)
    h = 1e-5 * w_gc
    ph = np.unwrap(np.angle(L(np.array([w_gc - h, w_gc, w_gc + h]))))
    gph = float(plant.phase(w_gc))
    A = pm - math.pi - gph
    ctrl = pdbeta_response(1.0, kd, beta, w_gc)
    printed = _roots(lambda b: _printed_isodamping(plant, kd, b, w_gc, A), 1e-6, 1.0)
    info = {
        "roots": roots,
        "slope_at_beta": float(f(beta)),
        "slope_numeric": float((ph[2] - ph[0]) / (2.0 * h)),
        "achieved_w_gc": m["w_gc"],
        "achieved_phase_margin_deg": m["phase_margin_deg"],
        "phase_margin_at_w_gc_deg": math.degrees(math.pi + gph + float(np.angle(ctrl))),
        "eq13_satisfied": bool(math.pi + gph + float(np.angle(ctrl)) < pm),
        "kp_eq14": float(1.0 / (plant.magnitude(w_gc) * abs(ctrl))),
        "beta_printed_form": max(printed) if printed else None,
    }
    return beta, info


# --------------------------------------------------------------------------------------------
# the satellite


def _rel(a: float, b: float) -> float:
    return (a - b) / b


def design_satellite(J: Sequence[float] = THESIS_J, tau_w: float = THESIS_TAU_W,
                     w_gc: float = THESIS_W_GC,
                     phase_margin_deg: float = THESIS_PHASE_MARGIN_DEG, *,
                     kd: str | Sequence[float] = "thesis") -> dict:
    """Per-axis PD (eq 17) and PD^β (eq 19) design of the thesis satellite, beside the thesis.

    Parameters
    ----------
    J : sequence of 3 floats, optional
        Principal inertias (x, y, z) [kg m²]; default the thesis's diag(50, 75, 100).
    tau_w, w_gc, phase_margin_deg : float, optional
        Wheel lag [s], ω_gc [rad/s], φ_m [deg]; defaults the thesis's 0.1, 1, 80.
    kd : {"thesis", "optimal"} or sequence of 3 floats, optional
        Where K_d comes from.  ``"thesis"`` (default): the thesis's K_D/K_P, K_p then from eq 14 —
        this reproduces the thesis's K_P within 0.3 % and its β within 0.0005.  ``"optimal"``: the
        minimiser of the thesis's stated PD problem, on the eq-13 bound (:func:`design_pd`) — a
        different design, for which eq 15 has no β in (0, 1).  Or explicit values.

    Returns
    -------
    dict
        JSON-serialisable: ``method``, ``plant``, ``J``, ``tau_w``, ``w_gc``,
        ``phase_margin_deg``, ``kd_source``, ``axes`` (one dict per axis: ``axis``, ``J``, ``kp``,
        ``kd``, ``K_D``, ``beta`` (None if eq 15 has no root), ``beta_error``, ``pd`` (the full
        :func:`design_pd` dict), ``pdbeta`` (the :func:`design_pdbeta` info or None), ``thesis``
        (``kp``, ``kd``, ``K_D``, ``beta``), ``rel_diff`` (``kp``, ``K_D``: (ours − thesis)/thesis)
        and ``beta_diff`` (ours − thesis)), and ``notes``.

    Raises
    ------
    ValueError
        On bad arguments (see :func:`design_pd`), a J of other than 3 entries, or an unknown
        ``kd``.
    """
    if isinstance(J, (str, bytes)) or not hasattr(J, "__len__") or len(J) != 3:
        raise ValueError(f"J must be 3 principal inertias (x, y, z), got {J!r}")
    Js = [_positive(f"J[{i}]", v) for i, v in enumerate(J)]
    thesis_kd = [K / k for K, k in zip(THESIS_K_D, THESIS_KP)]
    if isinstance(kd, str):
        if kd == "thesis":
            kds: list[float | None] = list(thesis_kd)
        elif kd == "optimal":
            kds = [None, None, None]
        else:
            raise ValueError(f"kd must be 'thesis', 'optimal' or 3 numbers, got {kd!r}")
        source = kd
    else:
        if not hasattr(kd, "__len__") or len(kd) != 3:
            raise ValueError(f"kd must be 'thesis', 'optimal' or 3 numbers, got {kd!r}")
        kds = [_positive(f"kd[{i}]", v) for i, v in enumerate(kd)]
        source = "given"

    axes = []
    for i, (name, Ji, kdi) in enumerate(zip(_AXES, Js, kds)):
        pd = design_pd(Ji, tau_w, w_gc, phase_margin_deg, kd=kdi)
        try:
            beta, info = design_pdbeta(Ji, tau_w, pd["kp"], pd["kd"], w_gc, phase_margin_deg,
                                       full_output=True)
            beta_error = None
        except ValueError as e:
            beta, info, beta_error = None, None, str(e)
        thesis = {"kp": THESIS_KP[i], "kd": thesis_kd[i], "K_D": THESIS_K_D[i],
                  "beta": THESIS_BETA[i]}
        axes.append({
            "axis": name, "J": Ji, "kp": pd["kp"], "kd": pd["kd"], "K_D": pd["K_D"],
            "beta": beta, "beta_error": beta_error, "pd": pd, "pdbeta": info, "thesis": thesis,
            "rel_diff": {"kp": _rel(pd["kp"], thesis["kp"]), "kd": _rel(pd["kd"], thesis["kd"]),
                         "K_D": _rel(pd["K_D"], thesis["K_D"])},
            "beta_diff": None if beta is None else beta - thesis["beta"],
        })

    notes = [
        "plant G_i(s) = 1/(2 J_i s^2 (tau_w s + 1)); PD G_c = Kp (1 + Kd s), K_D = Kp*Kd (eq 17, 18)",
        "Kp from the exact crossover condition |G(j w_gc)| Kp sqrt(1 + (Kd w_gc)^2) = 1 (eq 14)",
        ("beta from the exact isodamping condition d Arg[G G_cf]/dw = 0 at w_gc (eq 15), "
         "with the PD's Kp, Kd kept"),
    ]
    if source == "thesis":
        notes.append("Kd taken from the thesis (K_D/K_P): eq 13-14 leave Kd free and the thesis's "
                     "values sit inside the feasible set (eq 13 inactive); the effort-optimal "
                     "design is kd='optimal'")
    elif source == "optimal":
        notes.append("Kd on the eq-13 bound (phase margin = phase_margin_deg): the minimiser of "
                     "the control effort under eq 13-14; not the thesis's gains")
    if (tuple(Js), tau_w, w_gc, phase_margin_deg) != (THESIS_J, THESIS_TAU_W, THESIS_W_GC,
                                                     THESIS_PHASE_MARGIN_DEG):
        notes.append("parameters differ from the thesis's; the thesis columns are for reference")
    return {
        "method": "frequency",
        "plant": "G_i(s) = 1 / (2 J_i s^2 (tau_w s + 1))",
        "J": Js, "tau_w": float(tau_w), "w_gc": float(w_gc),
        "phase_margin_deg": float(phase_margin_deg), "kd_source": source,
        "axes": axes, "notes": notes,
    }


def format_design(result: dict) -> str:
    """Plain-text table of a :func:`design_satellite` result."""
    def num(v, fmt):
        width = int(fmt.lstrip("+").split(".")[0])
        return "-".rjust(width) if v is None else format(v, fmt)

    head = (f"{'axis':<4} {'J':>6} {'Kp':>9} {'thesis':>9} {'diff':>7}  {'Kd':>8} {'thesis':>8}  "
            f"{'K_D':>9} {'thesis':>9} {'diff':>7}  {'beta':>7} {'thesis':>7} {'diff':>8}  "
            f"{'PM':>6} {'w_gc':>6}")
    lines = [
        (f"Frequency-domain PD / PD^beta design (w_gc = {result['w_gc']:g} rad/s, "
         f"phi_m <= {result['phase_margin_deg']:g} deg, tau_w = {result['tau_w']:g} s, "
         f"Kd: {result['kd_source']})"),
        f"plant {result['plant']}",
        head,
        "-" * len(head),
    ]
    for a in result["axes"]:
        t, r = a["thesis"], a["rel_diff"]
        lines.append(
            f"{a['axis']:<4} {a['J']:>6g} {a['kp']:>9.4f} {t['kp']:>9.4f} {r['kp']:>+7.2%}  "
            f"{a['kd']:>8.4f} {t['kd']:>8.4f}  {a['K_D']:>9.4f} {t['K_D']:>9.4f} {r['K_D']:>+7.2%}  "
            f"{num(a['beta'], '7.4f')} {t['beta']:>7.4f} {num(a['beta_diff'], '+8.4f')}  "
            f"{a['pd']['achieved_phase_margin_deg']:>6.2f} {a['pd']['achieved_w_gc']:>6.4f}")
    lines.append("PM, w_gc: phase margin [deg] and gain crossover [rad/s] of G*G_c, computed "
                 "numerically.")
    lines += [f"note: {n}" for n in result["notes"]]
    return "\n".join(lines)
