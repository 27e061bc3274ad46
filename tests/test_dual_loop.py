"""Paper 002 (Fang & Wen 2025): Euler angles, the euler_cosine reference, the dual-loop / single-loop SMC and
PD laws, their scenarios (MuJoCo vs analytic) and the comparison (mjatt.studies.dual_loop002)."""

import json
import math

import numpy as np
import pytest

from mjatt import controllers
from mjatt.controllers.dual_loop import DualLoopISMC, EulerRatePD, EulerSMC, outer_loop, switch
from mjatt.euler import (EulerSingularityError, body_rates, body_rates_matrix, body_rates_matrix_dot, euler_rates,
                         euler_rates_matrix, euler_to_matrix, euler_to_quat, quat_to_euler, wrap_angle)
from mjatt.vehicles.satellite.references import EulerCosine
from mjatt.rotations import from_axis_angle, qconj, qmul, to_matrix
from mjatt.vehicles.satellite.state import AttitudeState

RNG = np.random.default_rng(20250002)
J_PAPER = np.diag([20.0, 17.0, 15.0])


def _rand_euler(n):
    return RNG.uniform([-3.0, -1.3, -3.0], [3.0, 1.3, 3.0], size=(n, 3))


def _exp(w, h):
    """Body-frame increment quaternion of a constant rate ω over h."""
    n = np.linalg.norm(w)
    return np.concatenate([[math.cos(0.5 * n * h)], math.sin(0.5 * n * h) * w / n])


# ------------------------------------------------------------------ Euler angles
def test_sequence_and_frame():
    """q(Θ) = q_y(θ) ⊗ q_z(ψ) ⊗ q_x(φ), body → world; roll about x, yaw about z, pitch about y."""
    a = 0.3
    assert np.allclose(euler_to_quat([a, 0, 0]), from_axis_angle([1, 0, 0], a), atol=1e-15)
    assert np.allclose(euler_to_quat([0, a, 0]), from_axis_angle([0, 0, 1], a), atol=1e-15)
    assert np.allclose(euler_to_quat([0, 0, a]), from_axis_angle([0, 1, 0], a), atol=1e-15)
    for e in _rand_euler(20):
        phi, psi, theta = e
        q = qmul(qmul(from_axis_angle([0, 1, 0], theta), from_axis_angle([0, 0, 1], psi)),
                 from_axis_angle([1, 0, 0], phi))
        assert np.allclose(euler_to_quat(e), q, atol=1e-14)
        assert np.allclose(to_matrix(euler_to_quat(e)), euler_to_matrix(e), atol=1e-14)


def test_quat_euler_round_trip():
    E = _rand_euler(200)
    Q = euler_to_quat(E)
    assert np.allclose(quat_to_euler(Q), E, atol=1e-12, rtol=0)
    assert np.allclose(quat_to_euler(-Q), E, atol=1e-12, rtol=0)  # q and −q: one attitude
    for q, e in zip(Q[:20], E[:20], strict=True):  # the scalar fast path agrees with the vectorised one
        assert np.allclose(quat_to_euler(q), e, atol=1e-12, rtol=0)
        assert np.allclose(quat_to_euler(3.0 * q), e, atol=1e-12, rtol=0)  # not unit: normalised
    for q in RNG.normal(size=(20, 4)):  # quaternion → Θ → quaternion: the same attitude (±q)
        q = q / np.linalg.norm(q)
        back = euler_to_quat(quat_to_euler(q, margin=None))
        assert min(np.abs(back - q).max(), np.abs(back + q).max()) < 1e-12


