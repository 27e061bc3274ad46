"""Golden outputs: every shipped scenario and scene, shortened, must give the pinned numbers on any machine.

This is a **regression pin**, not a correctness check (the physics and the laws are checked against
independent references elsewhere: cross-checks, closed forms, the papers' tables).  It asserts "nothing
moved" with a tolerance that holds across CPUs — numpy and glibc's libm pick SIMD kernels per CPU and
differ in the last bits — and still catches a real change; ``tests/golden_pins.py`` says what is stored,
how a deviation is measured and where the tolerance comes from.  Bit-identity that does not depend on
the machine is asserted bit-exact within one process: here the same run twice; elsewhere serial = local
pool = Ray (test_sweep), recorded = unrecorded (test_recording), ``run --from`` = the original
(test_reproduce), and the recording's metrics = the run's (below).

Regenerate only when a change of numbers is intended and explained in its commit::

    python tests/test_golden.py --write      # every entry anew
    python tests/test_golden.py --add        # only scenarios and scenes that have no entry yet
    python tests/test_golden.py --check      # compare this process's CPU path with the pins (exit 1: moved)
    python tests/test_golden.py --floor      # the deviation between the CPU paths of this machine

History: the first pins (bit-exact digests, issue 10) were written before the plug-in refactor, which
passed them unchanged; the winged-cone entries and the mixed-fleet scene were regenerated when the
compiled aerodynamics became the default (issue 11: 7.4e-11 relative at most).  Issue 18 replaced the
digests, which held on one machine only, with these toleranced values, written by the same code on a
machine without AVX-512 (numpy X86_V3).  The digest-era metrics (1 177, written on an AVX-512 machine)
deviate from them by at most 0.44 x their case's floor (crazyflie-pd-square-noise max_y: 7.3e-15), and
MuJoCo 4.1.0 and 4.2.0 give the same bits for every case here.  Issue 20 re-wrote the winged-cone entries
(``--add`` after removing them) when the aerodynamic polynomials' integer powers became products instead of
pow(): every winged-cone quantity moved by at most 2.1e-10 of its scale (hypersonic-ippdsc-frozen's NDO
estimate; the polynomials cancel heavily), beyond the tolerance of the two PPSMC cases only (their
deflection commands: 3.7e-11 and 9.9e-11).
"""

from __future__ import annotations

import json
import math
import os
import pickle
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
import golden_pins as gp  # noqa: E402


@pytest.fixture(scope="module")
def pins() -> gp.Pins:
    return gp.Pins.load()


def _check_recording(path: Path, runs: dict) -> None:
    """``mjatt inspect``'s reading of the run's recording: every vehicle's stored metrics and the metrics
    recomputed from its logged signals equal the run's own, bit for bit (one process, one machine)."""
    from mjatt.inspect import read_recording

    rec = read_recording(path)
    assert rec.run_info.get("status") in ("completed", "diverged")
    assert {tr.name for tr in rec.tracks} == set(runs) or len(runs) == 1
    for tr in rec.tracks:
        want = runs[tr.name] if tr.name in runs else next(iter(runs.values()))
        for what, got in (("stored", tr.stored_metrics), ("recomputed", tr.recompute_metrics())):
            assert got.keys() == want.keys(), f"{path.name}/{tr.name}: {what} metrics"
            assert all(gp._num(got[k]) == gp._num(want[k]) for k in want), f"{path.name}/{tr.name}: {what} metrics"


def test_pins_cover_every_shipped_scenario_and_scene(pins):
    cases = pins.doc["cases"]
    assert sorted(k.split(":", 1)[1] for k in cases if k.startswith("scenario:")) == gp.scenario_names()
    assert sorted({k.split(":", 1)[1].split("/")[0] for k in cases if k.startswith("scene:")}) == gp.scene_names()


def test_every_case_has_a_measured_floor_and_a_tolerance_at_most_100_times_it(pins):
    assert 1 <= gp.FACTOR <= 100 and pins.doc["factor"] == gp.FACTOR
    assert set(pins.doc["cpu_paths"]) == {label for label, _ in gp.cpu_paths(every=True)} or pins.doc["cpu_paths"]
    for key, entry in pins.doc["cases"].items():
        assert float(entry["floor"]) >= 0 and entry["floor_at"], key
        assert gp.tolerance(entry) == gp.FACTOR * max(float(entry["floor"]), gp.MIN_FLOOR), key


