"""Crazyflie 2.0 of paper 001: the MJCF, the eq 4 mixer and eq 11 allocation, the LQR reproduction, the
moment-noise power, the analytic model against MuJoCo, and closed loops in a plain MuJoCo loop."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

import mjatt.rotations as rot
from mjatt.controllers.base import ParamError
from mjatt.controllers import quadrotor as _q
from mjatt.controllers.quadrotor import (LQR_Q, LQR_R, QuadrotorState, euler_rates, euler_zyx_to_quat, inertia_matrix,
                                   lqr_gain, quat_to_euler_zyx, rotation_zyx)
from mjatt.vehicles.crazyflie.paper import (ARM, ARM_LENGTH, GRAVITY, HOVER_THRUST, INERTIA, INERTIA_PRODUCTS, KAPPA, KF,
                                            MASS, OMEGA_MAX, OMEGA_MIN, PUBLISHED_K, PUBLISHED_POLES, T_ROT, THRUST_MAX,
                                            paper_vehicle)

# the laws and helpers on paper 001's vehicle (what the runner hands them for the shipped model)
PAPER = paper_vehicle()


def mixer_matrix(arm=ARM, kappa=KAPPA):
    return _q.mixer_matrix(arm, kappa)


def mix(f):
    return _q.mix(f, ARM, KAPPA)


def unmix(U):
    return _q.unmix(U, ARM, KAPPA)


def eq11_matrix():
    return _q.eq11_matrix(ARM_LENGTH, KAPPA, KF)


def allocate(U):
    return _q.allocate(U, arm=ARM, kappa=KAPPA, kf=KF, omega_min=OMEGA_MIN, omega_max=OMEGA_MAX)


def hover_linearisation(inertia=INERTIA):
    return _q.hover_linearisation(MASS, inertia, ARM, KAPPA, GRAVITY)


def _law(cls):
    return lambda *a, **k: cls(*a, vehicle=PAPER, **k)


QuadPD, QuadSMC, QuadLQR, OpenLoopThrust = (_law(c) for c in (_q.QuadPD, _q.QuadSMC, _q.QuadLQR, _q.OpenLoopThrust))
from mjatt.controllers.trajectories import Hover, Square, Step
from mjatt.vehicles.crazyflie.analytic import quad_rhs, simulate_quadrotor
from mjatt.disturbances import NoiseTorque
from mjatt.disturbances.band_limited import BandLimitedWhiteNoise, simulink_sigma
from mjatt.resources import models_dir

ROTORS = ("rotor1", "rotor2", "rotor3", "rotor4")
ROTOR_XY = np.array([[ARM, -ARM], [-ARM, -ARM], [-ARM, ARM], [ARM, ARM]])


@pytest.fixture(scope="module")
def model():
    return mujoco.MjModel.from_xml_path(str(models_dir() / "crazyflie.xml"))


def _hover(m):
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("hover").id)
    return d


def _rotor_ids(m):
    return [m.actuator(n).id for n in ROTORS]


def _state(d) -> QuadrotorState:
    return QuadrotorState(d.time, d.qpos[0:3].copy(), d.qvel[0:3].copy(), d.qpos[3:7].copy(), d.qvel[3:6].copy())


def _model_params(m) -> dict:
    """The analytic model's parameters read from the MJCF (what a vehicle adapter would do)."""
    b = m.body("crazyflie").id
    ids = _rotor_ids(m)
    sites = m.actuator_trnid[ids, 0]
    xy = m.site_pos[sites, :2]
    assert np.allclose(np.abs(xy), xy[0, 0])
    return {"mass": float(m.body_mass[b]), "inertia": m.body_inertia[b].copy(), "arm": float(abs(xy[0, 0])),
            "kappa": float(abs(m.actuator_gear[ids[0], 5])), "t_rot": m.actuator_dynprm[ids, 0].copy(),
            "gravity": float(-m.opt.gravity[2]), "thrust_limit": tuple(m.actuator_ctrlrange[ids[0]])}


def _mujoco_run(m, ctrl, times, dist=None, d=None):
    """Plain loop: state → compute → ctrl held for one step (sample period = timestep)."""
    d = _hover(m) if d is None else d
    ids = _rotor_ids(m)
    dist_ids = [m.actuator(f"disturbance_{a}").id for a in "xyz"]
    n = len(times) - 1
    out = {k: np.zeros((n + 1, w)) for k, w in (("pos", 3), ("vel", 3), ("quat", 4), ("omega", 3), ("act", 4))}
    ctrl.reset()
    for k in range(n + 1):
        st = _state(d)
        out["pos"][k], out["vel"][k], out["quat"][k], out["omega"][k] = st.pos, st.vel, st.quat, st.omega
        out["act"][k] = d.act[m.actuator_actadr[ids]]
        if k == n:
            break
        d.ctrl[ids] = ctrl.compute(times[k], st)
        if dist is not None:
            d.ctrl[dist_ids] = dist[k]
        mujoco.mj_step(m, d)
    return out


# ---- the model -------------------------------------------------------------------------------------------

