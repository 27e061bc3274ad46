"""What the analytic cross-check models of every vehicle share (each model itself lives in its vehicle's
folder, ``mjatt/vehicles/<name>/analytic.py`` and ``crosscheck.py``).

* :func:`hold_step` — one control period of an analytic model: the command and the disturbance held
  (zero-order hold, as in MuJoCo), integrated with scipy's DOP853 at the given tolerances;
* :func:`mujoco_reference` — the MuJoCo side of a cross-check: the run, its wall time, the control
  instants and the time-only disturbance table, exactly as the runner tabulates it;
* :func:`perturbed` — the hook for deliberate modelling errors: overrides applied to the MuJoCo side only;
* :func:`target_from`, :func:`judge` — the target rule (:data:`TARGET_RULE`) and the verdict of a case.
"""

from __future__ import annotations

import math
import time

import numpy as np
from scipy.integrate import solve_ivp

from mjatt.disturbances import sample_all

__all__ = ["hold_step", "mujoco_reference", "MARGIN", "ROUNDING_FLOOR", "TARGET_RULE", "target_from", "perturbed",
           "judge"]


def hold_step(rhs, t0: float, t1: float, y: np.ndarray, args: tuple, rtol: float, atol: float):
    """``y(t1)`` from ``y(t0)`` under ``rhs(t, y, *args)`` with ``args`` held, and the evaluations used;
    RuntimeError if the integration fails or leaves a non-finite state."""
    sol = solve_ivp(rhs, (t0, t1), y, method="DOP853", rtol=rtol, atol=atol, args=args)
    if not sol.success:
        raise RuntimeError(f"analytic integration failed at t = {t0:.4f} s: {sol.message}")
    y = sol.y[:, -1]
    if not np.all(np.isfinite(y)):
        raise RuntimeError(f"analytic run diverged at t = {t1:.4f} s")
    return y, sol.nfev


def mujoco_reference(scenario, model=None):
    """(MuJoCo run, its wall time [s], the control instants [s], the time-only disturbances (N, 3))."""
    from mjatt.runner import simulate

    t0 = time.perf_counter()
    mj = simulate(scenario, model=model, progress=False)
    wall = time.perf_counter() - t0
    if mj.status != "completed":
        raise RuntimeError(f"MuJoCo run of {scenario.name!r} did not complete: {mj.message}")
    _ns, times = scenario.sample_times()
    return mj, wall, times, sample_all(scenario.make_disturbances(), times, scenario.seed)


# ---- what every cross-check shares: the deliberate-error hook and the target rule ------------------------
#: margin on the measured deviation (the project's rule: target = measured × margin, margin ≤ 100)
MARGIN = 10.0
#: measured figures below this are rounding, not physics: they count as this much (SI units of the quantity)
ROUNDING_FLOOR = 1e-14
TARGET_RULE = (f"target = {MARGIN:g} × the deviation the shipped model measured (MEASURED in the vehicle's "
               f"crosscheck.py; figures below {ROUNDING_FLOOR:g} count as {ROUNDING_FLOOR:g}), rounded up to 2 digits")


def target_from(measured: float) -> float:
    """The cross-check target for a quantity whose shipped-model deviation measured ``measured``."""
    raw = MARGIN * max(float(measured), ROUNDING_FLOOR)
    exp = math.floor(math.log10(raw)) - 1
    return float(f"{math.ceil(raw / 10.0 ** exp - 1e-9) * 10.0 ** exp:.2g}")


def perturbed(scenario, overrides=()):
    """``scenario`` with CLI-style overrides (``"plant.inertia=[…]"``) applied: the MuJoCo side of a cross-check
    with a deliberate modelling error, while the analytic side keeps the nominal parameters."""
    if not overrides:
        return scenario
    import copy

    from mjatt.scenario import _set_path, parse_override, scenario_from_dict

    data = copy.deepcopy(scenario.raw)
    for item in overrides:
        key, value = parse_override(item, "--perturb")
        _set_path(data, key, value, "--perturb")
    data["name"] = scenario.name + "-perturbed"
    return scenario_from_dict(data, source="--perturb")


def judge(row: dict, targets: dict) -> None:
    """``row["max_<q>_diff"]`` against ``targets`` {q: target}: adds targets, margins (target / figure), failures, passed."""
    fails = [k for k, tgt in targets.items() if not row[f"max_{k}_diff"] <= tgt]
    row["targets"] = dict(targets)
    row["margins"] = {k: (tgt / row[f"max_{k}_diff"] if row[f"max_{k}_diff"] > 0 else None) for k, tgt in targets.items()}
    row["failures"] = fails
    row["passed"] = not fails
