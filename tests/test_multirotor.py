"""Multirotors that are not paper 001's Crazyflie, flown from their MJCF alone (tests/models/: ours).

Expected values come from hand geometry (rotor positions, the CoM of the stated masses) and from MuJoCo's
own transmission (qfrc_actuator for a unit control), never from this project's output."""

from __future__ import annotations

import math
import re
import subprocess
import sys
from pathlib import Path

import mujoco
import numpy as np
import pytest

from mjatt.errors import ModelError, ScenarioError
from mjatt.multirotor import hover_controls
from mjatt.runner import prepare_plant, simulate
from mjatt.scenario import load_scenario
from mjatt.vehicles.crazyflie.adapter import CrazyflieAdapter

MODELS = Path(__file__).resolve().parent / "models"
#: each test model and a control rate its timestep allows
RATES = {"asym_quad": 100.0, "wrench_quad": 500.0, "hexarotor": 1000.0}
ROOT = Path(__file__).resolve().parent.parent


def model_file(name: str) -> str:
    return str(MODELS / f"{name}.xml")


def flown(base: str, name: str, *extra, law: str | None = None):
    """``mjatt run BASE --set model=... --set control_rate=...`` without any [controller] override."""
    sc = load_scenario(base, overrides=[f"model={model_file(name)!r}", f"control_rate={RATES[name]!r}", *extra],
                       controller=law)
    return sc, simulate(sc)


@pytest.mark.parametrize("name", sorted(RATES))
def test_allocation_is_the_wrench_mujoco_applies_for_each_unit_control(name):
    """B[:, j] = [F_z, moment about the CoM] of qfrc_actuator for ctrl = e_j (the free joint's rotational
    dofs carry the moment about the body origin in body axes: τ_CoM = τ_origin − c × F)."""
    m = mujoco.MjModel.from_xml_path(model_file(name))
    a = CrazyflieAdapter(m)
    m.actuator_ctrllimited[:] = 0
    d = mujoco.MjData(m)
    for j, act in enumerate(a.rotor_act):
        d.ctrl[:] = 0.0
        d.ctrl[act] = 1.0
        d.act[:] = 0.0
        if a.rotor.lag[j] >= 0:  # a lagged actuator's force is its activation
            d.act[a.rotor.lag[j]] = 1.0
        mujoco.mj_forward(m, d)
        F, tau = d.qfrc_actuator[0:3], d.qfrc_actuator[3:6]  # identity attitude: world = body axes
        np.testing.assert_allclose(F[:2], 0.0, atol=1e-12)
        np.testing.assert_allclose(a.mixer[:, j], [F[2], *(tau - np.cross(a.com, F))], rtol=1e-12, atol=1e-12)


def test_hand_geometry_of_the_test_models():
    """asym_quad: CoM of 0.8 kg at (0.02, 0, 0.04) and four 0.125 kg rotors at mean (0, 0, 0.065); hexarotor:
    rotor k at 60 k degrees on a 0.25 m circle (its sites are given in a frame turned by 30 degrees)."""
    a = CrazyflieAdapter(mujoco.MjModel.from_xml_path(model_file("asym_quad")))
    np.testing.assert_allclose(a.com, [0.8 * 0.02 / 1.3, 0.0, (0.8 * 0.04 + 0.5 * 0.065) / 1.3], atol=1e-15)
    assert abs(a.law_model.inertia[0, 1]) > 0 and abs(a.law_model.inertia[0, 2]) > 0  # products reach the law
    h = CrazyflieAdapter(mujoco.MjModel.from_xml_path(model_file("hexarotor")))
    ang = np.radians(60.0 * np.arange(6))
    want = np.array([np.ones(6), 0.25 * np.sin(ang), -0.25 * np.cos(ang), 0.015 * np.array([-1, 1] * 3)])
    np.testing.assert_allclose(h.mixer, want, atol=1e-7)
    np.testing.assert_allclose(hover_controls(h.law_model), np.full(6, 1.2 * 9.81 / 6.0), rtol=1e-12)


