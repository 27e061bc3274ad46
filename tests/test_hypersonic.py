"""Winged-cone hypersonic vehicle (paper 004): aerodynamics against an independent transcription of the
Keshmiri polynomials (aero.py), frame and sign conventions, the per-run passive callback (install/remove, also on
errors), the NDO test of eq 51, the PPF transformation and the adaptive-scaling logic, the laws under the
runner, and the MuJoCo-vs-analytic cross-check targets."""

from __future__ import annotations

import math
from pathlib import Path

import mujoco
import numpy as np
import pytest

from mjatt.controllers.hypersonic import (DSC_NDO, IPPDSC_NDO, NDO, PPDSC_NDO, PPSMC, AttitudeCommand, HypersonicState,
                                    NominalModel, PrescribedPerformance, g_s_matrix, ndo_test)
from mjatt.vehicles.winged_cone import aero
from mjatt.vehicles.winged_cone import callback as cb
from mjatt.models import load_model
from mjatt.vehicles.winged_cone.adapter import WingedConeAdapter, pose_from_flight

# ---- an independent transcription of paper 004's polynomials: monomials (coefficient, A, M, deflection)
# (A = alpha in degrees, M = Mach, deflection in degrees; (A*M)^2 -> A^2 M^2 etc.)
ELEVON = {
    "CL": [(-1.45E-05, 0, 0, 0), (1.01E-04, 1, 0, 0), (7.10E-06, 0, 1, 0), (-4.14E-04, 0, 0, 1),
           (-3.51E-06, 1, 0, 1), (4.70E-06, 1, 1, 0), (8.72E-06, 0, 1, 1), (-1.70E-07, 1, 1, 1)],
    "CD": [(4.5548E-04, 0, 0, 0), (2.5411E-05, 1, 0, 0), (-1.1436E-04, 0, 1, 0), (-3.6417E-05, 0, 0, 1),
           (-5.3015E-07, 1, 1, 1), (3.2187E-06, 2, 0, 0), (3.0140E-06, 0, 2, 0), (6.9629E-06, 0, 0, 2),
           (2.1026E-12, 2, 2, 2)],
    "CY": [(-1.02E-06, 0, 0, 0), (-1.12E-07, 1, 0, 0), (4.48E-07, 0, 1, 0), (2.27E-07, 0, 0, 1),
           (4.11E-09, 1, 1, 1), (2.82E-09, 2, 0, 0), (-2.36E-08, 0, 2, 0), (-5.04E-08, 0, 0, 2),
           (4.50E-14, 2, 2, 2)],
    "Cl": [(3.570E-04, 0, 0, 0), (-9.569E-05, 1, 0, 0), (-3.598E-05, 0, 1, 0), (1.170E-04, 0, 0, 1),
           (2.794E-08, 1, 1, 1), (4.950E-06, 2, 0, 0), (1.411E-06, 0, 2, 0), (-1.160E-06, 0, 0, 2),
           (-4.641E-11, 2, 2, 2)],
    "Cm": [(-5.67E-05, 0, 0, 0), (-6.59E-05, 1, 0, 0), (-1.51E-06, 0, 1, 0), (2.89E-04, 0, 0, 1),
           (4.48E-06, 1, 0, 1), (-4.46E-06, 1, 1, 0), (-5.87E-06, 0, 1, 1), (9.72E-08, 1, 1, 1)],
    "Cn": [(2.10E-04, 0, 0, 0), (1.83E-05, 1, 0, 0), (-3.56E-05, 0, 1, 0), (-1.30E-05, 0, 0, 1),
           (-8.93E-08, 1, 1, 1), (-6.39E-07, 2, 0, 0), (8.16E-07, 0, 2, 0), (1.97E-06, 0, 0, 2),
           (1.41E-11, 2, 2, 2)],
}
LEFT_SIGN = {"CL": 1.0, "CD": 1.0, "CY": -1.0, "Cl": -1.0, "Cm": 1.0, "Cn": -1.0}
RUDDER = {
    "CD": [(7.50E-04, 0, 0, 0), (-2.29E-05, 1, 0, 0), (-9.69E-05, 0, 1, 0), (-1.83E-06, 0, 0, 1),
           (9.13E-09, 1, 1, 1), (8.76E-07, 2, 0, 0), (2.70E-06, 0, 2, 0), (1.97E-06, 0, 0, 2), (-1.77E-11, 2, 2, 2)],
    "CY": [(-1.43E-18, 0, 0, 0), (4.86E-20, 1, 0, 0), (1.86E-19, 0, 1, 0), (3.84E-04, 0, 0, 1), (-1.17E-05, 1, 0, 1),
           (-1.07E-05, 0, 1, 1), (2.60E-07, 1, 1, 1)],
    "Cl": [(-5.0103E-19, 0, 0, 0), (6.2723E-20, 1, 0, 0), (2.3418E-20, 0, 1, 0), (1.1441E-04, 0, 0, 1),
           (-2.6824E-06, 1, 0, 1), (-3.4201E-21, 1, 1, 0), (-3.5496E-06, 0, 1, 1), (5.5547E-08, 1, 1, 1)],
    "Cm": [(-2.79E-05, 1, 0, 0), (-5.89E-08, 2, 0, 0), (1.58E-03, 0, 2, 0), (6.42E-08, 3, 0, 0), (-6.69E-04, 0, 3, 0),
           (-2.10E-08, 4, 0, 0), (1.05E-04, 0, 4, 0), (1.43E-07, 0, 0, 4), (3.14E-09, 5, 0, 0), (-7.74E-06, 0, 5, 0),
           (-4.77E-22, 0, 0, 5), (-2.18E-10, 6, 0, 0), (2.70E-07, 0, 6, 0), (-3.38E-10, 0, 0, 6), (5.74E-12, 7, 0, 0),
           (-3.58E-09, 0, 7, 0), (2.63E-24, 0, 0, 7)],
    "Cn": [(2.85E-18, 0, 0, 0), (-3.59E-19, 1, 0, 0), (-1.26E-19, 0, 1, 0), (-5.28E-04, 0, 0, 1), (1.39E-05, 1, 0, 1),
           (1.57E-20, 1, 1, 0), (1.65E-05, 0, 1, 1), (-3.13E-07, 1, 1, 1)],
}
BASIC = {  # alpha/beta/rate polynomials (A, M)
    "CLa": [(-8.19E-02, 0, 0), (4.70E-02, 0, 1), (1.86E-02, 1, 0), (-4.73E-04, 1, 1), (-9.19E-03, 0, 2),
            (-1.52E-04, 2, 0), (5.99E-07, 2, 2), (7.74E-04, 0, 3), (4.08E-06, 3, 0), (-2.93E-05, 0, 4),
            (-3.91E-07, 4, 0), (4.12E-07, 0, 5), (1.30E-08, 5, 0)],
    "CDa": [(8.717E-02, 0, 0), (-3.307E-02, 0, 1), (3.179E-03, 1, 0), (-1.250E-04, 1, 1), (5.036E-03, 0, 2),
            (-1.100E-03, 2, 0), (1.405E-07, 2, 2), (-3.658E-04, 0, 3), (3.175E-04, 3, 0), (1.274E-05, 0, 4),
            (-2.985E-05, 4, 0), (-1.705E-07, 0, 5), (9.766E-07, 5, 0)],
    "CYb": [(-2.9253E-01, 0, 1), (2.8803E-03, 1, 0), (-2.8943E-04, 1, 1), (5.4822E-02, 0, 2), (7.3535E-04, 2, 0),
            (-4.6490E-09, 2, 4), (-2.0675E-08, 4, 2), (4.6205E-06, 2, 2), (2.6144E-11, 4, 4), (-4.3203E-03, 0, 3),
            (-3.7405E-04, 3, 0), (1.5495E-04, 0, 4), (2.8183E-05, 4, 0), (-2.0829E-06, 0, 5), (-5.2083E-07, 5, 0)],
    "Clb": [(-1.402E-01, 0, 0), (3.326E-02, 0, 1), (-7.590E-04, 1, 0), (8.596E-06, 1, 1), (-3.794E-03, 0, 2),
            (2.354E-06, 2, 0), (-1.044E-08, 2, 2), (2.219E-04, 0, 3), (-8.964E-18, 3, 0), (-6.462E-06, 0, 4),
            (3.803E-19, 4, 0), (7.419E-08, 0, 5), (-3.353E-21, 5, 0)],
    "Clp": [(-2.99E-01, 0, 0), (7.47E-02, 0, 1), (1.38E-03, 1, 0), (-8.78E-05, 1, 1), (-9.13E-03, 0, 2),
            (-2.04E-04, 2, 0), (-1.52E-07, 2, 2), (5.73E-04, 0, 3), (-3.86E-05, 3, 0), (-1.79E-05, 0, 4),
            (4.21E-06, 4, 0), (2.20E-07, 0, 5), (-1.15E-07, 5, 0)],
    "Clr": [(3.82E-01, 0, 0), (-1.06E-01, 0, 1), (1.94E-03, 1, 0), (-8.15E-05, 1, 1), (1.45E-02, 0, 2),
            (-9.76E-06, 2, 0), (4.49E-08, 2, 2), (-1.02E-03, 0, 3), (-2.70E-07, 3, 0), (3.56E-05, 0, 4),
            (3.19E-08, 4, 0), (-4.81E-07, 0, 5), (-1.06E-09, 5, 0)],
    "Cma": [(-2.192E-02, 0, 0), (7.739E-03, 0, 1), (-2.260E-03, 1, 0), (1.808E-04, 1, 1), (-8.849E-04, 0, 2),
            (2.616E-04, 2, 0), (-2.880E-07, 2, 2), (4.617E-05, 0, 3), (-7.887E-05, 3, 0), (-1.143E-06, 0, 4),
            (8.288E-06, 4, 0), (1.082E-08, 0, 5), (-2.789E-07, 5, 0)],
    "Cmq": [(-1.36, 0, 0), (3.86E-01, 0, 1), (7.85E-04, 1, 0), (1.40E-04, 1, 1), (-5.42E-02, 0, 2),
            (2.36E-03, 2, 0), (-1.95E-06, 2, 2), (3.80E-03, 0, 3), (-1.48E-03, 3, 0), (-1.30E-04, 0, 4),
            (1.69E-04, 4, 0), (1.71E-06, 0, 5), (-5.93E-06, 5, 0)],
    "Cnb": [(6.9980E-04, 1, 0), (5.9115E-02, 0, 1), (-7.5250E-05, 1, 1), (2.5160E-04, 2, 0), (-1.4824E-02, 0, 2),
            (-2.1924E-07, 2, 2), (-1.0777E-04, 3, 0), (1.2692E-03, 0, 3), (1.0707E-08, 3, 3), (9.4989E-06, 4, 0),
            (-4.7098E-05, 0, 4), (-5.5472E-11, 4, 4), (-2.5953E-07, 5, 0), (6.4284E-07, 0, 5), (8.5863E-14, 5, 5)],
    "Cnp": [(3.68E-01, 0, 0), (-9.79E-02, 0, 1), (7.61E-16, 1, 0), (1.24E-02, 0, 2), (-4.64E-16, 2, 0),
            (-8.05E-04, 0, 3), (1.01E-16, 3, 0), (2.57E-05, 0, 4), (-9.18E-18, 4, 0), (-3.20E-07, 0, 5),
            (2.96E-19, 5, 0)],
    "Cnr": [(-2.41, 0, 0), (5.96E-01, 0, 1), (-2.74E-03, 1, 0), (2.09E-04, 1, 1), (-7.57E-02, 0, 2),
            (1.15E-03, 2, 0), (-6.53E-08, 2, 2), (4.90E-03, 0, 3), (-3.87E-04, 3, 0), (-1.57E-04, 0, 4),
            (3.60E-05, 4, 0), (1.96E-06, 0, 5), (-1.18E-06, 5, 0)],
}


