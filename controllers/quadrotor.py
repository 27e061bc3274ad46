"""Crazyflie 2.0 trajectory-tracking laws of paper 001 (LQR eq 7–9 and 22–24, PD eq 10–14, SMC eq 15–21).

numpy/scipy, each law's per-sample arithmetic a row kernel compiled by numba (:func:`_cascade_rows` for PD
and SMC, :func:`_lqr_rows` for LQR: one case or a batch's cases, row by row); never imports mujoco.  Every
law is called as ``compute(t, state) -> f`` with
``state`` a :class:`QuadrotorState` and returns the four **commanded rotor thrusts** f_d (4,) [N]
(rotor order of eq 4; the MJCF's ``rotor1..rotor4`` ctrl).  The reference is a trajectory object of
:mod:`controllers.trajectories` (``ref(t)`` → position, velocity, acceleration, yaw and its rates).

**Plant (paper eq 1–5, J = 0).**  World z up; body → world rotation
R = R_z(ψ) R_y(θ) R_x(φ) (eq 13, the ZYX roll-pitch-yaw convention; :func:`quat_to_euler_zyx`)::

    m [ẍ ÿ z̈]ᵀ = R e₃ U1 − m g e₃ + d_xyz                                     (eq 1)
    I_x ṗ = U2 + (I_y − I_z) q r + d_φ,  I_y q̇ = U3 + (I_z − I_x) p r + d_θ,
    I_z ṙ = U4 + (I_x − I_y) p q + d_ψ                                        (eq 2)
    [φ̇ θ̇ ψ̇]ᵀ = W(φ, θ) [p q r]ᵀ                                                (eq 3, :func:`euler_rates`)
    U = M f,  M = [[1, 1, 1, 1], [−a, −a, a, a], [−a, a, a, −a], [−κ, κ, −κ, κ]]   (eq 4, a = l/√2 = 0.046 m)
    f_i = K_F Ω_i²                                                              (eq 5)

and a first-order rotor lag (eq 6; the MJCF lags thrust, see models_xml/crazyflie.xml).

**Saturations (Table II), all reported in ``telemetry``** as signed flags (−1 lower clip, +1 upper clip,
0 free) so that a recording can count them: desired angles φ_d, θ_d ∈ [−0.5, 0.5] rad
(``sat_angle``), U1 ∈ [0.07, 0.71] N (``sat_u1``), U2..U4 ∈ [−1e-3, 1e-3] N m (``sat_torque``) and the
rotor speeds of eq 11, Ω ∈ [Ω_min, Ω_max] = [0, 3050] rad/s (``sat_rotor``; Ω² < 0 from eq 11 is the
lower clip).  Table II's U1 max 0.71 N exceeds 4 K_F Ω_max² = 0.599 N: the two are separate clips, as
in the paper.  ``limits = false`` turns all of a law's clips off.

**PD (eq 10–14, Table III), :class:`QuadPD`.**  All gains are *acceleration-level* (the printed
K_P = 11 on φ would be 11 N m/rad at torque level, 10⁴ × the 1e-3 N m torque limit)::

    a_p = K_P,pos e_p + K_D,pos ė_p                      e_p = p_d − p, ė_p = v_d − v   (eq 10, no I term)
    F   = m R_z(ψ)ᵀ (a_p + g e₃)                                                      (eq 12)
    φ_d = −atan2(F_y, F_z),  θ_d = atan2(F_x, F_z)   (clipped)                        (eq 14)
    U1  = F_z = m (g + a_p,z)
    U2..4 = I (K_P,att e_Θ + K_D,att ė_Θ),  e_Θ = Θ_d − Θ,  ė_Θ = Θ̇_d − Θ̇
    Ω²  = eq 11 (U)  →  clip  →  f = K_F Ω²

*Derivation from eq 2*: with p, q, r ≈ φ̇, θ̇, ψ̇ and the gyroscopic products neglected (linear PD),
I_x φ̈ = U2 gives ë_φ + K_D ė_φ + K_P e_φ = φ̈_d: poles −3 ± 1.41j for Table III.  Near hover eq 1 gives
ẍ = g θ, ÿ = −g φ and z̈ = U1/m − g, so eq 12–14 make θ_d = a_p,x/g, φ_d = −a_p,y/g, z̈ = a_p,z.

*Departures / readings* (the paper prints no more):
  * R in eq 12 is read as the **heading rotation R_z(ψ)** (measured ψ).  With the full R(φ, θ, ψ) the
    "desired" angles of eq 14 would be relative to the current attitude (θ_d ≈ a_x/g − θ) and the
    attitude loop would see 2θ: the printed structure only makes sense with the yaw-only rotation.
  * ė_Θ contains the rate of the desired angle, **Θ̇_d = backward difference** of the clipped φ_d, θ_d
    over the actual sample spacing (what a Simulink PD on the error signal does; ψ̇_d comes from the
    reference).  With Θ̇_d = 0 (``desired_derivatives = "none"``) the Table III cascade is *unstable*:
    the x-loop characteristic polynomial becomes s⁴ + 6s³ + 11s² + 55s + 55 (Routh: sign change),
    while with Θ̇_d it is s⁴ + 6s³ + 41s² + 85s + 55 (stable).
  * ``feedforward = true`` adds the reference acceleration to a_p (off by default: eq 10 has none);
    ``tilt_compensation = true`` divides U1 by cos φ cos θ (off: U1 = F_z as the block diagram reads).

**SMC (eq 15–21, Table IV), :class:`QuadSMC`.**  s = ė + λe (eq 15), u_D = k s/(|s| + ε) (eq 17, the
printed "k_s/(|s| + ε)" is k·s).  From eq 1 (m z̈ = cφ cθ U1 − m g) and eq 2 with p, q, r = φ̇, θ̇, ψ̇, J = 0,
requiring ṡ = −k s/(|s| + ε) (i.e. ë = −λė − u_D)::

    U1 = m/(cφ cθ) (g + z̈_d + λ_z ė_z + k_z s_z/(|s_z| + ε_z))                       (eq 18)
    U2 = I_x (φ̈_d + λ_φ ė_φ + k_φ s_φ/(|s_φ| + ε_φ)) − (I_y − I_z) θ̇ ψ̇               (eq 19)
    U3 = I_y (θ̈_d + λ_θ ė_θ + k_θ s_θ/(|s_θ| + ε_θ)) − (I_z − I_x) φ̇ ψ̇               (eq 20)
    U4 = I_z (ψ̈_d + λ_ψ ė_ψ + k_ψ s_ψ/(|s_ψ| + ε_ψ)) − (I_x − I_y) φ̇ θ̇               (eq 21, corrected)

  * **Eq 21 prints I_x as the leading factor**; eq 2 (I_z ṙ = U4 + (I_x − I_y) p q) needs I_z, and the
    printed "(I_x − I_y)/I_z" inside the bracket only cancels with I_z.  We use I_z.
  * Position (x, y) uses the PD law of Table III (the paper: "for position control, eqn 12, 13 and 14
    are used"; Table IV has no x, y gains); the z component of a_p in eq 12 is the SMC's
    z̈_d + λ_z ė_z + u_D,z.
  * Θ̇_d and Θ̈_d of φ_d, θ_d are backward first and second differences of the clipped desired angles
    (``desired_derivatives = "none"`` sets both to 0); ψ_d, ψ̇_d, ψ̈_d come from the reference.
  * Euler rates Θ̇ = W ω (eq 3) are used for ė and in the gyroscopic products, as printed.

**LQR (eq 7–9, 22–24), :class:`QuadLQR`.**  x = [x y z ẋ ẏ ż φ θ ψ φ̇ θ̇ ψ̇] (eq 8), u = f − m g/4 (eq 9),
f = m g/4 − K (x − x_ref) with x_ref = [p_d, v_d, 0, 0, ψ_d, 0, 0, ψ̇_d] (the paper's Fig. 3 regulates the
state error; angles and rates other than yaw are referenced to 0).  ``gain = "published"`` uses
:data:`PUBLISHED_K` (eq 22–24 verbatim; the block labelled K(:, 8:12) is columns 9–12), ``"riccati"``
solves the CARE for :func:`hover_linearisation` with ``q_diag`` and R = ``r`` I₄.  The paper's K is
*not* reproduced by identity weights; Q = diag(1, 1, 2, 0, 0, 0, 1, 1, 2, 0, 0, 0), R = 1000 I₄ gives
‖ΔK‖_F/‖K‖_F = 3.0 %, max |ΔK| = 0.00175 (6.8 % of max |K|) with the diagonal inertia, and 2.3 % /
0.00117 (4.5 %) with the identified full tensor (``inertia_products``) — the published K's asymmetric
entries (e.g. −0.0259 vs −0.0230 on φ) cannot come from a diagonal model.  The only clip is the rotor
range f ∈ [K_F Ω_min², K_F Ω_max²] (``sat_rotor``), the actuator's own.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import scipy.linalg

from mjatt.controllers.base import DeclaredParams, Param, ParamError, same_reference
from mjatt.controllers.trajectories import Hover
from mjatt.multirotor import MultirotorModel, QuadrotorState

__all__ = [
    "QuadrotorState", "QuadLQR", "QuadPD", "QuadSMC", "OpenLoopThrust", "VecParam", "ANGLE_MAX", "LQR_Q", "LQR_R",
    "LQR_R_THRUST", "mixer_matrix", "mix", "unmix", "eq11_matrix", "allocate", "inertia_matrix",
    "euler_zyx", "quat_to_euler_zyx", "euler_zyx_to_quat", "euler_rates", "rotation_zyx", "wrap_angle", "state_vector",
    "hover_linearisation", "lqr_gain", "collective_range", "moment_authority",
]

# The vehicle's physical constants (Table II, the published K) live with the vehicle
# (mjatt/vehicles/crazyflie/paper.py) and reach a law through the MultirotorModel it is built for.

ANGLE_MAX = 0.5                                    #: |φ_d|, |θ_d| clip [rad] (Table II; a law clip)
#: the weights that reproduce paper 001's K (ours: found so that the Riccati solution gives K)
LQR_Q = (1.0, 1.0, 2.0, 0.0, 0.0, 0.0, 1.0, 1.0, 2.0, 0.0, 0.0, 0.0)
LQR_R = 1000.0
#: the actuator control LQR_R is stated for: the Crazyflie's hover thrust m g / 4 [N].  On any other
#: vehicle the Riccati design keeps that weight on each actuator's control relative to its own scale
#: (Bryson's rule: R_jj = LQR_R (LQR_R_THRUST / s_j)², s_j its hover control or, for an actuator that
#: gives no thrust at hover, the moment m g ρ / 4 at the radius of gyration ρ per unit of its moment gain,
#: or half its range where that is smaller),
#: so the same weights fly a 28 g and a 1.3 kg vehicle.
LQR_R_THRUST = 0.06867


# ---- parameters with more than three components -------------------------------------------------------

def VecParam(kind: str, default, doc: str, size: int, **bounds) -> Param:
    """A fixed-length numeric vector parameter (``size`` components; a single number is broadcast)."""
    return Param("vec", default, doc, size=size, broadcast=True, **bounds)


# ---- rotations (ZYX roll-pitch-yaw of eq 13) ------------------------------------------------------------

def wrap_angle(a):
    """Angle(s) wrapped to [−π, π)."""
    if isinstance(a, float):
        return (a + math.pi) % (2.0 * math.pi) - math.pi
    return (np.asarray(a, float) + np.pi) % (2.0 * np.pi) - np.pi


def euler_zyx(w: float, x: float, y: float, z: float) -> tuple[float, float, float]:
    """Eq 13: (φ, θ, ψ) [rad] of the w-first body → world quaternion (w, x, y, z), R = R_z(ψ) R_y(θ) R_x(φ).

    The one definition of the angles: for one sample, many (:func:`quat_to_euler_zyx`), the state of eq 8
    (:func:`state_vector`) and the compiled LQR (:func:`_lqr_rows`), which all call this.  θ ∈ [−π/2, π/2]
    (asin of its argument clipped to [−1, 1]; a NaN stays NaN); φ, ψ ∈ (−π, π].  atan2 and asin are the C
    library's in Python and compiled alike (numba calls the same functions; numpy's vectorised arctan2 may
    differ in the last bit), so the angles a law saw are the angles a recording derives, to the bit."""
    s = 2.0 * (w * y - x * z)
    if s > 1.0:
        s = 1.0
    elif s < -1.0:
        s = -1.0
    return (math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y)), math.asin(s),
            math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z)))


def quat_to_euler_zyx(q) -> np.ndarray:
    """(φ, θ, ψ) [rad] of w-first quaternions (..., 4) by :func:`euler_zyx` (eq 13): one sample in Python
    floats, many in one compiled loop."""
    q = np.asarray(q, float)
    if q.ndim == 1:
        return np.array(euler_zyx(*q.tolist()))
    rows = np.ascontiguousarray(q.reshape(-1, 4))
    out = np.empty((rows.shape[0], 3))
    _euler_kernel()(rows, out)
    return out.reshape(*q.shape[:-1], 3)


def _euler_rows_python(q: np.ndarray, out: np.ndarray) -> None:
    """Row i of ``out`` = :func:`euler_zyx` of quaternion row i of ``q``."""
    for i in range(q.shape[0]):
        out[i, 0], out[i, 1], out[i, 2] = euler_zyx(q[i, 0], q[i, 1], q[i, 2], q[i, 3])


@functools.cache
def _compilable() -> bool:
    """Whether numba is there; if so :func:`euler_zyx` is registered for compiled callers (it stays a plain
    Python function for the others)."""
    try:
        from numba.extending import register_jitable
    except ImportError:  # pragma: no cover - numba is a dependency
        return False
    for fn in (euler_zyx, _clip_flag, _lqr_rows, _cascade_rows):  # compiled callers: the laws, their loops
        register_jitable(fn)
    return True


@functools.cache
def _euler_kernel():
    """:func:`_euler_rows_python` compiled (once per process, cached on disk; the plain Python without numba)."""
    from mjatt import jit  # numba's import (~0.8 s) only where many samples are derived

    _compilable()
    return jit.njit(_euler_rows_python)


def euler_zyx_to_quat(phi: float, theta: float, psi: float) -> np.ndarray:
    """w-first quaternion of R_z(ψ) R_y(θ) R_x(φ)."""
    cr, sr = math.cos(phi / 2), math.sin(phi / 2)
    cp, sp = math.cos(theta / 2), math.sin(theta / 2)
    cy, sy = math.cos(psi / 2), math.sin(psi / 2)
    return np.array([cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
                     cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy])


def rotation_zyx(phi: float, theta: float, psi: float) -> np.ndarray:
    """Eq 13: R = R_z(ψ) R_y(θ) R_x(φ), body → world."""
    cf, sf, ct, st, cs, ss = math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta), math.cos(psi), math.sin(psi)
    return np.array([[cs * ct, cs * st * sf - ss * cf, cs * st * cf + ss * sf],
                     [ss * ct, ss * st * sf + cs * cf, ss * st * cf - cs * sf],
                     [-st, ct * sf, ct * cf]])


def euler_rates(euler, omega) -> np.ndarray:
    """Eq 3: (φ̇, θ̇, ψ̇) from the body rates (p, q, r); singular at θ = ±π/2."""
    phi, theta = float(euler[0]), float(euler[1])
    p, q, r = omega.tolist() if isinstance(omega, np.ndarray) else omega
    sf, cf, ct = math.sin(phi), math.cos(phi), math.cos(theta)
    tt = math.tan(theta)
    return np.array([p + sf * tt * q + cf * tt * r, cf * q - sf * r, (sf * q + cf * r) / ct])


def state_vector(state: QuadrotorState) -> np.ndarray:
    """The 12-state x of eq 8: [x y z ẋ ẏ ż φ θ ψ φ̇ θ̇ ψ̇] (Euler rates by eq 3)."""
    return np.array(_state_list(state))


def _state_list(state: QuadrotorState) -> list[float]:
    """:func:`state_vector` as Python floats: the arithmetic of :func:`quat_to_euler_zyx` and
    :func:`euler_rates`, operation for operation (so the same values), without the small arrays."""
    phi, theta, psi = euler_zyx(*state.quat.tolist())
    p, q, r = state.omega.tolist()
    sf, cf, ct = math.sin(phi), math.cos(phi), math.cos(theta)
    tt = math.tan(theta)
    return [*state.pos.tolist(), *state.vel.tolist(), phi, theta, psi,
            p + sf * tt * q + cf * tt * r, cf * q - sf * r, (sf * q + cf * r) / ct]


# ---- mixer (eq 4) and its inverse (eq 11) ----------------------------------------------------------------

def mixer_matrix(arm: float, kappa: float) -> np.ndarray:
    """Eq 4: [U1 U2 U3 U4] = M f, a = l/√2."""
    a, k = arm, kappa
    return np.array([[1.0, 1.0, 1.0, 1.0], [-a, -a, a, a], [-a, a, a, -a], [-k, k, -k, k]])


def mix(f, arm: float, kappa: float) -> np.ndarray:
    """U = M f (eq 4): total thrust [N] and roll, pitch, yaw torques [N m] of rotor thrusts f [N]."""
    return mixer_matrix(arm, kappa) @ np.asarray(f, float)


def unmix(U, arm: float, kappa: float) -> np.ndarray:
    """f = M⁻¹ U, no clipping (eq 11 times K_F)."""
    return np.linalg.solve(mixer_matrix(arm, kappa), np.asarray(U, float))


def eq11_matrix(arm_length: float, kappa: float, kf: float) -> np.ndarray:
    """Eq 11 as printed (Ω² = this @ U), with l the arm length; equals (K_F M)⁻¹ for a = l/√2."""
    c, d, e = 1.0 / (4 * kf), math.sqrt(2.0) / (4 * kf * arm_length), 1.0 / (4 * kappa * kf)
    return np.array([[c, -d, -d, -e], [c, -d, d, e], [c, d, d, -e], [c, d, -d, e]])


def allocate(U, *, arm: float, kappa: float, kf: float, omega_min: float, omega_max: float, clip: bool = True) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Eq 11 and its square root: U → Ω² → Ω clipped to [Ω_min, Ω_max] → f = K_F Ω².

    Returns (f [N] (4,), Ω [rad/s] (4,), flags (4,): −1 where Ω was raised to Ω_min (including
    Ω² < 0), +1 where cut to Ω_max, else 0).  ``clip = False``: f = M⁻¹ U unclipped, Ω = sqrt(max(Ω², 0)).
    """
    w2 = np.linalg.solve(mixer_matrix(arm, kappa), np.asarray(U, float)) / kf
    if not clip:
        return kf * w2, np.sqrt(np.maximum(w2, 0.0)), np.zeros(4)
    lo2, hi2 = omega_min * omega_min, omega_max * omega_max
    flags = np.where(w2 < lo2, -1.0, np.where(w2 > hi2, 1.0, 0.0))
    w2 = np.clip(w2, lo2, hi2)
    return kf * w2, np.sqrt(w2), flags


