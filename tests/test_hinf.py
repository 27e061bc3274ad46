"""Paper 003 (nonlinear H∞ quaternion feedback vs Dalsmo–Egeland): the derivation, the design checker,
the conventions, the MuJoCo runs and the comparison's files and measured outcome."""

import csv
import importlib.util
import json
import math
from pathlib import Path

import numpy as np
import pytest

from mjatt import controllers
from mjatt.controllers.hinf import (
    DECODED,
    DalsmoEgeland,
    NonlinearHinf,
    check_design,
    hamiltonian,
    hinf_law,
    omega_quadratic,
    omega_quadratic_max,
    paper_quaternion,
    storage_constants,
    storage_function,
    storage_gradient,
)
from mjatt.studies.hinf003.study import (
    SCENARIOS,
    compare_hinf,
    format_hinf,
    hinf_metrics,
    linear_hinf_norm,
)
from mjatt.vehicles.satellite.crosscheck import compare_satellite
from mjatt.resources import scenario_path
from mjatt.rotations import from_axis_angle, normalize, qmul
from mjatt.runner import simulate
from mjatt.scenario import load_scenario
from mjatt.vehicles.satellite.state import AttitudeState

J = np.array([4.0, 4.0, 7.0])
JM = np.diag(J)
D = DECODED


def _random_state(rng, scale=0.3):
    q = normalize(rng.normal(size=4))
    q = q if q[0] >= 0 else -q
    return q, rng.normal(scale=scale, size=3)


# ------------------------------------------------------------------ conventions
def test_both_laws_registered():
    assert controllers.REGISTRY["hinf"][0] is NonlinearHinf
    assert controllers.REGISTRY["dalsmo_egeland"][0] is DalsmoEgeland
    assert {"open_loop", "pd_beta_smc_rl"} <= set(controllers.REGISTRY)  # neighbours' entries intact


def test_paper_quaternion_obeys_eq_5_and_6():
    """ε = −q_e, η = w_er of mjatt's q_er = q_s⁻¹ ⊗ q_r move as ε̇ = ½(ηω + ε×ω), η̇ = −½ εᵀω when
    q̇_s = ½ q_s ⊗ (0, ω) (target at rest)."""
    rng = np.random.default_rng(3)
    q_r = normalize(rng.normal(size=4))
    for _ in range(20):
        q, w = _random_state(rng)
        q_s = qmul(q_r, q)  # so that q_r⁻¹ ⊗ q_s = q with q's scalar part ≥ 0
        eps, eta = paper_quaternion(q_s, q_r)
        np.testing.assert_allclose(np.r_[eta, eps], q, atol=1e-12)
        h = 1e-6
        qd = 0.5 * qmul(q_s, np.r_[0.0, w])
        ep, np_ = paper_quaternion(normalize(q_s + h * qd), q_r)
        em, nm = paper_quaternion(normalize(q_s - h * qd), q_r)
        np.testing.assert_allclose((ep - em) / (2 * h), 0.5 * (eta * w + np.cross(eps, w)), atol=1e-8)
        assert (np_ - nm) / (2 * h) == pytest.approx(-0.5 * eps @ w, abs=1e-8)


def test_law_pushes_towards_the_target():
    """A pure attitude error about n gives a torque along −n; a pure rate gives a torque along −ω."""
    n = np.array([0.6, -0.48, 0.64])
    for cls in (NonlinearHinf, DalsmoEgeland):
        law = cls()
        u = law.compute(0.0, AttitudeState(0.0, from_axis_angle(n, math.radians(60.0)), np.zeros(3), np.zeros(3)))
        np.testing.assert_allclose(u / np.linalg.norm(u), -n, atol=1e-12)
        w = np.array([0.01, -0.02, 0.03])
        u = law.compute(0.0, AttitudeState(0.0, np.array([1.0, 0, 0, 0]), w, np.zeros(3)))
        np.testing.assert_allclose(u, -D["a"] * w / 2.0, atol=1e-15)


# ------------------------------------------------------------------ derivation
def _fd_grad(f, x, h=1e-6):
    x = np.asarray(x, float)
    g = np.zeros_like(x)
    for i in range(len(x)):
        e = np.zeros_like(x)
        e[i] = h
        g[i] = (f(x + e) - f(x - e)) / (2 * h)
    return g


