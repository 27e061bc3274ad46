"""mjatt.rotations: Hamilton algebra, w-first, body → world, agreeing with MuJoCo's own functions."""

from __future__ import annotations

import math
import subprocess
import sys

import mujoco
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mjatt import rotations as rot

#: property-test budget (kept per test, so no global hypothesis profile is changed)
fast = settings(max_examples=200, deadline=None)

_unit = st.floats(-1.0, 1.0, allow_nan=False, allow_infinity=False)
quats = st.tuples(_unit, _unit, _unit, _unit).filter(lambda v: np.linalg.norm(v) > 0.1).map(
    lambda v: rot.normalize(np.array(v)))
vecs = st.tuples(*[st.floats(-10.0, 10.0, allow_nan=False)] * 3).map(np.array)
axes = vecs.filter(lambda v: np.linalg.norm(v) > 1e-3)
IDENTITY = np.array([1.0, 0.0, 0.0, 0.0])


def _mj_mat(q):
    R = np.empty(9)
    mujoco.mju_quat2Mat(R, np.asarray(q, float))
    return R.reshape(3, 3)


def _angle_between(Ra, Rb):
    """Rotation angle of Raᵀ Rb in [0, π], robust near 0 and π (atan2 of sin and cos parts)."""
    D = Ra.T @ Rb
    s = 0.5 * np.linalg.norm([D[2, 1] - D[1, 2], D[0, 2] - D[2, 0], D[1, 0] - D[0, 1]])
    c = 0.5 * (np.trace(D) - 1.0)
    return math.atan2(s, c)


# ---- algebra ---------------------------------------------------------------------------------------

@fast
@given(quats, quats, quats)
def test_qmul_associative(a, b, c):
    """(a ⊗ b) ⊗ c = a ⊗ (b ⊗ c)."""
    np.testing.assert_allclose(rot.qmul(rot.qmul(a, b), c), rot.qmul(a, rot.qmul(b, c)), atol=1e-14)


@fast
@given(quats)
def test_qmul_identity(q):
    """(1, 0, 0, 0) is the two-sided identity of ⊗."""
    np.testing.assert_array_equal(rot.qmul(q, IDENTITY), q)
    np.testing.assert_array_equal(rot.qmul(IDENTITY, q), q)


@fast
@given(quats)
def test_conjugate_is_inverse(q):
    """q ⊗ q* = q* ⊗ q = identity for a unit quaternion."""
    np.testing.assert_allclose(rot.qmul(q, rot.qconj(q)), IDENTITY, atol=1e-15)
    np.testing.assert_allclose(rot.qmul(rot.qconj(q), q), IDENTITY, atol=1e-15)


@fast
@given(quats, quats)
def test_qmul_agrees_with_mujoco(a, b):
    """qmul is MuJoCo's mju_mulQuat (Hamilton, w-first)."""
    out = np.empty(4)
    mujoco.mju_mulQuat(out, a, b)
    np.testing.assert_allclose(rot.qmul(a, b), out, atol=1e-15)


def test_qmul_hamilton_units():
    """i ⊗ j = k (Hamilton, not JPL)."""
    i, j, k = np.eye(4)[1:]
    np.testing.assert_array_equal(rot.qmul(i, j), k)


@fast
@given(st.lists(quats, min_size=1, max_size=5), st.lists(quats, min_size=1, max_size=5))
def test_qmul_broadcasts(qa, qb):
    """qmul on (N, 4) arrays is the row-by-row product."""
    n = min(len(qa), len(qb))
    A, B = np.array(qa[:n]), np.array(qb[:n])
    np.testing.assert_array_equal(rot.qmul(A, B), np.array([rot.qmul(a, b) for a, b in zip(A, B)]))


def test_normalize_rejects_zero():
    """A zero quaternion has no orientation."""
    with pytest.raises(ValueError):
        rot.normalize(np.zeros(4))


# ---- matrices and rotation -------------------------------------------------------------------------

@fast
@given(quats)
def test_to_matrix_agrees_with_mujoco(q):
    """to_matrix(q) is mju_quat2Mat(q), a proper rotation."""
    R = rot.to_matrix(q)
    np.testing.assert_allclose(R, _mj_mat(q), atol=1e-15)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-14)
    assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-14)


@fast
@given(quats, quats)
def test_to_matrix_of_product_is_product_of_matrices(a, b):
    """R(a ⊗ b) = R(a) R(b): composition of body → world maps."""
    np.testing.assert_allclose(rot.to_matrix(rot.qmul(a, b)), rot.to_matrix(a) @ rot.to_matrix(b),
                               atol=1e-14)


