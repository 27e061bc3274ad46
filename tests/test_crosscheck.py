"""Analytic cross-check of the satellite (the targets in mjatt.vehicles.satellite.crosscheck.TARGETS): MuJoCo vs thesis eq 11 integrated by scipy.

The analytic model is first checked on its own against closed forms, then against MuJoCo.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from mjatt.vehicles.satellite.analytic import simulate_analytic
from mjatt.vehicles.satellite.crosscheck import TARGETS, compare_satellite, crosscheck_satellite, format_crosscheck
from mjatt.rotations import rotate
from mjatt.scenario import load_scenario, scenario_from_dict

J = np.diag([50.0, 75.0, 100.0])
TAU = 0.1


def _open_loop(duration, bias=(0.0, 0.0, 0.0), amplitude=(0.0, 0.0, 0.0), **initial):
    return scenario_from_dict({"duration": duration, "control_rate": 100.0, "initial": initial,
                               "controller": {"name": "open_loop", "bias": list(bias),
                                              "amplitude": list(amplitude)}})


# ------------------------------------------------------------------ analytic model alone
def test_constant_wheel_torque_from_rest_matches_closed_form():
    """T_w constant on x from rest: ḣ_w = T_w (1 − e^(−t/τ)), T_c = −ḣ_w, so
    ω_x = −(T_w/J_x)(t − τ(1 − e^(−t/τ))), h_w,x = −J_x ω_x, θ_x = ∫ω_x."""
    T_w = 0.3
    sc = _open_loop(3.0, bias=(-T_w, 0.0, 0.0))  # body torque T = −T_w
    r = simulate_analytic(sc, inertia=J, wheel_tau=TAU)
    t = r.times
    lag = t - TAU * (1.0 - np.exp(-t / TAU))
    w_x = -(T_w / J[0, 0]) * lag
    theta = -(T_w / J[0, 0]) * (t**2 / 2 - TAU * t + TAU**2 * (1.0 - np.exp(-t / TAU)))
    np.testing.assert_allclose(r.omega[:, 0], w_x, rtol=0, atol=1e-13)
    np.testing.assert_allclose(r.omega[:, 1:], 0.0, atol=1e-15)
    np.testing.assert_allclose(r.h_w[:, 0], T_w * lag, rtol=0, atol=1e-12)
    np.testing.assert_allclose(r.hdot_w[:, 0], T_w * (1.0 - np.exp(-t / TAU)), rtol=0, atol=1e-12)
    q = np.stack([np.cos(theta / 2), np.sin(theta / 2), 0 * t, 0 * t], axis=1)
    np.testing.assert_allclose(r.quat, q, rtol=0, atol=1e-12)


def test_torque_free_conserves_momentum_and_energy():
    """No command, no disturbance, constant h_w ≠ 0: world-frame H = R(q)(Jω + h_w) and the bus
    energy ½ ωᵀJω are constant; the quaternion norm stays 1 without renormalisation."""
    h0 = np.array([0.4, -0.3, 0.2])
    sc = _open_loop(50.0, quat=[0.5, 0.5, 0.5, 0.5], omega=[0.02, -0.07, 0.05], h_w=h0.tolist())
    r = simulate_analytic(sc, inertia=J, wheel_tau=TAU)
    np.testing.assert_allclose(r.h_w, np.tile(h0, (len(r.times), 1)), atol=1e-15)
    H = np.array([rotate(q, J @ w + h0) for q, w in zip(r.quat, r.omega)])
    assert np.abs(np.linalg.norm(H, axis=1) - np.linalg.norm(H[0])).max() < 1e-11
    assert np.abs(H - H[0]).max() < 1e-10
    E = 0.5 * np.einsum("ni,ij,nj->n", r.omega, J, r.omega)
    assert np.abs(E - E[0]).max() < 1e-12 * E[0] + 1e-15
    assert r.quat_norm_error < 1e-12


def test_saturation_clips_body_torque():
    sc = load_scenario("satellite-pd", overrides=["duration=1.0", "saturation=true"])
    with pytest.raises(ValueError, match="torque_limit"):
        simulate_analytic(sc, inertia=J, wheel_tau=TAU)
    limit = np.array([[-1.0, 1.0]] * 3)
    r = simulate_analytic(sc, inertia=J, wheel_tau=TAU, torque_limit=limit)
    assert np.abs(r.torque_cmd).max() == pytest.approx(1.0)  # the PD demands ~10 N m at t = 0
    assert np.abs(r.hdot_w).max() <= 1.0 + 1e-12


def test_analytic_controller_sees_the_runner_state():
    """Same sample instants and the same AttitudeState content (t, quat, omega, h_w) as the runner."""
    seen = []

    class Spy:
        telemetry: dict = {}

        def reset(self):
            seen.clear()

        def compute(self, t, state):
            seen.append((t, state.quat.copy(), state.omega.copy(), state.h_w.copy()))
            return np.zeros(3)

    sc = _open_loop(0.05, quat=[0.5, 0.5, 0.5, 0.5], omega=[0.02, -0.07, 0.05], h_w=[0.1, 0.0, 0.0])
    r = simulate_analytic(sc, Spy(), inertia=J, wheel_tau=TAU)
    assert [s[0] for s in seen] == list(r.times) == [k / 100 for k in range(6)]
    np.testing.assert_array_equal(seen[-1][1], r.quat[-1])
    np.testing.assert_array_equal(seen[-1][3], r.h_w[-1])


# ------------------------------------------------------------------ MuJoCo vs analytic
@pytest.fixture(scope="module")
def result():
    return crosscheck_satellite()  # open loop 20 s + PD 200 s: ~15 s in all


def test_open_loop_meets_target(result):
    c = result["cases"]["open_loop"]
    for q in ("omega", "angle", "h_w"):
        assert c[f"max_{q}_diff"] <= TARGETS["open_loop"][q], c
    assert c["passed"]


def test_closed_loop_pd_meets_target(result):
    c = result["cases"]["closed_loop_pd"]
    for q in ("omega", "angle", "h_w"):
        assert c[f"max_{q}_diff"] <= TARGETS["closed_loop_pd"][q], c
    assert c["passed"]


def test_result_is_json_and_formats(result):
    back = json.loads(json.dumps(result))
    assert back == result
    text = format_crosscheck(result)
    assert "open_loop" in text and "closed_loop_pd" in text and "overall" in text
    assert "h_w [N m s]" in text and "target = 10 ×" in text   # every figure beside its target, with units
    assert result["units"]["h_w"] == "N m s" and result["targets"]["closed_loop_pd"]["h_w"] > 0


PLANT_VARIANTS = {
    "full inertia tensor": {"plant": {"inertia": [[20, 0, 0.9], [0, 17, 0], [0.9, 0, 15]]}},
    "diagonal inertia, reordered": {"plant": {"inertia": [20, 17, 15]}},
    "inertia scale": {"plant": {"inertia_scale": [1.4, 1.6, 1.2]}},
    "fast lag, 0.5 N m limit": {"plant": {"wheel_tau": 0.02, "torque_limit": 0.5}, "saturation": True},
    "sinusoid + gravity gradient": {"disturbances": [
        {"type": "sinusoid", "amplitude": [0.5, 0.5, 0.5], "phase": [0.0, 1.5707963, 0.0]},
        {"type": "gravity_gradient", "orbit_rate": 0.01}]},
}


@pytest.mark.parametrize("variant", PLANT_VARIANTS, ids=list(PLANT_VARIANTS))
def test_plant_changes_and_disturbances_agree_with_eq11(variant):
    """Every [plant] change and disturbance type is applied the same way by MuJoCo and eq 11: a PD run
    from an oblique state agrees to 1e-9 rad/s.  (This caught MuJoCo trusting the compiler's
    'inertial frame = body frame' flag after the bus inertia was rotated at run time.)"""
    sc = scenario_from_dict({"duration": 20.0, "initial": {"quat": [0.9, 0.3, 0.2, 0.1], "omega": [0.01, 0.02, 0.0]},
                             "controller": {"name": "pd", "kp": [2, 2, 2], "kd": [8, 8, 8]},
                             **PLANT_VARIANTS[variant]})
    c = compare_satellite(sc)
    assert c["max_omega_diff"] < 1e-9 and c["max_angle_diff"] < 1e-9, c
