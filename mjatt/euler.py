"""Euler angles of paper 002 (Fang & Wen, PLOS ONE 20(7) e0328622, 2025) and their kinematics.

Pure numpy (controllers import this; it must never import mujoco).

**Angles.**  Θ = (φ roll, ψ yaw, θ pitch), in this order everywhere in mjatt (the paper's order).
The paper rotates "in the sequence of pitch, yaw, and roll": starting from the inertial frame OXYZ
(mjatt's world frame), the body frame is reached by rotating by θ about Y (pitch), then by ψ about the
new z (yaw), then by φ about the new x (roll).  As a body → world rotation (the mjatt convention,
``v_world = R_bw v_body``, quaternion w-first)::

    R_bw(Θ) = R_y(θ) R_z(ψ) R_x(φ),        q(Θ) = q_y(θ) ⊗ q_z(ψ) ⊗ q_x(φ)

with R_a(α) the right-handed rotation by α about axis a.  Body axes: roll about x (1), pitch about
y (2), yaw about z (3).

**Kinematics.**  Paper eq 4–5 (formulas lost in extraction; re-derived here from the sequence above)::

    Θ̇ = R(Θ) ω,   R(Θ) = (1/cos ψ) [[cos ψ, −cos φ sin ψ,  sin φ sin ψ],
                                     [0,      sin φ cos ψ,  cos φ cos ψ],
                                     [0,      cos φ,       −sin φ      ]]

    R(Θ)⁻¹ = [[1, 0,      sin ψ      ],          (ω = R⁻¹ Θ̇, defined everywhere)
              [0, sin φ,  cos φ cos ψ],
              [0, cos φ, −sin φ cos ψ]]

ω is the body-frame rate [rad/s].  R is singular at ψ = ±90° (gimbal lock): :func:`euler_rates_matrix`,
:func:`euler_rates` and :func:`quat_to_euler` raise :class:`EulerSingularityError` when |ψ| is within
``margin`` of 90°, never return NaN.  :func:`body_rates_matrix` (R⁻¹) is regular everywhere.
tests/test_dual_loop.py checks R against a finite-difference rotation.
"""

from __future__ import annotations

import math

import numpy as np

from mjatt.errors import EulerSingularityError
from mjatt.rotations import qmul

__all__ = [
    "DEFAULT_MARGIN",
    "EulerSingularityError",
    "body_rates",
    "body_rates_matrix",
    "body_rates_matrix_dot",
    "body_rates_dot_scalar",
    "body_rates_scalar",
    "check_yaw",
    "euler_rates",
    "euler_rates_scalar",
    "euler_rates_matrix",
    "euler_to_matrix",
    "euler_to_quat",
    "quat_to_euler",
    "quat_to_euler_scalar",
    "wrap_angle",
    "wrap_scalar",
]

#: default distance from ψ = ±90° at which the Euler description is refused [rad] (1°; 1/cos ψ ≤ 57)
DEFAULT_MARGIN = math.radians(1.0)




def check_yaw(psi, margin: float = DEFAULT_MARGIN) -> None:
    """Raise :class:`EulerSingularityError` if any |ψ| ≥ 90° − ``margin`` (ψ in rad; scalar or array)."""
    if isinstance(psi, float):  # one angle: the controllers' per-sample path
        if not abs(psi) < 0.5 * math.pi - margin:
            _refuse(abs(psi), margin)
        return
    psi = np.asarray(psi, dtype=float)
    if not np.all(np.isfinite(psi)):
        raise EulerSingularityError("yaw angle psi is not finite")
    worst = float(np.max(np.abs(psi))) if psi.size else 0.0
    if worst >= 0.5 * math.pi - margin:
        _refuse(worst, margin)


def _refuse(worst: float, margin: float):
    if not math.isfinite(worst):
        raise EulerSingularityError("yaw angle psi is not finite")
    raise EulerSingularityError(
        f"yaw angle psi = {math.degrees(worst):.4f} deg is within {math.degrees(margin):g} deg of +-90 deg: "
        "the roll/yaw/pitch angles (pitch -> yaw -> roll) are singular there (R(Theta) has 1/cos psi)")


def wrap_angle(a):
    """Angles wrapped into [−π, π)."""
    return (np.asarray(a, dtype=float) + math.pi) % (2.0 * math.pi) - math.pi


