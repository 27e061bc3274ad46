"""Frequency-domain PD / PD^β design (mjatt.studies.thesis000.tuning) against the thesis (paper 000, eq 13–19)."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from mjatt.studies.thesis000 import tuning
from mjatt.studies.thesis000.tuning import (
    THESIS_BETA,
    THESIS_J,
    THESIS_K_D,
    THESIS_KP,
    design_pd,
    design_pdbeta,
    design_satellite,
    format_design,
    isodamping_slope,
    loop_margins,
    pd_control_effort,
    pd_response,
    pdbeta_response,
    satellite_axis_plant,
)

TAU = 0.1
THESIS_KD = [K / k for K, k in zip(THESIS_K_D, THESIS_KP)]  # K_d = K_D / K_P


@pytest.fixture(scope="module")
def design():
    return design_satellite()


def test_thesis_constants_match_the_pd_law():
    from mjatt.controllers.pd import THESIS_KD as PD_KD
    from mjatt.controllers.pd import THESIS_KP as PD_KP

    assert THESIS_KP == PD_KP and THESIS_K_D == PD_KD
    pdbeta = pytest.importorskip("controllers.pdbeta")
    assert THESIS_BETA == pdbeta.THESIS_BETA


def test_plant_is_the_quaternion_output_lagged_double_integrator():
    G = satellite_axis_plant(50.0, TAU)
    w = np.array([0.1, 1.0, 7.0])
    ref = 1.0 / (2 * 50.0 * (1j * w) ** 2 * (TAU * 1j * w + 1))
    assert np.allclose(G(1j * w), ref, rtol=1e-14)
    assert np.allclose(G.magnitude(w), np.abs(ref), rtol=1e-14)
    assert np.allclose(np.exp(1j * G.phase(w)), ref / np.abs(ref), atol=1e-14)
    assert np.allclose(G.phase_slope(w), -TAU / (1 + (TAU * w) ** 2), rtol=1e-12)
    assert G.den == (2 * 50.0 * TAU, 2 * 50.0, 0.0, 0.0) and G.num == (1.0,)


def test_kp_reproduces_the_thesis_within_half_a_percent(design):
    for a, kp_thesis, kp_spec in zip(design["axes"], THESIS_KP, (16.619, 20.962, 43.186)):
        assert abs(a["kp"] / kp_thesis - 1) < 0.005, a["axis"]
        assert a["kp"] == pytest.approx(kp_spec, abs=6e-4)  # the crossover magnitude condition evaluated independently of this code
        assert a["K_D"] == pytest.approx(a["kp"] * a["kd"], rel=1e-15)  # K_D is the product
        assert abs(a["rel_diff"]["kp"]) < 0.005 and abs(a["rel_diff"]["K_D"]) < 0.005


def test_beta_reproduces_the_thesis_within_0002(design):
    for a, b_thesis, b_spec in zip(design["axes"], THESIS_BETA, (0.7440, 0.8119, 0.6627)):
        assert abs(a["beta"] - b_thesis) < 0.002, a["axis"]
        assert a["beta"] == pytest.approx(b_spec, abs=5e-5)
        assert 0 < a["beta"] < 1 and a["beta_error"] is None


def test_thesis_design_crosses_at_1_rad_s_with_eq13_inactive(design):
    """Eq 14 holds exactly (numerical crossover 1 rad/s); the phase margin is *not* 80°.

    The thesis's K_d = K_D/K_P give PM = atan(K_d) − atan(τ_w) = 74.77°, 76.30°, 71.88° < 80°: the
    upper-limit constraint eq 13 has 5–8° of slack, so it is inactive at the thesis's design.
    """
    for a, kd in zip(design["axes"], THESIS_KD):
        pd = a["pd"]
        assert pd["achieved_w_gc"] == pytest.approx(1.0, abs=1e-10)
        pm = math.degrees(math.atan(kd) - math.atan(TAU))
        assert pd["achieved_phase_margin_deg"] == pytest.approx(pm, abs=1e-8)
        assert 3.0 < pd["phase_slack_deg"] < 9.0
        assert pd["active_constraints"] == ["eq14 gain crossover"]
        assert pd["closed_loop_poles_max_real"] < 0
    pms = [a["pd"]["achieved_phase_margin_deg"] for a in design["axes"]]
    assert pms == pytest.approx([74.771, 76.296, 71.882], abs=1e-3)


def test_effort_optimum_lies_on_the_phase_bound():
    """Along eq 14 the effort falls monotonically in K_d, so the stated problem's optimum is on the
    eq-13 bound: PM = 80°, crossover 1 rad/s, K_d = tan A = 13.33 — not the thesis's gains."""
    for J, w0 in zip(THESIS_J, (0.02, -0.07, 0.05)):
        opt = design_pd(J, TAU)
        kds = np.linspace(opt["kd_min"] * 1.01, opt["kd_max"], 200)
        effort = [pd_control_effort(J, TAU, design_pd(J, TAU, kd=k)["kp"], k, -0.5, w0) for k in kds]
        assert np.all(np.diff(effort) < 0)
        assert opt["kd"] == pytest.approx(math.tan(math.radians(80) + math.atan(TAU)), rel=1e-12)
        assert opt["achieved_phase_margin_deg"] == pytest.approx(80.0, abs=1e-8)
        assert opt["achieved_w_gc"] == pytest.approx(1.0, abs=1e-10)
        assert "eq13 phase margin" in opt["active_constraints"]
    opt = design_satellite(kd="optimal")
    assert [a["kp"] for a in opt["axes"]] == pytest.approx([7.5167, 11.2751, 15.0335], abs=1e-4)
    assert all(a["beta"] is None and "no solution" in a["beta_error"] for a in opt["axes"])