def test_model_compiles_with_table_ii_parameters(model):
    m = model
    b = m.body("crazyflie").id
    assert m.body_mass[b] == pytest.approx(MASS, rel=1e-12)
    np.testing.assert_allclose(m.body_inertia[b], INERTIA, rtol=1e-12)
    np.testing.assert_array_equal(m.body_iquat[b], [1, 0, 0, 0])   # principal axes = body axes
    np.testing.assert_array_equal(m.body_ipos[b], [0, 0, 0])       # CoM at the body origin
    assert m.nq == 7 and m.nv == 6 and m.nu == 7 and m.na == 4
    assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4
    assert m.opt.timestep == pytest.approx(1e-3) and m.opt.timestep <= T_ROT / 20
    np.testing.assert_array_equal(m.opt.gravity, [0, 0, -GRAVITY])
    assert m.opt.density == 0 and m.opt.viscosity == 0
    assert m.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT
    for name in ("body_gyro", "body_quat", "body_pos", "body_linvel", "body_accel"):
        m.sensor(name)  # raises KeyError if missing


def test_rotor_sites_and_actuators(model):
    m = model
    for i, name in enumerate(ROTORS):
        s = m.site(name)
        np.testing.assert_allclose(s.pos, [*ROTOR_XY[i], 0.0], atol=1e-15)
        np.testing.assert_array_equal(s.quat, [1, 0, 0, 0])
        a = m.actuator(name)
        assert a.trntype == mujoco.mjtTrn.mjTRN_SITE and a.trnid[0] == s.id
        yaw = -KAPPA if i in (0, 2) else KAPPA  # eq 4 yaw row (−κ, κ, −κ, κ)
        np.testing.assert_allclose(a.gear, [0, 0, 1, 0, 0, yaw], atol=1e-15)
        assert a.dyntype == mujoco.mjtDyn.mjDYN_FILTER and a.dynprm[0] == pytest.approx(T_ROT)
        assert a.gaintype == mujoco.mjtGain.mjGAIN_FIXED and a.gainprm[0] == 1.0
        assert a.ctrllimited and a.ctrlrange[0] == 0.0
        assert a.ctrlrange[1] == pytest.approx(KF * OMEGA_MAX ** 2, rel=2e-5)  # 0.14977 N
    imu = m.site("imu").id
    for axis, name in enumerate(("disturbance_x", "disturbance_y", "disturbance_z")):
        a = m.actuator(name)
        assert a.trntype == mujoco.mjtTrn.mjTRN_SITE and a.trnid[0] == imu and not a.ctrllimited
        assert a.dyntype == mujoco.mjtDyn.mjDYN_NONE
        np.testing.assert_array_equal(a.gear, np.eye(6)[3 + axis])


@pytest.mark.parametrize("attitude", [(0.0, 0.0, 0.0), (0.3, -0.2, 1.1)])
def test_qfrc_actuator_is_the_eq4_mixer(model, attitude):
    """Unit thrust on rotor i: qfrc_actuator = (R e₃, M[1:, i]) — world force, body torque about the CoM."""
    m = model
    d = mujoco.MjData(m)
    q = euler_zyx_to_quat(*attitude)
    M = mixer_matrix()
    ids = _rotor_ids(m)
    for i in range(4):
        d.qpos[:] = [0.0, 0.0, 1.0, *q]
        d.act[:] = 0.0
        d.act[m.actuator_actadr[ids[i]]] = 1.0
        mujoco.mj_forward(m, d)
        np.testing.assert_allclose(d.qfrc_actuator[0:3], rot.rotate(q, [0, 0, 1]), atol=1e-15)
        np.testing.assert_allclose(d.qfrc_actuator[3:6], M[1:, i], atol=1e-15)
    # thrusts f: the whole wrench is U = M f
    f = np.array([0.05, 0.07, 0.09, 0.06])
    d.act[m.actuator_actadr[ids]] = f
    mujoco.mj_forward(m, d)
    U = mix(f)
    np.testing.assert_allclose(d.qfrc_actuator[0:3], U[0] * rot.rotate(q, [0, 0, 1]), atol=1e-15)
    np.testing.assert_allclose(d.qfrc_actuator[3:6], U[1:], atol=1e-15)


def test_pure_yaw_pattern_gives_no_roll_or_pitch_torque(model):
    m = model
    d = _hover(m)
    delta = 0.01
    d.act[m.actuator_actadr[_rotor_ids(m)]] = HOVER_THRUST + delta * np.array([-1.0, 1.0, -1.0, 1.0])
    mujoco.mj_forward(m, d)
    assert abs(d.qfrc_actuator[3]) < 1e-16 and abs(d.qfrc_actuator[4]) < 1e-16
    assert d.qfrc_actuator[5] == pytest.approx(4 * KAPPA * delta, rel=1e-12)
    assert d.qfrc_actuator[2] == pytest.approx(4 * HOVER_THRUST, rel=1e-12)


