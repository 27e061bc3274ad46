"""Quaternion algebra, scalar-first (w, x, y, z) as in MuJoCo.

Pure numpy: the controllers import this module, and it must never import mujoco.

Conventions (one place for each):

* ``q`` maps body-frame vectors to the world frame: ``v_world = R(q) v_body``; MuJoCo's free-joint
  ``qpos[3:7]`` is exactly this quaternion.
* Kinematics: ``q̇ = ½ q ⊗ (0, ω)`` with ω the body-frame rate (thesis eq 8).
* Attitude error (thesis eq 16): ``q_er = q_s⁻¹ ⊗ q_r``; ``q_e`` is its vector part and
  ``ω_e = ω_r − ω_s``.  :func:`attitude_error` applies the sign of ``q_er``'s scalar part so that the
  error is the short way round (``w ≥ 0``); the thesis is silent on this and with ``w < 0`` the PD law
  would push the long way round (unwinding).
* Papers write quaternions scalar-last (q1, q2, q3, q4): convert once with :func:`from_scalar_last`
  where a paper's number enters.  Rerun takes xyzw: convert with :func:`to_xyzw` only when logging.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "attitude_error",
    "attitude_error_parts",
    "components",
    "short_way",
    "error_angle",
    "error_kinematics",
    "from_axis_angle",
    "from_scalar_last",
    "normalize",
    "qconj",
    "qmul",
    "rotate",
    "to_matrix",
    "to_xyzw",
]


def qmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product ``a ⊗ b`` of w-first quaternions (works on (..., 4) arrays)."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    aw, ax, ay, az = np.moveaxis(a, -1, 0)
    bw, bx, by, bz = np.moveaxis(b, -1, 0)
    return np.stack(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ],
        axis=-1,
    )


def qconj(q: np.ndarray) -> np.ndarray:
    """Conjugate (the inverse of a unit quaternion)."""
    q = np.asarray(q, dtype=float)
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def normalize(q: np.ndarray) -> np.ndarray:
    """Unit quaternion along ``q``; raises ``ValueError`` for a zero quaternion."""
    q = np.asarray(q, dtype=float)
    n = np.linalg.norm(q, axis=-1, keepdims=True)
    if np.any(n == 0.0):
        raise ValueError("a zero quaternion has no orientation")
    return q / n


def from_scalar_last(q_xyzw) -> np.ndarray:
    """Paper order (q1, q2, q3, q4) with q4 the scalar → w-first (w, x, y, z)."""
    q = np.asarray(q_xyzw, dtype=float)
    return np.concatenate([q[..., 3:4], q[..., 0:3]], axis=-1)


def to_xyzw(q_wxyz) -> np.ndarray:
    """w-first → scalar-last (x, y, z, w), the order Rerun's ``Quaternion(xyzw=...)`` takes."""
    q = np.asarray(q_wxyz, dtype=float)
    return np.concatenate([q[..., 1:4], q[..., 0:1]], axis=-1)


def from_axis_angle(axis, angle: float) -> np.ndarray:
    """Rotation by ``angle`` [rad] about ``axis`` (normalised here)."""
    axis = np.asarray(axis, dtype=float)
    axis = axis / np.linalg.norm(axis)
    return np.concatenate([[math.cos(angle / 2.0)], math.sin(angle / 2.0) * axis])