# ---- one sample as Python floats: the scalar forms (plain arithmetic and libm only; controllers.dual_loop
# compiles these very functions with numba for its laws' kernels, so both give the same bits) ----------------
def wrap_scalar(a: float) -> float:
    """:func:`wrap_angle` of one float (Python's float modulo, as numpy's)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def quat_to_euler_scalar(w, x, y, z, margin):
    """(φ, ψ, θ, code) of one w-first quaternion, as :func:`quat_to_euler` (normalised first; cos ψ as
    √(R22² + R23²)): code 0, 1 for a zero or non-finite quaternion, 2 when |ψ| is within ``margin`` of 90°
    (ψ then returned, the others 0)."""
    n = math.sqrt(w * w + x * x + y * y + z * z)
    if not (0.0 < n < math.inf):
        return 0.0, 0.0, 0.0, 1
    w, x, y, z = w / n, x / n, y / n, z / n
    r22, r23 = 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)
    psi = math.atan2(2.0 * (x * y + w * z), math.sqrt(r22 * r22 + r23 * r23))
    if not abs(psi) < 0.5 * math.pi - margin:
        return 0.0, psi, 0.0, 2
    return math.atan2(-r23, r22), psi, math.atan2(-2.0 * (x * z - w * y), 1.0 - 2.0 * (y * y + z * z)), 0


def euler_rates_scalar(phi, psi, w):
    """Θ̇ = R(Θ) ω of :func:`euler_rates` for one sample (ψ already checked), ``w`` a 3-sequence."""
    cf, sf = math.cos(phi), math.sin(phi)
    a = cf * w[1] - sf * w[2]
    return w[0] - math.tan(psi) * a, sf * w[1] + cf * w[2], a / math.cos(psi)


def body_rates_scalar(phi, psi, v):
    """R(Θ)⁻¹ v (:func:`body_rates_matrix` times v) for one sample."""
    cf, sf, cp, sp = math.cos(phi), math.sin(phi), math.cos(psi), math.sin(psi)
    return v[0] + sp * v[2], sf * v[1] + cf * cp * v[2], cf * v[1] + -sf * cp * v[2]


def body_rates_dot_scalar(phi, psi, dphi, dpsi, v):
    """(d/dt R(Θ)⁻¹) v (:func:`body_rates_matrix_dot` times v) for one sample."""
    cf, sf, cp, sp = math.cos(phi), math.sin(phi), math.cos(psi), math.sin(psi)
    return (cp * dpsi * v[2], cf * dphi * v[1] + (-sf * cp * dphi - cf * sp * dpsi) * v[2],
            -sf * dphi * v[1] + (-cf * cp * dphi + sf * sp * dpsi) * v[2])


def _half_axis(angle, axis: int) -> np.ndarray:
    angle = np.asarray(angle, dtype=float)
    q = np.zeros(angle.shape + (4,))
    q[..., 0] = np.cos(0.5 * angle)
    q[..., 1 + axis] = np.sin(0.5 * angle)
    return q


def euler_to_quat(euler) -> np.ndarray:
    """q(Θ) = q_y(θ) ⊗ q_z(ψ) ⊗ q_x(φ), w-first, body → world; ``euler`` (..., 3) = (φ, ψ, θ) [rad]."""
    e = np.asarray(euler, dtype=float)
    phi, psi, theta = e[..., 0], e[..., 1], e[..., 2]
    return qmul(qmul(_half_axis(theta, 1), _half_axis(psi, 2)), _half_axis(phi, 0))


def euler_to_matrix(euler) -> np.ndarray:
    """R_bw(Θ) = R_y(θ) R_z(ψ) R_x(φ) (one Θ, (3,) → (3, 3))."""
    phi, psi, theta = np.asarray(euler, dtype=float)
    cf, sf, cp, sp = math.cos(phi), math.sin(phi), math.cos(psi), math.sin(psi)
    ct, st = math.cos(theta), math.sin(theta)
    return np.array([
        [ct * cp, -ct * sp * cf + st * sf, ct * sp * sf + st * cf],
        [sp, cp * cf, -cp * sf],
        [-st * cp, st * sp * cf + ct * sf, -st * sp * sf + ct * cf],
    ])


def quat_to_euler(q, margin: float | None = DEFAULT_MARGIN) -> np.ndarray:
    """Θ = (φ, ψ, θ) [rad] of a w-first body → world quaternion (..., 4) → (..., 3).

    From R_bw = R_y(θ) R_z(ψ) R_x(φ): R₂₁ = sin ψ, R₂₂ = cos ψ cos φ, R₂₃ = −cos ψ sin φ,
    R₁₁ = cos θ cos ψ, R₃₁ = −sin θ cos ψ, so ψ = asin R₂₁ ∈ [−90°, 90°], φ = atan2(−R₂₃, R₂₂),
    θ = atan2(−R₃₁, R₁₁), each in (−π, π].  ``q`` need not be unit (it is normalised); q and −q give
    the same angles.  Raises :class:`EulerSingularityError` within ``margin`` [rad] of ψ = ±90°
    (``margin=None``: never; the result is then finite but φ, θ are arbitrary at the lock).
    """
    q = np.asarray(q, dtype=float)
    if q.ndim == 1:  # one quaternion: scalar arithmetic, ~10x faster
        phi, psi, theta, code = quat_to_euler_scalar(*(float(v) for v in q), -math.inf if margin is None else margin)
        if code == 1:
            raise ValueError("quat_to_euler: a zero or non-finite quaternion has no orientation")
        if code == 2:
            check_yaw(psi, margin)
        return np.array((phi, psi, theta))
    n = np.linalg.norm(q, axis=-1, keepdims=True)
    if np.any(n == 0.0) or not np.all(np.isfinite(q)):
        raise ValueError("quat_to_euler: a zero or non-finite quaternion has no orientation")
    w, x, y, z = np.moveaxis(q / n, -1, 0)
    r21 = 2.0 * (x * y + w * z)
    r22 = 1.0 - 2.0 * (x * x + z * z)
    r23 = 2.0 * (y * z - w * x)
    r11 = 1.0 - 2.0 * (y * y + z * z)
    r31 = 2.0 * (x * z - w * y)
    # asin loses digits near ±90°; atan2 with cos ψ = hypot(R22, R23) does not
    psi = np.arctan2(r21, np.hypot(r22, r23))
    if margin is not None:
        check_yaw(psi, margin)
    phi = np.arctan2(-r23, r22)
    theta = np.arctan2(-r31, r11)
    return np.stack([phi, psi, theta], axis=-1)


def euler_rates_matrix(euler, margin: float = DEFAULT_MARGIN) -> np.ndarray:
    """R(Θ) of paper eq 5 with Θ̇ = R(Θ) ω; (..., 3) → (..., 3, 3).  Raises near ψ = ±90°."""
    e = np.asarray(euler, dtype=float)
    phi, psi = e[..., 0], e[..., 1]
    check_yaw(psi, margin)
    cf, sf, cp, tp = np.cos(phi), np.sin(phi), np.cos(psi), np.tan(psi)
    out = np.zeros(e.shape[:-1] + (3, 3))
    out[..., 0, 0] = 1.0
    out[..., 0, 1] = -cf * tp
    out[..., 0, 2] = sf * tp
    out[..., 1, 1] = sf
    out[..., 1, 2] = cf
    out[..., 2, 1] = cf / cp
    out[..., 2, 2] = -sf / cp
    return out


def body_rates_matrix(euler) -> np.ndarray:
    """R(Θ)⁻¹ with ω = R⁻¹ Θ̇ (regular everywhere); (..., 3) → (..., 3, 3)."""
    e = np.asarray(euler, dtype=float)
    if e.ndim == 1:  # one Θ: scalar arithmetic
        cf, sf, cp, sp = math.cos(e[0]), math.sin(e[0]), math.cos(e[1]), math.sin(e[1])
        return np.array(((1.0, 0.0, sp), (0.0, sf, cf * cp), (0.0, cf, -sf * cp)))
    phi, psi = e[..., 0], e[..., 1]
    cf, sf, cp, sp = np.cos(phi), np.sin(phi), np.cos(psi), np.sin(psi)
    out = np.zeros(e.shape[:-1] + (3, 3))
    out[..., 0, 0] = 1.0
    out[..., 0, 2] = sp
    out[..., 1, 1] = sf
    out[..., 1, 2] = cf * cp
    out[..., 2, 1] = cf
    out[..., 2, 2] = -sf * cp
    return out


def body_rates_matrix_dot(euler, euler_dot) -> np.ndarray:
    """d/dt R(Θ)⁻¹ = ∂R⁻¹/∂φ φ̇ + ∂R⁻¹/∂ψ ψ̇ (one Θ: (3,), (3,) → (3, 3))."""
    phi, psi, _ = np.asarray(euler, dtype=float)
    dphi, dpsi, _ = np.asarray(euler_dot, dtype=float)
    cf, sf, cp, sp = math.cos(phi), math.sin(phi), math.cos(psi), math.sin(psi)
    return np.array([
        [0.0, 0.0, cp * dpsi],
        [0.0, cf * dphi, -sf * cp * dphi - cf * sp * dpsi],
        [0.0, -sf * dphi, -cf * cp * dphi + sf * sp * dpsi],
    ])


def euler_rates(euler, omega, margin: float = DEFAULT_MARGIN) -> np.ndarray:
    """Θ̇ = R(Θ) ω (paper eq 4); (..., 3), (..., 3) → (..., 3).  Raises near ψ = ±90°.

    φ̇ = ω1 − tan ψ (cos φ ω2 − sin φ ω3),  ψ̇ = sin φ ω2 + cos φ ω3,  θ̇ = (cos φ ω2 − sin φ ω3) / cos ψ.
    """
    if np.ndim(euler) == 1 and np.ndim(omega) == 1:  # one sample: scalar arithmetic
        phi, psi = float(euler[0]), float(euler[1])
        check_yaw(psi, margin)
        return np.array(euler_rates_scalar(phi, psi, tuple(float(v) for v in omega)))
    return np.einsum("...ij,...j->...i", euler_rates_matrix(euler, margin), np.asarray(omega, dtype=float))


def body_rates(euler, euler_dot) -> np.ndarray:
    """ω = R(Θ)⁻¹ Θ̇; (..., 3), (..., 3) → (..., 3)."""
    return np.einsum("...ij,...j->...i", body_rates_matrix(euler), np.asarray(euler_dot, dtype=float))