def test_hover_keyframe_holds(model):
    m = model
    d = _hover(m)
    np.testing.assert_allclose(d.act, HOVER_THRUST, rtol=1e-12)
    np.testing.assert_allclose(d.ctrl[_rotor_ids(m)], HOVER_THRUST, rtol=1e-12)
    q0 = d.qpos.copy()
    mujoco.mj_step(m, d, 1000)
    dz = abs(d.qpos[2] - q0[2])
    print(f"\nhover keyframe after {d.time:.3f} s: |Δz| = {dz:.1e} m, |Δqpos| = {np.abs(d.qpos - q0).max():.1e}")
    assert dz < 1e-9
    assert np.abs(d.qpos - q0).max() < 1e-9 and np.abs(d.qvel).max() < 1e-9


def test_thrust_lag_is_an_accurate_first_order_lag(model):
    """ctrl step from hover: act(t) = f_h + (c − f_h)(1 − e^(−t/T_rot)) ('filter' integrated by RK4)."""
    m = model
    d = _hover(m)
    ids = _rotor_ids(m)
    c = np.array([0.10, 0.10, 0.10, 0.10])
    d.ctrl[ids] = c
    err = 0.0
    for _ in range(200):
        mujoco.mj_step(m, d)
        expect = HOVER_THRUST + (c - HOVER_THRUST) * (1 - math.exp(-d.time / T_ROT))
        err = max(err, np.abs(d.act[m.actuator_actadr[ids]] - expect).max())
    print(f"\nthrust lag step: max |act − closed form| = {err:.1e} N")
    assert err < 1e-10


# ---- mixer, allocation, Euler angles --------------------------------------------------------------------------

def test_mixer_inverse_and_eq11():
    rng = np.random.default_rng(1)
    for _ in range(20):
        U = np.array([rng.uniform(0.1, 0.5), *rng.uniform(-5e-4, 5e-4, 3)])
        np.testing.assert_allclose(mix(unmix(U)), U, rtol=1e-13, atol=1e-18)
    # eq 11 as printed (with l) is (K_F M)^-1 for a = l/√2
    M = mixer_matrix(ARM_LENGTH / math.sqrt(2.0), KAPPA)
    np.testing.assert_allclose(eq11_matrix() @ (KF * M), np.eye(4), atol=1e-12)
    # allocation away from the clips: f = M⁻¹ U, Ω = sqrt(f/K_F), no flags
    U = np.array([0.3, 2e-4, -1e-4, 5e-5])
    f, omega, flags = allocate(U)
    np.testing.assert_allclose(mix(f), U, rtol=1e-12, atol=1e-18)
    np.testing.assert_allclose(KF * omega ** 2, f, rtol=1e-12)
    np.testing.assert_array_equal(flags, 0)
    # beyond the clips: Ω² < 0 → Ω_min (flag −1), too fast → Ω_max (flag +1)
    f, omega, flags = allocate([0.4, 0.0, 0.0, 4e-3])  # huge yaw demand: f = 0.1 ∓ 0.167 N
    np.testing.assert_array_equal(flags, [-1, 1, -1, 1])
    np.testing.assert_allclose(omega, [0, OMEGA_MAX, 0, OMEGA_MAX])
    np.testing.assert_allclose(f, [0, THRUST_MAX, 0, THRUST_MAX])


def test_euler_convention_is_eq13():
    rng = np.random.default_rng(2)
    for _ in range(20):
        e = rng.uniform([-3, -1.4, -3], [3, 1.4, 3])
        q = euler_zyx_to_quat(*e)
        np.testing.assert_allclose(rotation_zyx(*e), rot.to_matrix(q), atol=1e-14)
        np.testing.assert_allclose(quat_to_euler_zyx(q), e, atol=1e-12)
        np.testing.assert_allclose(quat_to_euler_zyx(q[None, :])[0], e, atol=1e-12)  # array path
        # eq 3 against a finite difference of the angles under q̇ = ½ q ⊗ (0, ω)
        w = rng.normal(size=3)
        h = 1e-6
        dq = 0.5 * rot.qmul(q, np.concatenate([[0.0], w]))
        fd = (quat_to_euler_zyx(rot.normalize(q + h * dq)) - quat_to_euler_zyx(rot.normalize(q - h * dq))) / (2 * h)
        np.testing.assert_allclose(euler_rates(e, w), fd, atol=1e-6)


# ---- LQR ------------------------------------------------------------------------------------------------------------

def test_published_k_closed_loop_poles():
    A, B = hover_linearisation()
    poles = np.sort_complex(np.linalg.eigvals(A - B @ PUBLISHED_K))
    print("\npublished K closed-loop poles:", np.round(poles, 3))
    left = list(poles)
    for p in PUBLISHED_POLES:  # match each listed pole to a distinct computed one (spec: 2 decimals)
        j = int(np.argmin(np.abs(np.array(left) - p)))
        assert abs(left[j] - p) < 0.02, (p, left[j])
        left.pop(j)
    assert poles.real.max() < -1.2