@pytest.mark.parametrize("cls,params", [
    (NonlinearHinf, {}), (NonlinearHinf, {"rho": 2.0, "b1": 15.0, "b2": 7.0, "a": 50.0, "inertia": [3.0, 5.0, 9.0]}),
    (DalsmoEgeland, {}), (DalsmoEgeland, {"b": 30.0, "rho": 2.0}),
])
def test_law_is_minus_half_rho2_g2T_gradV(cls, params):
    """u = −(1/(2ρ²)) g2ᵀ ∂Vᵀ/∂x with g2 = [J⁻¹; 0; 0], i.e. −(1/(2ρ²)) J⁻¹ ∂V/∂ω: J cancels against
    ∂V/∂ω = aJω + (b1 + b2η)Jε, so the law needs no J.  ∂V/∂ω by central differences of V (eq 7)."""
    law = cls(**params)
    Jm = np.diag(law.inertia)
    b1, b2 = law._b()
    rng = np.random.default_rng(7)
    for _ in range(25):
        q, w = _random_state(rng)
        u = law.compute(0.0, AttitudeState(0.0, q, w, np.zeros(3)))
        eps, eta = paper_quaternion(q, np.array([1.0, 0, 0, 0]))
        dVdw = _fd_grad(lambda x: storage_function(Jm, x, eps, eta, law.a, b1, b2, law.c1, law.c2), w)
        np.testing.assert_allclose(u, -np.linalg.solve(Jm, dVdw) / (2 * law.rho ** 2), rtol=1e-7, atol=1e-9)
        assert law.telemetry["V"][0] == pytest.approx(
            storage_function(Jm, w, eps, eta, law.a, b1, b2, law.c1, law.c2), rel=1e-14)
        np.testing.assert_allclose(law.telemetry["eps"], eps)
        assert law.telemetry["eta"][0] == eta


def test_storage_gradient_and_constants():
    """∂V/∂(ω, ε, η) as coded equals central differences; c2 = −a b2 k/2, c1 = c2 − a b1 k > 0 when γ > ρ."""
    k, c1, c2 = storage_constants(8.0, 1.0, 80.0, 20.0, 10.0)
    assert k == pytest.approx(1 / 64 - 1)
    assert c2 == pytest.approx(-80 * 10 * k / 2) and c1 == pytest.approx(c2 - 80 * 20 * k)
    assert c1 > c2 > 0
    rng = np.random.default_rng(11)
    for _ in range(10):
        q, w = _random_state(rng)
        x = np.r_[w, q[1:], q[0]]
        f = lambda y: storage_function(JM, y[:3], y[3:6], y[6], 80.0, 20.0, 10.0, c1, c2)
        g = storage_gradient(JM, w, q[1:], q[0], 80.0, 20.0, 10.0, c1, c2)
        np.testing.assert_allclose(np.r_[g[0], g[1], g[2]], _fd_grad(f, x), rtol=1e-7, atol=1e-6)


def _closed_loop(x, d, a, b1, b2, rho):
    w, e, n = x[:3], x[3:6], x[6]
    u = hinf_law(w, e, n, a, b1, b2, rho)
    w_dot = np.linalg.solve(JM, -np.cross(w, JM @ w) + u + d)
    return np.r_[w_dot, 0.5 * (n * w + np.cross(e, w)), -0.5 * e @ w], u


