"""A custom MJCF that lacks or gets wrong what its vehicle needs, and an output file that cannot be made:
one line on stderr naming the file, the element and what is expected, exit status 2, no traceback."""

import re
import subprocess
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from mjatt.resources import model_path


def _edited(vehicle: str, edit) -> str:
    """The shipped MJCF of ``vehicle`` after ``edit(root)``, without keyframes (their sizes would break)."""
    root = ET.fromstring(model_path(vehicle).read_text(encoding="utf-8"))
    for parent in list(root.iter()):
        for child in list(parent):
            if child.tag == "keyframe":
                parent.remove(child)
    edit(root)
    return ET.tostring(root, encoding="unicode")


def _drop_actuator(name):
    def edit(root):
        for parent in root.iter("actuator"):
            for child in list(parent):
                if child.get("name") == name:
                    parent.remove(child)
    return edit


def _set(tag, name, **attrs):
    def edit(root):
        hits = [e for e in root.iter(tag) if e.get("name") == name]
        assert len(hits) == 1, (tag, name)
        for k, v in attrs.items():
            hits[0].set(k, v)
    return edit


CASES = [  # (id, scenario, model edited from, edit, what the line must say, in order)
    ("no-disturbance_z", "satellite-pd", "satellite", _drop_actuator("disturbance_z"),
     ["satellite model", "no actuator named 'disturbance_z'", "docs/models.md"]),
    ("no-rotor4", "crazyflie-pd-hover", "crazyflie", _drop_actuator("rotor4"),
     ["crazyflie model", "cannot command all four axes", "yaw is a combination of thrust, roll, pitch", "rank 3 < 4"]),
    # wheels of any geometry fly (tests/test_spacecraft_models.py); three axes in one plane cannot
    ("coplanar-wheels", "satellite-pd", "satellite", _set("joint", "wheel_z", axis="1 1 0"),
     ["satellite model", "the wheel axes span only 2 of the 3 bus axes (rank 2)", "wheel_x (1, 0, 0)",
      "wheel_z (0.7071, 0.7071, 0)", "add a wheel off their plane"]),
    ("wheel-with-integrator", "satellite-pd", "satellite", _set("general", "wheel_y", dyntype="integrator"),
     ["satellite model", "actuator 'wheel_y' has dyntype='integrator'", "plain motor", "dyntype='filter'"]),
    # a rotor without lag is a plain thruster now (tests/test_multirotor.py); one that pushes sideways is not
    ("rotor-sideways", "crazyflie-pd-hover", "crazyflie", _set("general", "rotor2", gear="1 0 0 0 0 0.006"),
     ["crazyflie model", "actuator 'rotor2' pushes along body [1.0, 0.0, 0.0]", "thrust along body z only"]),
    ("crazyflie-on-satellite-model", "crazyflie-pd-hover", "satellite", lambda root: None,
     ["crazyflie model", "no actuator acts on body 'bus'", "this is a satellite model", "model = 'crazyflie'"]),
    ("satellite-on-crazyflie-model", "satellite-pd", "crazyflie", lambda root: None,
     ["satellite model", "no body named 'bus'", "this is a crazyflie model", "model = 'satellite'"]),
    ("cone-on-satellite-model", "hypersonic-ippdsc-platform", "satellite", lambda root: None,
     ["winged_cone model", "no body named 'winged_cone'", "this is a satellite model"]),
]


def _one_line_exit_2(p):
    assert p.returncode == 2, (p.returncode, p.stderr)
    assert "Traceback" not in p.stderr and p.stdout == ""
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("mjatt: error: "), p.stderr
    return lines[0]