def test_lqr_reproduces_published_k():
    """K from Q = diag(1,1,2,0,0,0,1,1,2,0,0,0), R = 1000 I₄.

    Metric: ‖ΔK‖_F / ‖K_pub‖_F ≤ 5 % (a whole-matrix relative error) and max |ΔK| ≤ 0.002 (≤ 7.7 % of
    max |K_pub| = 0.0259).  The largest elementwise deviation, 0.00175 at (rotor 1, φ), is 6.8 % of
    max|K|: the published φ/θ columns are asymmetric across rotors (−0.0259 vs −0.0230), which no
    diagonal-inertia model gives; with the identified full tensor the same (Q, R) gives 4.5 %.
    """
    K = lqr_gain(LQR_Q, LQR_R, *hover_linearisation())
    dK = K - PUBLISHED_K
    fro = np.linalg.norm(dK) / np.linalg.norm(PUBLISHED_K)
    mx = np.abs(dK).max()
    A, B = hover_linearisation()
    poles = np.sort_complex(np.linalg.eigvals(A - B @ K))
    Af, Bf = hover_linearisation(inertia=inertia_matrix(INERTIA, INERTIA_PRODUCTS))
    dKf = lqr_gain(LQR_Q, LQR_R, Af, Bf) - PUBLISHED_K
    print(f"\nLQR reproduction, diagonal I: ‖ΔK‖_F/‖K‖_F = {fro:.3%}, max|ΔK| = {mx:.5f} "
          f"({mx / np.abs(PUBLISHED_K).max():.2%} of max|K|) at {tuple(int(i) for i in np.unravel_index(np.abs(dK).argmax(), dK.shape))}"
          f"\n  full tensor: ‖ΔK‖_F/‖K‖_F = {np.linalg.norm(dKf) / np.linalg.norm(PUBLISHED_K):.3%}, "
          f"max|ΔK| = {np.abs(dKf).max():.5f} ({np.abs(dKf).max() / np.abs(PUBLISHED_K).max():.2%})"
          f"\n  poles of the Riccati K: {np.round(poles, 3)}")
    assert fro < 0.05
    assert mx < 0.002
    assert np.abs(dKf).max() / np.abs(PUBLISHED_K).max() < 0.05
    big = np.abs(PUBLISHED_K) > 1e-3
    np.testing.assert_array_equal(np.sign(K[big]), np.sign(PUBLISHED_K[big]))
    assert poles.real.max() < 0
    # the law builds the same K
    np.testing.assert_allclose(QuadLQR(gain="riccati").K, K, rtol=1e-12)
    np.testing.assert_array_equal(QuadLQR().K, PUBLISHED_K)


def test_identity_weights_do_not_reproduce_k():
    K = lqr_gain(np.ones(12), 1.0, *hover_linearisation())
    assert np.abs(K).max() > 20 * np.abs(PUBLISHED_K).max()


def test_hover_linearisation_against_the_analytic_rhs():
    """ẍ = g θ, ÿ = −g φ, z̈ = ΣΔf/m, ω̇ = I⁻¹ M Δf — the A, B entries checked on eq 1–6's right-hand side."""
    A, B = hover_linearisation()
    f = quad_rhs(MASS, INERTIA, mixer_matrix(), T_ROT)
    eps = 1e-7
    for idx, angle in ((7, "theta"), (6, "phi")):
        e = [eps, 0, 0] if angle == "phi" else [0, eps, 0]
        y = np.concatenate([[0, 0, 1], [0, 0, 0], euler_zyx_to_quat(*e), [0, 0, 0], np.full(4, HOVER_THRUST)])
        acc = f(0.0, y, np.full(4, HOVER_THRUST), np.zeros(3))[3:6]
        np.testing.assert_allclose(acc[:2] / eps, A[3:5, idx], rtol=1e-6, atol=1e-9)
    for i in range(4):
        r = np.full(4, HOVER_THRUST)
        r[i] += eps
        y = np.concatenate([[0, 0, 1], [0, 0, 0], [1, 0, 0, 0], [0, 0, 0], r])
        dy = f(0.0, y, r, np.zeros(3))
        np.testing.assert_allclose(dy[5] / eps, B[5, i], rtol=1e-6)
        np.testing.assert_allclose(dy[10:13] / eps, B[9:12, i], rtol=1e-6)


def test_pd_cascade_needs_the_desired_angle_rate():
    """The docstring's Routh claim: Θ̇_d = 0 makes the Table III x-loop unstable, Θ̇_d in ė makes it stable."""
    assert np.roots([1, 6, 11, 55, 55]).real.max() > 0
    assert np.roots([1, 6, 41, 85, 55]).real.max() < 0


# ---- saturations, SMC eq 21 ------------------------------------------------------------------------------------

