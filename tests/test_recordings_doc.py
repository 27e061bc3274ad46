"""Keep docs/recordings.md true: its generated tables are what the code renders, every table path is
in a real recording of that vehicle, every signal has a unit, and the Rerun-SDK recipe runs as printed
and reads the run's own numbers."""

import re
from pathlib import Path

import numpy as np
import pytest

from mjatt import vehicles
from mjatt.entities import render, units, update_doc
from mjatt.inspect import read_recording
from mjatt.runner import simulate
from mjatt.scenario import load_scenario

DOC = Path(__file__).resolve().parent.parent / "docs" / "recordings.md"
SHORT = {"satellite": ("satellite-pd", 2.0), "crazyflie": ("crazyflie-lqr-square", 0.5),
         "winged_cone": ("hypersonic-ippdsc-platform", 0.1)}


def _doc() -> str:
    return DOC.read_text(encoding="utf-8")


def test_generated_sections_are_current():
    doc = _doc()
    assert update_doc(doc, render()) == doc, "docs/recordings.md is stale: run python -m mjatt.entities --write"


def test_update_doc_replaces_a_stale_table():
    """The check above can fail: a table edited by hand is rewritten."""
    doc = _doc()
    stale = doc.replace("`/satellite/wheels/momentum`", "`/satellite/wheels/h`", 1)
    assert stale != doc and update_doc(stale, render()) == doc


SHIPPED = sorted(p.name for p in Path(vehicles.__file__).parent.iterdir() if (p / "__init__.py").is_file())


@pytest.mark.parametrize("vehicle", SHIPPED)
def test_every_signal_has_a_unit(vehicle):
    """Each shipped vehicle's adapter gives every logged signal a unit (its UNITS table)."""
    assert set(units(vehicle)) == set(vehicles.adapter(vehicle).ENTITIES)
    assert all(units(vehicle).values())


def test_every_shipped_vehicle_is_documented():
    assert {key.split(' ', 1)[1] for key in render()} == set(SHIPPED)


@pytest.mark.parametrize("vehicle", sorted(SHORT))
def test_table_paths_are_in_a_recording(vehicle, tmp_path):
    name, duration = SHORT[vehicle]
    simulate(load_scenario(name, overrides=[f"duration={duration}"]), out=tmp_path / "r.rrd")
    rec = read_recording(tmp_path / "r.rrd")
    table = render()[f"signals {vehicle}"]
    rows = re.findall(r"^\| `(\w+)` \| `([^`]+)` \|", table, re.M)
    assert len(rows) == len(vehicles.adapter(vehicle).ENTITIES)
    command = vehicles.adapter(vehicle).COMMAND
    unrecorded = {"disturbance", f"{command}_demand"}  # known without recording them (see the doc)
    for signal, path in rows:
        assert path in rec.entities or signal in unrecorded, (signal, path)
        assert signal in rec.signals, signal  # inspect gives it back by that name
    assert "/model" in rec.entities and "/scenario" in rec.entities


def test_rerun_sdk_recipe_runs_as_printed(tmp_path, monkeypatch):
    m = re.search(r"<!-- recipe: rerun-sdk -->\s*```python\n(.*?)```", _doc(), re.S)
    assert m, "no recipe block"
    code = m.group(1)
    assert len(code.strip().splitlines()) <= 13
    run = simulate(load_scenario("satellite-pd", overrides=["duration=50", "recording.chunk=700"]),
                   out=tmp_path / "mjatt-runs" / "satellite-pd.rrd")  # several chunks, as a long run has
    monkeypatch.chdir(tmp_path)
    ns = {}
    exec(compile(code, "docs/recordings.md recipe", "exec"), ns)
    assert np.array_equal(ns["t"], run.times)
    assert np.array_equal(ns["h_w"], run.signals["h_w"])
