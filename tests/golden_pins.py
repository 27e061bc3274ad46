"""Regression pins that mean "nothing moved" on any machine.

Every shipped scenario and scene is flown shortened; its status, sample count, metrics and a compact
copy of every logged signal are stored in ``tests/golden/`` and compared with a stated tolerance:

* ``pins.json``: per case the status, the sample count, every metric (``repr``: exact), and per signal
  its shape and scale (the largest ``|x|`` over all its components and samples);
* ``pins.npz``: per signal the values at about 64 evenly spaced rows, the last row and each component's
  extreme rows; per case the sample times at the evenly spaced rows.

**The deviation of a quantity** is measured relative to the quantity's own scale:

* a signal: ``max |got[rows] - want| / scale`` over its pinned rows, and the change of its scale
  relative to the scale (a spike between pinned rows moves the scale).  A vector's components share
  the vector's scale, because a rotation mixes them: a component that is zero by symmetry carries
  rounding noise of the size of the whole vector.  A signal whose scale is zero must stay exactly zero.
* a metric: ``|got - want| / max(|want|, source scale)``.  A metric of one component of a vector
  (the winged cone's ``max_beta``, the Crazyflie's ``rms_y``) has the scale of the vector it summarises
  (``METRIC_SOURCES``): in a longitudinal manoeuvre ``max_beta`` is rounding noise, ~1e-17 rad, that
  moves by its own size between CPUs while the attitude error it belongs to is ~0.2 rad.
* times and sample counts, statuses: exact.

**Tolerance** (:func:`tolerance`): per case, ``FACTOR`` times the case's floor, the largest deviation of
any of its quantities between the CPU paths this machine can be set to (:func:`cpu_paths`), measured by
``python tests/test_golden.py --write`` (every case under each path, each in its own process) and stored
in ``pins.json`` with the path that set it.  The module's
tests also show that the tolerance still catches a 1e-9 relative change of one law's gain, a flipped
sign in one logged signal and a signal shifted by one sample.
"""

from __future__ import annotations

import json
import math
import os
import re
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
PINS_JSON = HERE / "golden" / "pins.json"
PINS_NPZ = HERE / "golden" / "pins.npz"

#: Each case's tolerance is FACTOR x its floor: the largest deviation of any of its quantities between
#: this machine's CPU paths (:func:`cpu_paths`), measured when the pins are written and stored with them
#: (a case whose last-bit differences grow — switching laws, the satellites, whose wheels reach ~3e5
#: rad/s — has a larger floor than a smooth one).  A floor below MIN_FLOOR counts as MIN_FLOOR: paths that agree
#: to the last bit here may not on a CPU with other kernels.
FACTOR = 10
MIN_FLOOR = 1e-14


def tolerance(entry: dict) -> float:
    return FACTOR * max(float(entry["floor"]), MIN_FLOOR)


#: quantities of one component of a vector (a metric, or a signal split off the vector): their scale is
#: at least the vector's (times a unit factor), as for a vector's components.  In a longitudinal
#: manoeuvre the winged cone's ``max_beta`` is rounding noise, ~1e-17 rad, that moves by its own size
#: between CPUs while the attitude error it belongs to is ~0.2 rad; so is the Crazyflie's yaw error
#: on a square flown at constant yaw.  A quantity not listed is compared relative to its own scale.
DEG = 180.0 / math.pi
SOURCES = {
    "winged_cone": {re.compile(r"metric (rms|max)_(alpha|beta|mu)(_window|_ramp|_pre_window)?"): ("attitude_error", 1.0),
                    re.compile(r"metric tv_d[ear]"): ("deflection", 1.0)},
    "crazyflie": {re.compile(r"metric (rms|max)_([xyz]|pos_error)"): ("pos_error", 1.0),
                  re.compile(r"metric torque_effort"): ("wrench_cmd", 1.0),
                  re.compile(r"metric rms_(tilt|yaw_error)_deg"): ("euler", DEG),
                  re.compile(r"(signal|scale) (yaw_error|tilt)"): ("euler", 1.0)},
}

#: shortened horizons per vehicle [s]; winged-cone runs move their uncertainty window and α ramp into it
DURATION = {"satellite": 5.0, "crazyflie": 3.0, "winged_cone": 3.0}
WINGED_CONE_SHORT = ["plant.uncertainty_start=1.0", "plant.uncertainty_stop=2.0",
                     "reference.t_start=0.5", "reference.t_ramp=1.0"]
SCENE_DURATION = 3.0
EVEN_ROWS = 64


