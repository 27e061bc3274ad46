"""Spacecraft models nobody on the paper wrote (tests/models/*.xml, ours): the structure and the wheel axes
are read from the compiled model in the bus frame, the allocation is the minimum-norm one, saturation keeps
the torque's direction, a rank-deficient wheel set is refused, and the thesis laws fly them.

Every expected value is hand-derived from the geometry the model files state in their headers.
"""

from __future__ import annotations

import math
import subprocess
import warnings
from pathlib import Path

import mujoco
import numpy as np
import pytest

from mjatt.runner import prepare_plant, simulate
from mjatt.scenario import load_scenario
from mjatt.vehicles.satellite.adapter import SatelliteAdapter, SpacecraftWarning

MODELS = Path(__file__).resolve().parent / "models"
S3 = 1.0 / math.sqrt(3.0)
I_S, I_T = 0.7259e-4, 3.6295e-5  # the thesis's wheel disc (every model here uses it)


def _transverse(axes) -> np.ndarray:
    """Σ I_t (I − a aᵀ): what the wheels' discs add to J about their common centre."""
    return sum(I_T * (np.eye(3) - np.outer(a, a)) for a in np.asarray(axes).T)


#: every spacecraft model in tests/models → its wheels (names, bus-frame axes as columns, by hand) and J
#: (kg m², from the header's bus inertia plus the wheels' transverse share); rank-deficient sets: REFUSED
PYRAMID_AXES = S3 * np.array([[1, -1, -1, 1], [1, 1, -1, -1], [1, 1, 1, 1]], float)
FOURTH_AXES = np.column_stack([np.eye(3), [S3, S3, S3]])
SPACECRAFT = {
    "pyramid.xml": (["rw1", "rw2", "rw3", "rw4"], PYRAMID_AXES,
                    np.diag([60.0, 60.0, 90.0])),
    "rotated_wheels.xml": (["wheel_x", "wheel_y", "wheel_z"], np.array([[0, 1, 0], [1, 0, 0], [0, 0, -1]], float),
                           np.diag([50.0, 75.0, 100.0])),
    "fourth_wheel.xml": (["wheel_x", "wheel_y", "wheel_z", "wheel_s"], FOURTH_AXES,
                         np.diag([50.0, 75.0, 100.0]) + _transverse(FOURTH_AXES[:, 3:])),
}
REFUSED = {"coplanar_wheels.xml": ["a (1, 0, 0)", "b (0, 1, 0)", "c (0.7071, 0.7071,"]}
THESIS_SLEWS = ["satellite-pd", "satellite-pd-beta", "satellite-pd-smc", "satellite-pd-smc-rl",
                "satellite-pd-beta-smc", "satellite-pd-beta-smc-rl"]


def _adapter(file: str, **parts) -> SatelliteAdapter:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SpacecraftWarning)
        return SatelliteAdapter(mujoco.MjModel.from_xml_path(str(MODELS / file)), parts=parts or None)


def test_every_test_model_is_registered():
    """A model added to tests/models is tested: a spacecraft by the tables above (structure, axes, J) or
    refused, a multirotor by tests/test_multirotor.py (its RATES table)."""
    from test_multirotor import RATES

    multirotors = {f"{name}.xml" for name in RATES}
    assert not multirotors & set({**SPACECRAFT, **REFUSED})
    assert sorted(p.name for p in MODELS.glob("*.xml")) == sorted(set(SPACECRAFT) | set(REFUSED) | multirotors)


@pytest.mark.parametrize("file", sorted(SPACECRAFT))
def test_structure_axes_spin_inertia_and_J_are_read_in_the_bus_frame(file):
    names, axes, J = SPACECRAFT[file]
    a = _adapter(file)
    assert a.wheel_names == names
    np.testing.assert_allclose(a.axes, axes, rtol=0, atol=1e-12)
    np.testing.assert_allclose(a.spin_inertia, I_S, rtol=1e-12)
    np.testing.assert_allclose(a.inertia(), J, rtol=0, atol=1e-11)