def test_dissipation_identity_on_the_paper_model():
    """Along the closed loop of eq 4–6 with eq 10 and any d:
    V̇ + ‖z‖² − γ²‖d‖² = H_V − γ²‖d − d*‖², d* = J⁻¹ ∂V/∂ω / (2γ²) — so H_V ≤ 0 gives the L2 gain γ.
    V̇ by central differences along the vector field."""
    g, rho, r1, r2, a, b1, b2 = D["gamma"], D["rho"], D["rho1"], D["rho2"], D["a"], D["b1"], D["b2"]
    _, c1, c2 = storage_constants(g, rho, a, b1, b2)
    rng = np.random.default_rng(5)
    for _ in range(30):
        q, w = _random_state(rng, scale=0.5)
        d = rng.normal(scale=2.0, size=3)
        x = np.r_[w, q[1:], q[0]]
        F, u = _closed_loop(x, d, a, b1, b2, rho)
        h = 1e-6
        V = lambda y: storage_function(JM, y[:3], y[3:6], y[6], a, b1, b2, c1, c2)
        v_dot = (V(x + h * F) - V(x - h * F)) / (2 * h)
        z2 = r1 ** 2 * w @ w + r2 ** 2 * q[1:] @ q[1:] + rho ** 2 * u @ u
        H = hamiltonian(JM, g, rho, r1, r2, a, b1, b2, w, q[1:], q[0])
        d_star = np.linalg.solve(JM, storage_gradient(JM, w, q[1:], q[0], a, b1, b2, c1, c2)[0]) / (2 * g * g)
        lhs = v_dot + z2 - g * g * d @ d
        assert lhs == pytest.approx(H - g * g * (d - d_star) @ (d - d_star), rel=1e-6, abs=1e-6)
        assert H < 0 and lhs < 0


def test_hamiltonian_has_no_cross_terms():
    """With c1, c2 of eq 9, H_V = ωᵀQ(ε,η)ω + (ρ1² + a²k/4)‖ω‖² + (ρ2² + kβ²/4)‖ε‖² exactly."""
    g, rho, r1, r2, a, b1, b2 = 8.0, 2.0, 1.5, 0.5, 60.0, 20.0, 10.0
    k = 1 / g ** 2 - 1 / rho ** 2
    rng = np.random.default_rng(2)
    for _ in range(20):
        q, w = _random_state(rng, scale=1.0)
        e, n = q[1:], q[0]
        expected = (w @ omega_quadratic(JM, b1, b2, e, n) @ w + (r1 ** 2 + a * a * k / 4) * w @ w
                    + (r2 ** 2 + k * (b1 + b2 * n) ** 2 / 4) * e @ e)
        assert hamiltonian(JM, g, rho, r1, r2, a, b1, b2, w, e, n) == pytest.approx(expected, rel=1e-10, abs=1e-10)


def test_paper_drops_a_sign_indefinite_term_but_its_bound_holds():
    """−½ b2 (ωᵀJε)(εᵀω) can be positive (non-spherical J), yet max λ_max(sym Q) over S³ is ½(b1 + b2)‖J‖,
    attained at η = 1."""
    e, w = np.array([1.0, 0.0, 1.0]) / 2, np.array([1.0, 0.0, -0.7])
    assert -0.5 * 10.0 * (w @ JM @ e) * (e @ w) > 0
    for Jd, b1, b2 in (((4, 4, 7), 20, 10), ((1, 1, 10), 20, 19), ((10, 1, 1), 5, 4)):
        qmax, at = omega_quadratic_max(np.array(Jd, float), b1, b2, samples=1500)
        assert qmax == pytest.approx((b1 + b2) / 2 * max(Jd), rel=1e-8)
        assert abs(at[0]) == pytest.approx(1.0, abs=1e-4)


# ------------------------------------------------------------------ design checker
def _dc(**over):
    p = dict(J=J, gamma=8.0, rho=1.0, rho1=1.0, rho2=1.0, a=80.0, b1=20.0, b2=10.0)
    p.update(over)
    return check_design(**p)


def test_design_decoded_passes_at_rho_1_and_2():
    for rho in (1.0, 2.0):
        rep = _dc(rho=rho)
        assert rep.passed and rep.failures == []
    rep = _dc()
    assert rep.condition("11a").value == pytest.approx(6400 * (1 - 1 / 64) * 20 - 900 * 7)
    assert rep.condition("11b").value == pytest.approx(1 + 1600 * (1 / 64 - 1) + 15 * 7)
    assert rep.condition("11c").value == pytest.approx(1 + 25 * (1 / 64 - 1))
    assert rep.condition("11b_exact").value == pytest.approx(rep.condition("11b").value, rel=1e-9)
    json.dumps(rep.as_dict())
    assert "PASS" in str(rep)


