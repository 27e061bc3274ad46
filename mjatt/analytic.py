"""What the analytic cross-check models of every vehicle share (each model itself lives in its vehicle's
folder, ``mjatt/vehicles/<name>/analytic.py`` and ``crosscheck.py``).

* :func:`hold_step` — one control period of an analytic model: the command and the disturbance held
  (zero-order hold, as in MuJoCo), integrated with scipy's DOP853 at the given tolerances;
* :func:`mujoco_reference` — the MuJoCo side of a cross-check: the run, its wall time, the control
  instants and the time-only disturbance table, exactly as the runner tabulates it.
"""

from __future__ import annotations

import time

import numpy as np
from scipy.integrate import solve_ivp

from mjatt.disturbances import sample_all

__all__ = ["hold_step", "mujoco_reference"]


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
