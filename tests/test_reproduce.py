"""A run is reproducible from its recording alone, and says what it ran.

* paths in a scenario file are relative to that file's folder (not the working directory);
* the recording embeds the MJCF it compiled at /model, which compiles to the same MjModel bit for bit
  (also for a model split with <include>); ``mjatt inspect FILE --model`` prints it;
* ``mjatt run --from FILE.rrd`` with the scenario file and the model deleted gives the same metrics,
  bit for bit (JSON floats are repr round trips);
* the run header names the scenario file and the model file; the viewer hint is a command that exists.
"""

import json
import re
import shlex
import subprocess
from pathlib import Path

import pytest

from mjatt.models import load_model, model_differences, model_from_source, model_source
from mjatt.resources import model_path

VEHICLES = ("satellite", "crazyflie", "winged_cone")


def run(cmd, *args, cwd):
    return subprocess.run(cmd + list(args), capture_output=True, text=True, cwd=cwd, timeout=300)


@pytest.mark.parametrize("vehicle", VEHICLES)
def test_embedded_model_compiles_to_the_same_model(vehicle):
    assert model_differences(load_model(vehicle), model_from_source(model_source(vehicle), vehicle)) == []


def test_model_differences_sees_a_change():
    """The comparison can fail: a bus inertia changed in the 9th digit is reported."""
    text = model_path("satellite").read_text(encoding="utf-8")
    edited = text.replace('diaginertia="49.99992741', 'diaginertia="49.99992742')
    assert edited != text
    assert "body_inertia" in model_differences(load_model("satellite"), model_from_source(edited, "edited"))


def test_included_parts_are_inlined_bit_for_bit(tmp_path):
    """A model split with <include>: the embedded text has no include left and is the same model.
    (MuJoCo's own MjSpec.to_xml() is not: it rewrites numbers in their last bits.)"""
    text = model_path("satellite").read_text(encoding="utf-8")
    for tag in ("actuator", "sensor"):
        part = re.search(rf"<{tag}>.*?</{tag}>", text, re.S).group(0)
        (tmp_path / f"{tag}.xml").write_text(f"<mujoco>{part}</mujoco>", encoding="utf-8")
        text = text.replace(part, f'<include file="{tag}.xml"/>')
    (tmp_path / "split.xml").write_text(text, encoding="utf-8")
    embedded = model_source(tmp_path / "split.xml")
    assert "<include" not in embedded
    assert model_differences(load_model("satellite"), model_from_source(embedded, "split")) == []


def _my_satellite(folder: Path) -> Path:
    """A satellite with a heavier bus in ``folder/models/``, and a scenario ``folder/s.toml`` using it."""
    (folder / "models").mkdir(parents=True)
    text = model_path("satellite").read_text(encoding="utf-8")
    old = 'diaginertia="49.99992741 74.99992741 99.99992741"'
    assert text.count(old) == 1
    (folder / "models" / "my_sat.xml").write_text(text.replace(old, 'diaginertia="80 90 100"'), encoding="utf-8")
    scenario = folder / "s.toml"
    scenario.write_text('extends = "satellite-pd"\nname = "my-sat"\ndescription = "my heavier bus"\n'
                        'model = "models/my_sat.xml"\nduration = 5.0\n', encoding="utf-8")
    return scenario


def test_model_path_is_relative_to_the_scenario_file(mjatt_cmd, tmp_path):
    """Run from another folder: the model beside the scenario is found; the header says which ran."""
    scenario = _my_satellite(tmp_path / "case")
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    p = run(mjatt_cmd, "run", str(scenario), "--out", "r.rrd", cwd=elsewhere)
    assert p.returncode == 0, p.stderr
    head = p.stdout.splitlines()[:3]
    assert head[0] == "scenario my-sat: my heavier bus"
    assert head[1] == f"  from {scenario}"
    assert head[2] == f"  model {tmp_path / 'case' / 'models' / 'my_sat.xml'}"
    shipped = run(mjatt_cmd, "run", "satellite-pd", "--set", "duration=5", "--out", "s.rrd", "--json", cwd=elsewhere)
    mine = run(mjatt_cmd, "run", str(scenario), "--out", "r2.rrd", "--json", cwd=elsewhere)
    assert json.loads(shipped.stdout)["model"].startswith("satellite (")
    # the heavier bus turned less in 5 s: the model in the scenario's folder is the one that ran
    assert json.loads(mine.stdout)["metrics"]["final_error_angle"] > json.loads(shipped.stdout)["metrics"]["final_error_angle"]