def test_R_against_finite_difference_rotation():
    """Θ̇ = R(Θ) ω (paper eq 4–5, R(Θ) of mjatt/euler.py) against Θ of the rotation propagated by ω."""
    h = 1e-6
    for e in _rand_euler(50):
        w = RNG.normal(size=3)
        q = euler_to_quat(e)
        fd = wrap_angle(quat_to_euler(qmul(q, _exp(w, h))) - quat_to_euler(qmul(q, _exp(w, -h)))) / (2 * h)
        assert np.allclose(fd, euler_rates(e, w), atol=2e-8 / math.cos(e[1]) ** 2, rtol=0)
        phi, psi = e[0], e[1]
        spec = (1 / math.cos(psi)) * np.array([
            [math.cos(psi), -math.cos(phi) * math.sin(psi), math.sin(phi) * math.sin(psi)],
            [0, math.sin(phi) * math.cos(psi), math.cos(phi) * math.cos(psi)],
            [0, math.cos(phi), -math.sin(phi)]])
        assert np.allclose(euler_rates_matrix(e), spec, atol=1e-12)
        assert np.allclose(body_rates_matrix(e) @ euler_rates_matrix(e), np.eye(3), atol=1e-12)
        assert np.allclose(body_rates(e, euler_rates(e, w)), w, atol=1e-12)
        # d/dt R⁻¹ along Θ(t) = Θ + t Θ̇
        ed = RNG.normal(size=3)
        fdm = (body_rates_matrix(e + h * ed) - body_rates_matrix(e - h * ed)) / (2 * h)
        assert np.allclose(body_rates_matrix_dot(e, ed), fdm, atol=1e-8)
    # the vectorised forms agree with the one-sample forms
    E, W = _rand_euler(10), RNG.normal(size=(10, 3))
    assert np.allclose(euler_rates(E, W), [euler_rates(e, w) for e, w in zip(E, W, strict=True)], atol=1e-14)
    assert np.allclose(body_rates_matrix(E), [body_rates_matrix(e) for e in E], atol=1e-15)


def test_singularity_is_a_clear_error_never_nan():
    near = euler_to_quat([0.2, math.radians(89.5), -0.4])
    with pytest.raises(EulerSingularityError, match="psi = 89.5"):
        quat_to_euler(near)
    assert issubclass(EulerSingularityError, ValueError)
    assert np.isfinite(quat_to_euler(near, margin=math.radians(0.1))).all()  # configurable margin
    with pytest.raises(EulerSingularityError):
        euler_rates_matrix([0.0, math.radians(89.9), 0.0])
    with pytest.raises(EulerSingularityError):
        euler_rates(np.array([0.0, -math.pi / 2, 0.0]), np.ones(3))
    lock = euler_to_quat([0.3, math.pi / 2, 0.1])
    assert np.isfinite(quat_to_euler(lock, margin=None)).all()
    assert np.isfinite(body_rates_matrix([0.3, math.pi / 2, 0.1])).all()  # R⁻¹ is regular everywhere
    with pytest.raises(EulerSingularityError):
        EulerCosine(amplitude=(0.5, 1.6, 0.5))
    # the thesis's initial state (0.5, 0.5, 0.5, 0.5) is exactly ψ = 90°: every Euler law refuses it
    st = AttitudeState(0.0, np.array([0.5, 0.5, 0.5, 0.5]), np.zeros(3), np.zeros(3))
    for cls in (DualLoopISMC, EulerSMC, EulerRatePD):
        with pytest.raises(EulerSingularityError):
            cls().compute(0.0, st)


# ------------------------------------------------------------------ reference
def test_euler_cosine_reference():
    ref = EulerCosine(amplitude=(0.5, 0.4, 0.3), frequency=(1.0, 0.7, 1.3), phase=(0.1, 0.0, -0.2),
                      offset=(0.05, -0.1, 0.2))
    h = 1e-5
    for t in (0.0, 0.37, 2.0, 11.1):
        th, thd, thdd = ref.euler(t)
        assert np.allclose(th, np.array([0.05, -0.1, 0.2]) + np.array([0.5, 0.4, 0.3])
                           * np.cos(np.array([1.0, 0.7, 1.3]) * t + np.array([0.1, 0.0, -0.2])), atol=1e-15)
        assert np.allclose((ref.euler(t + h)[0] - ref.euler(t - h)[0]) / (2 * h), thd, atol=1e-9)
        assert np.allclose((ref.euler(t + h)[1] - ref.euler(t - h)[1]) / (2 * h), thdd, atol=1e-9)
        q, w = ref(t)
        # body-frame ω_r from q_r: ω = 2 vec(q⁻¹ q̇)
        qd = (ref(t + h)[0] - ref(t - h)[0]) / (2 * h)
        assert np.allclose(2 * qmul(qconj(q), qd)[1:], w, atol=1e-8)
        assert np.allclose(quat_to_euler(q), th, atol=1e-12)
    times = np.linspace(0, 5, 11)
    Q, W = ref.sample(times)
    assert Q.shape == (11, 4) and W.shape == (11, 3)
    assert np.allclose(Q[3], ref(times[3])[0]) and np.allclose(W[3], ref(times[3])[1])

    from mjatt.scenario import load_scenario

    sc = load_scenario("dual-loop-ismc")
    assert sc.reference["type"] == "euler_cosine" and isinstance(sc.make_reference(), EulerCosine)


