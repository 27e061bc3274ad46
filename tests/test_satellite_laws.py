"""The six laws of paper 000 on the MuJoCo satellite: reaching condition, chattering, convergence,
disturbance rejection, robustness to inertia and the ±1 N m limit (issue 3's test list)."""

import numpy as np
import pytest

from mjatt import controllers
from mjatt.rotations import error_kinematics, from_axis_angle, normalize
from mjatt.runner import simulate
from mjatt.scenario import load_scenario
from mjatt.vehicles.satellite.state import AttitudeState

J = np.array([50.0, 75.0, 100.0])
LAWS = ["pd", "pd-beta", "pd-smc", "pd-smc-rl", "pd-beta-smc", "pd-beta-smc-rl"]
SMC = ["pd-smc", "pd-smc-rl", "pd-beta-smc", "pd-beta-smc-rl"]


def _run(name, *over):
    r = simulate(load_scenario(name, overrides=list(over)))
    assert r.status == "completed", r.message
    return r


@pytest.fixture(scope="module")
def nominal():
    return {law: _run(f"satellite-{law}") for law in LAWS}


# ---- the derivation: S·Ṡ < 0 on the design plant --------------------------------------------------
@pytest.mark.parametrize("name", ["pd_smc", "pd_smc_rl"])
def test_reaching_condition_on_design_plant(name):
    """For random states, Ṡ computed from eq 11 (T_c = T) with the law's torque satisfies the reaching
    law exactly — Ṡ = −K_D J⁻¹ K sgn S (PD-SMC) or −K_m |S|^α sgn S (power rate) — so S_i Ṡ_i < 0."""
    rng = np.random.default_rng(0)
    law = controllers.make(name)
    for _ in range(200):
        q = normalize(rng.normal(size=4))
        w = rng.normal(scale=0.1, size=3)
        h = rng.normal(scale=0.5, size=3)
        law.reset()
        T = law.compute(0.0, AttitudeState(0.0, q, w, h))
        s = law.telemetry["sliding"]
        w_dot = (-np.cross(w, J * w + h) + T) / J
        q_er = q * (1 if q[0] >= 0 else -1) * np.array([1, -1, -1, -1])  # q_s⁻¹ ⊗ identity, short way
        s_dot = law.kp * (error_kinematics(q_er) @ (-w)) + law.kd * (-w_dot)
        if name == "pd_smc":
            expected = -law.kd / J * law.k * np.sign(s)
        else:
            expected = -law.km * np.abs(s) ** law.alpha * np.sign(s)
        np.testing.assert_allclose(s_dot, expected, rtol=1e-9, atol=1e-12)
        assert np.all(s * s_dot < 0)


@pytest.mark.parametrize("law", SMC)
def test_reaching_condition_in_closed_loop(nominal, law):
    """On the MuJoCo plant (wheel lag, sampled control): off the surface (|S_i| above 10 % of its
    initial size, after the 0.5 s lag transient, before the first reaching) S_i Ṡ_i < 0 at every sample."""
    r = nominal[law]
    s = r.signals["sliding"]
    t = r.times
    s_dot = np.gradient(s, t, axis=0)
    off = (np.abs(s) > 0.1 * np.abs(s[0]).max()) & (t[:, None] > 0.5) & (t[:, None] < r.metrics["reaching_time"])
    assert off.sum() > 100
    assert np.all((s * s_dot)[off] < 0)


# ---- chattering -------------------------------------------------------------------------------------
def _tv(r):
    return float(np.abs(np.diff(r.signals["torque_cmd"], axis=0)).sum())


@pytest.mark.parametrize("sgn,smooth", [("pd-smc", "pd-smc-boundary"), ("pd-smc", "pd-smc-rl"),
                                        ("pd-beta-smc", "pd-beta-smc-boundary"),
                                        ("pd-beta-smc", "pd-beta-smc-rl")])
def test_boundary_layer_and_power_rate_cut_chattering(nominal, sgn, smooth):
    """Total variation Σ|ΔT| of the torque command falls at least 10× against the sgn law."""
    smooth_run = nominal.get(smooth) or _run(f"satellite-{smooth}")
    assert _tv(nominal[sgn]) >= 10 * _tv(smooth_run)


# ---- convergence -------------------------------------------------------------------------------------
@pytest.mark.parametrize("law", LAWS)
def test_converges_from_thesis_state(nominal, law):
    """From Table 1 (120° error): the integer-order and SMC laws settle below 0.1°; PD^β, whose full-memory
    fractional integral leaves a slow power-law tail, is below 5 % of the initial error and still falling."""
    e = np.degrees(nominal[law].signals["error_angle"])
    if law == "pd-beta":
        assert e[-1] < 0.05 * e[0] and e[-1] < e[-5000]
    else:
        assert e[-1] < 0.1


@pytest.mark.slow
@pytest.mark.parametrize("law", LAWS)
def test_converges_from_150_degrees_oblique(law):
    """150° about the oblique axis (1, −2, 1.5), thesis initial rate: same criteria."""
    q = from_axis_angle([1.0, -2.0, 1.5], np.radians(150.0)).tolist()
    r = _run(f"satellite-{law}", f"initial.quat={q}")
    e = np.degrees(r.signals["error_angle"])
    assert e[0] == pytest.approx(150.0, abs=1e-9)
    if law == "pd-beta":
        assert e[-1] < 0.05 * e[0] and e[-1] < e[-5000]
    else:
        assert e[-1] < 0.1


# ---- disturbance, inertia, saturation -----------------------------------------------------------------
@pytest.mark.slow
@pytest.mark.parametrize("law", LAWS)
def test_disturbance_rejected_after_it_stops(law):
    """Case 2 (noise 60–120 s): after 120 s the error returns inside the settling band (2 % of the
    initial error) and stays there — for PD^β, inside the band it had reached before 60 s."""
    r = _run(f"satellite-{law}-disturbance")
    e = r.signals["error_angle"]
    band = 0.02 * e[0] if law != "pd-beta" else e[6000]
    after = r.times > 150.0
    assert np.all(e[after] <= band)
    assert np.any(r.signals["disturbance"][(r.times >= 60) & (r.times < 120)] != 0)


@pytest.mark.slow
@pytest.mark.parametrize("law", LAWS)
def test_plus_60_percent_inertia_still_converges(law):
    """Case 5: plant J × 1.6 with the law's nominal J: same convergence criteria."""
    e = np.degrees(_run(f"satellite-{law}-inertia160").signals["error_angle"])
    if law == "pd-beta":
        assert e[-1] < 0.05 * e[0]
    else:
        assert e[-1] < 0.1


@pytest.mark.slow
@pytest.mark.parametrize("law", LAWS)
def test_torque_limit_never_exceeded_when_enforced(law):
    """Case 4: every command and the torque the wheels apply stay within ±1 N m."""
    r = _run(f"satellite-{law}-saturation")
    assert np.abs(r.signals["torque_cmd"]).max() <= 1.0
    assert np.abs(r.signals["torque_applied"]).max() <= 1.0 + 1e-12
    assert np.abs(r.signals["torque_demand"]).max() > 1.0  # the limit was active