def _variant(tmp_path, name: str, edit) -> str:
    path = tmp_path / f"{name}-variant.xml"
    path.write_text(edit(Path(model_file(name)).read_text()))
    return str(path)


def test_yaw_coupled_to_roll_is_refused_in_one_line(tmp_path):
    """Yaw gear signs (−, +, +, −) on rotors at y = (−, +, +, −): the yaw row is κ/0.18 × the roll row."""
    bad = _variant(tmp_path, "asym_quad", lambda s: s.replace(
        'name="thrust3" site="thrust3" gear="0 0 1 0 0 -.0201"', 'name="thrust3" site="thrust3" gear="0 0 1 0 0 .0201"')
        .replace('name="thrust4" site="thrust4" gear="0 0 1 0 0 .0201"', 'name="thrust4" site="thrust4" gear="0 0 1 0 0 -.0201"'))
    with pytest.raises(ModelError, match=r"yaw is coupled to roll.*rank 3 < 4"):
        prepare_plant(load_scenario("crazyflie-pd-square", overrides=[f"model={bad!r}"]))
    p = subprocess.run([sys.executable, "-m", "mjatt.cli", "run", "crazyflie-pd-square", "--set", f"model={bad}",
                        "--set", "control_rate=100", "--out", str(tmp_path / "x.rrd")], capture_output=True, text=True,
                       timeout=300, cwd=ROOT)
    assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1 and "yaw is coupled to roll" in p.stderr


@pytest.mark.parametrize("law", ["quad_pd", "quad_lqr"])
@pytest.mark.parametrize("name", sorted(RATES))
def test_models_fly_the_square_with_no_controller_overrides(name, law):
    """Two legs of the 1 m square: the tracking error stays at the paper vehicle's few centimetres."""
    sc, r = flown("crazyflie-pd-square", name, "duration=16.0", law=law)
    assert r.status == "completed", r.message
    assert r.metrics["rms_pos_error"] < 0.05 and r.metrics["max_pos_error"] < 0.1, r.metrics
    notes = " ".join(r.extra["notes"])
    assert "from the model" in notes
    if law == "quad_lqr":
        assert "gain designed from the model (Riccati" in notes


@pytest.mark.parametrize("law", ["quad_pd", "quad_lqr"])
@pytest.mark.parametrize("name", sorted(RATES))
def test_hover_thrust_is_the_weight_and_levels_the_moments(name, law):
    """From the hover scenario's 0.17 m offset, after 5 s the applied controls give B u = [m g, 0, 0, 0]
    (drag vanishes at rest)."""
    sc, r = flown("crazyflie-pd-hover", name, "duration=5.0", law=law)
    assert r.status == "completed", r.message
    m, a = prepare_plant(sc)
    w = a.mixer @ r.signals["thrust_applied"][-1]
    np.testing.assert_allclose(w[0], a.mass * a.gravity, rtol=1e-3)
    np.testing.assert_allclose(w[1:], 0.0, atol=1e-3 * a.mass * a.gravity * 0.1)


def test_explicit_controller_values_still_win():
    sc = load_scenario("crazyflie-pd-square", overrides=[f"model={model_file('asym_quad')!r}", "control_rate=100.0",
                                                        "controller.mass=1.0", "controller.torque_max=0.5"])
    _m, a = prepare_plant(sc)
    law = sc.make_controller(a.law_model)
    assert law.mass == 1.0 and law.torque_max == 0.5 and law.gravity == a.gravity


def test_published_gain_only_on_the_papers_vehicle():
    sc = load_scenario("crazyflie-lqr-square", overrides=[f"model={model_file('hexarotor')!r}",
                                                          "controller.gain='published'"])
    _m, a = prepare_plant(sc)
    with pytest.raises(Exception, match="paper 001's K"):
        sc.make_controller(a.law_model)
    _m, a = prepare_plant(load_scenario("crazyflie-lqr-square"))
    assert a.law_model.published is not None  # the shipped model is the paper's vehicle