@dataclass
class Run:
    """What one vehicle's run gives the pins (a single run, or one vehicle of a scene)."""

    vehicle: str
    status: str
    times: np.ndarray
    metrics: dict
    signals: dict = field(default_factory=dict)

    @classmethod
    def of(cls, result, vehicle: str) -> "Run":
        return cls(vehicle, result.status, np.asarray(result.times, dtype=np.float64),
                   dict(result.metrics), {k: np.asarray(v, dtype=np.float64) for k, v in result.signals.items()})


def scenario_names() -> list[str]:
    return sorted(p.stem for p in (ROOT / "mjatt" / "scenarios").glob("*.toml"))


def scene_names() -> list[str]:
    return sorted(p.stem for p in (ROOT / "mjatt" / "scenes").glob("*.toml"))


def run_scenario(name: str, out: Path | None = None, overrides: list[str] = (), controller=None):
    """Shipped scenario ``name``, shortened; the runner's result (recorded at ``out`` if given)."""
    from mjatt.runner import simulate
    from mjatt.scenario import load_scenario

    vehicle = load_scenario(name).vehicle
    over = [f"duration={DURATION[vehicle]!r}"] + (WINGED_CONE_SHORT if vehicle == "winged_cone" else [])
    scenario = load_scenario(name, overrides=over + list(overrides))
    return simulate(scenario, controller=controller, progress=False, out=out)


def run_scene(name: str, out: Path | None = None):
    from mjatt.scene import load_scene, simulate_scene

    text = (ROOT / "mjatt" / "scenes" / f"{name}.toml").read_text(encoding="utf-8")
    text, n = re.subn(r"(?m)^duration\s*=.*$", f"duration = {SCENE_DURATION!r}", text)
    assert n == 1, f"scene {name}: expected one top-level duration line"
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / f"{name}.toml"
        path.write_text(text, encoding="utf-8")
        return simulate_scene(load_scene(path), progress=False, out=out)


def vehicle_of_scenario(name: str) -> str:
    from mjatt.scenario import load_scenario

    return load_scenario(name).vehicle


def scenario_key(name: str) -> str:
    return f"scenario:{name}"


def scene_keys(name: str, result) -> dict[str, Run]:
    return {f"scene:{name}/{v}": Run.of(r, r.scenario.vehicle) for v, r in sorted(result.runs.items())}


def all_runs(progress=None, skip: set[str] = frozenset()):
    """Every pinned case: ``{key: Run}`` (no recordings); scenarios and scenes named in ``skip`` left out."""
    runs = {}
    for name in scenario_names():
        if name in skip:
            continue
        if progress:
            progress(name)
        r = run_scenario(name)
        runs[scenario_key(name)] = Run.of(r, r.scenario.vehicle)
    for name in scene_names():
        if name in skip:
            continue
        if progress:
            progress(name)
        runs.update(scene_keys(name, run_scene(name)))
    return runs


# -- what is stored -----------------------------------------------------------------------------------

def _num(v) -> str:
    v = float(v)
    return "nan" if math.isnan(v) else repr(v)


def _scale(a: np.ndarray) -> float:
    finite = a[np.isfinite(a)]
    return float(np.max(np.abs(finite))) if finite.size else 0.0