def test_design_fails_11b_only_and_says_by_how_much():
    rep = _dc(rho1=40.0)
    assert rep.failures == ["11b"]
    assert rep.condition("11b").margin == pytest.approx(-(1600 - 1575 + 105))
    assert "FAILS by 130" in str(rep)


def test_design_fails_11c_only():
    rep = _dc(rho2=5.0)
    assert rep.failures == ["11c"]
    assert -rep.condition("11c").margin == pytest.approx(25 - 25 * (1 - 1 / 64))


def test_design_fails_11a_only_with_b1_below_b2():
    """(11a) is implied by (11b) when b1 > b2, so it can only fail alone together with b1 > b2."""
    rep = _dc(b1=1.0, b2=30.0)
    assert rep.failures == ["b1>b2", "11a"]
    assert rep.condition("11a").value == pytest.approx(6400 * (1 - 1 / 64) * 1 - 31 ** 2 * 7)
    rng = np.random.default_rng(0)
    for _ in range(300):
        Jd = rng.uniform(0.5, 20, 3)
        b2 = rng.uniform(0, 30)
        r = check_design(Jd, rng.uniform(2, 20), rng.uniform(0.3, 2), rng.uniform(0, 3), rng.uniform(0, 3),
                         rng.uniform(1, 200), b2 + rng.uniform(0.01, 30), b2, exact=False)
        if r.condition("11b").passed:
            assert r.condition("11a").passed


def test_design_fails_when_gamma_below_rho():
    rep = _dc(gamma=0.5)
    assert {"gamma>rho", "11a", "11b", "11c"} <= set(rep.failures)
    assert rep.condition("gamma>rho").margin == pytest.approx(-0.5)


def test_design_takes_a_full_inertia_matrix():
    Jf = np.array([[4.0, 0.5, 0.0], [0.5, 4.0, 0.2], [0.0, 0.2, 7.0]])
    rep = check_design(Jf, 8, 1, 1, 1, 80, 20, 10)
    assert rep.params["norm_J"] == pytest.approx(np.linalg.eigvalsh(Jf).max())
    assert rep.passed
    with pytest.raises(ValueError):
        check_design(Jf + np.triu(np.ones((3, 3)), 1), 8, 1, 1, 1, 80, 20, 10)


def test_hamiltonian_sign_follows_the_conditions():
    """Decoded design: H_V < 0 at random states.  ρ2 = 6 (fails 11c): H_V > 0 at ω = 0, η = −0.9."""
    rng = np.random.default_rng(9)
    for _ in range(200):
        q = normalize(rng.normal(size=4))
        w = rng.normal(size=3) * 10 ** rng.uniform(-3, 1)
        assert hamiltonian(JM, 8, 1, 1, 1, 80, 20, 10, w, q[1:], q[0]) < 0
    eta = -0.9
    e = math.sqrt(1 - eta * eta) * np.array([0.0, 0.0, 1.0])
    assert not _dc(rho2=6.0).passed
    assert hamiltonian(JM, 8, 1, 1, 6.0, 80, 20, 10, np.zeros(3), e, eta) > 0


def test_linearised_gain_is_below_gamma():
    lin = linear_hinf_norm(J, 1.0, 1.0, 1.0, 80.0, 30.0)
    assert 1.0 < lin["norm"] < 1.1 < D["gamma"]
    # closed form: per axis J_i ω̇ = −k(a ω + b ε), ε̇ = ω/2, k = 1/(2ρ²) → J_i s² + k a s + k b / 2 = 0; the
    # slowest pole is the smaller root magnitude over the axes (k = 1/2, a = 80, b = 30: 0.19115 at J_i = 4)
    k, a, b = 0.5, 80.0, 30.0
    slow = min((k * a - math.sqrt((k * a) ** 2 - 2 * Ji * k * b)) / (2 * Ji) for Ji in J)
    assert lin["slowest_pole"] == pytest.approx(slow, rel=1e-9)
    assert slow == pytest.approx(0.191, abs=5e-4)   # the figure the report prints