def _poly(terms, A, M, d=0.0):
    total = 0.0
    for term in terms:
        c, a, m = term[:3]
        k = term[3] if len(term) > 3 else 0
        total += c * A ** a * M ** m * d ** k
    return total


def _independent(A, M, beta, le, re, rud, ph, qh, rh):
    b = {k: _poly(v, A, M) for k, v in BASIC.items()}
    el = {k: _poly(ELEVON[k], A, M, re) + LEFT_SIGN[k] * _poly(ELEVON[k], A, M, le) for k in ELEVON}
    ru = {k: _poly(RUDDER[k], A, M, rud) for k in RUDDER}
    return {"CL": b["CLa"] + el["CL"], "CD": b["CDa"] + el["CD"] + ru["CD"],
            "CY": b["CYb"] * beta + el["CY"] + ru["CY"],
            "Cl": b["Clb"] * beta + el["Cl"] + ru["Cl"] + b["Clp"] * ph + b["Clr"] * rh,
            "Cm": b["Cma"] + el["Cm"] + ru["Cm"] + b["Cmq"] * qh,
            "Cn": b["Cnb"] * beta + el["Cn"] + ru["Cn"] + b["Cnp"] * ph + b["Cnr"] * rh}


@pytest.mark.parametrize("A", [0.0, 3.0, 8.021, 12.0])
@pytest.mark.parametrize("M", [6.0, 15.1, 22.0])
def test_coefficients_match_an_independent_transcription(A, M):
    rng = np.random.default_rng(int(A * 10 + M))
    for defl in ([0.0, 0.0, 0.0], [-20.0, 20.0, 10.0], [5.0, -3.0, -20.0], list(rng.uniform(-20, 20, 3))):
        beta, ph, qh, rh = 0.03, 1e-3, -2e-3, 5e-4
        got = aero.coefficients(A, M, beta, *defl, ph, qh, rh)
        ref = _independent(A, M, beta, *defl, ph, qh, rh)
        for k, v in ref.items():
            assert getattr(got, k) == pytest.approx(v, rel=1e-11, abs=1e-15), (k, A, M, defl)