def test_saturations_are_reported():
    st = QuadrotorState(0.0, np.array([0.0, 0.0, 1.0]), np.zeros(3), np.array([1.0, 0, 0, 0]), np.zeros(3))
    pd = QuadPD(Hover(pos=(10.0, -10.0, 1.0)))  # 10 m away: desired angles clip
    pd.compute(0.0, st)
    tm = pd.telemetry
    np.testing.assert_array_equal(tm["sat_angle"], [1, 1])          # φ_d = −atan2(−...) > 0.5, θ_d > 0.5
    np.testing.assert_allclose(tm["euler_des"][:2], [0.5, 0.5])
    np.testing.assert_array_equal(tm["sat_torque"], 0)               # I_x · 11 · 0.5 = 9e-5 N m: inside
    spin = QuadrotorState(0.0, st.pos, st.vel, st.quat, np.array([20.0, 0.0, -30.0]))
    pd.reset()
    pd.compute(0.0, spin)                                            # I (−6 · 20) = −2e-3 N m: clipped
    np.testing.assert_array_equal(pd.telemetry["sat_torque"], [-1, 0, 1])
    np.testing.assert_allclose(pd.telemetry["u_cmd"][[1, 3]], [-1e-3, 1e-3])
    pd2 = QuadPD(Hover(pos=(0.0, 0.0, 5.0)))  # 4 m below: U1 demand above 0.71 N
    pd2.compute(0.0, st)
    assert pd2.telemetry["sat_u1"][0] == 1 and pd2.telemetry["u_cmd"][0] == pytest.approx(0.71)
    assert pd2.telemetry["u_demand"][0] > 0.71
    # U1 = 0.71 N exceeds 4 K_F Ω_max²: the rotor clip reports it too
    np.testing.assert_array_equal(pd2.telemetry["sat_rotor"], [1, 1, 1, 1])
    lqr = QuadLQR(Hover(pos=(0.0, 0.0, 20.0)))
    f = lqr.compute(0.0, st)
    np.testing.assert_array_equal(lqr.telemetry["sat_rotor"], [1, 1, 1, 1])
    np.testing.assert_allclose(f, THRUST_MAX)
    off = QuadPD(Hover(pos=(10.0, -10.0, 1.0)), limits=False)
    off.compute(0.0, st)
    assert not any(np.any(v) for k, v in off.telemetry.items() if k.startswith("sat_"))


def test_smc_eq21_uses_iz():
    """A pure yaw error at rest: U4 = I_z k_ψ s/(|s| + ε), s = λ e (eq 21 with the corrected I_z)."""
    e = 0.02
    st = QuadrotorState(0.0, np.array([0.0, 0.0, 1.0]), np.zeros(3), euler_zyx_to_quat(0, 0, -e), np.zeros(3))
    smc = QuadSMC(Hover(), limits=False)
    smc.compute(0.0, st)
    s = 4.0 * e
    assert smc.telemetry["sliding"][3] == pytest.approx(s)
    assert smc.telemetry["u_demand"][3] == pytest.approx(INERTIA[2] * 22.0 * s / (s + 0.1), rel=1e-9)
    assert smc.telemetry["u_demand"][0] == pytest.approx(MASS * GRAVITY, rel=1e-12)  # eq 18 at rest


def test_param_validation():
    with pytest.raises(ParamError, match="q_diag"):
        QuadLQR(gain="riccati", q_diag=[1.0, 2.0])
    with pytest.raises(ParamError, match="unknown parameter"):
        QuadPD(kp=3.0)
    with pytest.raises(ParamError, match="gain"):
        QuadLQR(gain="matlab")
    assert QuadLQR(gain="riccati", q_diag=1.0).q_diag.shape == (12,)


# ---- trajectories and noise ---------------------------------------------------------------------------------------

def test_square_trajectory():
    sq = Square()
    assert sq.duration == pytest.approx(30.0)
    t = np.arange(0.0, 31.0, 1e-3)
    s = sq.sample(t)
    np.testing.assert_allclose(s["pos"][:, 2], 1.0)
    for k, c in enumerate(sq.corners[[1, 2, 3, 0]]):  # each corner reached and held with zero velocity
        tc = sq.start + (k + 1) * sq.leg_time + k * sq.hold
        p = sq(tc + 0.5 * sq.hold)
        np.testing.assert_allclose(p.pos, c, atol=1e-12)
        np.testing.assert_allclose(p.vel, 0.0, atol=1e-12)
    # velocity and acceleration are the derivatives of position (min-jerk: continuous)
    np.testing.assert_allclose(np.gradient(s["pos"], t, axis=0)[1:-1], s["vel"][1:-1], atol=1e-5)
    # (the jerk steps at the corners: the central difference is off by ~jerk·h/2 = 2.4e-4 there)
    np.testing.assert_allclose(np.gradient(s["vel"], t, axis=0)[1:-1], s["acc"][1:-1], atol=5e-4)
    assert np.abs(np.diff(s["pos"], axis=0)).max() < 1e-3
    lin = Square(profile="linear")
    assert lin(2.0 + 2.5).vel[0] == pytest.approx(0.2)
    with pytest.raises(ValueError):
        Square(profile="spline")


def test_moment_noise_power():
    """Simulink semantics: variance P/T_s per axis, zero mean, held over T_s, seeded and reproducible."""
    noise = BandLimitedWhiteNoise()
    P, Ts = 1e-9, 0.01
    assert noise.sigma == pytest.approx(np.full(3, math.sqrt(P / Ts)))
    assert noise.sigma[0] == pytest.approx(3.1623e-4, rel=1e-4)
    times = np.arange(0.0, 2000.0, Ts)  # 2e5 independent draws per axis
    x = noise.draw(times, seed=7)
    var = x.var(axis=0)
    print(f"\nmoment noise: σ = {noise.sigma[0]:.4e} N m, sample variance / (P/T_s) = {var / (P / Ts)}")
    np.testing.assert_allclose(var, P / Ts, rtol=0.05)
    assert np.abs(x.mean(axis=0)).max() < 5 * noise.sigma[0] / math.sqrt(len(times))
    np.testing.assert_array_equal(noise.draw(times, seed=7), x)
    # held over T_s on a 1 ms grid; same draws as the equivalent NoiseTorque
    fine = np.arange(0.0, 1.0, 1e-3)
    xf = noise.draw(fine, seed=3)
    assert len(np.unique(xf[:, 0])) == 100
    np.testing.assert_array_equal(xf, NoiseTorque(sigma=tuple(noise.sigma), hold=Ts).sample(fine, np.random.default_rng(3)))
    assert simulink_sigma(P, 1e-3) == pytest.approx(1e-3)