# ------------------------------------------------------------------ laws
def test_registered():
    assert controllers.REGISTRY["dual_loop_ismc"][0] is DualLoopISMC
    assert controllers.REGISTRY["dual_loop_smc"][0] is EulerSMC
    assert controllers.REGISTRY["dual_loop_pd"][0] is EulerRatePD
    assert {"omega_c", "s1", "s2", "euler_error"} <= set(DualLoopISMC.TELEMETRY)
    with pytest.raises(controllers.ParamError, match="positive definite"):
        DualLoopISMC(inertia=[1.0, 1.0, 1.0], inertia_products=[0.0, 0.0, 5.0])


def test_omega_c_dot_is_the_derivative_of_omega_c():
    """The analytic ω̇_c of the outer loop against a finite difference along Θ̇ = R ω, ∫e' = e."""
    ref = EulerCosine(amplitude=(0.5, 0.5, 0.5))
    c1, k1 = np.array([2.0, 2.5, 3.0]), np.array([3.0, 1.0, 2.0])
    h = 1e-6
    for t in (0.0, 0.8, 3.3):
        th = RNG.uniform(-0.6, 0.6, 3)
        w = RNG.normal(size=3)
        ie = RNG.normal(size=3) * 0.1

        def wc(dt, t=t, th=th, w=w, ie=ie):
            th_d, th_d_dot, th_d_ddot = ref.euler(t + dt)
            theta = th + dt * euler_rates(th, w)
            e_now = wrap_angle(th - ref.euler(t)[0])
            return outer_loop(theta, th_d, th_d_dot, th_d_ddot, ie + dt * e_now, w, c1, k1)[2]

        th_d, th_d_dot, th_d_ddot = ref.euler(t)
        _, _, _, wcd = outer_loop(th, th_d, th_d_dot, th_d_ddot, ie, w, c1, k1)
        assert np.allclose((wc(h) - wc(-h)) / (2 * h), wcd, atol=1e-6)


def _fly_design_plant(ctrl, J, T=0.6, h=1e-4, d=None):
    """The paper's plant J ω̇ = −ω×Jω + u + d, q̇ = ½ q ⊗ ω, RK4 with step h, the law sampled every step."""
    ctrl.reset()
    q, w = np.array([1.0, 0, 0, 0]), np.zeros(3)
    Ji = np.linalg.inv(J)
    out_t, out_s, out_u = [], [], []

    def f(t, q, w, u):
        dd = np.zeros(3) if d is None else d(t)
        return 0.5 * qmul(q, np.concatenate([[0.0], w])), Ji @ (-np.cross(w, J @ w) + u + dd)

    for k in range(round(T / h) + 1):
        t = k * h
        u = ctrl.compute(t, AttitudeState(t, q, w, np.zeros(3)))
        out_t.append(t)
        out_u.append(u)
        out_s.append(dict(ctrl.telemetry))
        k1 = f(t, q, w, u)
        k2 = f(t + h / 2, q + h / 2 * k1[0], w + h / 2 * k1[1], u)
        k3 = f(t + h / 2, q + h / 2 * k2[0], w + h / 2 * k2[1], u)
        k4 = f(t + h, q + h * k3[0], w + h * k3[1], u)
        q = q + h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        w = w + h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
    return np.array(out_t), out_s


def _reaching_residual(law, key, want_rate, T, h, d=None):
    """max over the run of |ṡ − (imposed reaching law)| (central differences of the logged s), its scale,
    and the last s."""
    t, tel = _fly_design_plant(law, J_PAPER, T=T, h=h, d=d)
    s = np.array([x[key] for x in tel])
    sdot = (s[2:] - s[:-2]) / (2 * h)
    want = want_rate(s[1:-1]) + (0.0 if d is None else np.array([np.linalg.solve(J_PAPER, d(x)) for x in t[1:-1]]))
    return np.abs(sdot - want).max(), np.abs(want).max(), s[-1]