@fast
@given(quats, vecs)
def test_rotate_agrees_with_mujoco(q, v):
    """rotate(q, v) = mju_rotVecQuat(v, q) = vector part of q ⊗ (0, v) ⊗ q*."""
    out = np.empty(3)
    mujoco.mju_rotVecQuat(out, v, q)
    np.testing.assert_allclose(rot.rotate(q, v), out, atol=1e-13)
    sandwich = rot.qmul(rot.qmul(q, np.concatenate([[0.0], v])), rot.qconj(q))
    np.testing.assert_allclose(rot.rotate(q, v), sandwich[1:], atol=1e-13)


@fast
@given(quats, axes, st.floats(-3.0, 3.0))
def test_kinematics_body_rate_matches_mujoco(q, w_dir, h):
    """q̇ = ½ q ⊗ (0, ω) with ω body-frame: q(h) = q ⊗ exp(ω h / 2), as mju_quatIntegrate does."""
    w = 0.1 * w_dir / np.linalg.norm(w_dir)
    mj = np.array(q, dtype=float)
    mujoco.mju_quatIntegrate(mj, w, h)
    ours = rot.qmul(q, rot.from_axis_angle(w, np.linalg.norm(w) * h))
    np.testing.assert_allclose(ours, mj, atol=1e-14)


@fast
@given(axes, st.floats(-10.0, 10.0))
def test_from_axis_angle_is_mujoco(axis, angle):
    """from_axis_angle(a, θ) is mju_axisAngle2Quat(a/|a|, θ)."""
    out = np.empty(4)
    mujoco.mju_axisAngle2Quat(out, axis / np.linalg.norm(axis), angle)
    np.testing.assert_allclose(rot.from_axis_angle(axis, angle), out, atol=1e-15)


# ---- attitude error --------------------------------------------------------------------------------

@fast
@given(quats, quats)
def test_attitude_error_short_way_and_composes(q_s, q_r):
    """q_er has w ≥ 0 and q_s ⊗ q_er = ±q_r (eq 16, short-way sign)."""
    q_er = rot.attitude_error(q_s, q_r)
    assert q_er[0] >= 0.0
    back = rot.qmul(q_s, q_er)
    sign = 1.0 if np.dot(back, q_r) >= 0 else -1.0
    np.testing.assert_allclose(sign * back, q_r, atol=1e-14)
    # the unsigned product differs from q_er only by that sign
    raw = rot.qmul(rot.qconj(q_s), q_r)
    np.testing.assert_array_equal(q_er, raw if raw[0] >= 0 else -raw)


@fast
@given(quats, quats)
def test_error_angle_is_angle_between_attitudes(q_s, q_r):
    """error_angle(attitude_error(q_s, q_r)) is the rotation angle of R(q_s)ᵀ R(q_r), in [0, π]."""
    ang = rot.error_angle(rot.attitude_error(q_s, q_r))
    assert 0.0 <= ang <= math.pi
    assert ang == pytest.approx(_angle_between(rot.to_matrix(q_s), rot.to_matrix(q_r)), abs=1e-12)
    # the error does not depend on the sign (double cover) of either quaternion
    assert rot.error_angle(rot.attitude_error(-q_s, q_r)) == pytest.approx(ang, abs=1e-15)


@fast
@given(quats, axes, st.floats(0.0, 2 * math.pi))
def test_error_angle_closed_form(q_s, axis, theta):
    """q_r = q_s ⊗ axisangle(a, θ) gives error angle min(θ, 2π − θ) and q_e ∥ a (body frame)."""
    q_r = rot.qmul(q_s, rot.from_axis_angle(axis, theta))
    q_er = rot.attitude_error(q_s, q_r)
    assert rot.error_angle(q_er) == pytest.approx(min(theta, 2 * math.pi - theta), abs=1e-12)
    a = axis / np.linalg.norm(axis)
    np.testing.assert_allclose(np.cross(q_er[1:], a), np.zeros(3), atol=1e-14)


@pytest.mark.parametrize("theta", [1e-12, 1e-9, 1e-6])
def test_error_angle_precise_near_zero(theta):
    """Tiny errors keep full relative precision (atan2, not acos)."""
    q_r = rot.from_axis_angle([0.3, -0.2, 0.9], theta)
    assert rot.error_angle(rot.attitude_error(IDENTITY, q_r)) == pytest.approx(theta, rel=1e-12)