@pytest.mark.parametrize("file", sorted(SPACECRAFT))
def test_allocation_is_the_closed_form_minimum_norm_inverse(file):
    """u = −Bᵀ (B Bᵀ)⁻¹ T (every wheel here has unit gear and gain, so B = A); B u = −T."""
    _names, axes, _J = SPACECRAFT[file]
    alloc = _adapter(file).allocation
    closed = axes.T @ np.linalg.inv(axes @ axes.T)
    np.testing.assert_allclose(alloc.pinv, closed, rtol=0, atol=1e-12)
    T = np.array([0.3, -0.7, 0.2])
    u = alloc.command(T)
    np.testing.assert_allclose(axes @ u, -T, atol=1e-14)


def test_pyramid_allocation_is_three_quarters_of_the_transpose():
    """The standard pyramid (a_i = (±1, ±1, 1)/√3): A Aᵀ = (4/3) I, so A⁺ = (3/4) Aᵀ."""
    np.testing.assert_allclose(_adapter("pyramid.xml").allocation.pinv, 0.75 * PYRAMID_AXES.T, rtol=0, atol=1e-15)


def test_the_thesis_triad_keeps_T_w_equal_minus_T():
    """The shipped model's allocation is the identity: commands are −T bit for bit (the pins rely on it)."""
    model, a = prepare_plant(load_scenario("satellite-pd"))
    assert a.triad and a.allocation.identity
    T = np.array([0.123456789, -1e-7, 3.3])
    np.testing.assert_array_equal(a.allocation.command(T), -T)


@pytest.mark.parametrize("file", ["pyramid.xml", "fourth_wheel.xml"])
def test_saturation_keeps_the_torque_direction_and_every_wheel_limit(file):
    a = _adapter(file)
    lo, hi = a.torque_limit[:, 0], a.torque_limit[:, 1]
    for T in (np.array([5.0, -2.0, 1.0]), np.array([-0.1, 0.2, 9.0]), np.array([0.01, 0.02, -0.03])):
        limited = a.limit(T)
        u = a.allocation.command(limited)
        assert np.all(u <= hi + 1e-12) and np.all(u >= lo - 1e-12)
        np.testing.assert_allclose(np.cross(limited, T), 0.0, atol=1e-12)  # parallel
        assert limited @ T > 0
        if np.all(np.abs(a.allocation.command(T)) <= 1.0):
            np.testing.assert_array_equal(limited, T)  # inside the limits: untouched
        else:
            assert np.max(np.abs(u)) == pytest.approx(1.0, abs=1e-12)  # the nearest wheel sits on its limit


def test_saturated_pyramid_run_keeps_every_command_direction():
    sc = load_scenario("satellite-pd", overrides=[f"model={MODELS / 'pyramid.xml'}", "saturation=true", "duration=20"])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SpacecraftWarning)
        r = simulate(sc, progress=False)
    demand, cmd = r.signals["torque_demand"], r.signals["torque_cmd"]
    assert np.any(np.abs(demand - cmd) > 1e-3)  # the limit was reached
    np.testing.assert_allclose(np.cross(cmd, demand), 0.0, atol=1e-9)
    wheels = -0.75 * cmd @ PYRAMID_AXES  # u = −A⁺ T
    assert np.abs(wheels).max() <= 1.0 + 1e-12


@pytest.mark.parametrize("file", sorted(REFUSED))
def test_rank_deficient_wheels_are_refused_in_one_line(mjatt_cmd, tmp_path, file):
    p = subprocess.run(mjatt_cmd + ["run", "satellite-pd", "--set", f"model={MODELS / file}", "--set", "duration=1",
                                    "--out", str(tmp_path / "x.rrd")], capture_output=True, text=True, timeout=300)
    assert p.returncode == 2, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in p.stderr, p.stderr
    assert "span only 2 of the 3 bus axes" in lines[0]
    for wheel in REFUSED[file]:
        assert wheel in lines[0], lines[0]


def _fly(name, model, *overrides):
    sc = load_scenario(name, overrides=[f"model={model}", *overrides])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SpacecraftWarning)
        return simulate(sc, progress=False)