# ------------------------------------------------------------------ scenarios and MuJoCo
def test_scenarios_load_with_labelled_reconstructions():
    lines = scenario_path("hinf-proposed").read_text(encoding="utf-8").splitlines()
    for word in ("inertia =", "wheel_tau =", "quat =", "omega =", "nadir =", "rho =", "rho1 =", "duration ="):
        assert any(any("RECONSTRUCTION (ours)" in x for x in lines[max(i - 3, 0):i + 1])
                   for i, line in enumerate(lines) if line.startswith(word)), word
    for key, (name, _) in SCENARIOS.items():
        text = scenario_path(name).read_text(encoding="utf-8")
        assert "RECONSTRUCTION (ours)" in text or "every reconstruction" in text
        sc = load_scenario(name)
        assert sc.duration >= 100 and sc.saturation and sc.plant["torque_limit"] == 1.0
        assert sc.plant["wheel_tau"] >= 20 * 0.001
        c = sc.controller
        assert c["rho"] == (2.0 if key.endswith("rho2") else 1.0)
        assert c["name"] == ("hinf" if key.startswith("proposed") else "dalsmo_egeland")
        if c["name"] == "dalsmo_egeland":
            assert c["b"] == (30.0 if "b30" in key else 20.0)


@pytest.mark.parametrize("name", [s for s, _ in SCENARIOS.values()])
def test_scenario_crosschecks_tightly(name):
    """MuJoCo vs the analytic model (same sampling, hold, limit, gravity gradient) over 3 s."""
    c = compare_satellite(load_scenario(name, overrides=["duration=3.0"]))
    assert c["max_omega_diff"] < 1e-8
    assert c["max_angle_diff"] < 1e-9


def test_V_decreases_without_disturbance():
    """No disturbance, no limit: V (telemetry) falls at every control interval after the wheel lag's start-up
    (0.2 s = 10 τ_w), and ΔV + ∫‖z‖² ≤ 0 per interval (the dissipation inequality with d = 0)."""
    sc = load_scenario("hinf-proposed", overrides=["saturation=false", "disturbances=[]", "duration=20.0"])
    r = simulate(sc, progress=False)
    assert r.status == "completed"
    V = r.signals["V"][:, 0]
    late = r.times[:-1] > 0.2
    assert np.all(np.diff(V)[late] < 0)
    assert V[-1] < 1e-3 * V[0]
    m = hinf_metrics(r.times, r.signals, rho=1.0, rho1=1.0, rho2=1.0, gamma=8.0, saturation=False)
    assert m["dissipation_violations_after_0p2s"] == 0 and m["dissipation_slack"] > 0
    assert m["l2_d"] == 0.0


# ------------------------------------------------------------------ the comparison
DURATION = 20.0  # the machinery only; the claim is measured on full-length runs below


@pytest.fixture(scope="module")
def short(tmp_path_factory):
    out = tmp_path_factory.mktemp("hinf")
    return out, compare_hinf(out, record=False, progress=False, duration=DURATION, crosscheck_duration=1.0)