def inertia_matrix(inertia, products=(0.0, 0.0, 0.0)) -> np.ndarray:
    """3×3 inertia from the diagonal (I_x, I_y, I_z) and products (I_xy, I_xz, I_yz) [kg m²]."""
    ix, iy, iz = inertia
    xy, xz, yz = products
    return np.array([[ix, xy, xz], [xy, iy, yz], [xz, yz, iz]], float)


# ---- linearisation and LQR --------------------------------------------------------------------------------

def hover_linearisation(mass: float, inertia, arm: float | None = None, kappa: float | None = None,
                        gravity: float = 9.81, allocation=None) -> tuple[np.ndarray, np.ndarray]:
    """(A 12×12, B 12×N) of eq 1–4 about hover for x of eq 8 and u = f − f_hover (eq 9).

    ẍ = g θ, ÿ = −g φ, z̈ = Σ B[0] Δu / m, [φ̈ θ̈ ψ̈] = I⁻¹ B[1:4] Δu with B the eq 4 mixer of ``arm`` and
    ``kappa`` or, given, the model's 4×N ``allocation``.  ``inertia``: the diagonal (3,) or a full 3×3
    tensor.  The rotor lag is not part of the design model (the paper's 12 states).
    """
    I = np.asarray(inertia, float)
    I = np.diag(I) if I.ndim == 1 else I
    M = mixer_matrix(arm, kappa) if allocation is None else np.asarray(allocation, float)
    A = np.zeros((12, 12))
    A[0:3, 3:6] = np.eye(3)
    A[6:9, 9:12] = np.eye(3)
    A[3, 7] = gravity
    A[4, 6] = -gravity
    B = np.zeros((12, M.shape[1]))
    B[5] = M[0] / mass if allocation is not None else 1.0 / mass
    B[9:12] = np.linalg.solve(I, M[1:])
    return A, B