def test_a_model_that_cannot_hover_under_enforced_limits_is_refused(tmp_path):
    """4 × 2 N < 1.3 kg × 9.81: refused before the run with both numbers; without saturation a warning."""
    weak = _variant(tmp_path, "asym_quad", lambda s: s.replace('<motor ctrlrange="0 13"/>', '<motor ctrlrange="0 2"/>'))
    with pytest.raises(ModelError, match=r"m g = 12\.753 N of thrust, outside the 0 to 8 N"):
        prepare_plant(load_scenario("crazyflie-pd-hover", overrides=[f"model={weak!r}"]))
    _m, a = prepare_plant(load_scenario("crazyflie-pd-hover", overrides=[f"model={weak!r}", "saturation=false"]))
    assert any(n.startswith("warning: hover needs m g = 12.753 N") for n in a.notes)


def test_a_control_rate_the_timestep_cannot_run_says_which_can():
    with pytest.raises(ScenarioError, match=r"rates that can: 100 Hz divided by a whole number \(100, 50, 25"):
        simulate(load_scenario("crazyflie-pd-hover", overrides=[f"model={model_file('asym_quad')!r}"]))


FALL = ["controller.name='quad_open_loop'", "controller.bias=0.0", "controller.amplitude=0.0", "duration=5.0"]


