"""Each vehicle's control periods compiled (mjatt.vehicles.*.compiled_loop) against the runner's
Python loop: every shipped Crazyflie scenario, each way of stopping, disturbances, saturation, chunked
recordings — the same status, message, metrics and bits."""

from __future__ import annotations

from pathlib import Path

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


def _spy(monkeypatch) -> list:
    """Whether each run from now on was offered the compiled periods (a list that grows by one per run)."""
    taken = []
    make = runner.compiled_periods

    def spy(*a):
        f = make(*a)
        taken.append(f is not None)
        return f

    monkeypatch.setattr(runner, "compiled_periods", spy)
    return taken


def _same_recordings(fast, slow) -> bool:
    """Both recordings intact, with the same run information and signals."""
    a, b = read_recording(fast), read_recording(slow)
    return (a.integrity == b.integrity == "intact" and a.run_info == b.run_info and a.signals.keys() == b.signals.keys()
            and all(np.array_equal(a.signals[k], b.signals[k], equal_nan=True) for k in a.signals))


def _both(monkeypatch, scenario, **kw):
    """(compiled, Python loop) results of ``scenario``; the compiled path must have been taken."""
    taken = _spy(monkeypatch)
    fast = simulate(scenario, progress=False, **{k: v[0] for k, v in kw.items()})
    assert taken == [True], "the compiled periods were not used"
    assert fast.extra["engine"] == "single run, control periods compiled", fast.extra
    monkeypatch.setattr(runner, "COMPILED_PERIODS", False)
    slow = simulate(scenario, progress=False, **{k: v[1] for k, v in kw.items()})
    monkeypatch.setattr(runner, "COMPILED_PERIODS", True)
    assert slow.extra["engine"] == "single run, Python loop", slow.extra
    return fast, slow


def _ends_alike(monkeypatch, sc, status: str) -> None:
    """``sc`` ends with ``status`` (a divergence mid-run) compiled, and the same as in the Python loop."""
    fast, slow = _both(monkeypatch, sc)
    assert fast.status == status and _same(fast, slow) == [], (fast.message, slow.message)
    if status == "diverged":
        assert 1 < len(fast.times) < sc.n_samples + 1, fast.message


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
    _ends_alike(monkeypatch, load_scenario("crazyflie-pd-square-noise", overrides=["duration=3", *over]), status)


def test_a_chunked_recording_is_the_same_compiled(tmp_path, monkeypatch):
    sc = load_scenario("crazyflie-smc-square-noise", overrides=["duration=2", "recording.chunk=7"])
    fast, slow = _both(monkeypatch, sc, out=(tmp_path / "fast.rrd", tmp_path / "slow.rrd"))
    assert _same(fast, slow) == [] and _same_recordings(tmp_path / "fast.rrd", tmp_path / "slow.rrd")


def test_what_the_compiled_path_does_not_cover_runs_in_python(monkeypatch):
    """The open-loop law has no row kernel, a scene flies several vehicles: the Python loop, unchanged."""
    taken = _spy(monkeypatch)
    simulate(load_scenario("crazyflie-lqr-hover", overrides=["duration=0.5", "controller.name='quad_open_loop'"]),
             progress=False)
    assert taken == [False]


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
    _ends_alike(monkeypatch, load_scenario("satellite-pd-saturation", overrides=["duration=5", "saturation=false", *over]),
                status)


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


# ---- the winged cone: paper 004's four laws (controllers.hypersonic._law_step) --------------------------------
WINGED_CONE = [n for n in gp.scenario_names() if gp.vehicle_of_scenario(n) == "winged_cone"]


@pytest.mark.parametrize("name", WINGED_CONE)
def test_every_winged_cone_scenario_is_the_same_bits_compiled(name, monkeypatch):
    """Into the uncertainty window (20–30 s) of the cases that have one."""
    fast, slow = _both(monkeypatch, load_scenario(name, overrides=["duration=21"]))
    assert fast.status == slow.status and _same(fast, slow) == [], (fast.message, slow.message)


@pytest.mark.parametrize("over,status", [
    (["limits.max_rate=0.005"], "diverged"),                                      # the body rate
    (["initial.rates=[1.5, 0.0, 0.0]", "limits.max_rate=100.0", "saturation=false",
      "controller.c2=[1e-3, 1e-3, 1e-3]"], "diverged"),                           # the flight envelope at a read
    (["controller.lam=1000.0", "controller.psi2=0.001"], "diverged"),             # k overflows: a NaN command
    (["saturation=false"], "completed"),
    (["control_rate=500.0"], "completed"),                                        # 2 physics steps per period
], ids=["rate", "envelope", "nan-command", "unlimited", "500hz"])
def test_each_way_a_compiled_winged_cone_run_ends_is_the_python_loops(over, status, monkeypatch):
    _ends_alike(monkeypatch, load_scenario("hypersonic-ippdsc-small-platform", overrides=["duration=3", *over]), status)