def lqr_gain(Q, R, A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """K = R⁻¹ Bᵀ P with P from the continuous algebraic Riccati equation (MATLAB ``lqr``).

    Q: (12,) diagonal or 12×12; R: scalar (R = r I), (N,) diagonal or N×N.
    """
    Q = np.asarray(Q, float)
    Q = np.diag(Q) if Q.ndim == 1 else Q
    m = B.shape[1]
    R = np.asarray(R, float)
    R = R * np.eye(m) if R.ndim == 0 else (np.diag(R) if R.ndim == 1 else R)
    P = scipy.linalg.solve_continuous_are(A, B, Q, R)
    return np.linalg.solve(R, B.T @ P)


# ---- what a model's actuators can give ---------------------------------------------------------------------

def collective_range(allocation, ctrl_range) -> tuple[float, float]:
    """The collective thrust [N] within the controls' ranges: Σ of each actuator's extremes along B[0]."""
    b = np.asarray(allocation, float)[0]
    ends = np.where(b[:, None] == 0, 0.0, b[:, None] * np.asarray(ctrl_range, float))
    return float(ends.min(axis=1).sum()), float(ends.max(axis=1).sum())


def moment_authority(allocation, ctrl_range, hover) -> float:
    """The largest |moment| [N m] the controls can add about every body axis from ``hover``, along the
    pseudo-inverse direction and within their ranges (the smallest of the three axes): the model's own
    counterpart of Table II's torque clip."""
    B = np.asarray(allocation, float)
    lo, hi = np.asarray(ctrl_range, float).T
    P = np.linalg.pinv(B)
    out = np.inf
    for axis in (1, 2, 3):
        d = P[:, axis]
        with np.errstate(divide="ignore", invalid="ignore"):
            room = np.where(d > 0, (hi - hover) / d, np.where(d < 0, (lo - hover) / d, np.inf))
        out = min(out, float(np.min(room)))
    return out


# ---- the laws -----------------------------------------------------------------------------------------------

_FROM_MODEL = "; default: from the model (paper 001's Table II on its vehicle)"
_VEHICLE = {
    "mass": Param("float", None, "nominal mass m used by the law [kg]" + _FROM_MODEL, low=0.0, strict_low=True),
    "inertia": Param("vec3", None, "nominal I_x, I_y, I_z used by the law [kg m²]" + _FROM_MODEL, low=0.0,
                     strict_low=True),
    "inertia_products": Param("vec3", None, "I_xy, I_xz, I_yz of the law's inertia [kg m²]; default: from the model "
                              "(0 on paper 001's vehicle; the identified tensor has (0.830806, 0.718277, 1.800197)e-6)"),
    "arm": Param("float", None, "moment arm a = l/√2 of eq 4 [m]; given (with kappa), the law mixes with eq 4 "
                 "whatever the model's layout" + _FROM_MODEL, low=0.0, strict_low=True),
    "kappa": Param("float", None, "thrust-to-yaw-torque factor κ [m] (eq 5)" + _FROM_MODEL, low=0.0, strict_low=True),
    "kf": Param("float", None, "thrust factor K_F [N s²] (eq 5): with omega_min/max the rotor range K_F Ω²"
                + _FROM_MODEL + "; elsewhere the range is the actuators' ctrlrange", low=0.0, strict_low=True),
    "omega_min": Param("float", None, "minimum rotor speed Ω_min [rad/s]" + _FROM_MODEL, low=0.0),
    "omega_max": Param("float", None, "maximum rotor speed Ω_max [rad/s]" + _FROM_MODEL, low=0.0, strict_low=True),
    "gravity": Param("float", None, "g [m/s²]" + _FROM_MODEL, low=0.0),
    "limits": Param("bool", True, "apply the law's Table II clips (each reported in telemetry)"),
}
_CASCADE_LIMITS = {
    "u1_range": Param("vec2", None, "clip of U1 [N]; default: Table II on paper 001's vehicle, else the collective "
                      "thrust the actuators can give", low=0.0),
    "torque_max": Param("float", None, "clip of |U2|, |U3|, |U4| [N m]; default: Table II on paper 001's vehicle, "
                        "else the smallest moment the actuators can add about any axis at hover", low=0.0,
                        strict_low=True),
    "angle_max": Param("float", ANGLE_MAX, "clip of |φ_d|, |θ_d| [rad] (Table II)", low=0.0, strict_low=True),
    "desired_derivatives": Param("str", "difference", "rates (and for SMC accelerations) of φ_d, θ_d: backward "
                                 "differences ('difference') or zero ('none')", choices=("difference", "none")),
    "feedforward": Param("bool", False, "add the reference acceleration to the position PD (eq 10 has none)"),
}
_EQ4_KEYS = ("arm", "kappa", "kf", "omega_min", "omega_max")


class _QuadLaw(DeclaredParams):
    """Shared: parameters (explicit, else the vehicle's), reference, the allocation with its clips.

    ``vehicle``: the :class:`~mjatt.multirotor.MultirotorModel` the law flies (the runner passes the
    nominal compiled model).  On paper 001's vehicle (``vehicle.published``) every unset parameter takes
    the paper's printed value and the allocation is eq 11 (Ω² clipped to [Ω_min², Ω_max²]) — the paper's
    arithmetic.  On any other model they come from the model and the allocation is the bounded
    pseudo-inverse of its 4×N map: f = clip(B⁺ U, ctrlrange) (``sat_rotor`` flags the clipped actuators).
    """

    VEHICLE = "crazyflie"
    SAMPLED = False
    TELEMETRY: dict[str, int] = {}

    def __init__(self, reference=None, vehicle: MultirotorModel | None = None, **params):
        self._init_params(params)
        self.reference = reference if reference is not None else Hover()
        self.vehicle = vehicle
        self.notes: list[str] = []
        self._resolve_vehicle(vehicle)
        self._check()
        self.telemetry: dict[str, np.ndarray] = {}
        self.reset()

    def _resolve_vehicle(self, vehicle) -> None:
        """Every unset vehicle parameter from ``vehicle``; the allocation path (eq 4/11 or the model's B)."""
        published = vehicle.published["constants"] if vehicle is not None and vehicle.published else {}
        for k, v in published.items():
            if k in self.PARAMS and getattr(self, k) is None:
                setattr(self, k, self.PARAMS[k].coerce(k, list(v) if isinstance(v, tuple) else v))
        if vehicle is not None and not published:
            I = np.asarray(vehicle.inertia, float)
            for k, v in (("mass", vehicle.mass), ("gravity", vehicle.gravity),
                         ("inertia", np.diag(I).tolist()), ("inertia_products", [I[0, 1], I[0, 2], I[1, 2]])):
                if k in self.PARAMS and getattr(self, k) is None:
                    setattr(self, k, self.PARAMS[k].coerce(k, v))
        if "inertia_products" in self.PARAMS and self.inertia_products is None:
            self.inertia_products = np.zeros(3)
        missing = [k for k in ("mass", "inertia", "gravity") if getattr(self, k) is None]
        self.eq4 = self.arm is not None and self.kappa is not None
        if self.eq4:
            missing += [k for k in _EQ4_KEYS if getattr(self, k) is None]
        elif vehicle is None:
            missing += ["arm", "kappa"]
        if missing:
            raise ParamError(f"{type(self).__name__} needs the vehicle it flies (vehicle=, the runner passes the "
                             f"model's) or explicit {', '.join(missing)}")
        products = getattr(self, "inertia_products", None)
        self.full_inertia = products is not None and bool(np.any(products))
        self.inertia_tensor = inertia_matrix(self.inertia, products if products is not None else (0.0, 0.0, 0.0))
        if self.eq4:
            self._M = mixer_matrix(self.arm, self.kappa)
            self.n = 4
            lo, hi = self.kf * self.omega_min ** 2, self.kf * self.omega_max ** 2
            self.f_range = np.array([[lo, hi]] * 4)
        else:
            self._M = np.asarray(vehicle.allocation, float)
            self.n = self._M.shape[1]
            self.f_range = np.asarray(vehicle.ctrl_range, float).copy()
            if self.kf is not None and self.omega_max is not None:
                self.f_range[:] = [self.kf * (self.omega_min or 0.0) ** 2, self.kf * self.omega_max ** 2]
            self._Mpinv = np.linalg.pinv(self._M)
        self.f_hover = np.linalg.pinv(self._M) @ np.array([self.mass * self.gravity, 0.0, 0.0, 0.0])
        if not published and vehicle is not None:
            self.notes.append(f"{type(self).__name__}: mass {self.mass:.6g} kg, inertia and the {self.n}-actuator "
                              "allocation from the model (paper 001's constants are for its own vehicle only)")

    def _check(self) -> None:
        if self.eq4 and self.omega_min > self.omega_max:
            raise ParamError(f"omega_min = {self.omega_min:g} exceeds omega_max = {self.omega_max:g}")

    def reset(self) -> None:
        self.telemetry = {}

    _Minv = None  # eq 11's M⁻¹, once (the cascade's allocation)


class _Cascade(_QuadLaw):
    """Position loop → eq 12–14 → attitude loop → U → eq 11 (shared by PD and SMC), for one state or a
    batch's cases: :func:`_cascade_rows`, compiled, row by row (so a case gives the same bits alone as in
    a batch).  Each law's own equations are its two row functions (``_position_z`` and ``_torques``)."""

    TELEMETRY = {"euler": 3, "euler_des": 3, "accel_des": 3, "u_demand": 4, "u_cmd": 4, "u_alloc": 4,
                 "rotor_speed": 4, "sat_angle": 2, "sat_u1": 1, "sat_torque": 3, "sat_rotor": 4}
    CASE_AXIS = True  # compute() takes one state or a batch's (N, ...) states (see stack)
    SMC = False

    def _resolve_vehicle(self, vehicle) -> None:
        super()._resolve_vehicle(vehicle)
        if self.u1_range is None:
            self.u1_range = np.array(collective_range(self._M, self.f_range))
        if self.torque_max is None:
            self.torque_max = moment_authority(self._M, self.f_range, self.f_hover)
        if not self.eq4:  # the model's N actuators; no rotor speeds without K_F
            self.TELEMETRY = {k: (self.n if k == "sat_rotor" else w) for k, w in type(self).TELEMETRY.items()
                              if k != "rotor_speed"}
        _cascade_kernel()  # compiled (or loaded from numba's cache) now, not inside a run's loop

    def _check(self) -> None:
        super()._check()
        if self.u1_range[0] > self.u1_range[1]:
            raise ParamError(f"u1_range = {self.u1_range.tolist()} must be [low, high] with low <= high")

    def reset(self) -> None:
        super().reset()
        self._P = self._stacked  # a single law's row is built from its parameters at its first sample
        self._memory = None  # (N, MEMORY) per case: the desired angles' differences (see _cascade_rows)

    _stacked = None  # the rows of a law stacked over a case axis (stack)

    def _row_params(self) -> np.ndarray:
        """P (1, W) of :func:`_cascade_rows`: this law's gains, vehicle constants, clips and allocation."""
        n = self.n
        P = np.zeros((1, C_ALLOC + 10 * n))
        p = P[0]
        if self.SMC:
            p[C_KP:C_KP + 2], p[C_KD:C_KD + 2] = self.kp_pos, self.kd_pos
            p[C_GAIN1:C_GAIN1 + 3], p[C_GAIN2:C_GAIN2 + 3] = self.k_att, self.lam_att
            p[C_EPS:C_EPS + 3], p[C_KZ], p[C_LAMZ], p[C_EPSZ] = self.eps_att, self.k_z, self.lam_z, self.eps_z
            p[C_TILT] = 1.0                                                               # eq 18: m(g + …)/(cφ cθ)
        else:
            p[C_KP:C_KP + 3], p[C_KD:C_KD + 3] = self.kp_pos, self.kd_pos
            p[C_GAIN1:C_GAIN1 + 3], p[C_GAIN2:C_GAIN2 + 3] = self.kp_att, self.kd_att
            p[C_TILT] = 1.0 if self.tilt_compensation else 0.0
        p[C_MASS], p[C_G] = self.mass, self.gravity
        p[C_I:C_I + 3], p[C_IT:C_IT + 9] = self.inertia, np.asarray(self.inertia_tensor, float).ravel()
        p[C_ANGLE], p[C_U1:C_U1 + 2], p[C_TMAX] = self.angle_max, self.u1_range, self.torque_max
        if self.eq4:  # eq 11: Ω² = M⁻¹ U / K_F, clipped to [Ω_min², Ω_max²]
            if self._Minv is None:
                self._Minv = np.linalg.inv(self._M)
            p[C_KF], p[C_W2:C_W2 + 2] = self.kf, (self.omega_min * self.omega_min, self.omega_max * self.omega_max)
            p[C_ALLOC:C_ALLOC + 4 * n] = self._Minv.ravel()
        else:  # the bounded pseudo-inverse of the model's B, clipped to the actuators' range
            p[C_ALLOC:C_ALLOC + 4 * n] = self._Mpinv.ravel()
        p[C_ALLOC + 4 * n:C_ALLOC + 8 * n] = np.asarray(self._M, float).ravel()
        p[C_ALLOC + 8 * n:] = self.f_range.ravel()
        return P

    def _flags(self) -> int:
        """The switches every row of a batch shares (:func:`_cascade_rows`' ``flags``)."""
        return ((F_SMC if self.SMC else 0) | (F_LIMITS if self.limits else 0) | (F_FEEDFORWARD if self.feedforward else 0)
                | (F_DERIVATIVES if self.desired_derivatives != "none" else 0) | (F_EQ4 if self.eq4 else 0)
                | (F_FULL_INERTIA if self.full_inertia else 0))

    @classmethod
    def stack(cls, laws: list) -> "_Cascade | None":
        """One law over the case axis of ``laws`` (see :meth:`DeclaredParams.stack`): their parameter rows
        P, one when equal, else (N, W); None when their references, actuator counts or switches (limits,
        feedforward, desired derivatives, eq 4 or the model's allocation, full inertia) differ."""
        import copy

        first = laws[0]
        if (any(type(x) is not cls for x in laws) or not same_reference(laws)
                or any(x.n != first.n or x._flags() != first._flags() for x in laws)):
            return None
        law = copy.copy(first)
        rows = [x._row_params() for x in laws]
        law._stacked = rows[0] if all(np.array_equal(r, rows[0]) for r in rows[1:]) else np.concatenate(rows)
        law.reset()
        return law

    telemetry_packed = None  # until the first compute

    def compute(self, t: float, state: QuadrotorState) -> np.ndarray:
        """Eq 10–21 (:func:`_cascade_rows`) for one state (arrays (3,), (4,)) or a batch's (N, 3), (N, 4)."""
        ref = self.reference(t)
        if self._P is None:
            self._P = self._row_params()
        one = state.pos.ndim == 1
        if one:
            pos, vel, quat, omega = state.pos[None], state.vel[None], state.quat[None], state.omega[None]
        else:
            pos, vel, quat, omega = state.pos, state.vel, state.quat, state.omega
        if self._memory is None:
            self._memory = np.zeros((pos.shape[0], MEMORY))
            self._memory[:, M_PREV_T] = np.nan  # no sample yet
        cols = _cascade_columns(self.n, self.eq4, self.SMC)
        out = np.empty((pos.shape[0], next(reversed(cols.values())).stop))
        _cascade_kernel()(pos, vel, quat, omega, ref.pos, ref.vel, ref.acc, float(ref.yaw), float(ref.yaw_rate),
                          float(ref.yaw_acc), float(t), self._P, self._flags(), self._memory, out)
        if one:
            out = out[0]
        self.telemetry = {k: out[..., c] for k, c in cols.items() if k != "f"}
        self.telemetry_packed = out[..., self.n:]
        self.telemetry_columns = _cascade_telemetry_columns(self.n, self.eq4, self.SMC)
        return out[..., cols["f"]]


class QuadPD(_Cascade):
    """Cascaded PD of eq 10–14 (Table III gains, no integral term); returns rotor thrusts f [N]."""

    PARAMS = {
        "kp_pos": Param("vec3", (5.0, 5.0, 10.0), "K_P for x, y, z [1/s²] (Table III)", low=0.0),
        "kd_pos": Param("vec3", (5.0, 5.0, 5.0), "K_D for x, y, z [1/s] (Table III)", low=0.0),
        "kp_att": Param("vec3", (11.0, 11.0, 11.0), "K_P for φ, θ, ψ [1/s²] (Table III)", low=0.0),
        "kd_att": Param("vec3", (6.0, 6.0, 6.0), "K_D for φ, θ, ψ [1/s] (Table III)", low=0.0),
        "tilt_compensation": Param("bool", False, "U1 = F_z / (cos φ cos θ) instead of F_z"),
        **_VEHICLE, **_CASCADE_LIMITS,
    }


class QuadSMC(_Cascade):
    """Sliding mode, eq 15–21 (Table IV; eq 21 with I_z), position x, y by the Table III PD."""

    TELEMETRY = {**_Cascade.TELEMETRY, "sliding": 4}
    SMC = True
    PARAMS = {
        "k_z": Param("float", 4.0, "switching gain k_z [m/s²] (Table IV)", low=0.0),
        "lam_z": Param("float", 4.0, "λ_z [1/s] (Table IV)", low=0.0),
        "eps_z": Param("float", 0.1, "smoothing ε_z [m/s] (Table IV)", low=0.0, strict_low=True),
        "k_att": Param("vec3", (22.0, 22.0, 22.0), "switching gains k_φ, k_θ, k_ψ [rad/s²] (Table IV)", low=0.0),
        "lam_att": Param("vec3", (4.0, 4.0, 4.0), "λ_φ, λ_θ, λ_ψ [1/s] (Table IV)", low=0.0),
        "eps_att": Param("vec3", (0.1, 0.1, 0.1), "smoothing ε_φ, ε_θ, ε_ψ [rad/s] (Table IV)", low=0.0,
                         strict_low=True),
        "kp_pos": Param("vec2", (5.0, 5.0), "position PD K_P for x, y [1/s²] (Table III)", low=0.0),
        "kd_pos": Param("vec2", (5.0, 5.0), "position PD K_D for x, y [1/s] (Table III)", low=0.0),
        **_VEHICLE, **_CASCADE_LIMITS,
    }


# ---- the cascade's row kernel (PD eq 10–14, SMC eq 15–21, eq 11 or the model's B) ---------------------------
#: columns of a row of :func:`_cascade_rows`' parameters P (C_ALLOC on: the allocation inverse A (n, 4),
#: the mixer M (4, n) and the actuators' range (n, 2), row-major)
(C_KP, C_KD, C_GAIN1, C_GAIN2, C_EPS, C_KZ, C_LAMZ, C_EPSZ, C_TILT, C_MASS, C_G, C_I, C_IT, C_ANGLE, C_U1, C_TMAX,
 C_KF, C_W2, C_ALLOC) = 0, 3, 6, 9, 12, 15, 16, 17, 18, 19, 20, 21, 24, 33, 34, 36, 37, 38, 40
#: the switches of a batch (bits of ``flags``)
F_SMC, F_LIMITS, F_FEEDFORWARD, F_DERIVATIVES, F_EQ4, F_FULL_INERTIA = 1, 2, 4, 8, 16, 32
#: a case's memory: the previous sample's time (NaN: none yet) and clipped (φ_d, θ_d), whether a previous
#: rate exists, that rate, and the rates and accelerations of φ_d, θ_d in use
M_PREV_T, M_PREV_ANG, M_HAS_RATE, M_PREV_RATE, M_RATE_D, M_ACC_D, MEMORY = 0, 1, 3, 4, 6, 8, 10


@functools.lru_cache(maxsize=None)
def _cascade_columns(n: int, eq4: bool, smc: bool) -> dict[str, slice]:
    """Where each output of :func:`_cascade_rows` lies in a row of ``out`` (n actuators); the order of the
    laws' telemetry, rotor speeds only with eq 11, the sliding variables only for the SMC."""
    widths = {"f": n, "euler": 3, "euler_des": 3, "accel_des": 3, "u_demand": 4, "u_cmd": 4, "u_alloc": 4,
              **({"rotor_speed": 4} if eq4 else {}), "sat_angle": 2, "sat_u1": 1, "sat_torque": 3, "sat_rotor": n,
              **({"sliding": 4} if smc else {})}
    cols, start = {}, 0
    for name, w in widths.items():
        cols[name], start = slice(start, start + w), start + w
    return cols


@functools.lru_cache(maxsize=None)
def _cascade_telemetry_columns(n: int, eq4: bool, smc: bool) -> dict[str, slice]:
    return {k: slice(c.start - n, c.stop - n) for k, c in _cascade_columns(n, eq4, smc).items() if k != "f"}


def _clip_flag(x, lo, hi):
    """(x clipped to [lo, hi], −1 / +1 / 0 for the lower / upper clip / none); a NaN stays NaN, flags 0."""
    if x < lo:
        return lo, -1.0
    if x > hi:
        return hi, 1.0
    return x, 0.0


def _cascade_rows(pos, vel, quat, omega, ref_pos, ref_vel, ref_acc, yaw_d, yaw_rate_d, yaw_acc_d, t, P, flags,
                  memory, out):
    """The PD (eq 10–14) or SMC (eq 15–21) cascade for each row i (case) of the state arrays: rotor thrusts
    f and telemetry into ``out[i]`` (:func:`_cascade_columns`), the desired angles' differences in
    ``memory[i]`` (``M_*``).  ``P`` (C, W): the law's row (C = 1, every row) or row i's own (C = N).
    Scalar arithmetic in the order of the equations, one row alone the same bits as in a batch; compiled by
    numba (:func:`_cascade_kernel`)."""
    smc, limits, ff = flags & F_SMC != 0, flags & F_LIMITS != 0, flags & F_FEEDFORWARD != 0
    derivatives, eq4, full = flags & F_DERIVATIVES != 0, flags & F_EQ4 != 0, flags & F_FULL_INERTIA != 0
    n = (P.shape[1] - C_ALLOC) // 10
    A, MX, FR = C_ALLOC, C_ALLOC + 4 * n, C_ALLOC + 8 * n
    EUL, EULD, ACC, UD, UC, UA = n, n + 3, n + 6, n + 9, n + 13, n + 17
    RS = n + 21
    SA = RS + 4 if eq4 else RS
    SU1, ST, SR = SA + 2, SA + 3, SA + 6
    SL = SR + n
    for i in range(pos.shape[0]):
        p = P[i if P.shape[0] > 1 else 0]
        o, mem = out[i], memory[i]
        phi, theta, psi = euler_zyx(quat[i, 0], quat[i, 1], quat[i, 2], quat[i, 3])     # eq 13
        wp, wq, wr = omega[i, 0], omega[i, 1], omega[i, 2]
        sf, cf, ct = math.sin(phi), math.cos(phi), math.cos(theta)
        tt = math.tan(theta)
        dphi, dth, dpsi = wp + sf * tt * wq + cf * tt * wr, cf * wq - sf * wr, (sf * wq + cf * wr) / ct   # eq 3
        # position loop: a_p (eq 10; the SMC's z by eq 15-18)
        ax = p[C_KP] * (ref_pos[0] - pos[i, 0]) + p[C_KD] * (ref_vel[0] - vel[i, 0])
        ay = p[C_KP + 1] * (ref_pos[1] - pos[i, 1]) + p[C_KD + 1] * (ref_vel[1] - vel[i, 1])
        if ff:
            ax, ay = ax + ref_acc[0], ay + ref_acc[1]
        s_z = 0.0
        if smc:
            e_z, e_z_dot = ref_pos[2] - pos[i, 2], ref_vel[2] - vel[i, 2]
            s_z = e_z_dot + p[C_LAMZ] * e_z                                                           # eq 15
            az = ref_acc[2] + p[C_LAMZ] * e_z_dot + p[C_KZ] * s_z / (abs(s_z) + p[C_EPSZ])         # eq 17-18
        else:
            az = p[C_KP + 2] * (ref_pos[2] - pos[i, 2]) + p[C_KD + 2] * (ref_vel[2] - vel[i, 2])
            if ff:
                az += ref_acc[2]
        # eq 12-14 with R = R_z(ψ): F = m R_z(ψ)ᵀ (a + g e₃), the desired angles clipped
        c, s = math.cos(psi), math.sin(psi)
        mass = p[C_MASS]
        fx, fy, fz = mass * (c * ax + s * ay), mass * (-s * ax + c * ay), mass * (az + p[C_G])
        ang0, ang1 = -math.atan2(fy, fz), math.atan2(fx, fz)
        o[SA] = o[SA + 1] = 0.0
        if limits:
            am = p[C_ANGLE]
            ang0, o[SA] = _clip_flag(ang0, -am, am)
            ang1, o[SA + 1] = _clip_flag(ang1, -am, am)
        # rates (and accelerations) of φ_d, θ_d: backward differences over the sample spacing
        rate0 = rate1 = acc0 = acc1 = 0.0
        if derivatives:
            prev_t = mem[M_PREV_T]
            if prev_t == prev_t and t > prev_t:  # a previous sample (not NaN), earlier
                dt = t - prev_t
                r0, r1 = (ang0 - mem[M_PREV_ANG]) / dt, (ang1 - mem[M_PREV_ANG + 1]) / dt
                if mem[M_HAS_RATE] != 0.0:
                    mem[M_ACC_D], mem[M_ACC_D + 1] = (r0 - mem[M_PREV_RATE]) / dt, (r1 - mem[M_PREV_RATE + 1]) / dt
                else:
                    mem[M_ACC_D], mem[M_ACC_D + 1] = 0.0, 0.0
                mem[M_RATE_D], mem[M_RATE_D + 1] = r0, r1
                mem[M_PREV_RATE], mem[M_PREV_RATE + 1], mem[M_HAS_RATE] = r0, r1, 1.0
            if not prev_t == prev_t or t > prev_t:
                mem[M_PREV_T], mem[M_PREV_ANG], mem[M_PREV_ANG + 1] = t, ang0, ang1
            rate0, rate1, acc0, acc1 = mem[M_RATE_D], mem[M_RATE_D + 1], mem[M_ACC_D], mem[M_ACC_D + 1]
        # attitude errors e_Θ = Θ_d − Θ (ψ wrapped), ė_Θ = Θ̇_d − Θ̇
        e0, e1, e2 = ang0 - phi, ang1 - theta, yaw_d - psi
        e2 = (e2 + math.pi) % (2.0 * math.pi) - math.pi
        ed0, ed1, ed2 = rate0 - dphi, rate1 - dth, yaw_rate_d - dpsi
        o[EUL], o[EUL + 1], o[EUL + 2] = phi, theta, psi
        o[EULD], o[EULD + 1], o[EULD + 2] = ang0, ang1, yaw_d
        o[ACC], o[ACC + 1], o[ACC + 2] = ax, ay, az
        # U1: F_z, or F_z / (cφ cθ) (PD's tilt compensation; the SMC's eq 18)
        o[UD] = fz / (math.cos(phi) * math.cos(theta)) if p[C_TILT] != 0.0 else fz
        if smc:  # eq 15, 19-21: I (Θ̈_d + λ ė + k s/(|s| + ε)) − the gyroscopic products (eq 21 with I_z)
            s0, s1, s2 = ed0 + p[C_GAIN2] * e0, ed1 + p[C_GAIN2 + 1] * e1, ed2 + p[C_GAIN2 + 2] * e2
            v0 = acc0 + p[C_GAIN2] * ed0 + p[C_GAIN1] * s0 / (abs(s0) + p[C_EPS])
            v1 = acc1 + p[C_GAIN2 + 1] * ed1 + p[C_GAIN1 + 1] * s1 / (abs(s1) + p[C_EPS + 1])
            v2 = yaw_acc_d + p[C_GAIN2 + 2] * ed2 + p[C_GAIN1 + 2] * s2 / (abs(s2) + p[C_EPS + 2])
            o[SL], o[SL + 1], o[SL + 2], o[SL + 3] = s_z, s0, s1, s2
        else:  # eq 10 on the angles: I (K_P e_Θ + K_D ė_Θ)
            v0 = p[C_GAIN1] * e0 + p[C_GAIN2] * ed0
            v1 = p[C_GAIN1 + 1] * e1 + p[C_GAIN2 + 1] * ed1
            v2 = p[C_GAIN1 + 2] * e2 + p[C_GAIN2 + 2] * ed2
        ix, iy, iz = p[C_I], p[C_I + 1], p[C_I + 2]
        if full:  # the inertia tensor: I v, and for the SMC eq 2's ω × I ω with the Euler rates
            it = C_IT
            t0 = p[it] * v0 + p[it + 1] * v1 + p[it + 2] * v2
            t1 = p[it + 3] * v0 + p[it + 4] * v1 + p[it + 5] * v2
            t2 = p[it + 6] * v0 + p[it + 7] * v1 + p[it + 8] * v2
            if smc:
                h0 = p[it] * dphi + p[it + 1] * dth + p[it + 2] * dpsi
                h1 = p[it + 3] * dphi + p[it + 4] * dth + p[it + 5] * dpsi
                h2 = p[it + 6] * dphi + p[it + 7] * dth + p[it + 8] * dpsi
                t0, t1, t2 = t0 + (dth * h2 - dpsi * h1), t1 + (dpsi * h0 - dphi * h2), t2 + (dphi * h1 - dth * h0)
        else:
            t0, t1, t2 = ix * v0, iy * v1, iz * v2
            if smc:
                t0, t1, t2 = (t0 - (iy - iz) * dth * dpsi, t1 - (iz - ix) * dphi * dpsi, t2 - (ix - iy) * dphi * dth)
        o[UD + 1], o[UD + 2], o[UD + 3] = t0, t1, t2
        # Table II's clips of U1 and the torques
        for b in range(4):
            o[UC + b] = o[UD + b]
        o[SU1] = o[ST] = o[ST + 1] = o[ST + 2] = 0.0
        if limits:
            tm = p[C_TMAX]
            o[UC], o[SU1] = _clip_flag(o[UD], p[C_U1], p[C_U1 + 1])
            for b in range(3):
                o[UC + 1 + b], o[ST + b] = _clip_flag(o[UD + 1 + b], -tm, tm)
        # allocation: eq 11 (Ω² = M⁻¹ U / K_F, clipped; f = K_F Ω²) or f = B⁺ U within the actuators' range
        for a in range(n):
            x = 0.0
            for b in range(4):
                x += p[A + 4 * a + b] * o[UC + b]
            o[SR + a] = 0.0
            if eq4:
                kf = p[C_KF]
                w2 = x / kf
                if limits:
                    w2, o[SR + a] = _clip_flag(w2, p[C_W2], p[C_W2 + 1])
                    o[RS + a] = math.sqrt(w2)
                else:
                    o[RS + a] = math.sqrt(w2 if not w2 < 0.0 else 0.0)
                o[a] = kf * w2
            else:
                if limits:
                    x, o[SR + a] = _clip_flag(x, p[FR + 2 * a], p[FR + 2 * a + 1])
                o[a] = x
        for b in range(4):                                                                # eq 4: U = M f
            x = 0.0
            for a in range(n):
                x += p[MX + n * b + a] * o[a]
            o[UA + b] = x


_CASCADE_KERNEL = None


def _cascade_kernel():
    """:func:`_cascade_rows` compiled once per process (cached on disk by numba; plain Python without
    numba), for the argument types the runs pass, at a law's construction (not in a timed loop)."""
    global _CASCADE_KERNEL
    if _CASCADE_KERNEL is None:
        if not _compilable():  # pragma: no cover - numba is a dependency
            return _cascade_rows
        import numba

        kernel = numba.njit(cache=True, nogil=True)(_cascade_rows)
        state, quat = np.zeros((1, 3)), np.array([[1.0, 0.0, 0.0, 0.0]])
        P, memory, out = np.ones((1, C_ALLOC + 40)), np.zeros((1, MEMORY)), np.zeros((1, 48))
        ref = np.zeros(3)
        for writable in (True, False):  # a trajectory's own arrays; a run's read-only table rows
            ref.setflags(write=writable)
            kernel(state, state, quat, state, ref, ref, ref, 0.0, 0.0, 0.0, 0.0, P, 0, memory, out)
        _CASCADE_KERNEL = kernel
    return _CASCADE_KERNEL


#: columns of :func:`_lqr_rows`' per-row parameters P[c, a] (actuator a) and outputs out[i]
P_K, P_HOVER, P_LO, P_HI, P_M = 0, 12, 13, 14, 15


@functools.lru_cache(maxsize=None)
def _out_columns(n: int) -> dict[str, slice]:
    """Where each output of :func:`_lqr_rows` lies in a row of ``out`` (n actuators)."""
    widths = {"f": n, "u_demand": n, "sat_rotor": n, "state_error": 12, "euler": 3, "u_alloc": 4}
    cols, start = {}, 0
    for name, w in widths.items():
        cols[name], start = slice(start, start + w), start + w
    return cols


@functools.lru_cache(maxsize=None)
def _telemetry_columns(n: int) -> dict[str, slice]:
    """QuadLQR's telemetry within its packed row (the outputs of :func:`_lqr_rows` after the thrusts)."""
    return {k: slice(c.start - n, c.stop - n) for k, c in _out_columns(n).items() if k != "f"}


def _lqr_rows(pos, vel, quat, omega, ref_pos, ref_vel, yaw_d, yaw_rate_d, P, limits, out):
    """Eq 8–9 for each row i (case) of the state arrays (N, 3)/(N, 4), written once for one case and many:
    x by eq 8 (ZYX angles of eq 13, Euler rates of eq 3), e = x − x_ref, f = f_hover − K e, the rotor clip
    f ∈ [lo, hi] with its flags, and the wrench U = M f (eq 4).

    ``P`` (C, n, 19): per actuator a its row of K, f_hover, lo, hi and column of M (``P_*``); C = 1 (one
    law for every row) or N (row i's own).  ``out`` (N, 3n + 19): the columns of :func:`_out_columns`.
    Scalar arithmetic only, in a fixed order, so a row gives the same bits alone as in a batch; compiled
    by numba (:func:`_lqr_kernel`)."""
    n = P.shape[1]
    F, FD, SAT, E, EUL, U = 0, n, 2 * n, 3 * n, 3 * n + 12, 3 * n + 15
    for i in range(pos.shape[0]):
        c = i if P.shape[0] > 1 else 0
        phi, theta, psi = euler_zyx(quat[i, 0], quat[i, 1], quat[i, 2], quat[i, 3])     # eq 13
        p, q, r = omega[i, 0], omega[i, 1], omega[i, 2]
        sf, cf, ct = math.sin(phi), math.cos(phi), math.cos(theta)
        tt = math.tan(theta)
        o = out[i]
        # e = x − x_ref (eq 8), x_ref = [p_d, v_d, 0, 0, ψ_d, 0, 0, ψ̇_d]; Euler rates by eq 3
        for j in range(3):
            o[E + j] = pos[i, j] - ref_pos[j]
            o[E + 3 + j] = vel[i, j] - ref_vel[j]
        o[E + 6], o[E + 7] = phi, theta
        o[E + 8] = (psi - yaw_d + math.pi) % (2.0 * math.pi) - math.pi                    # wrapped
        o[E + 9] = p + sf * tt * q + cf * tt * r
        o[E + 10] = cf * q - sf * r
        o[E + 11] = (sf * q + cf * r) / ct - yaw_rate_d
        o[EUL], o[EUL + 1], o[EUL + 2] = phi, theta, psi
        for a in range(n):                                                                # eq 9
            s = 0.0
            for j in range(12):
                s += P[c, a, P_K + j] * o[E + j]
            fa = P[c, a, P_HOVER] - s
            o[FD + a] = fa
            o[SAT + a] = 0.0
            if limits:  # the rotor range; a NaN stays NaN and flags nothing
                if fa < P[c, a, P_LO]:
                    fa, o[SAT + a] = P[c, a, P_LO], -1.0
                elif fa > P[c, a, P_HI]:
                    fa, o[SAT + a] = P[c, a, P_HI], 1.0
            o[F + a] = fa
        for b in range(4):                                                                # eq 4: U = M f
            s = 0.0
            for a in range(n):
                s += P[c, a, P_M + b] * o[F + a]
            o[U + b] = s


_LQR_KERNEL = None


def _lqr_kernel():
    """:func:`_lqr_rows` compiled once per process (cached on disk by numba; plain Python without numba).
    It is compiled (or loaded) here, for the argument types the runs pass, so that a law's construction,
    not its first sample in a timed loop, pays for it."""
    global _LQR_KERNEL
    if _LQR_KERNEL is None:
        if not _compilable():  # pragma: no cover - numba is a dependency
            return _lqr_rows
        import numba

        kernel = numba.njit(cache=True, nogil=True)(_lqr_rows)
        state, P, out = np.zeros((1, 3)), np.zeros((1, 4, 19)), np.zeros((1, 31))
        quat = np.array([[1.0, 0.0, 0.0, 0.0]])
        ref = np.zeros(3)
        kernel(state, state, quat, state, ref, ref, 0.0, 0.0, P, True, out)  # a trajectory's own arrays
        ref.setflags(write=False)
        kernel(state, state, quat, state, ref, ref, 0.0, 0.0, P, True, out)  # a run's read-only table rows
        _LQR_KERNEL = kernel
    return _LQR_KERNEL


class QuadLQR(_QuadLaw):
    """Full-state LQR, eq 7–9: f = f_hover − K (x − x_ref); K published (eq 22–24, on paper 001's vehicle only)
    or from the CARE on the model's hover linearisation."""

    TELEMETRY = {"euler": 3, "state_error": 12, "u_demand": 4, "u_alloc": 4, "sat_rotor": 4}
    CASE_AXIS = True  # compute() takes one state or a batch's (N, ...) states (see stack)
    PARAMS = {
        "gain": Param("str", None, "K: the paper's eq 22–24 ('published', paper 001's vehicle only) or solved "
                      "from q_diag, r ('riccati'); default: published on the paper's vehicle, riccati elsewhere",
                      choices=("published", "riccati")),
        "q_diag": VecParam("vec", LQR_Q, "diagonal of Q for x = [x y z ẋ ẏ ż φ θ ψ φ̇ θ̇ ψ̇] ('riccati')",
                           low=0.0, size=12),
        "r": Param("float", None, "R = r I [1/N²] ('riccati'); default: 1000 on paper 001's vehicle, else the same "
                   "weight per actuator relative to its scale (LQR_R_THRUST)", low=0.0, strict_low=True),
        **_VEHICLE,
    }

    def __init__(self, reference=None, vehicle: MultirotorModel | None = None, **params):
        super().__init__(reference, vehicle, **params)
        published = vehicle.published if vehicle is not None else None
        if self.gain == "published" and not published:
            raise ParamError("gain = 'published' is paper 001's K for its Crazyflie; this model is another vehicle: "
                             "use gain = 'riccati' (the default here)")
        if self.gain is None:
            self.gain = "published" if published and self.eq4 else "riccati"
        if self.gain == "published":
            self.K = np.array(published["K"])
        else:
            A, B = hover_linearisation(self.mass, self.inertia_tensor, self.arm, self.kappa, self.gravity,
                                       None if self.eq4 else self._M)
            self.K = lqr_gain(self.q_diag, self._weights(published), A, B)
            if not published:
                self.notes.append(f"QuadLQR: gain designed from the model (Riccati on its hover linearisation, "
                                  f"Q = diag{tuple(self.q_diag.tolist())}, R = diag of {np.round(self._weights(None), 6).tolist()})")
        _lqr_kernel()  # compiled (or loaded from numba's cache) now, not inside a run's loop
        if self.eq4:
            self.hover_thrust = self.mass * self.gravity / 4.0
            self.f_lo, self.f_hi = self.kf * self.omega_min ** 2, self.kf * self.omega_max ** 2
        else:
            self.hover_thrust = self.f_hover
            self.f_lo, self.f_hi = self.f_range[:, 0], self.f_range[:, 1]
            self.TELEMETRY = {**type(self).TELEMETRY, "u_demand": self.n, "sat_rotor": self.n}

    def _weights(self, published):
        """R: r I (r = LQR_R on the paper's vehicle); elsewhere Bryson's rule on each actuator's scale."""
        if self.r is not None or published:
            return self.r if self.r is not None else LQR_R
        # an actuator that gives no thrust at hover (a moment motor) is scaled by the moment of a quarter of
        # the weight at the radius of gyration ρ = sqrt(mean I / m), per unit of its moment gain
        # — or by its range where that is smaller (Bryson: the largest control it may take)
        rho = math.sqrt(float(np.mean(self.inertia)) / self.mass)
        moment = 0.25 * self.mass * self.gravity * rho / np.maximum(np.abs(self._M[1:]).max(axis=0), 1e-300)
        lo, hi = self.f_range.T
        moment = np.minimum(moment, np.where(np.isfinite(hi - lo), 0.5 * (hi - lo), np.inf))
        scale = np.where(np.abs(self.f_hover) > 1e-9 * np.abs(self.f_hover).max(), np.abs(self.f_hover), moment)
        return LQR_R * (LQR_R_THRUST / scale) ** 2

    def _row_params(self) -> np.ndarray:
        """P (1, n, 19) of :func:`_lqr_rows`: this law's K, f_hover, rotor range and M, per actuator."""
        n = self.n
        P = np.empty((1, n, 19))
        P[0, :, P_K:P_HOVER] = np.asarray(self.K, float)
        for col, v in ((P_HOVER, self.hover_thrust), (P_LO, self.f_lo), (P_HI, self.f_hi)):
            P[0, :, col] = v
        P[0, :, P_M:] = np.asarray(self._M, float).T
        return P

    @classmethod
    def stack(cls, laws: list) -> "QuadLQR | None":
        """One QuadLQR over the case axis of ``laws`` (see :meth:`DeclaredParams.stack`).  Every parameter
        but ``limits`` acts through K, f_hover, the rotor range and M, so those are what is stacked: one
        P (1, n, 19) when the cases' are equal, else (N, n, 19).  None when the laws' references, actuator
        counts or ``limits`` differ."""
        import copy

        first = laws[0]
        if (any(type(x) is not cls for x in laws) or not same_reference(laws)
                or any(x.n != first.n or x.limits != first.limits for x in laws)):
            return None
        law = copy.copy(first)
        rows = [x._row_params() for x in laws]
        law._P = rows[0] if all(np.array_equal(r, rows[0]) for r in rows[1:]) else np.concatenate(rows)
        return law

    _P = None
    telemetry_packed = None  # until the first compute

    def compute(self, t: float, state: QuadrotorState) -> np.ndarray:
        """Eq 8–9 (:func:`_lqr_rows`) for one state (arrays (3,), (4,)) or a batch's (N, 3), (N, 4)."""
        ref = self.reference(t)
        if self._P is None:
            self._P = self._row_params()
        if state.pos.ndim == 1:
            pos, vel, quat, omega = state.pos[None], state.vel[None], state.quat[None], state.omega[None]
        else:
            pos, vel, quat, omega = state.pos, state.vel, state.quat, state.omega
        out = np.empty((pos.shape[0], 3 * self.n + 19))
        _lqr_kernel()(pos, vel, quat, omega, ref.pos, ref.vel, float(ref.yaw), float(ref.yaw_rate), self._P,
                      bool(self.limits), out)
        if state.pos.ndim == 1:
            out = out[0]
        cols = _out_columns(self.n)
        self.telemetry = {k: out[..., c] for k, c in cols.items() if k != "f"}
        self.telemetry_packed, self.telemetry_columns = out[..., self.n:], _telemetry_columns(self.n)
        return out[..., cols["f"]]


class OpenLoopThrust(DeclaredParams):
    """Open-loop rotor thrusts f_i(t) = bias_i + amplitude_i sin(2π frequency_i t + phase_i) [N] (cross-checks).

    The vehicle is open-loop unstable: keep horizons short (≲ 1 s).
    """

    VEHICLE = "crazyflie"
    SAMPLED = False
    TELEMETRY: dict[str, int] = {}
    PARAMS = {
        "bias": VecParam("vec", None, "constant thrust per rotor [N]; default: the vehicle's hover controls "
                         "(m g/4 on paper 001's vehicle)", size=4),
        "amplitude": VecParam("vec", (5e-4, -4e-4, 3e-4, 2e-4), "sinusoid amplitude per rotor [N]", size=4),
        "frequency": VecParam("vec", (1.0, 1.7, 2.3, 3.1), "sinusoid frequency per rotor [Hz]", low=0.0, size=4),
        "phase": VecParam("vec", (0.0, 0.5, 1.0, 1.5), "sinusoid phase per rotor [rad]", size=4),
    }

    def __init__(self, reference=None, vehicle: MultirotorModel | None = None, **params):
        self._init_params(params)
        self.reference = reference  # unused: open loop
        if self.bias is None:
            if vehicle is None:
                raise ParamError("OpenLoopThrust needs the vehicle it flies (vehicle=) or an explicit bias")
            c = vehicle.published["constants"] if vehicle.published else None
            hover = (np.full(4, c["mass"] * c["gravity"] / 4.0) if c else
                     np.linalg.pinv(vehicle.allocation) @ np.array([vehicle.mass * vehicle.gravity, 0.0, 0.0, 0.0]))
            self.bias = self.PARAMS["bias"].coerce("bias", hover.tolist())
        self.telemetry: dict[str, np.ndarray] = {}

    def reset(self) -> None:
        """No internal state."""

    def compute(self, t: float, state=None) -> np.ndarray:
        return self.bias + self.amplitude * np.sin(2.0 * np.pi * self.frequency * t + self.phase)