@pytest.mark.slow
@pytest.mark.parametrize("saturation", [False, True], ids=["free", "saturated"])
@pytest.mark.parametrize("name", THESIS_SLEWS)
def test_pyramid_flies_every_thesis_slew(name, saturation):
    """From thesis Table 1's state (error angle 2π/3), 200 s.  The PD and sliding-mode laws end within 1e-3 rad;
    the fractional PD^β's tail decays slowly (on the shipped model too: 0.085 rad at 200 s), so for it the error
    must still be falling (below 0.7 × its value at 100 s) and under 0.1 rad."""
    r = _fly(name, MODELS / "pyramid.xml", f"saturation={str(saturation).lower()}")
    assert r.status == "completed", r.message
    e = r.signals["error_angle"]
    if name == "satellite-pd-beta":
        assert e[-1] < 0.1 and e[-1] < 0.7 * e[len(e) // 2], (e[len(e) // 2], e[-1])
    else:
        assert e[-1] < 1e-3, e[-1]


@pytest.mark.parametrize("name, rel", [("satellite-pd", 1e-9), ("satellite-pd-smc-saturation", 1e-7),
                                       ("satellite-pd-beta-smc-disturbance", 1e-7)])
def test_rotated_wheel_bodies_fly_the_shipped_numbers(name, rel):
    """The same three wheels on the same bus axes, only their bodies turned: the same physics.  Not bit for
    bit: the turned frames leave ~1e-16 in the axes MuJoCo integrates, which the PD law carries as such
    (measured 1e-12 relative in the metrics) and the sliding-mode laws' sgn switching amplifies (measured
    6e-9 relative); a wheel read on the wrong axis diverges."""
    shipped = _fly(name, "satellite", "duration=60")
    rotated = _fly(name, MODELS / "rotated_wheels.xml", "duration=60")
    assert shipped.status == rotated.status == "completed"
    for k, v in shipped.metrics.items():
        assert rotated.metrics[k] == pytest.approx(v, rel=rel, abs=1e-12), k
    np.testing.assert_allclose(rotated.signals["quat"], shipped.signals["quat"], rtol=0, atol=100 * rel)


def test_a_wheel_left_out_of_the_allocation_warns_by_name():
    with pytest.warns(SpacecraftWarning, match=r"nothing commands actuator\(s\) 'wheel_s'"):
        a = SatelliteAdapter(mujoco.MjModel.from_xml_path(str(MODELS / "fourth_wheel.xml")),
                             parts={"wheels": ["wheel_x", "wheel_y", "wheel_z"]})
    assert a.wheel_names == ["wheel_x", "wheel_y", "wheel_z"] and a.triad


def test_a_wheel_name_that_is_not_a_wheel_suggests_one():
    from mjatt.errors import ModelError

    with pytest.raises(ModelError, match=r"'wheel_q' is not a wheel actuator \(did you mean 'wheel_."):
        _adapter("fourth_wheel.xml", wheels=["wheel_x", "wheel_q"])


def test_plain_motor_wheel_applies_its_command_at_once():
    """wheel_s is a <motor> (no lag): the bus feels −a_s u at once."""
    a = _adapter("fourth_wheel.xml")
    assert list(a.lagged) == [True, True, True, False]
    d = mujoco.MjData(a.model)
    a.set_state(d, [1, 0, 0, 0], np.zeros(3))
    d.ctrl[a.wheel_act[3]] = 0.4
    np.testing.assert_allclose(a.applied_torque(d), -0.4 * np.array([S3, S3, S3]), atol=1e-15)


@pytest.mark.parametrize("edit, needle", [
    (('<option timestep="0.001"', '<option density="1.2" timestep="0.001"'), "MuJoCo applies drag the laws do not model"),
    (("<mujoco", "<mujoco"), None),  # the model as written: nothing to warn about
    (('<inertial pos="0 0 0" mass="150"', '<inertial pos="0.2 0 0" mass="150"'), "the state is reported at the bus origin"),
])
def test_unmodelled_physics_warns_in_one_line(edit, needle):
    text = (MODELS / "pyramid.xml").read_text(encoding="utf-8").replace(*edit)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        SatelliteAdapter(mujoco.MjModel.from_xml_string(text))
    msgs = [str(w.message) for w in caught if issubclass(w.category, SpacecraftWarning)]
    if needle is None:
        assert msgs == []
    else:
        assert len(msgs) == 1 and needle in msgs[0] and "\n" not in msgs[0], msgs


def test_com_warning_names_the_offset():
    """Bus CoM 0.2 m out in x: the system CoM is 0.2 × 150 / (150 + 4 × 0.058) m from the origin."""
    text = (MODELS / "pyramid.xml").read_text(encoding="utf-8").replace('<inertial pos="0 0 0" mass="150"',
                                                                         '<inertial pos="0.2 0 0" mass="150"')
    a = _adapter_from_text(text)
    np.testing.assert_allclose(a.centre_of_mass(), [0.2 * 150 / 150.232, 0, 0], rtol=1e-12)


def _adapter_from_text(text):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SpacecraftWarning)
        return SatelliteAdapter(mujoco.MjModel.from_xml_string(text))