def test_a_law_failing_mid_run_compiled_raises_as_in_python(tmp_path, monkeypatch):
    """The PPF expansion cannot cover the error (h → 0: no growth) at sample 4: the compiled loop hands the
    sample back and the runner's Python sample raises; the same exception, and the same closed recording."""
    sc = load_scenario("hypersonic-ippdsc-small-platform",
                       overrides=["duration=1", "controller.lam=1000.0", "controller.psi2=0.001", "controller.h=1e-12"])
    errors, taken = [], _spy(monkeypatch)
    for compiled_periods, out in ((True, tmp_path / "fast.rrd"), (False, tmp_path / "slow.rrd")):
        monkeypatch.setattr(runner, "COMPILED_PERIODS", compiled_periods)
        with pytest.raises(ArithmeticError) as e:
            simulate(sc, progress=False, out=out)
        errors.append(str(e.value))
    assert taken == [True, False] and errors[0] == errors[1] and "t = 0.004" in errors[0]
    assert _same_recordings(tmp_path / "fast.rrd", tmp_path / "slow.rrd")
    assert read_recording(tmp_path / "fast.rrd").run_info["status"] == "error"


def test_a_timed_disturbance_and_a_chunked_recording_are_the_same_compiled(tmp_path, monkeypatch):
    path = tmp_path / "disturbed.toml"
    path.write_text('extends = "hypersonic-ippdsc-small-platform"\nname = "disturbed"\nduration = 2.0\n'
                    "[recording]\nchunk = 7\n"
                    '[[disturbances]]\ntype = "constant"\ntorque = [2e5, -1e5, 5e4]\nstart = 0.5\nstop = 1.2\n')
    sc = load_scenario(str(path))
    fast, slow = _both(monkeypatch, sc, out=(tmp_path / "fast.rrd", tmp_path / "slow.rrd"))
    assert fast.status == "completed" and _same(fast, slow) == []
    assert np.abs(fast.signals["disturbance"]).max() == 2e5
    assert _same_recordings(tmp_path / "fast.rrd", tmp_path / "slow.rrd")


def test_the_python_aerodynamics_stay_in_the_python_loop(monkeypatch):
    taken = _spy(monkeypatch)
    simulate(load_scenario("hypersonic-ippdsc-small-platform", overrides=["duration=0.05", "plant.aero='python'"]),
             progress=False)
    assert taken == [False]


# -- numba's caches follow every file compiled in -------------------------------------------------------

def test_a_cache_is_dropped_when_a_dependency_of_a_dependency_changes(tmp_path):
    """numba compiles a callee's code into its caller's cache: the caller's cache goes when any file down
    the chain changes (here c, which only b declared), and stays when nothing changed."""
    from mjatt import jit

    if not jit.AVAILABLE:
        pytest.skip("numba not installed")
    a, b, c = (tmp_path / f"{n}.py" for n in "abc")
    for f in (a, b, c):
        f.write_text(f"# {f.stem}\n")
    jit.drop_stale(c)
    jit.drop_stale(b, c)
    cached = tmp_path / "__pycache__" / "a.f-1.py311.nbi"

    def cache_a():
        jit.drop_stale(a, b)
        cached.write_text("compiled")

    cache_a()
    jit.drop_stale(a, b)
    assert cached.exists()                     # nothing changed: kept
    c.write_text("# c, changed\n")
    jit.drop_stale(a, b)
    assert not cached.exists()                 # c changed: a's cache dropped
    assert jit.dependency_closure(a, b)[2:] == [b.resolve(), c.resolve()]


@pytest.mark.parametrize("vehicle, needs", [
    ("winged_cone", ("winged_cone_aero.py", "hypersonic.py", "compiled.py", "period_kernels.py", "jit.py")),
    ("crazyflie", ("quadrotor.py", "envelope.py", "period_kernels.py")),
    ("satellite", ("rotations.py", "pd.py", "period_kernels.py"))])
def test_each_compiled_loop_is_recompiled_when_any_file_it_compiles_in_changes(vehicle, needs):
    """The files whose digest guards each vehicle's cached loop include every file its code comes from
    (the winged cone's: the aerodynamic polynomials, through the law and the read)."""
    import importlib

    from mjatt import jit

    if not jit.AVAILABLE:
        pytest.skip("numba not installed")
    loop = importlib.import_module(f"mjatt.vehicles.{vehicle}.compiled_loop")
    assert loop._kernel() is not None
    owner = Path(loop.__file__).resolve()
    files = {f.name for f in jit.dependency_closure(owner, *jit._DEPENDS[owner])}
    assert set(needs) <= files, (vehicle, sorted(files))