def test_spec_sanity_figures():
    """Paper 004's flight condition: q̄, Mach, g at 33 km / 4590 m/s; coefficients at M = 15, α = 0.14 rad."""
    assert aero.density(33000) == pytest.approx(0.01347, rel=1e-3)
    assert aero.dynamic_pressure(4590, 33000) == pytest.approx(141878, rel=1e-4)
    assert aero.gravity(33000) == pytest.approx(9.699, rel=1e-4)
    assert aero.mach(4590, 33000) == pytest.approx(15.11, abs=0.01)
    c = aero.coefficients(math.degrees(0.14), 15.0, 0.0)
    p = aero.coefficient_parts(math.degrees(0.14), 15.0)
    assert c.CL == pytest.approx(0.0922, abs=1e-4) and c.CD == pytest.approx(0.0190, abs=1e-4)
    assert c.CL / c.CD == pytest.approx(4.85, abs=0.01)
    assert c.Cm == pytest.approx(-1.16e-3, abs=1e-5)
    for k, v in {"Cmq": -0.337, "Clp": -0.059, "Cnr": -0.438, "CYb": -0.39, "Clb": -0.022, "Cnb": -0.068}.items():
        assert p[k] == pytest.approx(v, abs=6e-3), k
    assert p["Cm_RUD"] == pytest.approx(-7.4e-4, abs=1e-5)  # O(1) Mach terms cancel


