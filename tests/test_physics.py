"""The satellite model reproduces thesis eq 9–11 (paper 000).

    J ω̇ = −ω × (J ω + h_w) + T_c + T_d,   T_c = −ḣ_w,   τ_w ḧ_w = −ḣ_w + T_w

Closed forms used here:

* from rest with total momentum zero (J ω + h_w = 0) the gyroscopic term vanishes, so a held body
  torque T gives ω(t) = J⁻¹ T t exactly (RK4 integrates a linear-in-t solution to rounding);
* torque-free, the world-frame momentum, the energy, each wheel's absolute spin momentum and hence
  the bus part ½ ωᵀJω are all constant.

Run with ``pytest -s`` to see the measured figures.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from mjatt import rotations as rot
from mjatt.models import load_model
from mjatt.vehicles.satellite.adapter import SatelliteAdapter, wheel_command

J_DIAG = np.array([50.0, 75.0, 100.0])
TAU_W = 0.1


def _fresh():
    """A new model, data and adapter (tests edit model options, so none is shared)."""
    m = load_model("satellite")
    d = mujoco.MjData(m)
    return m, d, SatelliteAdapter(m)


# ---- (a) reaction-torque sign and the one-axis analytic solution ----------------------------------

@pytest.mark.parametrize("k", [0, 1, 2], ids=["x", "y", "z"])
def test_wheel_motor_torque_reacts_on_bus(k):
    """Motor torque τ on wheel k (lag settled) spins the bus the other way: ω_k(t) = −τ t / J_k."""
    m, d, ad = _fresh()
    tau = 0.5
    a = ad.wheel_act[k]
    d.ctrl[a] = tau
    d.act[m.actuator_actadr[a]] = tau  # lag state already at the command: no transient
    mujoco.mj_step(m, d, 1000)
    t = d.time
    expected = np.zeros(3)
    expected[k] = -tau * t / J_DIAG[k]
    err = np.abs(ad.omega(d) - expected).max()
    print(f"\none-axis {'xyz'[k]}: t = {t:.6f} s, ω_k = {ad.omega(d)[k]:.15e}, max error {err:.2e} rad/s")
    assert t == pytest.approx(1.0, abs=1e-9)
    np.testing.assert_allclose(ad.omega(d), expected, rtol=0, atol=1e-9)
    # the wheel took the opposite momentum: absolute spin momentum h_w,k = +τ t, total stays zero
    h = np.zeros(3)
    h[k] = tau * t
    np.testing.assert_allclose(ad.wheel_momentum(d), h, rtol=0, atol=1e-12)


def test_wheel_command_sign():
    """wheel_command is the one place for the sign: T_w = −T."""
    T = np.array([0.3, -0.5, 0.8])
    np.testing.assert_array_equal(wheel_command(T), -T)


def test_adapter_body_torque_gives_positive_rate_lag_settled():
    """adapter.command(T) with the lag settled gives ω(t) = +J⁻¹ T t on all three axes at once."""
    m, d, ad = _fresh()
    T = np.array([0.3, -0.5, 0.8])
    ad.set_state(d, [0.5, 0.5, 0.5, 0.5], np.zeros(3), hdot_w=wheel_command(T))
    ad.command(d, T)
    np.testing.assert_array_equal(d.ctrl[ad.wheel_act], -T)
    np.testing.assert_allclose(ad.applied_torque(d), T, rtol=0, atol=0)
    mujoco.mj_step(m, d, 1000)
    err = np.abs(ad.omega(d) - T / J_DIAG * d.time).max()
    print(f"\nadapter, lag settled, 1 s: max |ω − J⁻¹T t| = {err:.2e} rad/s")
    np.testing.assert_allclose(ad.omega(d), T / J_DIAG * d.time, rtol=0, atol=1e-9)


def test_adapter_body_torque_through_the_lag():
    """From ḣ_w = 0, adapter.command(T) gives ω = J⁻¹T (t − τ_w(1 − e^(−t/τ_w))), then ω̇ = +J⁻¹T."""
    m, d, ad = _fresh()
    T = np.array([0.3, -0.5, 0.8])
    ad.set_state(d, [0.5, 0.5, 0.5, 0.5], np.zeros(3))
    ad.command(d, T)
    mujoco.mj_step(m, d, 2000)
    t = d.time
    expected = T / J_DIAG * (t - TAU_W * (1 - np.exp(-t / TAU_W)))
    err = np.abs(ad.omega(d) - expected)
    print(f"\nadapter through the lag, {t:.3f} s: |ω − closed form| = {err} rad/s")
    # RK4 on the whole state, lag included ('filter'): the closed form holds to roundoff.
    np.testing.assert_array_less(err, 1e-12)
    # after 20 τ_w the lag has settled: the bus accelerates at +J⁻¹T (sign pinned through the adapter)
    mujoco.mj_forward(m, d)
    np.testing.assert_allclose(d.qacc[ad.qvel_omega], T / J_DIAG, rtol=1e-7)


# ---- (b) torque-free conservation ------------------------------------------------------------------

@pytest.mark.slow
def test_torque_free_conservation_1000s():
    """Torque-free, RK4 1 ms, 1000 s: world H, energy, wheel h_w and ½ωᵀJω conserved to ≤ 1e-10."""
    m, d, ad = _fresh()
    m.opt.enableflags |= mujoco.mjtEnableBit.mjENBL_ENERGY
    J = np.diag(J_DIAG)
    # tumbling about no principal axis, wheels spinning hard (|h_w| ~ 1/4 of |J ω|)
    ad.set_state(d, rot.normalize([0.3, -0.5, 0.7, 0.4]), [0.05, -0.03, 0.04], h_w=[0.5, -1.0, 0.8])
    omega0 = ad.omega(d)

    def world_momentum():
        mujoco.mj_subtreeVel(m, d)
        return d.subtree_angmom[ad.bus].copy()

    def energy():
        mujoco.mj_forward(m, d)  # data.energy after mj_step belongs to the previous state
        return float(d.energy.sum())

    H0, E0, hw0 = world_momentum(), energy(), ad.wheel_momentum(d)
    np.testing.assert_allclose(d.sensor("angmom").data, H0, rtol=1e-14)
    Eb0 = 0.5 * omega0 @ J @ omega0
    dH = dE = dEb = dhw = 0.0
    for _ in range(10):  # 10 × 1e5 steps; track the worst checkpoint, not just the end
        mujoco.mj_step(m, d, 100_000)
        H = world_momentum()
        w = ad.omega(d)
        dH = max(dH, np.linalg.norm(H - H0) / np.linalg.norm(H0))
        dE = max(dE, abs(energy() - E0) / E0)
        dEb = max(dEb, abs(0.5 * w @ J @ w - Eb0) / Eb0)
        dhw = max(dhw, np.abs(ad.wheel_momentum(d) - hw0).max() / np.abs(hw0).max())
        np.testing.assert_allclose(d.sensor("angmom").data, H, rtol=1e-12)
    print(f"\ntorque-free {d.time:.3f} s ({round(d.time / m.opt.timestep)} RK4 steps, h = 1 ms):"
          f"\n  max |ΔH|/|H|          = {dH:.2e}   (|H| = {np.linalg.norm(H0):.6f} N m s, world frame)"
          f"\n  max |ΔE|/E            = {dE:.2e}   (E = {E0:.6f} J, wheel spin dominates)"
          f"\n  max |Δ(½ωᵀJω)|/(½ωᵀJω) = {dEb:.2e}   (bus part {Eb0:.6f} J)"
          f"\n  max |Δh_w|/|h_w|∞     = {dhw:.2e}"
          f"\n  ω: {omega0} → {ad.omega(d)} rad/s")
    assert d.time == pytest.approx(1000.0, abs=1e-6)
    # the bus really tumbled and exchanged momentum with the wheels' gyroscopic coupling
    assert np.linalg.norm(ad.omega(d) - omega0) > 1e-2
    assert dH <= 1e-10
    assert dE <= 1e-10
    assert dEb <= 1e-10
    assert dhw <= 1e-10


# ---- (c) the wheel lag -----------------------------------------------------------------------------

STEP_TIMES = (1, 2, 10, 100, 250, 1000)  # steps of 1 ms


def _lag_step(integrator, dyntype=None):
    """act of wheel_x after a ctrl step c = 0.7 from act = 0, at STEP_TIMES."""
    m, d, ad = _fresh()
    m.opt.integrator = integrator
    if dyntype is not None:
        m.actuator_dyntype[ad.wheel_act] = dyntype
    c = 0.7
    d.ctrl[ad.wheel_act[0]] = c
    t, act, n = [], [], 0
    for target in STEP_TIMES:
        mujoco.mj_step(m, d, target - n)
        n = target
        t.append(d.time)
        act.append(d.act[ad.act_adr[0]])
    return c, m.opt.timestep, np.array(t), np.array(act)


def test_lag_step_response_shipped_model():
    """Shipped model (dyntype='filter', RK4): a ctrl step c gives act(t) = c (1 − e^(−t/τ_w)) to 1e-10."""
    m, _, _ = _fresh()
    assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4
    c, _, t, act = _lag_step(mujoco.mjtIntegrator.mjINT_RK4)
    err = np.abs(act - c * (1 - np.exp(-t / TAU_W)))
    print(f"\nlag step, shipped model (filter, RK4): max error {err.max():.2e} N m")
    np.testing.assert_array_less(err, 1e-10)


def test_filterexact_is_exact_only_under_euler():
    """Why the model uses 'filter': filterexact is exact under Euler (1e-12) ..."""
    c, _, t, act = _lag_step(mujoco.mjtIntegrator.mjINT_EULER, mujoco.mjtDyn.mjDYN_FILTEREXACT)
    np.testing.assert_array_less(np.abs(act - c * (1 - np.exp(-t / TAU_W))), 1e-12)


def test_filterexact_under_rk4_is_first_order():
    """... but under RK4 MuJoCo 4.0.1 feeds it the RK4-averaged act_dot and applies the decay twice:
    the lag is geometric with ρ = 1 − (1 − r/2 + r²/6 − r³/24)(1 − e^(−r)), r = h/τ_w, i.e.
    τ_eff ≈ τ_w + h/2.  If MuJoCo changes this, this test fails: revisit the model's dyntype."""
    c, h, t, act = _lag_step(mujoco.mjtIntegrator.mjINT_RK4, mujoco.mjtDyn.mjDYN_FILTEREXACT)
    r = h / TAU_W
    rho = 1 - (1 - r / 2 + r * r / 6 - r**3 / 24) * (1 - np.exp(-r))
    n = np.array(STEP_TIMES)
    np.testing.assert_allclose(act, c * (1 - rho**n), rtol=0, atol=1e-13)
    tau_eff = -h / np.log(rho)
    dev = np.abs(act - c * (1 - np.exp(-t / TAU_W))).max()
    print(f"\nfilterexact under RK4: τ_eff = {tau_eff:.6f} s (τ_w + h/2 = {TAU_W + h / 2}), "
          f"max |act − exact| = {dev:.2e} N m (c = {c})")
    assert tau_eff == pytest.approx(TAU_W + h / 2, rel=1e-4)  # + O(h²/τ)