@pytest.mark.parametrize("scenario, source, edit, needles", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_model_error_is_one_line_exit_2(mjatt_cmd, tmp_path, scenario, source, edit, needles):
    """From a scenario file beside the model: the line names the scenario file, the model file and the
    element (in that order), for the vehicle the scenario flies; no recording is left behind."""
    (tmp_path / "my.xml").write_text(_edited(source, edit), encoding="utf-8")
    (tmp_path / "s.toml").write_text(f'extends = "{scenario}"\nmodel = "my.xml"\nduration = 1.0\n', encoding="utf-8")
    p = subprocess.run(mjatt_cmd + ["run", str(tmp_path / "s.toml"), "--out", str(tmp_path / "x.rrd")],
                       capture_output=True, text=True, cwd="/", timeout=300)
    line = _one_line_exit_2(p)
    at = [line.index(str(tmp_path / "s.toml")), line.index(f"model = {str(tmp_path / 'my.xml')!r}")]
    for n in needles:
        assert n in line, (n, line)
        at.append(line.index(n))
    assert at == sorted(at), line
    assert not list(tmp_path.glob("*.rrd"))


def test_uncreatable_output_is_one_line_exit_2(mjatt_cmd, tmp_path):
    """/proc accepts no new files even for root (os.access says it is writable)."""
    p = subprocess.run(mjatt_cmd + ["run", "satellite-pd", "--set", "duration=1", "--out", "/proc/x.rrd"],
                       capture_output=True, text=True, cwd=tmp_path, timeout=300)
    line = _one_line_exit_2(p)
    assert re.search(r"--out '/proc/x\.rrd': cannot create the file \(.+\)", line), line


def test_output_probe_leaves_no_file(mjatt_cmd, tmp_path):
    """Checking that --out can be created does not leave an empty file when the run then stops on bad input."""
    out = tmp_path / "never.rrd"
    p = subprocess.run(mjatt_cmd + ["run", "satellite-pd", "--set", "control_rate=333", "--out", str(out)],
                       capture_output=True, text=True, cwd=tmp_path, timeout=300)
    _one_line_exit_2(p)
    assert not out.exists()


@pytest.mark.parametrize("case", ["coplanar-wheels", "wheel-with-integrator", "crazyflie-on-satellite-model"])
def test_docs_quote_the_messages(case):
    """docs/models.md quotes these messages, with "(...)" for a part left out."""
    import mujoco

    from mjatt import vehicles
    from mjatt.errors import ModelError
    from mjatt.scenario import load_scenario

    scenario, source, edit, _needles = next(c[1:] for c in CASES if c[0] == case)
    model = mujoco.MjModel.from_xml_string(_edited(source, edit))
    with pytest.raises(ModelError) as err:
        vehicles.adapter(load_scenario(scenario).vehicle)(model)
    doc = (Path(__file__).resolve().parent.parent / "docs" / "models.md").read_text(encoding="utf-8")
    quoted = [re.escape(q).replace(r"\(\.\.\.\)", r"\(.*\)") for q in re.findall(r"^\* `([^`]+)`", doc, re.M)]
    assert any(re.fullmatch(q, str(err.value)) for q in quoted), str(err.value)


def test_scene_model_error_names_the_scene_and_the_vehicle(mjatt_cmd, tmp_path):
    (tmp_path / "my.xml").write_text(_edited("satellite", _drop_actuator("disturbance_z")), encoding="utf-8")
    scene = tmp_path / "two.toml"
    scene.write_text('name = "two"\nduration = 1.0\ncontrol_rate = 100.0\n'
                     f'[[vehicles]]\nname = "a"\nscenario = "satellite-pd"\nset = [\'model="{tmp_path / "my.xml"}"\']\n'
                     '[[vehicles]]\nname = "b"\nscenario = "satellite-pd"\nposition = [5.0, 0.0, 0.0]\n')
    p = subprocess.run(mjatt_cmd + ["scene", str(scene), "--out", str(tmp_path / "x.rrd")],
                       capture_output=True, text=True, cwd=tmp_path, timeout=300)
    line = _one_line_exit_2(p)
    assert line.startswith(f"mjatt: error: {scene}: vehicle 'a': model = '{tmp_path / 'my.xml'}': "
                           "satellite model: no actuator named 'a/disturbance_z'"), line