def test_trim_caveat_of_the_spec():
    """Eq 1's transfer term: α = 0.14 rad needs ≈ −45° in true degrees, ≈ −6° with the platform factor 5."""
    from scipy.optimize import brentq

    def trim(cfg):
        f = lambda d: aero.aero_wrench(0.14, 0.0, 4590.0, 33000.0, (0, 0, 0), (d, d, 0.0), cfg).moment_cg[1]  # noqa
        return math.degrees(brentq(f, -1.5, 1.5))

    assert trim(aero.PHYSICAL) == pytest.approx(-45.5, abs=1.0)
    assert trim(aero.PLATFORM) == pytest.approx(-6.0, abs=0.3)


def test_control_jacobian_is_the_derivative_at_zero():
    for A, M in ((0.5, 15.0), (8.0, 12.0)):
        jac = aero.control_jacobian(A, M)
        h = 1e-4
        for j in range(3):
            dp, dm = np.zeros(3), np.zeros(3)
            dp[j], dm[j] = h, -h
            cp, cm = aero.coefficients(A, M, 0.0, *dp), aero.coefficients(A, M, 0.0, *dm)
            for k in ("CL", "CD", "CY", "Cl", "Cm", "Cn"):
                assert (getattr(cp, k) - getattr(cm, k)) / (2 * h) == pytest.approx(jac[k][j], rel=1e-6, abs=1e-12)


# ---- frames and signs ---------------------------------------------------------------------------------------
def test_frames_round_trip_and_wind_axes():
    rng = np.random.default_rng(3)
    for _ in range(20):
        a, b, mu, g, chi = rng.uniform([-0.3, -0.2, -1.0, -0.3, -2.0], [0.3, 0.2, 1.0, 0.3, 2.0])
        R = aero.attitude_from_flight(a, b, mu, g, chi)
        assert np.allclose(R @ R.T, np.eye(3), atol=1e-14)
        v_ned = 4590.0 * np.array([math.cos(g) * math.cos(chi), math.cos(g) * math.sin(chi), -math.sin(g)])
        back = aero.flight_from_attitude(R, v_ned)
        for k, v in dict(alpha=a, beta=b, mu=mu, gamma=g, chi=chi).items():
            assert back[k] == pytest.approx(v, abs=1e-12), k


def _data_at(m, alpha=0.0, beta=0.0, mu=0.0, pqr=(0.0, 0.0, 0.0), defl=(0.0, 0.0, 0.0), v=4590.0):
    d = mujoco.MjData(m)
    d.qpos[:3] = [0.0, 0.0, 33000.0]
    d.qpos[3:7] = pose_from_flight(alpha, beta, mu)
    d.qvel[:3] = [v, 0.0, 0.0]
    d.qvel[3:6] = aero.T_FLU @ np.asarray(pqr, float)
    d.act[:] = defl
    mujoco.mj_forward(m, d)
    return d


def test_pitch_up_gives_positive_alpha_and_positive_elevon_gives_cm_delta_sign():
    m = load_model("winged_cone")
    # a pure nose-up rotation of the MuJoCo body about its (left-pointing) y axis, velocity along world x
    d = mujoco.MjData(m)
    d.qpos[:3] = [0, 0, 33000.0]
    th = 0.1
    d.qpos[3:7] = [math.cos(-th / 2), 0.0, math.sin(-th / 2), 0.0]  # −θ about +y_FLU = nose up
    d.qvel[:3] = [4590.0, 0, 0]
    mujoco.mj_forward(m, d)
    nose = d.xmat[1].reshape(3, 3)[:, 0]
    assert nose[2] > 0  # the nose points up
    h = cb.WingedConeAero(m, aero.PLATFORM)
    s = h.inputs(d)
    assert s["alpha"] == pytest.approx(th, abs=1e-12) and s["beta"] == pytest.approx(0.0, abs=1e-12)
    # C_mδ > 0 in the table, trailing edge up: +δe raises C_m, i.e. a nose-up increment in MuJoCo
    assert aero.control_jacobian(5.0, 15.0)["Cm"][0] > 0
    torques = []
    for de in (0.0, math.radians(5.0)):
        d2 = _data_at(m, alpha=0.05, defl=(de, 0.0, 0.0))
        with cb.installed(m, cb.WingedConeAero(m, aero.AeroConfig(transfer="none"))):
            mujoco.mj_forward(m, d2)
            torques.append(d2.qfrc_passive[3:6].copy())
    dm_frd = -(torques[1][1] - torques[0][1])  # FLU y torque → FRD pitch moment
    assert dm_frd > 0
    # and a positive pitch moment rotates the nose up (q > 0, α grows) in a frozen-flight step
    d3 = _data_at(m, alpha=0.05, defl=(math.radians(10), math.radians(10), 0.0))
    with cb.installed(m, cb.WingedConeAero(m, aero.AeroConfig(transfer="none"), flight_mode="frozen")):
        mujoco.mj_step(m, d3, 50)
        assert -d3.qvel[4] > 0  # q = −ω_y > 0