def test_inner_loop_imposes_its_reaching_law_on_the_design_plant():
    """d = 0, nominal J = the plant's: ṡ2 = −k2 s2 − η sat(s2/Δ), up to the O(h) of the sampled law (the
    residual halves with the step)."""
    ref = EulerCosine(amplitude=(0.5, 0.5, 0.5))
    k2, eta, delta = 20.0, 1.0, 0.05
    law = DualLoopISMC(reference=ref, k2=k2, eta=eta, delta=delta, inertia=[20.0, 17.0, 15.0])

    def rate(s2):
        return -k2 * s2 - eta * switch(s2, delta)

    err1, scale, _ = _reaching_residual(law, "s2", rate, T=0.25, h=1e-4)
    err2, _, s_end = _reaching_residual(law, "s2", rate, T=0.25, h=5e-5)
    assert scale > 40.0                       # s2 starts far outside the layer (|ṡ2| ≈ 51)
    assert err2 < 1.5e-3 * scale              # measured 1.2e-3 · scale at h = 5e-5 s
    assert 1.6 < err1 / err2 < 2.5            # first order in the sampling step
    assert np.abs(s_end).max() < delta        # inside the boundary layer by 0.25 s
    # with a disturbance the same law gives ṡ2 = −k2 s2 − η sat(s2/Δ) + J⁻¹ d

    def d(tt):
        return 0.5 * np.array([math.sin(tt), math.cos(tt), math.sin(tt)])

    err, scale, _ = _reaching_residual(law, "s2", rate, T=0.1, h=5e-5, d=d)
    assert err < 1.5e-3 * scale


def test_single_loop_smc_imposes_its_reaching_law():
    """Section 3.1 law on the design plant, d = 0: ṡ = −K s − η sat(s/Δ)."""
    ref = EulerCosine(amplitude=(0.5, 0.5, 0.5))
    K, eta, delta = 2.0, 1.0, 0.05
    law = EulerSMC(reference=ref, lam=3.0, k=K, eta=eta, delta=delta)
    err, scale, _ = _reaching_residual(law, "sliding", lambda s: -K * s - eta * switch(s, delta), T=0.4, h=1e-4)
    assert scale > 3.0 and err < 2e-3 * scale


def test_rate_pd_maps_errors_to_body_axes():
    ref = EulerCosine(amplitude=(0.5, 0.5, 0.5))
    st = AttitudeState(0.0, euler_to_quat([0.1, -0.2, 0.3]), np.array([0.1, 0.2, -0.3]), np.zeros(3))
    u = EulerRatePD(reference=ref, kp=2.0, kd=3.0).compute(0.0, st)
    th = quat_to_euler(st.quat)
    th_d, th_d_dot, _ = ref.euler(0.0)
    M = body_rates_matrix(th)
    assert np.allclose(u, -2.0 * M @ (th - th_d) - 3.0 * (st.omega - M @ th_d_dot), atol=1e-14)


# ------------------------------------------------------------------ scenarios and the comparison
SCENARIOS = ("dual-loop-ismc", "dual-loop-smc", "dual-loop-pd")


@pytest.mark.parametrize("name", SCENARIOS)
def test_scenario_crosschecks_mujoco_vs_analytic(name):
    from mjatt.vehicles.satellite.crosscheck import compare_satellite
    from mjatt.scenario import load_scenario

    r = compare_satellite(load_scenario(name, overrides=["duration=2.0"]))
    assert r["max_omega_diff"] < 1e-8, r
    assert r["max_angle_diff"] < 1e-9, r


def test_claim_outcome_pinned():
    """Measured (20 s, report.md): the dual-loop law tracks ~1000x better than PD and its torque varies less
    after the transient (TV ratio 0.82), but its whole-run TV is ~21x PD's and its peak torque ~16x
    (the initial ω_c jump); at ±50 N m it diverges."""
    from mjatt.studies.dual_loop002.study import run_metrics, window_start
    from mjatt.runner import simulate
    from mjatt.scenario import load_scenario

    m = {}
    for law in ("ismc", "pd"):
        sc = load_scenario(f"dual-loop-{law}")
        r = simulate(sc, progress=False)
        assert r.status == "completed"
        m[law] = run_metrics(r.times, r.signals, sc.make_reference(), window_start(sc.duration))
    a, b = m["ismc"], m["pd"]
    assert a["e_max_total"] < 0.01 * b["e_max_total"]            # measured ratio 1.1e-3
    assert a["e_rms_total"] < 0.01 * b["e_rms_total"]
    assert a["e_max_total"] < 2e-4                                # 6.4e-5 rad
    assert a["torque_tv_window_total"] < 0.9 * b["torque_tv_window_total"]   # 0.82
    assert a["torque_tv_total"] > 10.0 * b["torque_tv_total"]                # 21.5
    assert a["torque_peak_total"] > 10.0 * b["torque_peak_total"]            # 16.4
    assert b["torque_peak_total"] == pytest.approx(100.0, rel=1e-6)          # Kp |e(0)| = 200 · 0.5
    r50 = simulate(load_scenario("dual-loop-ismc-limit50", overrides=["duration=4.0"]), progress=False)
    assert r50.status == "diverged"                                          # at 2.1 s