def test_laws_take_J_from_the_model_unless_the_scenario_sets_it():
    assert load_scenario("satellite-pd-smc").controller["inertia"] == [50.0, 75.0, 100.0]  # thesis Table 1
    pyr = load_scenario("satellite-pd-smc", overrides=[f"model={MODELS / 'pyramid.xml'}"])
    np.testing.assert_allclose(pyr.controller["inertia"], [60.0, 60.0, 90.0], rtol=1e-12)
    own = load_scenario("satellite-pd-smc", overrides=[f"model={MODELS / 'pyramid.xml'}", "controller.inertia=[1, 2, 3]"])
    assert own.controller["inertia"] == [1.0, 2.0, 3.0]


def test_disturbances_without_actuators_match_the_actuator_path():
    """satellite-pd-disturbance on the shipped model, the torque through the three site actuators or as the
    free joint's generalised force ([plant] disturbance_actuators = []): the same body-frame torque at every
    RK4 stage; measured max |Δω| = 2.5e-14 rad/s over the whole 200 s run (|Δq| 8e-15), asserted to 1e-12
    rad/s over the first 80 s (the noise acts from 60 s)."""
    via_actuators = _fly("satellite-pd-disturbance", "satellite", "duration=80")
    via_force = _fly("satellite-pd-disturbance", "satellite", "duration=80", "plant.disturbance_actuators=[]")
    assert np.abs(via_actuators.signals["disturbance"]).max() > 0
    np.testing.assert_allclose(via_force.signals["omega"], via_actuators.signals["omega"], rtol=0, atol=1e-12)


@pytest.mark.slow
@pytest.mark.parametrize("file", ["pyramid.xml"])  # fourth_wheel.xml passes too (34 s more: measured by hand)
def test_crosscheck_passes_with_the_shipped_targets(mjatt_cmd, file):
    """``mjatt crosscheck satellite --set model=...``: eq 11 with the axis matrix against MuJoCo, judged by the
    shipped model's targets (measured on the pyramid: Δω 1.5e-15 / 1.1e-11 rad/s, per-wheel Δh 6.8e-9 N m s)."""
    import json

    p = subprocess.run(mjatt_cmd + ["crosscheck", "satellite", "--set", f"model={MODELS / file}", "--json"],
                       capture_output=True, text=True, timeout=900)
    assert p.returncode == 0, p.stdout + p.stderr
    result = json.loads(p.stdout)
    assert result["passed"] and result["model"] == str(MODELS / file)
    wheels = len(SPACECRAFT[file][0])
    assert all(c["wheels"] == wheels and c["passed"] for c in result["cases"].values())


def _doc_block(marker: str) -> str:
    import re

    doc = (Path(__file__).resolve().parent.parent / "docs" / "models.md").read_text(encoding="utf-8")
    m = re.search(rf"<!-- example: {re.escape(marker)} -->\s*```[\w-]*\n(.*?)```", doc, re.S)
    assert m, marker
    return m.group(1)