def test_site_transfer_is_eq1_pitch_term_and_mujoco_applies_it():
    w = aero.aero_wrench(0.12, 0.0, 4590.0, 33000.0, (0, 0, 0), (-0.05, -0.05, 0), aero.PLATFORM)
    sa, ca = math.sin(0.12), math.cos(0.12)
    assert w.moment_cg[1] - w.moment_ref[1] == pytest.approx(aero.X_CG * (w.D * sa + w.L * ca), rel=1e-12)
    m = load_model("winged_cone")
    assert np.allclose(m.site_pos[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "aero_centre")], [aero.X_CG, 0, 0])
    for transfer in ("site", "eq1", "none"):
        cfg = aero.AeroConfig(alpha_scale=5.0, transfer=transfer)
        d = _data_at(m, alpha=0.12, beta=0.02, mu=0.1, pqr=(0.01, 0.02, -0.01), defl=(-0.05, -0.04, 0.01))
        h = cb.WingedConeAero(m, cfg)
        with cb.installed(m, h):
            mujoco.mj_forward(m, d)
        wr = h.wrench(d)
        R = d.xmat[1].reshape(3, 3)
        expect_f = R @ aero.T_FLU @ wr.force + [0, 0, -aero.MASS * aero.gravity(33000.0)]
        assert np.allclose(d.qfrc_passive[:3], expect_f, rtol=1e-12, atol=1e-6)
        assert np.allclose(d.qfrc_passive[3:], aero.T_FLU @ wr.moment_cg, rtol=1e-9, atol=1e-3), transfer


# ---- the callback registry ----------------------------------------------------------------------------------
def test_callback_install_remove_also_on_errors():
    m1, m2 = load_model("winged_cone"), load_model("winged_cone")
    assert mujoco.get_mjcb_passive() is None and cb.active_models() == 0
    seen = []

    def foreign(m, d):
        seen.append(m._address)

    mujoco.set_mjcb_passive(foreign)
    try:
        h1 = cb.WingedConeAero(m1, aero.PLATFORM)
        with pytest.raises(RuntimeError, match="boom"):
            with cb.installed(m1, h1):
                assert mujoco.get_mjcb_passive() is not foreign
                d1, d2 = mujoco.MjData(m1), mujoco.MjData(m2)
                d1.qvel[0] = d2.qvel[0] = 4590.0
                mujoco.mj_step(m1, d1)
                mujoco.mj_step(m2, d2)          # an unknown model: the previous callback runs
                assert h1.calls == 4 and seen == [m2._address] * 4
                with pytest.raises(cb.CallbackError):
                    cb.install(m1, h1)          # the same handler twice
                raise RuntimeError("boom")
        assert mujoco.get_mjcb_passive() is foreign and cb.active_models() == 0
        # an exception raised inside the callback during mj_step propagates, and the context still cleans up
        with pytest.raises(ZeroDivisionError):
            with cb.installed(m1, lambda m, d: 1 / 0):
                mujoco.mj_step(m1, mujoco.MjData(m1))
        assert mujoco.get_mjcb_passive() is foreign and cb.active_models() == 0
        # two models (and two handlers on one model) coexist
        ha, hb, hc = (cb.WingedConeAero(m, aero.PLATFORM) for m in (m1, m2, m1))
        da, db = _data_at(m1), _data_at(m2)
        with cb.installed(m1, ha), cb.installed(m2, hb), cb.installed(m1, hc):
            assert cb.active_models() == 2
            mujoco.mj_step(m1, da)
            mujoco.mj_step(m2, db)
        assert (ha.calls, hb.calls, hc.calls) == (4, 4, 4) and cb.active_models() == 0
    finally:
        mujoco.set_mjcb_passive(None)
    assert mujoco.get_mjcb_passive() is None


def test_runner_removes_the_callback_after_a_run_and_after_an_error():
    from mjatt.runner import simulate
    from mjatt.scenario import load_scenario

    sc = load_scenario("hypersonic-ippdsc-small-platform", overrides=["duration=0.2"])
    res = simulate(sc, progress=False)
    assert res.status == "completed" and mujoco.get_mjcb_passive() is None and cb.active_models() == 0

    class Boom:
        telemetry = {}

        def reset(self):
            pass

        def compute(self, t, state):
            if t > 0.05:
                raise ValueError("controller failure")
            return np.zeros(3)

    with pytest.raises(ValueError, match="controller failure"):
        simulate(sc, controller=Boom(), progress=False)
    assert mujoco.get_mjcb_passive() is None and cb.active_models() == 0


# ---- NDO (eq 26 / eq 51) ---------------------------------------------------------------------------------------
def test_ndo_test_of_eq51():
    r = ndo_test(duration=12.0)
    late = r.t > 2.0
    assert np.abs(r.estimation_error[late]).max() < 0.01     # |d| up to 0.32
    assert np.abs(r.z - r.z_d)[late].max() < 1e-3
    # without the NDO compensation the same loop tracks an order of magnitude worse
    assert np.abs(r.d).max() / 10.0 > 10 * np.abs(r.z - r.z_d)[late].max()


def test_ndo_estimates_a_constant_disturbance():
    obs = NDO(60.0, 1.0, 0.8)
    obs.reset([0.0])
    z, dt = 0.0, 1e-3
    for _ in range(3000):
        z_new = z + dt * 0.3                  # ż = 0.3 (known part 0): d = 0.3
        obs.advance(dt, np.array([z]), np.array([z_new]), np.zeros(1), np.zeros(1))
        z = z_new
    assert obs.d_hat[0] == pytest.approx(0.3, abs=1e-3)