# ---- analytic model against MuJoCo ------------------------------------------------------------------------------

OPEN_LOOP = {"amplitude": [1.5e-3, -1.2e-3, 0.8e-3, 0.4e-3]}


def test_analytic_matches_mujoco_open_loop(model):
    """Open-loop rotor profile from hover, 1 s (the open loop is unstable): same ZOH at 1 ms."""
    m = model
    n = 1000
    times = np.arange(n + 1) * m.opt.timestep
    mj = _mujoco_run(m, OpenLoopThrust(**OPEN_LOOP), times)
    an = simulate_quadrotor(OpenLoopThrust(**OPEN_LOOP), times, **_model_params(m))
    dpos = np.abs(mj["pos"] - an.pos).max()
    dang = rot.error_angle(rot.attitude_error(mj["quat"], an.quat)).max()
    dw = np.abs(mj["omega"] - an.omega).max()
    dact = np.abs(mj["act"] - an.thrust).max()
    tilt = np.degrees(np.abs(quat_to_euler_zyx(mj["quat"][-1])).max())
    print(f"\nopen loop 1 s (excursion {np.abs(mj['pos'] - mj['pos'][0]).max():.3f} m, {tilt:.1f}° max angle): "
          f"max |Δpos| = {dpos:.1e} m, attitude {dang:.1e} rad, |Δω| = {dw:.1e} rad/s, |Δf| = {dact:.1e} N")
    assert np.abs(mj["pos"] - mj["pos"][0]).max() > 0.05 and tilt > 5  # it really moved
    assert dpos < 1e-6 and dang < 1e-6
    assert dw < 1e-6 and dact < 1e-9
    assert an.quat_norm_error < 1e-10
    # the paper's Ω lag (eq 6) instead of the MJCF's thrust lag: same τ about hover, a visible difference
    om = simulate_quadrotor(OpenLoopThrust(**OPEN_LOOP), times, lag="omega", **_model_params(m))
    d_om = np.abs(om.pos - an.pos).max()
    print(f"  Ω lag (eq 6) vs thrust lag: max |Δpos| = {d_om:.1e} m, attitude "
          f"{rot.error_angle(rot.attitude_error(om.quat, an.quat)).max():.1e} rad")
    assert 1e-6 < d_om < 1e-2


def test_analytic_matches_mujoco_closed_loop_pd(model):
    """QuadPD on a step, 2 s, fresh controllers for each engine (the law keeps Θ_d differences)."""
    m = model
    times = np.arange(2001) * m.opt.timestep
    ref = Step(stop=(0.2, -0.1, 1.1), t_step=0.1)
    mj = _mujoco_run(m, QuadPD(ref), times)
    an = simulate_quadrotor(QuadPD(ref), times, **_model_params(m))
    dpos = np.abs(mj["pos"] - an.pos).max()
    dang = rot.error_angle(rot.attitude_error(mj["quat"], an.quat)).max()
    print(f"\nclosed loop PD 2 s: max |Δpos| = {dpos:.1e} m, attitude {dang:.1e} rad")
    assert dpos < 1e-8 and dang < 1e-8


# ---- closed loops in plain MuJoCo ------------------------------------------------------------------------------

@pytest.mark.parametrize("law", [QuadPD, QuadSMC, QuadLQR])
def test_closed_loop_step_converges(model, law):
    m = model
    ref = Step(start=(0.0, 0.0, 1.0), stop=(0.3, -0.2, 1.2), t_step=0.5, yaw_stop=0.2)
    times = np.arange(8001) * m.opt.timestep
    out = _mujoco_run(m, law(ref), times)
    target = np.array(ref.stop)
    err = np.linalg.norm(out["pos"] - target, axis=1)
    yaw_err = abs(quat_to_euler_zyx(out["quat"][-1])[2] - 0.2)
    overshoot = max(0.0, (out["pos"][:, 0].max() - 0.3) / 0.3)
    print(f"\n{law.__name__} step: |e| at 3 s = {err[3000]:.2e} m, at 8 s = {err[-1]:.2e} m, "
          f"yaw error {yaw_err:.1e} rad, x overshoot {overshoot:.1%}")
    assert err[-1] < 1e-3 and yaw_err < 1e-3
    assert err[3000:].max() < 0.1
    assert overshoot < 0.3


@pytest.mark.parametrize("square", [
    {}, {"profile": "linear", "laps": 2, "side": 0.7, "hold": 0.0, "origin": (0.3, -1.0)},
    {"start": 0.0, "leg_time": 0.3, "hold": 0.1}])
