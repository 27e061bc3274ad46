"""Scenario loading and validation: every mistake is one line naming file, key, value, what is allowed."""

import tomllib

import pytest

from mjatt.scenario import ScenarioError, load_scenario, scenario_from_dict, to_toml

BASE = {"name": "t", "duration": 1.0}


def err(data):
    with pytest.raises(ScenarioError) as e:
        scenario_from_dict(data, source="f.toml")
    msg = str(e.value)
    assert "\n" not in msg and msg.startswith("f.toml:")
    return msg


def test_default_scenario_is_the_thesis_case():
    """satellite-pd: thesis Table 1 state, PD gains, 200 s."""
    sc = load_scenario("satellite-pd")
    assert sc.duration == 200.0 and sc.controller["name"] == "pd"
    assert sc.initial["quat"] == [0.5, 0.5, 0.5, 0.5] and sc.initial["omega"] == [0.02, -0.07, 0.05]
    assert sc.controller["kp"] == [16.6086, 20.9914, 43.3096]


def test_unknown_key_suggests_close_match():
    assert "did you mean 'duration'" in err({**BASE, "duratoin": 3})
    assert "did you mean 'omega'" in err({**BASE, "initial": {"omgea": [0, 0, 0]}})


def test_wrong_type_and_range():
    assert "duration = 'x'" in err({**BASE, "duration": "x"})
    assert "expected a number > 0" in err({**BASE, "control_rate": 0})
    assert "list of 3 numbers" in err({**BASE, "initial": {"omega": [1, 2]}})
    assert "true or false" in err({**BASE, "saturation": 1})
    assert "not all 0" in err({**BASE, "initial": {"quat": [0, 0, 0, 0]}})


def test_unknown_controller_suggests():
    msg = err({**BASE, "controller": {"name": "pdd"}})
    assert "did you mean 'pd'" in msg and "allowed:" in msg


def test_controller_params_checked():
    assert "unknown key controller.kq" in err({**BASE, "controller": {"name": "pd", "kq": 1}})
    assert ">= 0" in err({**BASE, "controller": {"name": "pd", "kp": -1}})


def test_disturbance_validation():
    assert "type = 'wind'" in err({**BASE, "disturbances": [{"type": "wind"}]})
    assert "needs 'hold'" in err({**BASE, "disturbances": [{"type": "noise", "sigma": [1, 1, 1]}]})
    assert "multiple of the control period" in err(
        {**BASE, "disturbances": [{"type": "noise", "sigma": [1, 1, 1], "hold": 0.015}]})
    assert "after start" in err({**BASE, "disturbances": [{"type": "constant", "torque": [1, 0, 0],
                                                            "start": 0.5, "stop": 0.2}]})


def test_duration_must_be_whole_periods():
    assert "whole" in err({**BASE, "duration": 1.005})


def test_missing_and_malformed_files(tmp_path):
    with pytest.raises(ScenarioError, match="does not exist"):
        load_scenario(tmp_path / "nope.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("duration = [1,\n")
    with pytest.raises(ScenarioError, match="not valid TOML"):
        load_scenario(bad)
    with pytest.raises(ScenarioError, match="did you mean 'satellite-pd'"):
        load_scenario("satelite-pd")


def test_overrides_and_controller_switch():
    sc = load_scenario("satellite-pd", overrides=["controller.kp=[1, 2, 3]", "duration=10", "seed=7"])
    assert sc.controller["kp"] == [1.0, 2.0, 3.0] and sc.duration == 10.0 and sc.seed == 7
    sc = load_scenario("satellite-pd", controller="open_loop")
    assert sc.controller["name"] == "open_loop" and "kp" not in sc.controller
    with pytest.raises(ScenarioError, match="KEY=VALUE"):
        load_scenario("satellite-pd", overrides=["duration"])
    # another reference type (or law) through --set starts that table afresh
    sc = load_scenario("crazyflie-pd-square", overrides=['reference.type="step"', "reference.t_step=2.0"])
    assert sc.reference["type"] == "step" and sc.reference["t_step"] == 2.0 and "side" not in sc.reference


def test_toml_round_trip():
    """The resolved scenario written to TOML (as stored in recordings) reads back equal."""
    sc = load_scenario("satellite-pd", overrides=[
        'disturbances=[{type="noise", sigma=[0.1,0.1,0.1], hold=0.1, start=60.0, stop=120.0}]'])
    again = scenario_from_dict(tomllib.loads(to_toml(sc.raw)))
    assert again.raw == sc.raw


def test_extends_merges_tables_and_replaces_the_law(tmp_path):
    """A scenario extending another keeps the base's tables, overrides key by key, and a [controller]
    naming another law drops the base law's parameters."""
    base = tmp_path / "base.toml"
    base.write_text('name = "b"\nduration = 10.0\n[initial]\nomega = [0.1, 0.0, 0.0]\n'
                    '[controller]\nname = "pd"\nkp = [1.0, 2.0, 3.0]\n')
    child = tmp_path / "child.toml"
    child.write_text('extends = "base.toml"\nname = "c"\n[initial]\nquat = [0.0, 1.0, 0.0, 0.0]\n'
                     '[controller]\nkd = [4.0, 5.0, 6.0]\n')
    sc = load_scenario(child)
    assert sc.name == "c" and sc.duration == 10.0
    assert sc.initial["omega"] == [0.1, 0.0, 0.0] and sc.initial["quat"] == [0.0, 1.0, 0.0, 0.0]
    assert sc.controller["kp"] == [1.0, 2.0, 3.0] and sc.controller["kd"] == [4.0, 5.0, 6.0]
    other = tmp_path / "other.toml"
    other.write_text('extends = "base.toml"\n[controller]\nname = "pd_smc"\n')
    assert load_scenario(other).controller["kp"] == [2.3997] * 3  # the SMC law's own defaults
    loop = tmp_path / "loop.toml"
    loop.write_text('extends = "loop.toml"\n')
    with pytest.raises(ScenarioError, match="cycle"):
        load_scenario(loop)
    bad = tmp_path / "bad.toml"
    bad.write_text('extends = "nowhere"\n')
    with pytest.raises(ScenarioError, match="extends: unknown scenario"):
        load_scenario(bad)


def test_every_shipped_scenario_loads():
    from mjatt.resources import scenario_names

    names = scenario_names()
    assert len(names) >= 32
    for n in names:
        sc = load_scenario(n)
        assert sc.name == n, n
