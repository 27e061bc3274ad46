"""Keep docs/models.md true: what it says an MJCF must contain for each vehicle, and its examples.

* The element tables (each after a ``<!-- elements: VEHICLE -->`` marker) name only elements the shipped
  model has, and list every name the vehicle's adapter looks up.  Removing any actuator the tables say is
  found by name makes the adapter raise :class:`mjatt.errors.ModelError` naming it.  A site the tables
  say is reached through "its actuator" is an actuator's transmission target in the shipped model.
* The examples (fenced blocks after ``<!-- example: VEHICLE/PART -->`` markers): each "shipped line"
  is in the shipped model exactly once, and the model with the "new line" in its place still builds
  the vehicle's adapter.  The satellite's runs: ``mjatt run`` from the doc, with
  ``--set duration=2``, run from the folder holding ``my_sat.xml`` (so the relative path resolves
  against the working directory, as the doc says).  It must exit 0, and its metrics must differ from
  the shipped model's the way the doc says.
* The error messages the doc quotes are the ones the code raises.
"""

from __future__ import annotations

import json
import os
import re
import shlex
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import mujoco
import numpy as np
import pytest

from mjatt import vehicles
from mjatt.errors import ModelError

ROOT = Path(__file__).resolve().parent.parent
DOC = ROOT / "docs" / "models.md"
MODELS = ROOT / "models_xml"
VEHICLES = ("satellite", "crazyflie", "winged_cone")
KINDS = {"body": mujoco.mjtObj.mjOBJ_BODY, "joint": mujoco.mjtObj.mjOBJ_JOINT,
         "actuator": mujoco.mjtObj.mjOBJ_ACTUATOR, "site": mujoco.mjtObj.mjOBJ_SITE}


#: how a table says an element is found: by its name (required), by name if present ("name, optional"),
#: as an actuator's transmission target ("its actuator"), or by the model's structure ("structure")
FOUND_BY = ("name", "name, optional", "its actuator", "structure")


def _doc() -> str:
    return DOC.read_text(encoding="utf-8")


def _block(marker: str) -> str:
    """The body of the fenced code block right after ``<!-- example: marker -->``."""
    m = re.search(rf"<!-- example: {re.escape(marker)} -->\s*```[\w-]*\n(.*?)```", _doc(), re.S)
    assert m, f"docs/models.md has no fenced block after <!-- example: {marker} -->"
    return m.group(1).strip()


def _tables() -> dict[str, list[tuple[str, str, str]]]:
    """vehicle → [(kind, name, found_by)] of its element table (rows after ``<!-- elements: v -->``)."""
    out = {}
    for m in re.finditer(r"<!-- elements: (\w+) -->\s*\n((?:\|.*\n)+)", _doc()):
        rows = []
        for line in m.group(2).splitlines()[2:]:  # skip the header and the |---| line
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            name = re.fullmatch(r"`([^`]+)`", cells[1])
            assert name, f"{m.group(1)} table: name cell {cells[1]!r} is not one `name`"
            rows.append((cells[0], name.group(1), cells[2]))
        out[m.group(1)] = rows
    return out


def _shipped(vehicle: str) -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_path(str(MODELS / f"{vehicle}.xml"))


def _without(vehicle: str, actuator: str) -> str:
    """The shipped MJCF without one actuator (and without keyframes, whose sizes it would break)."""
    root = ET.fromstring((MODELS / f"{vehicle}.xml").read_text(encoding="utf-8"))
    for parent in list(root.iter()):
        for child in list(parent):
            if child.tag == "keyframe" or (parent.tag == "actuator" and child.get("name") == actuator):
                parent.remove(child)
    return ET.tostring(root, encoding="unicode")


def _row_params(kind: str | None = None, found_by: str | None = None):
    return [pytest.param(v, k, n, id=f"{v}-{k}-{n}") for v, rows in _tables().items() for k, n, f in rows
            if (kind is None or k == kind) and (found_by is None or f == found_by)]


# ---- (a) the element tables ------------------------------------------------------------------------

def test_every_vehicle_has_a_table():
    tables = _tables()
    assert set(tables) == set(VEHICLES)
    for v, rows in tables.items():
        assert rows, v
        for kind, name, found_by in rows:
            assert kind in KINDS, f"{v}: {name}: kind {kind!r}"
            assert found_by in FOUND_BY, f"{v}: {name}: found by {found_by!r}"