def test_square_sample_equals_its_calls_bit_for_bit(square):
    """The vectorised Square.sample is the per-instant __call__, element for element (including the
    corner, hold and end instants), and Tabulated gives back exactly what the trajectory gives."""
    from mjatt.controllers.trajectories import Square, Tabulated
    sq = Square(**square)
    grid = np.round(np.arange(sq.duration * 200 + 400) * 5e6) / 1e9
    edges = [sq.start, sq.start + sq.leg_time, sq.start + sq.leg_time + sq.hold, sq.duration, -1.0, 1e9]
    times = np.concatenate([grid, edges])
    table = sq.sample(times)
    for k, arr in table.items():
        per_call = np.array([getattr(sq(float(t)), k) for t in times])
        assert arr.tobytes() == per_call.reshape(arr.shape).tobytes(), k
    tab = Tabulated(sq, grid, sq.sample(grid))
    for t in [0.0, 2.5, 3.0001, 17.3, 29.999, 0.007, 100.0, 0.00049]:
        a, b = tab(t), sq(t)
        for f in ("pos", "vel", "acc", "yaw", "yaw_rate", "yaw_acc"):
            assert np.array_equal(getattr(a, f), getattr(b, f)), (t, f)


def test_euler_angles_one_sample_and_many_are_the_same_bits():
    """The law takes ZYX angles one sample at a time, the recording derives them for a whole chunk:
    the two paths must agree exactly (both use the C library's atan2/asin)."""
    from mjatt.controllers.quadrotor import quat_to_euler_zyx
    rng = np.random.default_rng(7)
    q = rng.normal(size=(20000, 4))
    q[:500] = [1.0, 0.0, 0.0, 0.0] + 1e-4 * rng.normal(size=(500, 4))  # near hover, as flown
    q[500:510] = [np.sqrt(0.5), 0.0, np.sqrt(0.5), 0.0]              # θ = π/2: asin at its edge
    q /= np.linalg.norm(q, axis=1)[:, None]
    one_by_one = np.array([quat_to_euler_zyx(x) for x in q])
    assert one_by_one.tobytes() == quat_to_euler_zyx(q).tobytes()
    assert quat_to_euler_zyx(q.reshape(40, 500, 4)).tobytes() == one_by_one.tobytes()


def _euler_numpy_over_libm(q: np.ndarray) -> np.ndarray:
    """The many-sample Euler angles as they were written before the compiled loop: numpy over the C
    library's atan2/asin (``math``'s, elementwise), numpy's clip (NaN stays NaN)."""
    w, x, y, z = q.T
    atan2, asin = np.frompyfunc(math.atan2, 2, 1), np.frompyfunc(math.asin, 1, 1)
    return np.stack([atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y)),
                     asin(np.minimum(1.0, np.maximum(-1.0, 2.0 * (w * y - x * z)))),
                     atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))], axis=1).astype(float)


def test_euler_angles_compiled_equal_numpy_over_the_c_library():
    """The many-sample path's compiled loop equals numpy over the C library's atan2/asin (what it replaced)
    bit for bit, quaternions off the unit sphere included, and NaN where that has NaN."""
    from mjatt.controllers.quadrotor import quat_to_euler_zyx

    rng = np.random.default_rng(8)
    q = rng.normal(size=(5000, 4)) * rng.uniform(0.5, 2.0, size=(5000, 1))  # not normalised: clipped asin
    q[:7] = [[np.nan, 0, 0, 0], [1, np.nan, 0, 0], [0.5, 0.5, 0.5, 0.5], [0, 0, 0, 0],
             [np.sqrt(0.5), 0, np.sqrt(0.5), 0], [-0.0, 0, -0.0, 0], [np.inf, 0, 0, 0]]
    compiled = quat_to_euler_zyx(q)
    with np.errstate(invalid="ignore"):  # inf · 0
        reference = _euler_numpy_over_libm(q)
    nan = np.isnan(reference)
    assert nan[:2].all() and nan[6, 0] and np.array_equal(np.isnan(compiled), nan)  # (a NaN's sign bit may differ)
    assert compiled[~nan].tobytes() == reference[~nan].tobytes()