def test_a_falling_multirotor_ends_diverged_in_run(tmp_path):
    """No thrust command from hover at the reference: the lagged thrust decays as e^(−t/τ), so the drop is
    ½ g t² − g τ t + g τ² (1 − e^(−t/τ)) and reaches the 10 m envelope at t ≈ τ + √(20 m / g − τ²) = 1.477 s."""
    r = simulate(load_scenario("crazyflie-pd-square", overrides=FALL))
    assert r.status == "diverged" and "max_position_error" in r.message
    tau, g = 0.05, 9.81
    assert abs(r.times[-1] - (tau + math.sqrt(2 * 10.0 / g - tau ** 2))) < 0.003
    p = subprocess.run([sys.executable, "-m", "mjatt.cli", "run", "crazyflie-pd-square", *(a for o in FALL for a in ("--set", o)),
                        "--out", str(tmp_path / "fall.rrd")], capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert p.returncode == 1 and "diverged" in p.stderr


def test_a_falling_multirotor_counts_as_diverged_in_a_sweep(tmp_path):
    from mjatt import sweep as sw

    spec = sw.sweep_from_dict({"base": "crazyflie-pd-hover", "cases": 2, "seed": 0, "overrides": FALL,
                               "success": "rms_pos_error < 100",
                               "dispersions": {"controller.bias": {"low": 0.0, "high": 0.01}}}, source="t.toml")
    summary = sw.run_sweep(spec, tmp_path, backend="serial")
    assert summary["status_counts"]["diverged"] == 2 and summary["status_counts"]["completed"] == 0, summary


@pytest.mark.parametrize("bound", [("max_tilt", "0.01"), ("floor", "1.5")])
def test_the_envelope_is_the_scenarios_limits(bound):
    key, value = bound
    r = simulate(load_scenario("crazyflie-pd-step", overrides=[f"limits.{key}={value}", "duration=3.0"]))
    assert r.status == "diverged" and f"limits.{key}" in r.message


def test_disturbances_without_disturbance_actuators_go_through_xfrc_applied():
    """The shipped model without its disturbance_x/y/z: the noise scenario still feels the noise, and the two
    paths differ only by the body's turn within a control period (measured: 4e-4 m of a 1.5 m excursion)."""
    from mjatt.resources import models_dir

    xml = (models_dir() / "crazyflie.xml").read_text()
    xml = re.sub(r'\s*<general name="disturbance_[xyz]"[^>]*/>', "", xml).replace(
        'ctrl="0.06867 0.06867 0.06867 0.06867  0 0 0"', 'ctrl="0.06867 0.06867 0.06867 0.06867"')
    bare = mujoco.MjModel.from_xml_string(xml)
    sc = load_scenario("crazyflie-lqr-square-noise", overrides=["duration=10.0"])
    a, b = simulate(sc), simulate(sc, model=bare)
    quiet = simulate(load_scenario("crazyflie-lqr-square", overrides=["duration=10.0"]), model=bare)
    felt = np.abs(b.signals["pos"] - quiet.signals["pos"]).max()
    assert felt > 1e-3
    assert np.abs(a.signals["pos"] - b.signals["pos"]).max() < 0.05 * felt


def test_an_explicit_name_map_picks_and_orders_the_actuators_with_did_you_mean():
    """[parts] names the body and the commanded actuators (in that order); a misspelling is refused."""
    over = [f"model={model_file('hexarotor')!r}", "parts.body='hexa'", "parts.actuators=['r6','r1','r2','r3','r4','r5']"]
    _m, a = prepare_plant(load_scenario("crazyflie-pd-hover", overrides=over))
    assert a.rotor.names == ("r6", "r1", "r2", "r3", "r4", "r5")
    np.testing.assert_allclose(a.mixer[1:3, 0], [-0.25 * math.sin(math.radians(60)), -0.25 * math.cos(math.radians(60))],
                               atol=1e-7)  # r6 sits at 300 degrees: roll arm y, pitch arm −x
    with pytest.raises(ModelError, match=r"actuator 'thrustt4' \(parts.actuators\) .*did you mean 'thrust4'"):
        prepare_plant(load_scenario("crazyflie-pd-hover", overrides=[
            f"model={model_file('asym_quad')!r}", "parts.actuators=['thrust1','thrust2','thrust3','thrustt4']"]))
    with pytest.raises(ScenarioError, match=r"unknown key parts.actuator \(did you mean 'actuators'\?\)"):
        load_scenario("crazyflie-pd-hover", overrides=[*over[:2], "parts.actuator=['r1']"])


def test_an_actuator_nothing_commands_gets_a_warning_naming_it(tmp_path):
    """A gimbal motor on a hinged child body: not on the vehicle's rigid body, so no law commands it."""
    def gimbal(s):
        s = s.replace('<body name="rotors">', '<body name="camera" pos="0.1 0 0"><joint name="pan" type="hinge"/>'
                      '<geom type="sphere" size=".02" mass=".01"/></body>\n      <body name="rotors">')
        return s.replace("</actuator>", '  <motor name="pan_motor" joint="pan" ctrlrange="-1 1"/>\n  </actuator>')
    _m, a = prepare_plant(load_scenario("crazyflie-pd-hover", overrides=[f"model={_variant(tmp_path, 'asym_quad', gimbal)!r}"]))
    assert any("'pan_motor'" in n and "nothing this vehicle commands" in n for n in a.notes), a.notes


@pytest.mark.parametrize("name", ["asym_quad", "wrench_quad"])
def test_crosscheck_runs_on_a_model_that_is_not_the_papers(name):
    """`mjatt crosscheck crazyflie --set model=...`: the same cases, judged by 10 × the model's own
    integration error (MuJoCo against MuJoCo at a tenth of the timestep under RK4); air switched off."""
    from mjatt.vehicles.crazyflie.crosscheck import MODEL_TARGET_RULE, crosscheck_crazyflie

    r = crosscheck_crazyflie(closed_loop_duration=2.0, overrides=[f"model={model_file(name)!r}"])
    assert r["passed"], {k: c["failures"] for k, c in r["cases"].items()}
    assert r["target_rule"] == MODEL_TARGET_RULE
    assert any("switched off" in n for n in r["notes"]) == (name == "asym_quad")  # only asym_quad has air