@pytest.mark.parametrize("name", gp.scenario_names())
def test_scenario_pinned_and_inspectable(name, pins, tmp_path):
    """Pinned numbers, and ``mjatt inspect`` of the run's recording recomputes the run's metrics."""
    result = gp.run_scenario(name, out=tmp_path / "run.rrd")
    bad = gp.failures(gp.scenario_key(name), gp.Run.of(result, result.scenario.vehicle), pins)
    assert not bad, "\n".join(bad)
    _check_recording(tmp_path / "run.rrd", {"_": result.metrics})


@pytest.mark.parametrize("name", gp.scene_names())
def test_scene_pinned_and_inspectable(name, pins, tmp_path):
    result = gp.run_scene(name, out=tmp_path / "scene.rrd")
    runs = gp.scene_keys(name, result)
    assert sorted(runs) == sorted(k for k in pins.doc["cases"] if k.startswith(f"scene:{name}/"))
    bad = [line for key, run in runs.items() for line in gp.failures(key, run, pins)]
    assert not bad, "\n".join(bad)
    _check_recording(tmp_path / "scene.rrd", {v: r.metrics for v, r in result.runs.items()})


@pytest.mark.slow
def test_pins_hold_on_every_other_cpu_path():
    """The machine set to each lower SIMD level numpy can run at (and to the libm, numba and OpenBLAS code of a
    CPU without FMA/AVX2) still matches the pins: what a machine without those extensions sees.  The paths
    run side by side, each in a process of its own."""
    runs = {label: subprocess.Popen([sys.executable, __file__, "--check"], env=os.environ | env,
                                    stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            for label, env in gp.cpu_paths()}
    failed = []
    for label, proc in runs.items():
        out, err = proc.communicate(timeout=1200)
        if proc.returncode != 0:
            failed.append(f"{label}:\n{out[-6000:]}\n{err[-3000:]}")
    assert not failed, "\n".join(failed)


# -- the tolerance catches real changes -------------------------------------------------------------------

BASE = "satellite-pd"


@pytest.fixture(scope="module")
def base_run():
    r = gp.run_scenario(BASE)
    return gp.Run.of(r, r.scenario.vehicle)


def test_same_run_twice_is_bit_identical_for_every_vehicle():
    """Within one process the same scenario and seed give the same bits (every vehicle of the registry,
    on its noisiest shipped scenario when it has one)."""
    from mjatt import vehicles

    for vehicle in vehicles.names():
        names = [n for n in gp.scenario_names() if gp.vehicle_of_scenario(n) == vehicle]
        name = next((n for n in names if "noise" in n), names[0])
        a, b = gp.run_scenario(name), gp.run_scenario(name)
        assert a.status == b.status and np.array_equal(a.times, b.times), name
        assert all(gp._num(a.metrics[k]) == gp._num(b.metrics[k]) for k in a.metrics), name
        for sig in a.signals:
            assert np.array_equal(a.signals[sig], b.signals[sig], equal_nan=True), f"{name}: {sig}"


def test_unchanged_run_has_no_failures(base_run, pins):
    assert gp.failures(gp.scenario_key(BASE), base_run, pins) == []


#: (scenario, gain, its value): laws whose cases have a floor well below 1e-9.  The satellite cases' floors
#: are ~1e-10 (libm's last-bit differences grow there within 0.5 s, while a 1-ulp change of the initial
#: rate dies out; the wheels reach ~3e5 rad/s), so a 1e-9 change is at their edge: satellite-pd's kp
#: x (1 + 1e-9) moves control_effort by 1.76e-9 of its scale against the case's tolerance 1.48e-9.
GAIN_CHANGES = [("hinf-proposed", "b1", 20.0), ("crazyflie-pd-square", "kp_pos", [5.0, 5.0, 10.0])]


@pytest.mark.parametrize("name,gain,value", GAIN_CHANGES, ids=[f"{n}:{g}" for n, g, _ in GAIN_CHANGES])
def test_a_1e9_relative_change_of_one_gain_is_caught(name, gain, value, pins):
    from mjatt import controllers
    from mjatt.scenario import load_scenario

    law = load_scenario(name).controller
    flown = law.get(gain, controllers.REGISTRY[law["name"]][0].PARAMS[gain].default)
    assert list(np.atleast_1d(flown)) == list(np.atleast_1d(value))  # the value the case flies with
    changed = [v * (1 + 1e-9) for v in value] if isinstance(value, list) else value * (1 + 1e-9)
    r = gp.run_scenario(name, overrides=[f"controller.{gain}={changed!r}"])
    bad = gp.failures(gp.scenario_key(name), gp.Run.of(r, r.scenario.vehicle), pins)
    assert any(" signal " in line for line in bad) and any(" metric " in line for line in bad), bad


def test_a_flipped_sign_in_one_logged_signal_is_caught(base_run, pins):
    run = gp.Run(base_run.vehicle, base_run.status, base_run.times, base_run.metrics,
                 dict(base_run.signals, q_e=base_run.signals["q_e"] * np.array([1.0, -1.0, 1.0])))
    bad = gp.failures(gp.scenario_key(BASE), run, pins)
    assert bad and all("signal q_e" in line for line in bad), bad


def test_a_signal_shifted_by_one_sample_is_caught(base_run, pins):
    shifted = np.r_[base_run.signals["omega"][:1], base_run.signals["omega"][:-1]]
    run = gp.Run(base_run.vehicle, base_run.status, base_run.times, base_run.metrics,
                 dict(base_run.signals, omega=shifted))
    bad = gp.failures(gp.scenario_key(BASE), run, pins)
    assert bad and all("signal omega" in line for line in bad), bad


def test_a_shifted_time_axis_and_a_new_status_are_caught(base_run, pins):
    run = gp.Run(base_run.vehicle, "diverged", base_run.times + 1e-3, base_run.metrics, base_run.signals)
    bad = gp.failures(gp.scenario_key(BASE), run, pins)
    assert any("status" in line for line in bad) and any("sample times moved" in line for line in bad), bad


# -- the command line: --write, --add, --check, --floor --------------------------------------------------

def _progress(name: str) -> None:
    print(f"  {name}", file=sys.stderr, flush=True)


def _check() -> int:
    t0 = time.perf_counter()
    runs, stored = gp.all_runs(), gp.Pins.load()
    bad = [line for key, run in runs.items() for line in gp.failures(key, run, stored)]
    bad += [f"{key}: pinned but not run" for key in sorted(set(stored.doc["cases"]) - set(runs))]
    print(f"{gp.environment_label()}: {len(runs)} cases in {time.perf_counter() - t0:.0f} s, "
          f"{len(bad)} quantities beyond their case's tolerance")
    print("\n".join(bad))
    return 1 if bad else 0


def _other_paths(skip: set[str]) -> tuple[dict[str, dict], dict[str, dict]]:
    """Every case on each other CPU path of this machine, each path in its own process."""
    envs, runs = {}, {}
    with tempfile.TemporaryDirectory() as tmp:
        for i, (label, env) in enumerate(gp.cpu_paths(every=True)):
            print(f"{label}: {env}", file=sys.stderr, flush=True)
            path = Path(tmp) / f"{i}.pkl"
            subprocess.run([sys.executable, __file__, "--dump", str(path), *sorted(skip)],
                           env=os.environ | env, check=True)
            with open(path, "rb") as fh:
                envs[label], runs[label] = env, pickle.load(fh)
    return envs, runs


def _floor_report(stored: gp.Pins) -> int:
    cases = stored.doc["cases"]
    print(f"floors stored in {gp.PINS_JSON.name} (FACTOR = {gp.FACTOR}, MIN_FLOOR = {gp.MIN_FLOOR:g}); "
          f"CPU paths: {json.dumps(stored.doc['cpu_paths'])}")
    for key, e in sorted(cases.items(), key=lambda kv: -float(kv[1]["floor"])):
        print(f"  {float(e['floor']):9.3g}  tolerance {gp.tolerance(e):9.3g}  {key}  ({e['floor_at']})")
    tols = np.array([gp.tolerance(e) for e in cases.values()])
    print(f"{len(cases)} cases; floor max {max(float(e['floor']) for e in cases.values()):.3g}; "
          f"tolerance median {np.median(tols):.3g}; {int((tols < 1e-9).sum())} cases with a tolerance below 1e-9")
    return 0


def main(argv: list[str]) -> int:
    if argv[:1] == ["--check"]:
        return _check()
    if argv[:1] == ["--dump"] and len(argv) >= 2:
        with open(argv[1], "wb") as fh:
            pickle.dump(gp.all_runs(skip=set(argv[2:])), fh)
        return 0
    if argv == ["--floor"]:
        return _floor_report(gp.Pins.load())
    if argv in (["--write"], ["--add"]):
        keep = gp.Pins.load() if argv == ["--add"] else None
        have = {k.split(":", 1)[1].split("/")[0] for k in keep.doc["cases"]} if keep else set()
        runs = gp.all_runs(progress=_progress, skip=have)
        envs, paths = _other_paths(have)
        floors = gp.floors(runs, paths)
        gp.write(runs, floors, envs, note=f"written by tests/test_golden.py {argv[0]} on {gp.environment_label()}",
                 keep=keep)
        print(f"wrote {len(runs)} cases to {gp.PINS_JSON} and {gp.PINS_NPZ}")
        return _floor_report(gp.Pins.load())
    print("usage: python tests/test_golden.py --write | --add | --check | --floor", file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