def test_every_path_to_the_euler_angles_is_the_one_definition():
    """Eq 13 is written once (controllers.quadrotor.euler_zyx): one sample, many samples, the state of eq 8
    and the compiled LQR's angles give the same bits, for quaternions off the unit sphere (clipped asin) and
    NaN (kept as NaN on every path; one sample used to turn it into θ = −π/2)."""
    from mjatt.controllers.quadrotor import _lqr_kernel, _out_columns, quat_to_euler_zyx, state_vector
    from mjatt.multirotor import QuadrotorState

    rng = np.random.default_rng(9)
    q = rng.normal(size=(300, 4)) * rng.uniform(0.5, 2.0, size=(300, 1))
    q[:4] = [[np.nan, 0, 0, 0], [1, 0, np.nan, 0], [2.0, 0, 1.0, 0], [2.0, 0, -1.0, 0]]
    many = quat_to_euler_zyx(q)
    one = np.array([quat_to_euler_zyx(x) for x in q])
    zeros = np.zeros(3)
    state = np.array([state_vector(QuadrotorState(0.0, zeros, zeros, x, zeros))[6:9] for x in q])
    out = np.empty((len(q), 3 * 4 + 19))
    _lqr_kernel()(np.zeros((len(q), 3)), np.zeros((len(q), 3)), q, np.zeros((len(q), 3)), zeros, zeros, 0.0, 0.0,
                  np.zeros((1, 4, 19)), True, out)
    lqr = out[:, _out_columns(4)["euler"]]
    assert np.isnan(many[:2, 1]).all() and abs(many[2, 1]) == abs(many[3, 1]) == np.pi / 2
    for name, other in (("one sample", one), ("state of eq 8", state), ("compiled LQR", lqr)):
        assert np.array_equal(np.isnan(other), np.isnan(many)), name
        assert other[~np.isnan(many)].tobytes() == many[~np.isnan(many)].tobytes(), name


@pytest.mark.parametrize("smc", [False, True], ids=["pd", "smc"])
def test_cascade_kernel_compiled_is_its_python_to_the_bit(smc):
    """The PD and SMC cascades are one row kernel (controllers.quadrotor._cascade_rows): compiled by numba it
    gives the bits of its own plain Python (what runs without numba; NaN where it is NaN) — outputs and the
    desired angles' memory over successive samples — for every switch (limits, feed-forward, desired derivatives, eq 11 or
    the model's allocation, full inertia), per-case rows, clipped and NaN states."""
    from mjatt.multirotor import MultirotorModel

    cls = _q.QuadSMC if smc else _q.QuadPD
    six = MultirotorModel(mass=0.05, inertia=np.diag([2e-5, 2.2e-5, 4e-5]), gravity=9.81,
                          allocation=np.array([[1.0] * 6, [0.03, -0.03, 0.02, -0.02, 0.0, 0.01],
                                               [0.0, 0.01, 0.03, -0.03, 0.02, -0.02], [0.01, -0.01] * 3]),
                          ctrl_range=np.array([[0.0, 0.2]] * 6), published=None)
    rng = np.random.default_rng(3)
    for vehicle in (PAPER, six):
        for limits, ff, derivatives, products in ((True, False, "difference", None), (False, True, "none", None),
                                                  (True, True, "difference", [1e-6, 7e-7, 1.8e-6])):
            extra = {"tilt_compensation": True} if not smc and ff else {}
            laws = [cls(Square(side=1.0, start=0.0, leg_time=0.02), vehicle=vehicle, limits=limits, feedforward=ff,
                        desired_derivatives=derivatives, inertia_products=products, angle_max=0.5 - 0.1 * i, **extra)
                    for i in range(3)]
            P = cls.stack(laws)._stacked
            flags, n = laws[0]._flags(), laws[0].n
            width = next(reversed(_q._cascade_columns(n, laws[0].eq4, smc).values())).stop
            memory = {k: np.zeros((8, _q.MEMORY)) for k in ("compiled", "python")}
            for m in memory.values():
                m[:, _q.M_PREV_T] = np.nan
            for t in (0.0, 0.01, 0.02, 0.02, 0.03):
                pos, vel, omega = rng.normal(size=(8, 3)), rng.normal(size=(8, 3)), rng.normal(size=(8, 3))
                quat = rot.normalize(rng.normal(size=(8, 4)))
                pos[5, 1], quat[6, 2] = np.nan, np.nan
                pos[7] = [30.0, -30.0, 40.0]  # far: every clip
                ref = laws[0].reference(t)
                out = {k: np.zeros((8, width)) for k in memory}
                for k, fn in (("compiled", _q._cascade_kernel()), ("python", _q._cascade_rows)):
                    fn(pos, vel, quat, omega, ref.pos, ref.vel, ref.acc, float(ref.yaw), float(ref.yaw_rate),
                       float(ref.yaw_acc), t, P[[0, 1, 2, 0, 1, 2, 0, 1]], flags, memory[k], out[k])
                for what in (out, memory):  # (a NaN's sign bit may differ)
                    nan = np.isnan(what["python"])
                    assert np.array_equal(np.isnan(what["compiled"]), nan) and nan[5:7].any(axis=1).all()
                    assert what["compiled"][~nan].tobytes() == what["python"][~nan].tobytes(), (vehicle is PAPER, limits, t)
            assert limits is False or out["compiled"][7, n + 21:].any()  # the far row clipped


def test_cascade_laws_stack_only_with_the_same_switches():
    """Cases with other gains share one evaluation (a row each); other switches (here limits) cannot."""
    a, b = QuadPD(Hover()), QuadPD(Hover(), kp_att=[12.0, 11.0, 11.0])
    both = _q.QuadPD.stack([a, b])
    assert both is not None and both._stacked.shape[0] == 2
    assert _q.QuadPD.stack([a, a])._stacked.shape[0] == 1
    assert _q.QuadPD.stack([a, QuadPD(Hover(), limits=False)]) is None
    assert _q.QuadPD.stack([a, QuadSMC(Hover())]) is None
