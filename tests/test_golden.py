"""Golden outputs: every shipped scenario and scene, shortened, must give bit-identical results.

This is a **regression pin**, not a correctness check: ``tests/golden/metrics.json`` was written by this
file's ``--write`` mode from the code *before* a refactor, and a refactor changes shape, not numbers.
The physics and the laws are checked against independent references elsewhere (cross-checks, closed
forms, the papers' tables); here only "nothing moved" is asserted, to the last bit:

* every metric (compared as ``repr`` of the float, NaN equal to NaN);
* a SHA-256 digest of every logged signal array (float64 bytes, C order), so a change that leaves the
  metrics alone but moves a sample is caught too.  A signal added later is allowed; one that
  disappears or changes is not.

The digests hold for one machine's floating point (MuJoCo's C and numpy's kernels); CI runs on the
developers' machine.  Regenerate only when a change of numbers is intended and explained in its commit::

    python tests/test_golden.py --write      # every entry anew
    python tests/test_golden.py --add        # only scenarios and scenes that have no entry yet

An entry added with ``--add`` pins a *new* scenario or scene from the day it was added (its numbers are
checked independently elsewhere, e.g. the mixed scene against each vehicle's single run).

History: written before the plug-in refactor (issue 10), which passed it unchanged; the winged-cone
entries and the mixed-fleet scene were regenerated when the compiled aerodynamics became the default
(issue 11: largest change 7.4e-11 relative for metrics above 1e-9; the compiled path agrees with the
Python reference to ~1e-13 over a full run, tests/test_winged_cone_compiled.py).
"""

from __future__ import annotations

import hashlib
import json
import math
import re
import sys
import tempfile
from pathlib import Path

import numpy as np
import pytest

GOLDEN = Path(__file__).resolve().parent / "golden" / "metrics.json"
ROOT = Path(__file__).resolve().parent.parent

#: shortened horizons per vehicle [s]; winged-cone runs move their uncertainty window and α ramp into it
DURATION = {"satellite": 5.0, "crazyflie": 3.0, "winged_cone": 3.0}
WINGED_CONE_SHORT = ["plant.uncertainty_start=1.0", "plant.uncertainty_stop=2.0",
                     "reference.t_start=0.5", "reference.t_ramp=1.0"]
SCENE_DURATION = 3.0


def _scenario_names() -> list[str]:
    return sorted(p.stem for p in (ROOT / "mjatt" / "scenarios").glob("*.toml"))


def _scene_names() -> list[str]:
    return sorted(p.stem for p in (ROOT / "mjatt" / "scenes").glob("*.toml"))


def _num(v) -> str:
    v = float(v)
    return "nan" if math.isnan(v) else repr(v)


def _digest(arr) -> str:
    a = np.ascontiguousarray(np.asarray(arr, dtype=np.float64))
    return hashlib.sha256(a.tobytes()).hexdigest()[:24] + f":{a.shape}"


def _summary(result) -> dict:
    return {"status": result.status,
            "samples": int(len(result.times)),
            "metrics": {k: _num(v) for k, v in sorted(result.metrics.items())},
            "signals": {k: _digest(v) for k, v in sorted(result.signals.items())}}


def scenario_case(name: str, out: Path | None = None) -> dict:
    """The golden summary of shipped scenario ``name`` (shortened); a recording at ``out`` if given."""
    from mjatt.runner import simulate
    from mjatt.scenario import load_scenario

    vehicle = load_scenario(name).vehicle
    overrides = [f"duration={DURATION[vehicle]!r}"]
    if vehicle == "winged_cone":
        overrides += WINGED_CONE_SHORT
    result = simulate(load_scenario(name, overrides=overrides), progress=False, out=out)
    return _summary(result) | {"_metrics": result.metrics}


def scene_case(name: str, out: Path | None = None) -> dict:
    from mjatt.scene import load_scene, simulate_scene

    text = (ROOT / "mjatt" / "scenes" / f"{name}.toml").read_text(encoding="utf-8")
    text, n = re.subn(r"(?m)^duration\s*=.*$", f"duration = {SCENE_DURATION!r}", text)
    assert n == 1, f"scene {name}: expected one top-level duration line"
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / f"{name}.toml"
        path.write_text(text, encoding="utf-8")
        result = simulate_scene(load_scene(path), progress=False, out=out)
    return {"status": result.status,
            "vehicles": {v: _summary(r) | {"_metrics": r.metrics} for v, r in sorted(result.runs.items())}}


