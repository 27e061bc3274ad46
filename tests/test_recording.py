"""Recordings: layout, exact round trip, and a crash loses at most one chunk."""

import subprocess
import sys
import textwrap

import numpy as np
import pytest

from mjatt import provenance
from mjatt.inspect import read_recording
from mjatt.runner import simulate
from mjatt.scenario import load_scenario


def test_round_trip_signals_and_times_exact(tmp_path):
    r = simulate(load_scenario("satellite-pd", overrides=["duration=15"]), out=tmp_path / "a.rrd")
    rec = read_recording(tmp_path / "a.rrd")
    assert np.array_equal(rec.times, r.times)
    for name, arr in r.signals.items():
        assert np.array_equal(rec.signals[name], arr), name
    assert rec.recompute_metrics().keys() == r.metrics.keys()
    for k, v in r.metrics.items():
        assert rec.stored_metrics[k] == v or (np.isnan(v) and np.isnan(rec.stored_metrics[k]))
        got = rec.recompute_metrics()[k]
        assert got == v or (np.isnan(v) and np.isnan(got))
    for ent in ["/satellite/attitude/quat", "/satellite/attitude/error_angle", "/satellite/attitude/q_e",
                "/satellite/rate/omega", "/satellite/wheels/speed", "/satellite/wheels/momentum",
                "/satellite/control/torque_cmd", "/satellite/control/torque_applied",
                "/world/satellite", "/world/satellite/wheel_x", "/scenario"]:
        assert ent in rec.entities, ent
    assert rec.scenario["controller"]["name"] == "pd"


def test_blueprint_stored(tmp_path):
    import rerun as rr

    simulate(load_scenario("satellite-pd", overrides=["duration=1"]), out=tmp_path / "b.rrd")
    assert rr.chunk.RrdReader(str(tmp_path / "b.rrd")).blueprints()


def test_crash_mid_run_keeps_flushed_chunks(tmp_path):
    """A process killed at t = 50 s (os._exit, no cleanup) leaves a file with every flushed chunk, and with
    what the run ran on (written when it started)."""
    out = tmp_path / "crash.rrd"
    script = textwrap.dedent(f"""
        import os
        from mjatt.controllers.pd import QuaternionPD
        from mjatt.runner import simulate
        from mjatt.scenario import load_scenario

        class Dies(QuaternionPD):
            def compute(self, t, state):
                if t >= 50.0:
                    os._exit(3)
                return super().compute(t, state)

        sc = load_scenario("satellite-pd", overrides=["recording.chunk=500"])
        simulate(sc, controller=Dies(reference=sc.make_reference()), out={str(out)!r})
    """)
    p = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert p.returncode == 3, p.stderr
    rec = read_recording(out)
    assert rec.run_info == {} and rec.integrity == "not closed"  # never closed
    assert rec.environment == provenance.environment()
    # chunks of 500 samples (5 s) were flushed up to t = 50 s: at most one chunk lost
    assert 45.0 - 1e-9 <= rec.times[-1] < 50.0
    assert len(rec.times) == round(rec.times[-1] * 100) + 1
    assert np.all(np.isfinite(rec.signals["omega"]))


def test_controller_exception_closes_recording(tmp_path):
    """An error inside a controller re-raises, and the file is closed with status 'error'."""
    import pytest

    from mjatt.controllers.pd import QuaternionPD

    class Breaks(QuaternionPD):
        def compute(self, t, state):
            if t >= 12.0:
                raise ZeroDivisionError("boom")
            return super().compute(t, state)

    sc = load_scenario("satellite-pd", overrides=["duration=20"])
    with pytest.raises(ZeroDivisionError):
        simulate(sc, controller=Breaks(reference=sc.make_reference()), out=tmp_path / "e.rrd")
    rec = read_recording(tmp_path / "e.rrd")
    assert rec.run_info["status"] == "error" and "boom" in rec.run_info["message"]
    assert len(rec.times) == 1200 and rec.times[-1] == 11.99


def test_what_is_known_is_not_recorded_and_inspect_restores_it(tmp_path):
    """No disturbance and no saturation: the all-zero disturbance and the demand (== command) are left out of
    the file; inspect gives them back exactly.  With a disturbance and saturation both are recorded."""
    r = simulate(load_scenario("satellite-pd", overrides=["duration=2"]), out=tmp_path / "a.rrd")
    rec = read_recording(tmp_path / "a.rrd")
    assert "/satellite/disturbance" not in rec.entities and "/satellite/control/torque_demand" not in rec.entities
    assert np.array_equal(rec.signals["disturbance"], r.signals["disturbance"]) and not r.signals["disturbance"].any()
    assert np.array_equal(rec.signals["torque_demand"], r.signals["torque_demand"])
    r = simulate(load_scenario("satellite-pd", overrides=["duration=2", "saturation=true",
                                                          'disturbances=[{type="constant", torque=[0.5, 0, 0], start=0.5}]']),
                 out=tmp_path / "b.rrd")
    rec = read_recording(tmp_path / "b.rrd")
    assert "/satellite/disturbance" in rec.entities and "/satellite/control/torque_demand" in rec.entities
    assert r.signals["disturbance"].any()
    for name in ("disturbance", "torque_demand", "torque_cmd"):
        assert np.array_equal(rec.signals[name], r.signals[name]), name


def test_decimated_recording(tmp_path):
    """[recording] every = k records every k-th sample and the last; the run's metrics (every sample) are
    stored unchanged, and inspect says the file is decimated."""
    r = simulate(load_scenario("satellite-pd", overrides=["duration=2.05", "recording.every=10"]),
                 out=tmp_path / "d.rrd")
    rec = read_recording(tmp_path / "d.rrd")
    assert len(r.times) == 206 and rec.decimated == 10
    assert np.array_equal(rec.times, np.concatenate([r.times[::10], r.times[-1:]]))
    assert np.array_equal(rec.signals["omega"], np.concatenate([r.signals["omega"][::10], r.signals["omega"][-1:]]))
    same = lambda a, b: a.keys() == b.keys() and all(repr(a[k]) == repr(b[k]) for k in a)  # NaN == NaN
    assert same(rec.stored_metrics, r.metrics)
    full = simulate(load_scenario("satellite-pd", overrides=["duration=2.05"]))
    assert same(full.metrics, r.metrics)


@pytest.mark.parametrize("name", ["satellite-pd", "crazyflie-lqr-square", "hypersonic-ippdsc-small-platform"])
def test_recorded_run_equals_unrecorded_run(tmp_path, name):
    """Derived signals are computed chunk by chunk for a recording (small chunks here) and once for
    the whole run without one: the run's signals and metrics are the same bits either way."""
    over = ["duration=1.5", "recording.chunk=7"]
    plain = simulate(load_scenario(name, overrides=over), out=None)
    recorded = simulate(load_scenario(name, overrides=over), out=tmp_path / "r.rrd")
    assert plain.signals.keys() == recorded.signals.keys()
    for k, a in plain.signals.items():
        assert a.tobytes() == recorded.signals[k].tobytes(), k
    assert repr(plain.metrics) == repr(recorded.metrics)