def test_a_path_relative_to_the_working_directory_is_refused(mjatt_cmd, tmp_path):
    scenario = _my_satellite(tmp_path / "case")
    scenario.write_text(scenario.read_text().replace('"models/my_sat.xml"', '"case/models/my_sat.xml"'))
    p = run(mjatt_cmd, "run", str(scenario), cwd=tmp_path)
    assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1, p.stderr
    assert "relative to its own folder" in p.stderr and "case/models/my_sat.xml" in p.stderr


def test_set_model_is_relative_to_the_working_directory(mjatt_cmd, tmp_path):
    """``--set`` is typed at the shell, so a path there is relative to where mjatt runs."""
    _my_satellite(tmp_path)
    p = run(mjatt_cmd, "run", "satellite-pd", "--set", "model=models/my_sat.xml", "--set", "duration=1",
            "--out", "r.rrd", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert p.stdout.splitlines()[2] == "  model models/my_sat.xml"


def test_run_from_recording_reproduces_bit_for_bit(mjatt_cmd, tmp_path):
    scenario = _my_satellite(tmp_path / "case")
    first = run(mjatt_cmd, "run", str(scenario), "--out", str(tmp_path / "a.rrd"), "--json", cwd=tmp_path)
    assert first.returncode == 0, first.stderr
    shown = run(mjatt_cmd, "inspect", str(tmp_path / "a.rrd"), "--model", cwd=tmp_path)
    assert shown.returncode == 0 and shown.stdout == (tmp_path / "case" / "models" / "my_sat.xml").read_text()
    summary = run(mjatt_cmd, "inspect", str(tmp_path / "a.rrd"), cwd=tmp_path).stdout
    assert f"model: the MJCF the run compiled, {len(shown.stdout.splitlines())} lines at /model" in summary
    for f in (scenario, tmp_path / "case" / "models" / "my_sat.xml"):
        f.unlink()  # the recording alone from here on
    again = run(mjatt_cmd, "run", "--from", str(tmp_path / "a.rrd"), "--out", str(tmp_path / "b.rrd"), "--json",
                cwd=tmp_path)
    assert again.returncode == 0, again.stderr
    a, b = json.loads(first.stdout), json.loads(again.stdout)
    assert a["metrics"] == b["metrics"] and a["sim_time"] == b["sim_time"] and a["status"] == b["status"]
    assert b["model"].startswith(f"{tmp_path / 'a.rrd'}:/model")
    # the reproduction embeds the same model again, and a --set applies on top of the recorded scenario
    shorter = run(mjatt_cmd, "run", "--from", str(tmp_path / "b.rrd"), "--set", "duration=2", "--out",
                  str(tmp_path / "c.rrd"), "--json", cwd=tmp_path)
    assert shorter.returncode == 0 and json.loads(shorter.stdout)["sim_time"] == 2.0, shorter.stderr


def test_run_from_refuses_to_overwrite_its_source(mjatt_cmd, tmp_path):
    p = run(mjatt_cmd, "run", "satellite-pd", "--set", "duration=1", "--out", "a.rrd", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    size = (tmp_path / "a.rrd").stat().st_size
    q = run(mjatt_cmd, "run", "--from", "a.rrd", "--out", "a.rrd", cwd=tmp_path)
    assert q.returncode == 2 and "the recording being reproduced" in q.stderr
    assert (tmp_path / "a.rrd").stat().st_size == size
    r = run(mjatt_cmd, "run", "satellite-pd", "--from", "a.rrd", cwd=tmp_path)
    assert r.returncode == 2 and "one of them" in r.stderr


def test_viewer_hint_commands_exist(mjatt_cmd, tmp_path):
    """Every command the hint prints starts with an executable that exists (the venv's, which need not be
    on PATH), and the headless one uses a flag the installed rerun has."""
    p = run(mjatt_cmd, "run", "satellite-pd", "--set", "duration=1", "--out", "a.rrd", cwd=tmp_path)
    commands = [shlex.split(line.split(":", 1)[1].split("(")[0]) for line in p.stdout.splitlines()
                if line.startswith(("open it with:", "headless:", "read it back:"))]
    assert len(commands) == 3, p.stdout
    import shutil
    import sys

    for argv, name in zip(commands, ("rerun", "rerun", "mjatt")):
        beside = Path(sys.executable).parent / name  # a venv's, used when it is there, whatever PATH says
        assert argv[0] == (str(beside) if beside.is_file() else name), argv
        assert argv[-1] == "a.rrd"
    assert "port 9876" in p.stdout and "--new" in p.stdout
    rerun = shutil.which(commands[0][0])
    if rerun is None:
        pytest.skip("no rerun executable next to this interpreter or on PATH")
    rerun_help = subprocess.run([rerun, "--help"], capture_output=True, text=True, timeout=60).stdout
    assert "--serve-web" in commands[1] and "--serve-web" in rerun_help and "--new" in rerun_help
