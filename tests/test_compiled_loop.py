"""The Crazyflie's control periods compiled (mjatt.vehicles.crazyflie.compiled_loop) against the runner's
Python loop: every shipped Crazyflie scenario, each way of stopping, disturbances, saturation, chunked
recordings — the same status, message, metrics and bits."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

import golden_pins as gp
from mjatt import mjc, runner
from mjatt.inspect import read_recording
from mjatt.runner import simulate
from mjatt.scenario import load_scenario
from test_batch import _same

CRAZYFLIE = [n for n in gp.scenario_names() if gp.vehicle_of_scenario(n) == "crazyflie"]


def _both(monkeypatch, scenario, **kw):
    """(compiled, Python loop) results of ``scenario``; the compiled path must have been taken."""
    taken = []
    make = runner.compiled_periods

    def spy(*a):
        f = make(*a)
        taken.append(f is not None)
        return f

    monkeypatch.setattr(runner, "compiled_periods", spy)
    fast = simulate(scenario, progress=False, **{k: v[0] for k, v in kw.items()})
    assert taken == [True], "the compiled periods were not used"
    monkeypatch.setattr(runner, "COMPILED_PERIODS", False)
    slow = simulate(scenario, progress=False, **{k: v[1] for k, v in kw.items()})
    monkeypatch.setattr(runner, "COMPILED_PERIODS", True)
    return fast, slow


@pytest.mark.parametrize("name", CRAZYFLIE)
def test_every_crazyflie_scenario_is_the_same_bits_compiled(name, monkeypatch):
    fast, slow = _both(monkeypatch, load_scenario(name, overrides=["duration=3"]))
    assert fast.status == "completed" and _same(fast, slow) == []


@pytest.mark.parametrize("over,status", [
    (["limits.max_rate=2.0"], "diverged"),                 # the body rate, after a period
    (["limits.max_position_error=0.05"], "diverged"),      # the envelope: position error
    (["limits.floor=0.999"], "diverged"),                  # the envelope: the floor
    (["limits.max_tilt=0.001"], "diverged"),               # the envelope: the tilt
    (["saturation=false", "controller.limits=false", "controller.kp_pos=[1e15, 1e15, 1e15]"], "diverged"),  # beyond the bound
    (["saturation=false", "controller.limits=false"], "completed"),
    (["control_rate=500.0"], "completed"),                 # 2 physics steps per period
], ids=["rate", "position", "floor", "tilt", "command", "unlimited", "500hz"])
def test_each_way_a_compiled_run_ends_is_the_python_loops(over, status, monkeypatch):
    sc = load_scenario("crazyflie-pd-square-noise", overrides=["duration=3", *over])
    fast, slow = _both(monkeypatch, sc)
    assert fast.status == status and _same(fast, slow) == [], (fast.message, slow.message)
    if status == "diverged":
        assert 1 < len(fast.times) < sc.n_samples + 1, fast.message


def test_a_chunked_recording_is_the_same_compiled(tmp_path, monkeypatch):
    sc = load_scenario("crazyflie-smc-square-noise", overrides=["duration=2", "recording.chunk=7"])
    fast, slow = _both(monkeypatch, sc, out=(tmp_path / "fast.rrd", tmp_path / "slow.rrd"))
    assert _same(fast, slow) == []
    a, b = read_recording(tmp_path / "fast.rrd"), read_recording(tmp_path / "slow.rrd")
    assert a.integrity == b.integrity == "intact" and a.signals.keys() == b.signals.keys()
    assert all(np.array_equal(a.signals[k], b.signals[k], equal_nan=True) for k in a.signals)


def test_what_the_compiled_path_does_not_cover_runs_in_python(monkeypatch):
    """The open-loop law has no row kernel, a scene flies several vehicles: the Python loop, unchanged."""
    taken = []
    make = runner.compiled_periods
    monkeypatch.setattr(runner, "compiled_periods", lambda *a: taken.append(make(*a)) or taken[-1])
    simulate(load_scenario("crazyflie-lqr-hover", overrides=["duration=0.5", "controller.name='quad_open_loop'"]),
             progress=False)
    assert taken == [None]


def test_the_time_view_is_mujocos_clock():
    m = mujoco.MjModel.from_xml_string("<mujoco><worldbody><body><freejoint/><geom size='0.1'/></body></worldbody></mujoco>")
    d = mujoco.MjData(m)
    t = mjc.time_view(d)
    for _ in range(3):
        mujoco.mj_step(m, d)
        assert t[0] == d.time > 0


# ---- the satellite: the thesis's triad under the quaternion PD (eq 18) ----------------------------------------
SATELLITE_PD = [n for n in gp.scenario_names() if gp.vehicle_of_scenario(n) == "satellite"
                and load_scenario(n).controller["name"] == "pd"]


@pytest.fixture
def satellite_always(monkeypatch):
    """The satellite's path even for short runs in a process without numba loaded (it is taken for long ones)."""
    from mjatt.vehicles.satellite import compiled_loop

    monkeypatch.setattr(compiled_loop, "MIN_SAMPLES", 0)


@pytest.mark.parametrize("name", SATELLITE_PD)
def test_every_satellite_pd_scenario_is_the_same_bits_compiled(name, monkeypatch, satellite_always):
    fast, slow = _both(monkeypatch, load_scenario(name, overrides=["duration=20", "control_rate=1000"]))
    assert fast.status == "completed" and _same(fast, slow) == []


@pytest.mark.parametrize("over,status", [
    (["initial.omega=[0.0, 0.0, 0.0]", "limits.max_rate=0.02"], "diverged"),   # the body rate, mid-slew
    (["controller.kd=[1e6, 1e6, 1e6]", "limits.max_rate=1e15"], "diverged"),    # unstable: MuJoCo's bad-state warning
], ids=["rate", "mujoco-warning"])
def test_a_satellite_run_ends_compiled_as_in_python(over, status, monkeypatch, satellite_always):
    sc = load_scenario("satellite-pd-saturation", overrides=["duration=5", "saturation=false", *over])
    fast, slow = _both(monkeypatch, sc)
    assert fast.status == status and _same(fast, slow) == [], (fast.message, slow.message)
    assert 1 < len(fast.times) < sc.n_samples + 1, fast.message


def test_a_short_satellite_run_without_numba_stays_in_python():
    """Loading numba costs a satellite run ~1 s: a short run in a fresh process neither takes the compiled
    path nor imports numba (a long one does)."""
    code = ("import sys; from mjatt import runner; from mjatt.scenario import load_scenario; "
            "f = runner.compiled_periods; taken = []; "
            "runner.compiled_periods = lambda *a: taken.append(f(*a)) or taken[-1]; "
            "runner.simulate(load_scenario('satellite-pd', overrides=['duration=%s', 'control_rate=1000']), progress=False); "
            "print(taken[0] is not None, 'numba' in sys.modules)")
    import subprocess
    import sys

    short = subprocess.run([sys.executable, "-c", code % "5"], capture_output=True, text=True, check=True)
    long = subprocess.run([sys.executable, "-c", code % "60"], capture_output=True, text=True, check=True)
    assert short.stdout.split() == ["False", "False"] and long.stdout.split() == ["True", "True"], (short, long)