def test_compare_dual_loop_short_run(tmp_path):
    from mjatt.studies.dual_loop002.study import compare_dual_loop, format_dual_loop

    res = compare_dual_loop(tmp_path, record=False, progress=False, duration=2.0, crosscheck_duration=0.5)
    json.dumps(res)
    for key in ("report", "metrics", "crosscheck"):
        assert (tmp_path / res["files"][key].split("/")[-1]).is_file(), key
    text = (tmp_path / "report.md").read_text()
    assert "RECONSTRUCTION (ours)" in text and "Short run" in text and "claim" in text
    assert set(res["runs"]) >= {"ismc/nominal", "smc/nominal", "pd/nominal", "ismc/limit50", "pd_euler/nominal"}
    assert all(c["passed"] for c in res["crosscheck"].values()), res["crosscheck"]
    rows = (tmp_path / "metrics.csv").read_text().splitlines()
    assert len(rows) == 1 + len(res["runs"]) and "e_max_roll" in rows[0]
    assert not (tmp_path / "recordings").exists()
    for fig in res["figures"]:
        assert (tmp_path / fig.split("/")[-1]).is_file()
    assert res["figures"] or "matplotlib" in res["figures_note"]
    out = format_dual_loop(res)
    assert "ismc/nominal" in out and "cross-check" in out


def _law_samples() -> dict:
    """Commands and telemetry of each paper-002 law (both PD forms, sgn and boundary layer, a dispersed
    batch) over 200 samples of random states, as (N, ...) rows: the kernels' whole arithmetic."""
    from mjatt.controllers.dual_loop import _EulerLaw

    rng = np.random.default_rng(2)
    ref = EulerCosine(amplitude=(0.5, 0.5, 0.5))
    laws = {"ismc": lambda i: DualLoopISMC(reference=ref, c1=2.0 + 0.1 * i, delta=0.05 * (i % 2),
                                           inertia_products=[0.1 * i, 0.0, 0.2]),
            "smc": lambda i: EulerSMC(reference=ref, lam=3.0 + i, delta=0.05 * (i % 2), wheel_momentum=bool(i % 2)),
            "pd": lambda i: EulerRatePD(reference=ref, kp=200.0 + i),
            "pd-euler": lambda i: EulerRatePD(reference=ref, form="euler", kd=50.0 + i)}
    out = {}
    for name, make in laws.items():
        law = _EulerLaw.stack.__func__(type(make(0)), [make(i) for i in range(4)])
        us, tels = [], []
        for k in range(200):
            q = rng.normal(size=(4, 4))
            st = AttitudeState(1e-3 * k, q / np.linalg.norm(q, axis=1, keepdims=True), rng.normal(size=(4, 3)),
                               rng.normal(size=(4, 3)))
            us.append(law.compute(1e-3 * k, st))
            tels.append(np.concatenate([law.telemetry[s] for s in law.TELEMETRY], axis=1))
        out[f"{name}|u"], out[f"{name}|tel"] = np.array(us), np.array(tels)
    return out


def test_compiled_laws_equal_their_python_source(tmp_path):
    """The laws' kernels are numba-compiled from the Python they are written in: run as that Python
    (``NUMBA_DISABLE_JIT=1``: what an environment without numba runs), every command and telemetry value of
    every law equals the compiled one to the last bit."""
    import os
    import subprocess
    import sys
    from pathlib import Path

    script = tmp_path / "python_path.py"
    script.write_text("import sys, numpy as np; sys.path.insert(0, sys.argv[2]); import test_dual_loop as t\n"
                      "np.savez(sys.argv[1], **t._law_samples())\n")
    out = tmp_path / "python.npz"
    subprocess.run([sys.executable, str(script), str(out), str(Path(__file__).parent)],
                   env={**os.environ, "NUMBA_DISABLE_JIT": "1"}, check=True, timeout=600)
    got = _law_samples()
    with np.load(out) as py:
        assert sorted(py.files) == sorted(got)
        for k, v in got.items():
            assert np.isfinite(v).any() and np.array_equal(v, py[k], equal_nan=True), k