def test_effort_matches_a_time_integration():
    from scipy.integrate import solve_ivp

    J, kp, kd = 75.0, 20.0, 7.0
    KD = kp * kd

    def f(t, x):
        q, w, tc, _ = x
        T = -(2 * kp * q + KD * w)
        return [w / 2, tc / J, (-tc + T) / TAU, T * T]

    s = solve_ivp(f, (0, 200), [-0.5, -0.07, 0.0, 0.0], rtol=1e-10, atol=1e-12)
    assert pd_control_effort(J, TAU, kp, kd, -0.5, -0.07) == pytest.approx(s.y[3, -1], rel=1e-6)
    assert pd_control_effort(J, TAU, kp, 0.05) == math.inf  # kd < tau_w: unstable


def test_isodamping_derivative_vanishes_at_beta(design):
    for a in design["axes"]:
        J, kp, kd, beta = a["J"], a["kp"], a["kd"], a["beta"]
        G = satellite_axis_plant(J, TAU)
        assert abs(isodamping_slope(J, TAU, kd, beta, 1.0)) < 1e-12
        # independent: central difference of the unwrapped open-loop phase
        h = 1e-4
        w = np.array([1 - h, 1.0, 1 + h])
        ph = np.unwrap(np.angle(G(1j * w) * pdbeta_response(kp, kd, beta, w)))
        assert abs((ph[2] - ph[0]) / (2 * h)) < 1e-7
        # and not zero a little away from beta, so it is a genuine root
        assert abs(isodamping_slope(J, TAU, kd, beta + 0.02, 1.0)) > 1e-4
        assert abs(a["pdbeta"]["slope_numeric"]) < 1e-8


def test_beta_is_independent_of_kp_and_pdbeta_report():
    """β depends on K_d only, so re-solving K_p from eq 14 for the PD^β gives the same β."""
    J, kd = 50.0, THESIS_KD[0]
    b1, info = design_pdbeta(J, TAU, 16.6086, kd, full_output=True)
    assert design_pdbeta(J, TAU, info["kp_eq14"], kd) == pytest.approx(b1, abs=1e-14)
    # kp_eq14 satisfies eq 14 for the PD^β; with the PD's kp kept the crossover moves a little up
    G = satellite_axis_plant(J, TAU)
    assert abs(G(1j) * pdbeta_response(info["kp_eq14"], kd, b1, 1.0)) == pytest.approx(1.0, rel=1e-12)
    assert 1.0 < info["achieved_w_gc"] < 1.1 and info["eq13_satisfied"]
    # the printed tan-B form (eq 13 assumed active) does not give the thesis's β
    assert abs(info["beta_printed_form"] - THESIS_BETA[0]) > 0.1


def test_no_isodamping_solution_is_a_clear_error():
    with pytest.raises(ValueError, match="no solution.*tau_w = 0"):
        design_pdbeta(50.0, 0.0, 16.6, 5.96)
    with pytest.raises(ValueError, match="no solution.*0.1 < kd < 10"):
        design_pdbeta(50.0, TAU, 7.5, 13.33)


def test_loop_margins_against_the_closed_form():
    G = satellite_axis_plant(100.0, TAU)
    kp, kd = 30.0, 3.0
    m = loop_margins(lambda w: G(1j * w) * pd_response(kp, kd, w))
    assert abs(G(1j * m["w_gc"]) * pd_response(kp, kd, m["w_gc"])) == pytest.approx(1, rel=1e-12)
    pm = math.degrees(math.atan(kd * m["w_gc"]) - math.atan(TAU * m["w_gc"]))
    assert m["phase_margin_deg"] == pytest.approx(pm, abs=1e-9) and m["crossings"] == 1
    with pytest.raises(ValueError, match="does not cross 1"):
        loop_margins(lambda w: 0.5 + 0 * w)