# ---- PPF transformation and Algorithm 1 -------------------------------------------------------------------------
def test_ppf_transformation_eq15_to_18():
    ppf = PrescribedPerformance(L=0.8, U=1.0, lam=0.1, l=1.1, psi1=1.0, psi2=0.8, scaling=False)
    ppf.start([0.04, -0.02, 0.0])
    t, e, e_dot = 3.0, np.array([0.3, -0.2, 0.05]), np.array([0.1, -0.05, 0.02])
    eps, Td, TcTd, x, viol = ppf.transform(t, e)
    rho, rho_dot = ppf.rho(t)
    L, U = 0.8, 1.0
    assert np.allclose(eps, 0.5 * np.log((L * U + U * e / rho) / (L * U - L * e / rho)))
    h = 1e-6
    eps_p = ppf.transform(t + h, e + h * e_dot)[0]
    eps_m = ppf.transform(t - h, e - h * e_dot)[0]
    assert np.allclose((eps_p - eps_m) / (2 * h), Td * e_dot + Td * TcTd, rtol=1e-6)  # ε̇ = T_d ė + T_c
    assert not viol.any()
    assert rho[0] == pytest.approx((1.1 * 0.04 + 1.0 - 0.8) * math.exp(-0.3) + 0.8)


def test_adaptive_scaling_expands_locks_restores():
    ppf = PrescribedPerformance(scaling=True)   # Table 3: L = U = 1, λ = 0.1, l = 1.1, ψ1 = 1, ψ2 = 0.8, T = 2, h = 6
    ppf.start([0.0, 0.0, 0.0])
    rng = np.random.default_rng(0)
    t = 10.0
    rho, _ = ppf.rho(t)
    e = np.array([rho[0] * 1.3, -rho[1] * 2.0, 0.1])
    ev = ppf.update(t, e, np.zeros(3))
    assert list(ev) == [1.0, 1.0, 0.0] and ppf.inside(t, e).all()     # no violation survives an expansion
    k_after = ppf.k.copy()
    # within the lock the coefficient is kept even with the error back to zero
    assert list(ppf.update(t + 1.0, np.zeros(3), np.zeros(3))) == [0, 0, 0] and np.all(ppf.k == k_after)
    # a further violation during the lock expands again and restarts it
    t2 = t + 1.5
    e2 = np.array([ppf.rho(t2)[0][0] * 1.2, 0.0, 0.0])
    assert ppf.update(t2, e2, np.zeros(3))[0] == 1.0 and ppf.k[0] > k_after[0]
    ev = ppf.update(t + 3.0, np.zeros(3), np.zeros(3))
    assert ev[0] == 0.0 and ev[1] == -1.0 and ppf.k[1] == 1.0          # β unlocked at t + 2: restored; α not yet
    ev = ppf.update(t2 + 2.0, np.zeros(3), np.zeros(3))
    assert ev[0] == -1.0 and ppf.k[0] == 1.0                          # α restored at t2 + T
    # property: any violation, any time, is covered by one call
    for _ in range(200):
        tt = float(rng.uniform(0, 60))
        ee = rng.normal(0, 3, 3)
        ppf.update(tt, ee, rng.normal(0, 1, 3))
        assert ppf.inside(tt, ee).all()
    # the error-rate rule (|ė| > tan ϑ) grows faster for a fast error
    p2 = PrescribedPerformance(theta=0.5)
    assert p2.factor(1.0, 5.0) > p2.factor(1.0, 0.1) == PrescribedPerformance().factor(1.0, 0.1)


def test_fixed_ppf_reports_a_violation_and_clamps():
    ppf = PrescribedPerformance(scaling=False)
    ppf.start(np.zeros(3))
    e = np.array([2.0, 0.0, 0.0])
    assert not ppf.update(5.0, e, np.zeros(3)).any()
    eps, Td, _, x, viol = ppf.transform(5.0, e)
    assert viol[0] and np.isfinite(eps).all() and Td[0] > 1e4


# ---- laws ---------------------------------------------------------------------------------------------------------
def _state(alpha=0.14, airframe=aero.PLATFORM):
    return HypersonicState(0.0, np.array([alpha, 0.01, -0.02]), np.array([0.01, 0.0, -0.01]), 4590.0, 0.0, 0.0,
                           33000.0, np.zeros(3), np.array([1.0, 0, 0, 0]), airframe)


@pytest.mark.parametrize("cls", [IPPDSC_NDO, PPDSC_NDO, DSC_NDO, PPSMC])
def test_laws_follow_the_protocol(cls):
    c = cls(sample_time=1e-3)
    for k in range(5):
        st = _state()
        st.t = k * 1e-3
        u = c.compute(st.t, st)
        assert u.shape == (3,) and np.all(np.isfinite(u)) and np.all(np.abs(u) <= aero.DELTA_MAX)
    assert set(cls.TELEMETRY) <= set(c.telemetry)
    assert cls.VEHICLE == "winged_cone"