# ---- (d) disturbance torques are body-frame ------------------------------------------------------

def test_disturbance_is_body_frame_torque():
    """set_disturbance(T_d) on a rotated bus at rest gives ω̇ = J⁻¹ T_d in the body frame."""
    m, d, ad = _fresh()
    q = rot.normalize([0.3, -0.5, 0.7, 0.4])
    T_d = np.array([0.02, -0.05, 0.03])
    R = rot.to_matrix(q)
    assert np.linalg.norm(R.T @ T_d - T_d) > 0.5 * np.linalg.norm(T_d)  # world ≠ body reading
    ad.set_state(d, q, np.zeros(3))
    ad.set_disturbance(d, T_d)
    mujoco.mj_forward(m, d)
    np.testing.assert_allclose(d.qacc[ad.qvel_omega], T_d / J_DIAG, rtol=1e-12, atol=1e-16)
    # the wheels are not driven: their absolute spin stays zero, so each hinge runs at −ω̇
    np.testing.assert_allclose(d.qacc[ad.wheel_qvel], -T_d / J_DIAG, rtol=1e-9, atol=1e-16)


@pytest.mark.parametrize("k", [0, 1, 2], ids=["x", "y", "z"])
def test_disturbance_single_axis_integrates_in_body_frame(k):
    """A held body-axis disturbance T on a rotated bus gives ω_k(t) = T t / J_k, other axes 0, for 1 s."""
    m, d, ad = _fresh()
    T = np.zeros(3)
    T[k] = 0.05
    ad.set_state(d, [0.5, 0.5, 0.5, 0.5], np.zeros(3))
    ad.set_disturbance(d, T)
    mujoco.mj_step(m, d, 1000)
    np.testing.assert_allclose(ad.omega(d), T / J_DIAG * d.time, rtol=0, atol=1e-12)