def to_matrix(q: np.ndarray) -> np.ndarray:
    """Rotation matrix R(q) with ``v_world = R v_body``."""
    w, x, y, z = normalize(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``R(q) v``: a body-frame vector expressed in the world frame."""
    return to_matrix(q) @ np.asarray(v, dtype=float)


def _inverse_times(s, r) -> tuple:
    """``q_s⁻¹ ⊗ q_r`` for unit ``q_s`` (its conjugate) on components: ``s``, ``r`` are (w, x, y, z) as
    Python floats (one sample) or arrays (columns of many) alike: the one formula of eq 16, the same IEEE
    operations in either form."""
    sw, sx, sy, sz = s
    rw, rx, ry, rz = r
    return (sw * rw + sx * rx + sy * ry + sz * rz,
            sw * rx - sx * rw - sy * rz + sz * ry,
            sw * ry + sx * rz - sy * rw - sz * rx,
            sw * rz - sx * ry + sy * rx - sz * rw)


def attitude_error(q_s: np.ndarray, q_r: np.ndarray) -> np.ndarray:
    """Error quaternion of thesis eq 16, ``q_er = q_s⁻¹ ⊗ q_r``, made short-way (``w ≥ 0``).

    ``q_s`` is the measured attitude, ``q_r`` the reference; both w-first.  Works on (..., 4) arrays.
    The vector part ``q_er[..., 1:]`` is the thesis's ``q_e``.  (``qmul(qconj(q_s), q_r)`` gives the same bits.)
    """
    if np.ndim(q_s) == 1 and np.ndim(q_r) == 1:
        return np.array(attitude_error_parts(q_s, q_r))
    s, r = np.asarray(q_s, dtype=float), np.asarray(q_r, dtype=float)
    e = np.stack(_inverse_times((s[..., i] for i in range(4)), (r[..., i] for i in range(4))), axis=-1)
    return np.negative(e, out=e, where=e[..., :1] < 0.0)


def attitude_error_parts(q_s, q_r) -> tuple:
    """(w, x, y, z) of :func:`attitude_error`: Python floats for one sample (scalar arithmetic, ~5x faster
    than on 4-arrays: the hot path of the satellite's laws), else the columns of the (..., 4) result."""
    s, r = components(q_s), components(q_r)
    if type(s) is list and type(r) is list:
        return short_way(_inverse_times(s, r))
    e = attitude_error(q_s, q_r)
    return e[..., 0], e[..., 1], e[..., 2], e[..., 3]


def short_way(e: tuple) -> tuple:
    """The error quaternion ``e`` (w, x, y, z as floats) with a non-negative scalar part: −e where w < 0
    (a NaN w keeps e).  One sample's form of :func:`attitude_error`'s flip, compiled where compiled code
    calls it."""
    return (-e[0], -e[1], -e[2], -e[3]) if e[0] < 0.0 else e


def components(a) -> list | np.ndarray:
    """The components of a vector for arithmetic written on components (as :func:`_inverse_times`):
    Python floats of one (n,) vector, the columns of (..., n) rows (``a[..., i]``, views)."""
    if type(a) is not np.ndarray:
        a = np.asarray(a, dtype=float)
    return a.tolist() if a.ndim == 1 else np.moveaxis(a, -1, 0)


def error_kinematics(q_er: np.ndarray) -> np.ndarray:
    """Q_e with ``q̇_e = ½ Q_e ω_e`` for the error of :func:`attitude_error` and ω_e = ω_r − ω_s, at a
    constant reference (the thesis's case): ``Q_e = w I − [q_e×]``.

    The thesis prints (eq 24–25) ``Q_e = q_e4 I + [q_e×]``, which belongs to the opposite error
    convention; with its own eq 16 and ω_e = ω_r − ω_s the cross term changes sign (checked by finite
    differences in tests/test_smc.py).
    """
    w, x, y, z = q_er
    return np.array([[w, z, -y], [-z, w, x], [y, -x, w]])


def error_kinematics_times(q_er: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``Q_e v`` (:func:`error_kinematics` times a vector), written out on (..., 4) and (..., 3) arrays:
    row by row the same operations for one sample and for a batch's case axis (a matrix product may take
    another summation order, or fused multiply-adds, for one shape than for another)."""
    w, x, y, z = (q_er[..., i] for i in range(4))
    a, b, c = (v[..., i] for i in range(3))
    return np.stack((w * a + z * b - y * c, -z * a + w * b + x * c, y * a - x * b + w * c), axis=-1)


def error_angle(q_er: np.ndarray) -> np.ndarray:
    """Rotation angle [rad] of an error quaternion, in [0, π]: ``2 atan2(|q_e|, |w|)``.

    atan2 rather than ``2 acos(w)``: acos loses half the digits near zero error, where settling
    times are decided.
    """
    q_er = np.asarray(q_er, dtype=float)
    return 2.0 * np.arctan2(np.linalg.norm(q_er[..., 1:], axis=-1), np.abs(q_er[..., 0]))
