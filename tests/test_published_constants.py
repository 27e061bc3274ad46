"""The constants the papers print, pinned where the simulator uses them: the compiled MJCF models
(mujoco.MjModel), the MuJoCo-side aerodynamics and the independent analytic data.  Every expected value
below is copied from the paper's text (source named per test), never from the project's output."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from mjatt.models import load_model
from mjatt.runner import prepare_plant
from mjatt.scenario import load_scenario

# ---- paper 004 (winged cone), Table 1 "HV and environment parameters" -----------------------------------------
TABLE1_004 = {"m": 63_500.0, "c": 24.38, "b": 18.29, "S": 334.73, "Jx": 637_234.0, "Jy": 6_101_181.0,
              "Jz": 6_101_181.0, "x_cg": 4.467, "g0": 9.8, "R_e": 6_356_766.0, "rho0": 1.226, "H0_scale": 7315.2,
              "gamma": 0.0, "V": 4590.0, "H": 33_000.0}


def test_winged_cone_mjcf_mass_inertia_and_site_are_table1_of_paper_004():
    """Paper 004 Table 1: m = 63,500 kg; J_x = 637,234, J_y = J_z = 6,101,181 kg m²; x_cg = 4.467 m (the
    force's point of application, site aero_centre, ahead of the CoM)."""
    m = load_model("winged_cone")
    b = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "winged_cone")
    assert m.body_mass[b] == TABLE1_004["m"] and m.body_subtreemass[b] == TABLE1_004["m"]
    np.testing.assert_array_equal(m.body_inertia[b], [TABLE1_004["Jx"], TABLE1_004["Jy"], TABLE1_004["Jz"]])
    np.testing.assert_array_equal(m.body_iquat[b], [1.0, 0.0, 0.0, 0.0])   # principal axes = body axes
    np.testing.assert_array_equal(m.body_ipos[b], [0.0, 0.0, 0.0])
    site = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "aero_centre")
    np.testing.assert_array_equal(m.site_pos[site], [TABLE1_004["x_cg"], 0.0, 0.0])


@pytest.mark.parametrize("module", ["aero", "aero_data"])
def test_winged_cone_constants_of_both_aerodynamic_paths_are_table1_of_paper_004(module):
    """Paper 004 Table 1, in the MuJoCo side's aero.py and in the analytic model's own aero_data.py."""
    import importlib

    mod = importlib.import_module(f"mjatt.vehicles.winged_cone.{module}")
    names = {"aero": {"m": "MASS", "c": "CHORD", "b": "SPAN", "S": "AREA", "Jx": "JX", "Jy": "JY", "Jz": "JZ",
                      "x_cg": "X_CG", "g0": "G0", "R_e": "R_EARTH", "rho0": "RHO0", "H0_scale": "SCALE_HEIGHT",
                      "gamma": "GAMMA0", "V": "V0", "H": "H0"},
             "aero_data": {"m": "MASS", "c": "C_REF", "b": "B_REF", "S": "S_REF", "Jx": "JX", "Jy": "JY", "Jz": "JZ",
                           "x_cg": "X_CG", "g0": "G0", "R_e": "R_E", "rho0": "RHO0", "H0_scale": "H_SCALE",
                           "V": "V_TRIM", "H": "H_TRIM"}}[module]
    for key, attr in names.items():
        assert getattr(mod, attr) == TABLE1_004[key], (module, attr)


def test_winged_cone_scenario_starts_at_the_table1_flight_condition():
    """Paper 004 Table 1: γ = 0 rad, V = 4,590 m/s, H = 33 km; section 4: θ(0) = (0.14, 0, 0) rad."""
    sc = load_scenario("hypersonic-ippdsc-platform")
    assert sc.initial["speed"] == TABLE1_004["V"] and sc.initial["altitude"] == TABLE1_004["H"]
    assert sc.initial["gamma"] == TABLE1_004["gamma"]
    np.testing.assert_array_equal(sc.initial["attitude"], [0.14, 0.0, 0.0])


# ---- paper 000 (satellite), Table 1 "Parameters of the Satellite" ---------------------------------------------
def test_satellite_J_spin_inertia_lag_and_limit_are_table1_of_paper_000():
    """Paper 000 Table 1: J = diag[50, 75, 100] kg m²; reaction wheel inertia 0.7259e-4 I kg m²; maximum
    wheel torque 1 N m; wheel time constant 100 ms — read from the compiled satellite MJCF."""
    model, adapter = prepare_plant(load_scenario("satellite-pd"))
    np.testing.assert_allclose(adapter.inertia(), np.diag([50.0, 75.0, 100.0]), rtol=0, atol=1e-12)
    np.testing.assert_array_equal(adapter.spin_inertia, [0.7259e-4] * 3)
    np.testing.assert_array_equal(adapter.wheel_tau, [0.1] * 3)
    np.testing.assert_array_equal(adapter.torque_limit, [[-1.0, 1.0]] * 3)


def test_satellite_total_inertia_is_J_plus_the_wheels_spin_inertia():
    """The model's total inertia about the bus axes is J + I_s per axis (paper 000: J is the satellite's,
    the wheels spin on top of it): mj_fullM at rest, the free joint's rotational block."""
    m = load_model("satellite")
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    M = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, M)
    # the wheel joints measure the wheels relative to the bus: with them at rest (locked), the kinetic energy
    # is ½ ωᵀ M[rot, rot] ω, so that block is the whole spacecraft's inertia
    rot = slice(3, 6)
    np.testing.assert_allclose(M[rot, rot], np.diag([50.0, 75.0, 100.0]) + 0.7259e-4 * np.eye(3), rtol=0, atol=1e-10)


# ---- paper 001 (Crazyflie 2.0), Table II "The physical parameters of Crazyflie 2.0" -----------------------------
def test_crazyflie_mass_inertia_arm_kappa_rotor_lag_are_table2_of_paper_001():
    """Paper 001 Table II: m = 0.028 kg; I_x, I_y, I_z = 16.571710, 16.655602, 29.261652 (×1e-6 kg m²);
    l = 0.065 m (eq 4's moment arm is l/√2); κ = 0.006; T_rot = 0.05 s — read from the compiled MJCF."""
    from mjatt.vehicles.crazyflie.crosscheck import model_params

    sc = load_scenario("crazyflie-pd-square")
    model, adapter = prepare_plant(sc)
    p = model_params(model, adapter)
    assert p["mass"] == 0.028
    np.testing.assert_array_equal(np.diag(p["inertia"]), [16.571710e-6, 16.655602e-6, 29.261652e-6])
    np.testing.assert_array_equal(p["inertia"] - np.diag(np.diag(p["inertia"])), np.zeros((3, 3)))
    assert p["arm"] == pytest.approx(0.065 / math.sqrt(2), rel=1e-3)   # the MJCF's 0.046 m: l/√2 to 3 digits
    assert p["kappa"] == 0.006
    np.testing.assert_array_equal(p["t_rot"], [0.05] * 4)
