"""What every vehicle's compiled loop of control periods does alike (``compiled_loop`` of a vehicle, e.g.
:mod:`mjatt.vehicles.crazyflie.compiled_loop`): step the physics and make the runner's checks after a
period, and take a sample's command.  Plain scalar Python, compiled into each vehicle's loop by numba
(:func:`register`), each in the order of :func:`mjatt.runner.run_loop` and :class:`mjatt.runner.VehicleRun`,
so a compiled run is the same bits as the Python loop."""

from __future__ import annotations

import functools

__all__ = ["register", "step_and_check", "take_command"]

#: mjatt.jit.call_c2 once :func:`register` ran (importing this module does not import numba: a satellite
#: run that stays in Python never loads it)
call_c2 = None


def step_and_check(k, steps, step_fn, m, d, w, max_rate, time_now, times, half_step, warnings):
    """Step the physics ``steps`` times (MuJoCo's ``mj_step`` at ``step_fn``); whether the vehicle is fine
    after period k as far as the runner's common checks go: the body rate ``w`` within ±max_rate (NaN
    fails), the clock at the period's end (MuJoCo resets the data after a bad state), no bad-state warning
    counted.  (A vehicle's own envelope is its loop's to check.)"""
    for _ in range(steps):
        call_c2(step_fn, m, d)
    if not (abs(w[0]) <= max_rate and abs(w[1]) <= max_rate and abs(w[2]) <= max_rate):
        return False
    if time_now[0] < times[k + 1] - half_step:
        return False
    for i in range(warnings.shape[0]):
        if warnings[i] != 0:
            return False
    return True


def take_command(j, u, demand, cmd, saturate, lo, hi, max_command):
    """Sample j's command from the law's ``u`` (n,): ``demand[j]``, then ``cmd[j]`` within [lo, hi] per
    component when the scenario saturates (``np.minimum(np.maximum(u, lo), hi)``; a NaN stays NaN); whether
    every component is within ±max_command (else the run diverges at sample j, as alone)."""
    ok = True
    for a in range(demand.shape[1]):
        f = u[a]
        demand[j, a] = f
        if saturate:
            if f < lo[a]:
                f = lo[a]
            if f > hi[a]:
                f = hi[a]
        cmd[j, a] = f
        if not -max_command < f < max_command:
            ok = False
    return ok


@functools.cache
def register() -> bool:
    """Make these callable from compiled code (numba); whether numba is there."""
    global call_c2
    from mjatt import jit

    if not jit.AVAILABLE:
        return False
    from numba.extending import register_jitable

    call_c2 = jit.call_c2
    register_jitable(step_and_check)
    register_jitable(take_command)
    return True