def _law_samples(name: str, units: str, n: int = 300) -> dict[str, np.ndarray]:
    """Commands and telemetry of law ``name`` over ``n`` samples of a moving, seeded state (past the
    ramp's start and through PPF expansions), stacked per key."""
    import mjatt.controllers.hypersonic as hyp

    rng = np.random.default_rng(7)
    law = getattr(hyp, name)(sample_time=1e-3, units=units)
    out: dict[str, list] = {"u": []}
    for k in range(n):
        t = 9.9 + k * 1e-3
        st = HypersonicState(t, np.array([0.14, 0.01, -0.02]) + rng.normal(0, 0.3 if k == 150 else 0.02, 3),
                             rng.normal(0, 0.05, 3), 4590.0, 0.0, 0.0, 33000.0 + rng.normal(0, 10.0),
                             rng.normal(0, 0.05, 3), np.array([1.0, 0, 0, 0]), aero.PLATFORM)
        out["u"].append(law.compute(t, st))
        for key, v in law.telemetry.items():
            out.setdefault(key, []).append(np.array(v))
    return {k: np.array(v) for k, v in out.items()}


LAW_CASES = [(n, u) for n in ("IPPDSC_NDO", "PPDSC_NDO", "DSC_NDO", "PPSMC") for u in ("rad", "deg")]


def test_compiled_laws_equal_their_python_source(tmp_path):
    """Each law is one implementation: numba kernels (``_law_step`` and what it calls) compiled from the
    Python they are written in.  Run as that Python (``NUMBA_DISABLE_JIT=1``: what an environment without
    numba runs), every command and telemetry value is the same to the last bit as compiled, for every law
    in both units, through PPF expansions (compiling with fastmath, which lets numba contract and reorder,
    fails this test)."""
    import json
    import os
    import subprocess
    import sys

    script = tmp_path / "python_path.py"
    script.write_text("import sys, numpy as np; sys.path.insert(0, sys.argv[2]); import test_hypersonic as t\n"
                      "np.savez(sys.argv[1], **{f'{n}|{u}|{k}': v for n, u in t.LAW_CASES\n"
                      "         for k, v in t._law_samples(n, u).items()})\n")
    out = tmp_path / "python.npz"
    env = {**os.environ, "NUMBA_DISABLE_JIT": "1"}
    subprocess.run([sys.executable, str(script), str(out), str(Path(__file__).parent)], env=env, check=True,
                   timeout=600)
    with np.load(out) as py:
        events = 0
        for n, u in LAW_CASES:
            got = _law_samples(n, u)
            for k, v in got.items():
                assert np.array_equal(v, py[f"{n}|{u}|{k}"], equal_nan=True), (n, u, k, json.dumps(
                    float(np.nanmax(np.abs(v - py[f"{n}|{u}|{k}"])))))
            events += int(np.abs(got["scaling_event"]).sum())
    assert events > 0   # the expansions' path was run


def test_nominal_model_allocation():
    """g_s (eq 6) inverts; g_f has the elevons' symmetric pitch and antisymmetric roll/yaw columns."""
    gs = g_s_matrix(0.1, 0.05)
    assert np.linalg.det(gs) == pytest.approx(-1.0 / math.cos(0.05))
    _gs, ff, gf = NominalModel(5.0, "site").evaluate(0.12, 0.0, 4590.0, 33000.0, np.zeros(3))
    assert gf[0, 0] == pytest.approx(gf[0, 1]) and gf[0, 0] > 0           # pitch: δe, δa alike, nose up
    assert gf[2, 0] == pytest.approx(-gf[2, 1])                            # roll: antisymmetric
    assert abs(np.linalg.cond(gf)) < 1e3


def test_reference_command():
    r = AttitudeCommand()
    th, dth = r.attitude(0.0)
    assert np.allclose(th, [0.10, 0, 0]) and np.allclose(dth, 0)
    assert r.attitude(12.5)[0][0] == pytest.approx(0.11) and r.attitude(20.0)[0][0] == pytest.approx(0.12)
    h = 1e-6
    assert (r.attitude(12.0 + h)[0][0] - r.attitude(12.0 - h)[0][0]) / (2 * h) == pytest.approx(r.attitude(12.0)[1][0])


@pytest.mark.parametrize("command", [AttitudeCommand(), AttitudeCommand(-0.05, 0.2, 0.0, 3.0, 0.01, -0.02),
                                     AttitudeCommand(t_start=7.3, t_ramp=1e-3)])
def test_reference_table_is_attitude_at_each_time_to_the_bit(command):
    """sample() (one call per region outside the ramp) gives attitude()'s floats at every time: before,
    on and after the ramp, its two ends exactly, in any order."""
    rng = np.random.default_rng(3)
    ends = [command.t_start, command.t_start + command.t_ramp]
    times = np.concatenate([np.arange(20001) * 1e-3 * 2.0, ends, np.nextafter(ends, -1), np.nextafter(ends, 99),
                            rng.uniform(-1.0, 25.0, 500)])
    table = command.sample(times)
    want = [command.attitude(t) for t in times.tolist()]
    assert np.array_equal(table["attitude"], np.array([w[0] for w in want]))
    assert np.array_equal(table["attitude_rate"], np.array([w[1] for w in want]))
    assert command.sample(times[:0])["attitude"].shape == (0, 3)