def _same_metrics(a: dict, b: dict) -> bool:
    return a.keys() == b.keys() and all(_num(a[k]) == _num(b[k]) for k in a)


def _check_recording(path: Path, runs: dict) -> None:
    """``mjatt inspect``'s reading of the run's recording: every vehicle's stored metrics and the metrics
    recomputed from its logged signals equal the run's own, bit for bit."""
    from mjatt.inspect import read_recording

    rec = read_recording(path)
    assert rec.run_info.get("status") in ("completed", "diverged")
    assert {tr.name for tr in rec.tracks} == set(runs) or len(runs) == 1
    for tr in rec.tracks:
        want = runs[tr.name] if tr.name in runs else next(iter(runs.values()))
        assert _same_metrics(tr.stored_metrics, want), f"{path.name}/{tr.name}: stored metrics"
        assert _same_metrics(tr.recompute_metrics(), want), f"{path.name}/{tr.name}: recomputed metrics"


def _load() -> dict:
    return json.loads(GOLDEN.read_text(encoding="utf-8"))


def _compare(got: dict, want: dict, where: str) -> None:
    assert got["status"] == want["status"], where
    assert got["samples"] == want["samples"], where
    assert got["metrics"] == want["metrics"], f"{where}: metrics moved"
    for sig, digest in want["signals"].items():
        assert sig in got["signals"], f"{where}: signal {sig!r} is no longer logged"
        assert got["signals"][sig] == digest, f"{where}: signal {sig!r} changed"


def test_golden_covers_every_shipped_scenario_and_scene():
    golden = _load()
    assert sorted(golden["scenarios"]) == _scenario_names()
    assert sorted(golden["scenes"]) == _scene_names()


@pytest.mark.parametrize("name", _scenario_names())
def test_scenario_bit_identical_and_inspectable(name, tmp_path):
    """Golden numbers, and ``mjatt inspect`` of the run's recording recomputes the run's metrics."""
    want = _load()["scenarios"].get(name)
    assert want is not None, f"no golden entry for scenario {name!r} (python tests/test_golden.py --add)"
    got = scenario_case(name, out=tmp_path / "run.rrd")
    _compare(got, want, name)
    _check_recording(tmp_path / "run.rrd", {"_": got["_metrics"]})


@pytest.mark.parametrize("name", _scene_names())
def test_scene_bit_identical_and_inspectable(name, tmp_path):
    want = _load()["scenes"].get(name)
    assert want is not None, f"no golden entry for scene {name!r} (python tests/test_golden.py --add)"
    got = scene_case(name, out=tmp_path / "scene.rrd")
    assert got["status"] == want["status"]
    assert sorted(got["vehicles"]) == sorted(want["vehicles"])
    for v in want["vehicles"]:
        _compare(got["vehicles"][v], want["vehicles"][v], f"{name}/{v}")
    _check_recording(tmp_path / "scene.rrd", {v: r["_metrics"] for v, r in got["vehicles"].items()})


def _write(only_missing: bool = False) -> None:
    out = _load() if only_missing and GOLDEN.is_file() else {"scenarios": {}, "scenes": {}}
    for name in _scenario_names():
        if name not in out["scenarios"]:
            print("scenario", name, flush=True)
            out["scenarios"][name] = {k: v for k, v in scenario_case(name).items() if k != "_metrics"}
    for name in _scene_names():
        if name not in out["scenes"]:
            print("scene", name, flush=True)
            case = scene_case(name)
            out["scenes"][name] = {"status": case["status"], "vehicles": {
                v: {k: x for k, x in r.items() if k != "_metrics"} for v, r in case["vehicles"].items()}}
    GOLDEN.parent.mkdir(exist_ok=True)
    GOLDEN.write_text(json.dumps(out, indent=1, sort_keys=True) + "\n", encoding="utf-8")
    print(f"wrote {GOLDEN}")


if __name__ == "__main__":
    if sys.argv[1:] not in (["--write"], ["--add"]):
        sys.exit("usage: python tests/test_golden.py --write | --add")
    _write(only_missing=sys.argv[1:] == ["--add"])