def test_attitude_error_batched():
    """attitude_error and error_angle on (N, 4) arrays equal the per-row results."""
    rng = np.random.default_rng(7)
    Q_s = rot.normalize(rng.normal(size=(20, 4)))
    Q_r = rot.normalize(rng.normal(size=(20, 4)))
    E = rot.attitude_error(Q_s, Q_r)
    np.testing.assert_array_equal(E, np.array([rot.attitude_error(a, b) for a, b in zip(Q_s, Q_r)]))
    np.testing.assert_array_equal(rot.error_angle(E), np.array([rot.error_angle(e) for e in E]))


# ---- orderings -------------------------------------------------------------------------------------

def test_from_scalar_last_order():
    """Paper order (q1, q2, q3, q4), scalar last → (w, x, y, z); to_xyzw goes back."""
    np.testing.assert_array_equal(rot.from_scalar_last([1.0, 2.0, 3.0, 4.0]), [4.0, 1.0, 2.0, 3.0])
    np.testing.assert_array_equal(rot.to_xyzw([4.0, 1.0, 2.0, 3.0]), [1.0, 2.0, 3.0, 4.0])


@fast
@given(st.lists(quats, min_size=1, max_size=4))
def test_scalar_last_round_trip(qs):
    """from_scalar_last and to_xyzw are inverse permutations, also on (N, 4) arrays."""
    Q = np.array(qs)
    np.testing.assert_array_equal(rot.from_scalar_last(rot.to_xyzw(Q)), Q)
    np.testing.assert_array_equal(rot.to_xyzw(rot.from_scalar_last(Q)), Q)


def test_rotations_does_not_import_mujoco():
    """The controllers' quaternion module stays simulator-free (module contract)."""
    code = "import sys, mjatt.rotations; sys.exit('mujoco' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code], check=False).returncode == 0


def test_attitude_error_parts_are_the_error_in_either_form():
    """One sample (Python floats) and many (columns) give the bits of attitude_error, the short-way flip,
    a reference shared by every row, and a NaN kept, included."""
    rng = np.random.default_rng(11)
    Q_s = rot.normalize(rng.normal(size=(16, 4)))
    Q_s[3] = np.nan
    q_r = rot.normalize(rng.normal(size=4))
    E = rot.attitude_error(Q_s, q_r)
    assert (E[~np.isnan(E[:, 0]), 0] >= 0).all() and (rot.qmul(rot.qconj(Q_s[:3]), q_r)[:, 0] < 0).any()
    cols = rot.attitude_error_parts(Q_s, q_r)
    np.testing.assert_array_equal(np.stack(cols, axis=-1), E)
    for q, e in zip(Q_s, E):
        one = rot.attitude_error_parts(q, q_r)
        assert all(type(c) is float for c in one)
        np.testing.assert_array_equal(np.array(one), e)
        np.testing.assert_array_equal(rot.attitude_error(tuple(q), q_r), e)


def test_pd_law_on_components_is_eq_18_on_arrays():
    """The thesis PD (written on components) gives, for one sample and over a case axis with per-case
    gains, the bits of eq 18 written on 3-arrays, 2 K_P q_e + K_D ω_e."""
    from mjatt.controllers.pd import QuaternionPD
    from mjatt.spacecraft import AttitudeState, ConstantAttitude

    rng = np.random.default_rng(5)
    ref = ConstantAttitude(tuple(rot.normalize(rng.normal(size=4))), (0.01, -0.02, 0.03))
    laws = [QuaternionPD(ref, kp=rng.uniform(1, 50, 3), kd=rng.uniform(1, 200, 3)) for _ in range(6)]
    Q, W = rot.normalize(rng.normal(size=(6, 4))), rng.normal(size=(6, 3))
    Q[2, 0] = -abs(Q[2, 0])
    W[4, 1] = np.nan
    expected = []
    for law, q, w in zip(laws, Q, W):
        q_r, w_r = law.reference(0.0)
        want = 2.0 * law.kp * rot.attitude_error(q, q_r)[1:] + law.kd * (w_r - w)
        np.testing.assert_array_equal(law.compute(0.0, AttitudeState(0.0, q, w, np.zeros(3))), want)
        expected.append(want)
    stacked = QuaternionPD.stack(laws)
    np.testing.assert_array_equal(stacked.compute(0.0, AttitudeState(0.0, Q, W, np.zeros((6, 3)))), np.array(expected))