def test_compare_writes_all_files(short):
    out, res = short
    for name in ("report.md", "runs.csv", "design.csv", "crosscheck.csv"):
        assert (out / name).is_file(), name
    assert not (out / "recordings").exists() and res["recordings"] == []
    assert len(res["runs"]) == 18 and {r["status"] for r in res["runs"].values()} == {"completed"}
    json.loads(json.dumps(res, allow_nan=False))
    with open(out / "runs.csv", newline="", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 18 and {"t_att", "t_rate", "int_abs_u", "l2_ratio", "sat_fraction"} <= set(rows[0])
    text = (out / "report.md").read_text(encoding="utf-8")
    for needle in ("RECONSTRUCTION (ours)", "eight-satellite constellation", "multi-vehicle", "decoded, ρ = ρ1 = ρ2 = 1",
                   "decoded, ρ = 2", "does not hold", "Saturation", "Cross-check"):
        assert needle in text, needle
    if importlib.util.find_spec("matplotlib") is None:
        assert res["figures"] == [] and "matplotlib is not installed" in text
    else:
        assert len(res["figures"]) == 8 and all(Path(p).is_file() for p in res["figures"])
    summary = format_hinf(res)
    assert "Dalsmo–Egeland b = b1, ρ = 1" in summary and "report:" in summary
    for c in res["crosscheck"].values():
        assert c["max_omega_diff"] < 1e-8


@pytest.fixture(scope="module")
def settled():
    """The six shipped scenarios over 55 s — every law has settled by then (slowest: Dalsmo–Egeland b = b1,
    t_att ≈ 51 s); metrics as the comparison computes them."""
    out = {}
    for key, (name, _) in SCENARIOS.items():
        sc = load_scenario(name, overrides=["duration=55.0"])
        r = simulate(sc, progress=False)
        assert r.status == "completed"
        c = sc.controller
        out[key] = hinf_metrics(r.times, r.signals, rho=c["rho"], rho1=c["rho1"], rho2=c["rho2"], gamma=c["gamma"])
    return out


def test_claim_measured_outcome(settled):
    """The paper claims a faster response with less control activity than Dalsmo–Egeland.  Measured
    (b = b1, both ρ): faster — yes, by > 10 s in attitude; less activity — no: ∫|u| and the peak demand are
    > 1.3× the baseline's.  Against b = b1 + b2 (same linearisation) the two are within 0.5 s, and the
    proposed law uses ≥ 2 % less ∫|u| and peak torque."""
    m = settled
    for p, de, de30 in (("proposed", "de", "de_b30"), ("proposed_rho2", "de_rho2", "de_b30_rho2")):
        a, b, c = m[p], m[de], m[de30]
        assert a["spec_met"] and b["spec_met"] and c["spec_met"]
        assert a["t_att"] < b["t_att"] - 10 and a["t_rate"] < b["t_rate"] - 5
        assert a["int_abs_u"] > 1.3 * b["int_abs_u"] and a["peak_demand"] > 1.3 * b["peak_demand"]
        assert abs(a["t_att"] - c["t_att"]) < 0.5
        assert a["int_abs_u"] < 0.98 * c["int_abs_u"] and a["peak_demand"] < 0.98 * c["peak_demand"]
    # saturation, honestly: ρ = 1 asks for > 4 N m and is clipped; Dalsmo–Egeland at ρ = 2 stays inside ±1 N m
    assert m["proposed"]["peak_demand"] > 4 and m["proposed"]["sat_fraction"] > 0
    assert m["proposed"]["peak_cmd"] == pytest.approx(1.0)
    assert m["de_rho2"]["peak_demand"] < 1 and m["de_rho2"]["sat_fraction"] == 0


def test_claim_verdict_in_the_comparison(short):
    _, res = short
    verdicts = {(c["proposed"], c["baseline"], c["variant"]): c for c in res["claims"]}
    c = verdicts[("proposed", "de", "shipped")]
    assert not c["less_activity"] and not c["claim_holds"]


def test_saturation_and_gains_reported(short):
    """The unlimited runs apply the full demand; from rest (x(0) = 0) the measured ‖z‖₂/‖d‖₂ is ≈ ρ < γ."""
    _, res = short
    m = {rid: r["metrics"] for rid, r in res["runs"].items()}
    assert m["proposed/unlimited"]["peak_cmd"] > 4 and m["proposed/unlimited"]["sat_fraction"] == 0
    assert m["proposed/shipped"]["sat_time"] > 0.5
    for key in SCENARIOS:
        g = m[f"{key}/gg"]
        rho = res["runs"][f"{key}/gg"]["params"]["rho"]
        assert g["l2_ratio"] < g["gamma"] and g["l2_ratio"] == pytest.approx(rho, rel=0.05)
        assert m[f"{key}/shipped"]["dissipation_slack"] > 0
    for d in res["designs"].values():
        assert d["passed"]


def test_compare_records_one_file_per_run(tmp_path):
    res = compare_hinf(tmp_path, record=True, progress=False, duration=0.5, crosscheck_duration=0.2, figures=False)
    recs = sorted((tmp_path / "recordings").glob("*.rrd"))
    assert len(recs) == 18 and all(p.stat().st_size > 0 for p in recs)
    assert "proposed__shipped.rrd" in {p.name for p in recs}
    assert res["figures"] == [] and res["figures_note"].startswith("figures not requested")