@pytest.mark.parametrize("vehicle, kind, name", _row_params())
def test_table_element_is_in_the_shipped_model(vehicle, kind, name):
    assert mujoco.mj_name2id(_shipped(vehicle), KINDS[kind], name) >= 0, \
        f"docs/models.md lists {kind} {name!r} for the {vehicle}, but models_xml/{vehicle}.xml has none"


@pytest.mark.parametrize("vehicle, kind, name", _row_params("site", "its actuator"))
def test_site_found_through_its_actuator(vehicle, kind, name):
    m = _shipped(vehicle)
    site = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, name)
    targets = {int(m.actuator_trnid[a, 0]) for a in range(m.nu)
               if m.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_SITE}
    assert site in targets, f"{vehicle}: site {name!r} is no actuator's transmission"


def test_tables_list_every_name_the_adapters_look_up():
    from mjatt.vehicles.crazyflie.adapter import ROTORS
    from mjatt.vehicles.crazyflie.geometry import DISTURBANCE_NAMES
    from mjatt.vehicles.satellite.adapter import DISTURBANCES
    from mjatt.vehicles.winged_cone.adapter import SURFACES

    needed = {
        # wheels and rotors are found by structure (rows "structure"); the bodies and disturbance names are defaults
        "satellite": {("body", "bus"), *(("actuator", a) for a in DISTURBANCES)},
        "crazyflie": {("body", "crazyflie")},
        "winged_cone": {("body", "winged_cone"), ("site", "aero_centre"), *(("actuator", a) for a in SURFACES)},
    }
    for v, rows in _tables().items():
        by_name = {(k, n) for k, n, f in rows if f == "name"}
        if v == "crazyflie":  # rotors are found by structure, the disturbance actuators by name if present
            assert {("actuator", a) for a in ROTORS} <= {(k, n) for k, n, f in rows if f == "structure"}
            assert {("actuator", a) for a in DISTURBANCE_NAMES} <= {(k, n) for k, n, f in rows if f == "name, optional"}
        assert vehicles.adapter(v).BODY in {n for k, n in by_name if k == "body"}
        assert needed[v] <= by_name, f"{v}: the doc's table lacks {sorted(needed[v] - by_name)}"


@pytest.mark.parametrize("vehicle", VEHICLES)
def test_shipped_model_builds_its_adapter(vehicle):
    vehicles.adapter(vehicle)(_shipped(vehicle))


@pytest.mark.parametrize("vehicle, kind, name", _row_params("actuator", "name"))
def test_removing_a_named_actuator_is_a_model_error(vehicle, kind, name):
    m = mujoco.MjModel.from_xml_string(_without(vehicle, name))
    with pytest.raises(ModelError, match=re.escape(repr(name))):
        vehicles.adapter(vehicle)(m)


@pytest.mark.parametrize("vehicle, kind, name", _row_params("actuator", "name, optional"))
def test_removing_an_optional_actuator_still_builds_the_adapter(vehicle, kind, name):
    vehicles.adapter(vehicle)(mujoco.MjModel.from_xml_string(_without(vehicle, name)))


# ---- (c) the quoted error messages -----------------------------------------------------------------

def test_missing_disturbance_z_message_is_the_docs(tmp_path):
    path = tmp_path / "no_disturbance_z.xml"
    path.write_text(_without("satellite", "disturbance_z"), encoding="utf-8")
    with pytest.raises(ModelError) as err:
        vehicles.adapter("satellite")(mujoco.MjModel.from_xml_path(str(path)))
    assert "disturbance_z" in str(err.value)
    assert str(err.value) == _block("satellite/missing-element")


def _cone(*edits) -> str:
    text = (MODELS / "winged_cone.xml").read_text(encoding="utf-8")
    for old, new in edits:
        assert old in text, old
        text = text.replace(old, new)
    return text


@pytest.mark.parametrize("edits", [
    [('<site name="aero_centre"', '<site name="elsewhere"'), ('site="aero_centre"', 'site="cg"')],
    [('<site name="aero_centre" pos="4.467 0 0"', '<site name="aero_centre" pos="4.0 0 0"')],
    [('gravity="0 0 0"', 'gravity="0 0 -9.81"')],
], ids=["no-site", "site-moved", "gravity"])
def test_winged_cone_callback_messages_are_the_docs(edits):
    m = mujoco.MjModel.from_xml_string(_cone(*edits))
    with pytest.raises(ModelError) as err:
        vehicles.adapter("winged_cone")(m)
    quoted = [re.escape(q).replace(r"\[\.\.\.\]", r"\[.*\]")
              for q in re.findall(r"^\* `([^`]+)`", _doc(), re.M)]
    assert any(re.fullmatch(q, str(err.value)) for q in quoted), f"doc does not quote {str(err.value)!r}"