def even_rows(n: int) -> np.ndarray:
    k = max(1, n // EVEN_ROWS)
    return np.unique(np.r_[np.arange(0, n, k), n - 1]).astype(np.int64)


def signal_rows(a: np.ndarray) -> np.ndarray:
    """The pinned rows of a signal: evenly spaced, the last, and each component's extremes."""
    flat = a.reshape(len(a), -1)
    with np.errstate(invalid="ignore"):
        safe = np.where(np.isfinite(flat), flat, 0.0)
    ext = np.r_[np.argmax(safe, axis=0), np.argmin(safe, axis=0)] if len(a) else np.array([], dtype=np.int64)
    return np.unique(np.r_[even_rows(len(a)), ext]).astype(np.int64)


def pin(run: Run) -> tuple[dict, dict]:
    """The JSON entry and the arrays of one run."""
    entry = {"vehicle": run.vehicle, "status": run.status, "samples": int(len(run.times)),
             "metrics": {k: _num(v) for k, v in sorted(run.metrics.items())},
             "signals": {k: {"shape": list(v.shape), "scale": _num(_scale(v))} for k, v in sorted(run.signals.items())}}
    arrays = {"times": run.times[even_rows(len(run.times))]}
    for k, v in run.signals.items():
        rows = signal_rows(v)
        arrays[f"{k}|rows"], arrays[f"{k}|values"] = rows, v[rows]
    return entry, arrays


def floors(runs: dict[str, Run], paths: dict[str, dict[str, Run]]) -> dict[str, tuple[float, str]]:
    """Per case: the largest deviation of any quantity between ``runs`` and the same cases run on each
    other CPU path (``{label: runs}``), and where it was (path, quantity)."""
    out = {}
    for key, run in runs.items():
        entry, arrays = pin(run)
        entry = json.loads(json.dumps(entry))  # as stored
        worst = (0.0, "every path gives the same bits")
        for label, other in paths.items():
            dev, exact = deviations(other[key], entry, arrays)
            if exact:
                raise RuntimeError(f"{key} on {label}: {'; '.join(exact)}")
            for q, d in dev.items():
                if d > worst[0]:
                    worst = (d, f"{label}: {q}")
        out[key] = worst
    return out


def write(runs: dict[str, Run], case_floors: dict[str, tuple[float, str]], paths: dict[str, dict],
          note: str = "", keep: "Pins | None" = None) -> None:
    """Store the pins of ``runs`` with their floors (and every entry of ``keep`` that ``runs`` has no new
    value for)."""
    entries = dict(keep.doc["cases"]) if keep else {}
    arrays = {k: v for k, v in keep.arrays.items() if k.split("|")[0] not in runs} if keep else {}
    for key, run in sorted(runs.items()):
        entries[key], arr = pin(run)
        entries[key]["floor"], entries[key]["floor_at"] = _num(case_floors[key][0]), case_floors[key][1]
        arrays.update({f"{key}|{k}": v for k, v in arr.items()})
    PINS_JSON.parent.mkdir(exist_ok=True)
    doc = {"format": 2, "note": note, "factor": FACTOR, "min_floor": MIN_FLOOR, "cpu_paths": paths,
           "cases": entries}
    PINS_JSON.write_text(json.dumps(doc, indent=1, sort_keys=True) + "\n", encoding="utf-8")
    np.savez_compressed(PINS_NPZ, **arrays)


@dataclass
class Pins:
    doc: dict
    arrays: dict

    @classmethod
    def load(cls) -> "Pins":
        with np.load(PINS_NPZ) as z:
            arrays = {k: z[k] for k in z.files}
        return cls(json.loads(PINS_JSON.read_text(encoding="utf-8")), arrays)

    def stored(self, key: str) -> tuple[dict, dict]:
        prefix = f"{key}|"
        return self.doc["cases"][key], {k[len(prefix):]: v for k, v in self.arrays.items() if k.startswith(prefix)}


# -- comparison -----------------------------------------------------------------------------------------

def source_scale(vehicle: str, quantity: str, scales: dict[str, float]) -> float:
    """The scale of the vector ``quantity`` (``"metric NAME"``, ``"signal NAME"``) belongs to (SOURCES)."""
    for pattern, (source, unit) in SOURCES.get(vehicle, {}).items():
        if pattern.fullmatch(quantity) and source in scales:
            return unit * scales[source]
    return 0.0


def _rel(got: float, want: float, floor: float) -> float:
    if math.isnan(want) or math.isnan(got):
        return 0.0 if math.isnan(want) and math.isnan(got) else math.inf
    if got == want:
        return 0.0
    denom = max(abs(want), floor)
    return abs(got - want) / denom if denom > 0 else math.inf


def deviations(run: Run, entry: dict, arrays: dict) -> tuple[dict[str, float], list[str]]:
    """Every pinned quantity's deviation (relative to its scale) and the exact mismatches (status,
    sample count, times, missing signals) of ``run`` against its stored pins."""
    exact = []
    if run.status != entry["status"]:
        exact.append(f"status {run.status!r}, pinned {entry['status']!r}")
    if len(run.times) != entry["samples"]:
        exact.append(f"{len(run.times)} samples, pinned {entry['samples']}")
    elif not np.array_equal(run.times[even_rows(len(run.times))], arrays["times"]):
        exact.append("sample times moved")
    dev = {}
    scales = {k: float(s["scale"]) for k, s in entry["signals"].items()}
    for m, want in entry["metrics"].items():
        if m not in run.metrics:
            exact.append(f"metric {m!r} is no longer reported")
            continue
        q = f"metric {m}"
        dev[q] = _rel(float(run.metrics[m]), float(want), source_scale(run.vehicle, q, scales))
    for sig, spec in entry["signals"].items():
        got = run.signals.get(sig)
        if got is None:
            exact.append(f"signal {sig!r} is no longer logged")
            continue
        if list(got.shape) != spec["shape"]:
            exact.append(f"signal {sig!r} has shape {list(got.shape)}, pinned {spec['shape']}")
            continue
        rows, want = arrays[f"{sig}|rows"], arrays[f"{sig}|values"]
        scale = max(scales[sig], source_scale(run.vehicle, f"signal {sig}", scales))
        diff = np.abs(got[rows] - want)
        same_nan = np.isnan(got[rows]) & np.isnan(want)
        diff = np.where(same_nan, 0.0, diff)
        worst = float(np.max(diff)) if diff.size else 0.0
        if math.isnan(worst):
            worst = math.inf
        dev[f"signal {sig}"] = (worst / scale if scale > 0 else (0.0 if worst == 0 else math.inf))
        dev[f"scale {sig}"] = _rel(_scale(got), scales[sig], source_scale(run.vehicle, f"scale {sig}", scales))
    return dev, exact


def failures(key: str, run: Run, pins: Pins) -> list[str]:
    """What moved beyond the case's tolerance, one line each (empty: nothing moved)."""
    if key not in pins.doc["cases"]:
        return [f"{key}: no pinned entry (python tests/test_golden.py --add)"]
    entry, arrays = pins.stored(key)
    dev, exact = deviations(run, entry, arrays)
    tol = tolerance(entry)
    lines = [f"{key}: {e}" for e in exact]
    lines += [f"{key}: {q} moved {d:.3g} of its scale (tolerance {tol:.3g} = {FACTOR} x floor)"
              for q, d in sorted(dev.items()) if not d <= tol]
    return lines


# -- the CPU paths --------------------------------------------------------------------------------------

def numpy_levels() -> list[tuple[str, str]]:
    """(label, NPY_DISABLE_CPU_FEATURES) for every SIMD level below the machine's highest that numpy can be
    set to: on x86 the dispatched groups X86_V4 / X86_V3 turned off from the top; elsewhere every
    dispatched target off (numpy's baseline)."""
    from numpy._core import _multiarray_umath as mu

    enabled = [t for t in mu.__cpu_dispatch__ if mu.__cpu_features__.get(t)]
    if "X86_V3" in enabled:
        off = [t for t in enabled if t.startswith("AVX512")]  # the targets above X86_V4 go with it
        levels = []
        for group, remains in (("X86_V4", "X86_V3"), ("X86_V3", "X86_V2")):
            if group in enabled:
                off.append(group)
                levels.append((f"numpy {remains}", " ".join(off)))
        return levels
    return [("numpy baseline", " ".join(enabled))] if enabled else []


#: glibc's libm picks FMA / AVX2 variants of sin, cos, atan2, exp, log … on CPUs that have them (their
#: results differ in the last bit); this tunable makes it take the variants of a CPU without them.
#: numba compiles for the host CPU unless NUMBA_CPU_NAME says otherwise.  MuJoCo's own code has no
#: runtime dispatch (its wheel is built for AVX without FMA and never asks the CPU).
OLD_LIBM = {"GLIBC_TUNABLES": "glibc.cpu.hwcaps=-AVX2,-FMA,-AVX", "NUMBA_CPU_NAME": "generic"}
#: OpenBLAS (numpy's matrix products: the fractional operators' history sums) picks its kernels per CPU
#: (Haswell, Zen, SkylakeX, …); Sandybridge's are those of an AVX CPU without FMA
OLD_BLAS = {"OPENBLAS_CORETYPE": "Sandybridge"}


def cpu_paths(every: bool = False) -> list[tuple[str, dict]]:
    """Other CPU paths this machine can run: (label, environment additions).  The suite runs each lower
    numpy level and all of the lowest paths together; ``every`` adds each library's path alone."""
    paths = [(label, {"NPY_DISABLE_CPU_FEATURES": off}) for label, off in numpy_levels()]
    lowest = paths[-1][1] if paths else {}
    if every:
        paths += [("libm without FMA/AVX2, numba generic", OLD_LIBM), ("OpenBLAS Sandybridge", OLD_BLAS)]
    paths.append(("a CPU without FMA/AVX2 (numpy lowest, libm, numba, OpenBLAS)", lowest | OLD_LIBM | OLD_BLAS))
    return paths


def environment_label() -> str:
    from numpy._core import _multiarray_umath as mu

    level = next((g for g in ("X86_V4", "X86_V3", "X86_V2") if mu.__cpu_features__.get(g)), "baseline")
    parts = [f"numpy {level}"] + [f"{k}={os.environ[k]}" for k in ("NPY_DISABLE_CPU_FEATURES", "GLIBC_TUNABLES",
                                                                   "NUMBA_CPU_NAME", "OPENBLAS_CORETYPE") if os.environ.get(k)]
    return ", ".join(parts)