def test_scenarios_load_and_fly():
    """Every hypersonic scenario loads; the platform one flies under the runner with the rate limit."""
    from mjatt.resources import scenario_names
    from mjatt.runner import simulate
    from mjatt.scenario import load_scenario

    names = [n for n in scenario_names() if n.startswith("hypersonic-")]
    assert len(names) >= 19
    for n in names:
        sc = load_scenario(n)
        assert sc.vehicle == "winged_cone" and sc.plant["uncertainty"] in ("none", "small", "large")
    res = simulate(load_scenario("hypersonic-ippdsc-platform", overrides=["duration=1.0"]), progress=False)
    assert res.status == "completed"
    s = res.signals
    rate = np.abs(np.diff(s["deflection"], axis=0)) / 1e-3
    assert rate.max() <= aero.RATE_LIMIT * (1 + 1e-9)
    assert np.all(np.abs(s["deflection"]) <= aero.DELTA_MAX + 1e-12)
    assert s["attitude_error"][-1, 0] < s["attitude_error"][0, 0]          # converging to the command


def test_frozen_flight_keeps_the_flight_path():
    from mjatt.runner import simulate
    from mjatt.scenario import load_scenario

    sc = load_scenario("hypersonic-ippdsc-frozen", overrides=["duration=0.5"])
    res = simulate(sc, progress=False)
    fl = res.signals["flight"]
    assert np.ptp(fl[:, 0]) < 1e-9 and np.ptp(fl[:, 1]) < 1e-12 and np.ptp(fl[:, 3]) < 1e-6
    assert np.abs(res.signals["ndo_outer"]).max() < 1e-3                   # Δ_s = 0: θ̇ = g_s ω exactly


def test_adapter_rejects_bad_configuration():
    m = load_model("winged_cone")
    a = WingedConeAdapter(m)
    for key, bad in (("flight_mode", "glide"), ("uncertainty", "huge"), ("transfer", "aft")):
        with pytest.raises(ValueError, match=key):
            a.configure({key: bad})


# ---- cross-check targets --------------------------------------------------------------------------------------------
def test_crosscheck_targets():
    from mjatt.vehicles.winged_cone.crosscheck import crosscheck_hypersonic, format_crosscheck_hypersonic

    r = crosscheck_hypersonic(duration=1.5, sensitivity=True, cases=("free", "frozen"))
    text = format_crosscheck_hypersonic(r)
    assert r["passed"], text
    assert r["cases"]["free"]["sensitivity_x_cg_plus_1pct"]["detected"], text
    for c in r["cases"].values():
        assert c["max_alpha_diff"] < 1e-8 and c["max_q_diff"] < 1e-7, text


def test_compare_hypersonic_smoke(tmp_path):
    """The comparison pipeline end to end on very short runs: files, figures, claims n/a before the window."""
    from mjatt.studies.hypersonic004.study import CONFIGS, compare_hypersonic, format_compare_hypersonic

    res = compare_hypersonic(tmp_path, record=True, progress=False, duration=0.05, crosscheck_duration=None)
    assert len(res["runs"]) == 4 * 2 * len(CONFIGS) and all(r["status"] == "completed" for r in res["runs"].values())
    for key in ("metrics_csv", "events_csv", "timeseries_csv", "claims_csv", "report"):
        assert Path(res["files"][key]).is_file()
    assert len(res["recordings"]) == len(res["runs"])
    for cl in res["claims"].values():
        assert cl["large_ppsmc_diverges"]["verdict"] == "n/a"       # the runs never reach the window
    text = (tmp_path / "report.md").read_text()
    assert "Reconstructions" in text and "Table 4" in text
    assert "report:" in format_compare_hypersonic(res)


def test_the_laws_3x3_solve_is_numpys_on_random_and_pivoting_systems():
    """The laws' written-out solve (eq 33, eq 39) against numpy's LAPACK solve: random systems, ones that
    need each row exchange, a singular one (refused, as numpy refuses it) and NaN (propagated, as numpy)."""
    from mjatt.controllers.hypersonic import _solve3

    rng = np.random.default_rng(3)
    mats = [rng.normal(size=(3, 3)) for _ in range(500)]
    mats += [np.array([[1e-9, 1, 2], [3, 1, 0], [1, 5, 1]]), np.array([[1e-9, 1, 2], [1, 2, 0], [3, 5, 1]]),
             np.array([[2.0, 1, 0], [1, 0.5, 3], [0, 4, 1]])]          # pivots from row 1, row 2, then in column 1
    for A in mats:
        b, x = rng.normal(size=3), np.empty(3)
        assert _solve3(A, b, x)
        want = np.linalg.solve(A, b)
        assert np.allclose(x, want, rtol=1e-9, atol=1e-12 * np.abs(want).max()), (A, x, want)
    x = np.empty(3)
    assert not _solve3(np.array([[1.0, 2, 3], [2, 4, 6], [1, 0, 1]]), np.ones(3), x)
    with pytest.raises(np.linalg.LinAlgError):
        np.linalg.solve(np.array([[1.0, 2, 3], [2, 4, 6], [1, 0, 1]]), np.ones(3))
    assert _solve3(np.eye(3), np.array([np.nan, 1.0, 2.0]), x) and np.isnan(x).all()
    assert np.isnan(np.linalg.solve(np.eye(3), np.array([np.nan, 1.0, 2.0]))).all()