def test_winged_cone_gravity_with_gravcomp_is_accepted():
    m = mujoco.MjModel.from_xml_string(_cone(('gravity="0 0 0"', 'gravity="0 0 -9.81"'),
                                             ('<body name="winged_cone"', '<body name="winged_cone" gravcomp="1"')))
    vehicles.adapter("winged_cone")(m)


# ---- (b) the examples ------------------------------------------------------------------------------

def _edited(vehicle: str) -> str:
    """The shipped model with the doc's shipped line replaced by its new line (the line is there once)."""
    text = (MODELS / f"{vehicle}.xml").read_text(encoding="utf-8")
    old, new = _block(f"{vehicle}/shipped-line"), _block(f"{vehicle}/new-line")
    assert text.count(old) == 1, f"models_xml/{vehicle}.xml has the doc's line {text.count(old)} times: {old}"
    assert new != old
    return text.replace(old, new)


@pytest.mark.parametrize("vehicle", VEHICLES)
def test_example_edit_builds_the_adapter(vehicle):
    vehicles.adapter(vehicle)(mujoco.MjModel.from_xml_string(_edited(vehicle)))


def test_satellite_example_inertia_is_as_the_doc_says():
    """J of the edited model is diag(100, 150, 200), as plant.inertia = [100, 150, 200] makes it."""
    sat = vehicles.adapter("satellite")
    edited = sat(mujoco.MjModel.from_xml_string(_edited("satellite")))
    np.testing.assert_allclose(edited.inertia(), np.diag([100.0, 150.0, 200.0]), atol=1e-9)
    assert "--set plant.inertia=[100,150,200]" in _doc()
    shipped = sat(_shipped("satellite"))
    shipped.apply_plant({"inertia": [100.0, 150.0, 200.0]})
    np.testing.assert_allclose(shipped.model.body_inertia[shipped.bus], edited.model.body_inertia[edited.bus],
                               atol=1e-9)


def _mjatt_run(argv: list[str], cwd: Path) -> dict:
    env = dict(os.environ, MUJOCO_GL="disable")
    env.pop("MJATT_VEHICLE_PATH", None)
    p = subprocess.run([sys.executable, "-m", "mjatt.cli", *argv, "--set", "duration=2", "--out", "tmp.rrd", "--force",
                        "--json"], capture_output=True, text=True, cwd=cwd, env=env, timeout=300)
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert out["status"] == "completed", out
    return out["metrics"]


def test_satellite_example_runs_and_slows_the_slew(tmp_path):
    (tmp_path / "my_sat.xml").write_text(_edited("satellite"), encoding="utf-8")
    argv = shlex.split(_block("satellite/run"))
    assert argv[:3] == ["mjatt", "run", "satellite-pd"] and 'model=my_sat.xml' in argv, argv
    custom = _mjatt_run(argv[1:], tmp_path)
    shipped = _mjatt_run(["run", "satellite-pd"], tmp_path)
    # the doc: "After the first 2 s the heavier bus has turned less (a larger `final_error_angle`) and
    # has used more torque (a larger `control_effort`)"
    doc = " ".join(_doc().split())
    assert "larger `final_error_angle`" in doc and "larger `control_effort`" in doc
    assert custom["final_error_angle"] > shipped["final_error_angle"] + 1.0  # deg
    assert custom["control_effort"] > 1.2 * shipped["control_effort"]
    assert custom["peak_torque"] == pytest.approx(shipped["peak_torque"], rel=1e-9)  # "the same"



def test_minimal_satellite_flies_like_the_shipped_one(tmp_path):
    """The doc's minimal model (only the contract's elements) gives the shipped model's metrics bit for bit,
    through the command the doc prints and with the wheel limit enforced."""
    from mjatt.models import load_model
    from mjatt.runner import simulate
    from mjatt.scenario import load_scenario

    (tmp_path / "min_sat.xml").write_text(_block("satellite/minimal"), encoding="utf-8")
    argv = shlex.split(_block("satellite/minimal-run"))
    assert argv[:3] == ["mjatt", "run", "satellite-pd"] and "model=min_sat.xml" in argv, argv
    assert _mjatt_run(argv[1:], tmp_path) == _mjatt_run(["run", "satellite-pd"], tmp_path)
    minimal = load_model(tmp_path / "min_sat.xml")
    assert minimal.ngeom == 0 and minimal.nbody == 5
    sc = load_scenario("satellite-pd-saturation", overrides=["duration=20"])
    assert simulate(sc, model=minimal).metrics == simulate(sc).metrics