def test_the_docs_pyramid_is_the_tested_pyramid():
    """docs/models.md's four-wheel pyramid reads as tests/models/pyramid.xml does: the same axes and J."""
    a = _adapter_from_text(_doc_block("satellite/pyramid"))
    names, axes, J = SPACECRAFT["pyramid.xml"]
    assert a.wheel_names == names and a.dist_act is None
    np.testing.assert_allclose(a.axes, axes, rtol=0, atol=1e-12)
    np.testing.assert_allclose(a.inertia(), J, rtol=0, atol=1e-11)
    commands = _doc_block("satellite/pyramid-run").split("\n")
    assert "mjatt crosscheck satellite --set model=pyramid.xml" in commands


def test_an_ambiguous_bus_is_named_in_plant(tmp_path):
    """Two free bodies with wheels: without a name map the run is refused in one line asking for
    [plant] bus; with it, the named one is the spacecraft."""
    from mjatt.errors import ScenarioError

    text = (MODELS / "pyramid.xml").read_text(encoding="utf-8").replace('<body name="bus">', '<body name="sc">')
    other = ('<body name="other" pos="5 0 0"><freejoint/><inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/>'
             '<body name="ow"><inertial pos="0 0 0" mass="0.1" diaginertia="1e-3 1e-3 1e-3"/>'
             '<joint name="ow" axis="1 0 0"/></body></body>\n  </worldbody>')
    text = text.replace("</worldbody>", other, 1).replace("</actuator>", '<motor name="ow" joint="ow"/></actuator>')
    path = tmp_path / "two.xml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(ScenarioError, match=r"cannot tell which body is the bus \(free bodies with wheels: 'sc', "
                                            r"'other'\); name it: \[plant\] bus = 'NAME'"):
        prepare_plant(load_scenario("satellite-pd", overrides=[f"model={path}"]))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SpacecraftWarning)
        _m, a = prepare_plant(load_scenario("satellite-pd", overrides=[f"model={path}", "plant.bus=sc"]))
    assert a.wheel_names == ["rw1", "rw2", "rw3", "rw4"]
    with pytest.raises(ScenarioError, match=r"\[plant\] bus = 'scc': no body of that name \(did you mean 'sc'\?\)"):
        prepare_plant(load_scenario("satellite-pd", overrides=[f"model={path}", "plant.bus=scc"]))


def test_cli_warns_in_one_line_about_a_wheel_nothing_commands(mjatt_cmd, tmp_path):
    p = subprocess.run(mjatt_cmd + ["run", "satellite-pd", "--set", f"model={MODELS / 'fourth_wheel.xml'}",
                                    "--set", "duration=1", "--set", 'plant.wheels=["wheel_x", "wheel_y", "wheel_z"]',
                                    "--out", str(tmp_path / "x.rrd")], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    warned = [ln for ln in p.stderr.splitlines() if "warning" in ln]
    assert warned == ["mjatt: warning: satellite model: nothing commands actuator(s) 'wheel_s' (not in the wheel set "
                      "the allocation uses, nor disturbance actuators): they stay at zero"], p.stderr


def test_gear_scales_a_wheels_column_of_the_torque_map():
    """rw1 with gear 2: B = A diag(2, 1, 1, 1); the allocation is Bᵀ (B Bᵀ)⁻¹ and the bus feels −B f."""
    text = (MODELS / "pyramid.xml").read_text(encoding="utf-8").replace('<general name="rw1" class="wheel" joint="rw1"/>',
                                                                         '<general name="rw1" class="wheel" joint="rw1" gear="2"/>')
    a = _adapter_from_text(text)
    B = PYRAMID_AXES * np.array([2.0, 1.0, 1.0, 1.0])
    np.testing.assert_allclose(a.allocation.pinv, B.T @ np.linalg.inv(B @ B.T), rtol=0, atol=1e-12)
    d = mujoco.MjData(a.model)
    f = np.array([0.1, -0.2, 0.3, 0.05])
    a.set_state(d, [1, 0, 0, 0], np.zeros(3), hdot_w=f)
    np.testing.assert_allclose(a.applied_torque(d), -B @ f, atol=1e-15)