def test_eq18_loop_has_twice_the_design_gain(design):
    for a in design["axes"]:
        pd = a["pd"]
        G = satellite_axis_plant(a["J"], TAU)
        w = pd["eq18_w_gc"]
        assert abs(2 * G(1j * w) * pd_response(a["kp"], a["kd"], w)) == pytest.approx(1, rel=1e-10)
        assert 1.9 < w < 2.0


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: design_pd(0.0), "J_i must be a positive"),
        (lambda: design_pd(-50.0), "J_i must be a positive"),
        (lambda: design_pd(float("nan")), "J_i must be a positive"),
        (lambda: design_pd("fifty"), "J_i must be a positive"),
        (lambda: design_pd(50.0, -0.1), "tau_w must be a non-negative"),
        (lambda: design_pd(50.0, TAU, 0.0), "w_gc must be a positive"),
        (lambda: design_pd(50.0, TAU, 1.0, 0.0), "phase_margin_deg must be a positive"),
        (lambda: design_pd(50.0, TAU, 1.0, 180.0), r"phase_margin_deg must lie in \(0, 180\)"),
        (lambda: design_pd(50.0, TAU, 1.0, 5.0, kd=0.2), "violates the phase-margin"),
        (lambda: design_pd(50.0, TAU, 1.0, 95.0), "no optimum; pass kd explicitly"),
        (lambda: design_pd(50.0, TAU, kd=20.0), "violates the phase-margin constraint"),
        (lambda: design_pd(50.0, TAU, kd=0.05), "non-positive phase margin"),
        (lambda: design_pd(50.0, TAU, kd=0.0), "kd must be a positive"),
        (lambda: design_pdbeta(50.0, TAU, 0.0, 5.0), "kp must be a positive"),
        (lambda: design_pdbeta(50.0, TAU, 16.0, -1.0), "kd must be a positive"),
        (lambda: design_satellite(J=(50.0, 75.0)), "J must be 3 principal inertias"),
        (lambda: design_satellite(J=(50.0, 0.0, 100.0)), r"J\[1\] must be a positive"),
        (lambda: design_satellite(kd="best"), "kd must be 'thesis', 'optimal' or 3 numbers"),
        (lambda: design_satellite(kd=(1.0, 2.0)), "kd must be 'thesis', 'optimal' or 3 numbers"),
        (lambda: satellite_axis_plant(50.0, float("inf")), "tau_w must be a non-negative"),
    ],
)
def test_bad_arguments_raise_value_error(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def test_phase_margin_90_with_explicit_kd_is_fine():
    d = design_pd(50.0, TAU, 1.0, 95.0, kd=20.0)
    assert d["kd_max"] is None and d["achieved_w_gc"] == pytest.approx(1.0, abs=1e-10)


def test_result_is_json_serialisable_and_formats(design):
    text = json.dumps(design, allow_nan=False)
    back = json.loads(text)
    assert back["method"] == "frequency" and [a["axis"] for a in back["axes"]] == ["x", "y", "z"]
    assert json.dumps(design_satellite(kd="optimal"), allow_nan=False)
    table = format_design(design)
    assert "16.6188" in table and "16.6086" in table and "0.7440" in table and "0.6632" in table
    assert len([ln for ln in table.splitlines() if ln.split()[:1] in (["x"], ["y"], ["z"])]) == 3
    assert "-" in format_design(design_satellite(kd="optimal")).splitlines()[4].split()[10]


def test_explicit_kd_and_other_parameters():
    r = design_satellite(J=(10.0, 20.0, 30.0), kd=(2.0, 3.0, 4.0))
    assert r["kd_source"] == "given" and [a["kd"] for a in r["axes"]] == [2.0, 3.0, 4.0]
    assert any("differ from the thesis" in n for n in r["notes"])
    for a in r["axes"]:  # Kp ∝ J at fixed Kd
        assert a["kp"] == pytest.approx(2 * a["J"] * math.sqrt(1 + TAU**2) / math.sqrt(1 + a["kd"] ** 2))


def test_imports_no_simulator():
    code = ("import sys, mjatt.studies.thesis000.tuning as t; t.design_satellite();"
            "assert 'mujoco' not in sys.modules and 'rerun' not in sys.modules")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=False)
    assert p.returncode == 0, p.stderr
    assert set(tuning.__all__) <= set(dir(tuning))
