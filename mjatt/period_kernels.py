"""What every vehicle's compiled loop of control periods does alike (``compiled_loop`` of a vehicle, e.g.
:mod:`mjatt.vehicles.crazyflie.compiled_loop`): step the physics and make the runner's checks after a
period, and take a sample's command.  Plain scalar Python, compiled into each vehicle's loop by numba
(:func:`register`), each in the order of :func:`mjatt.runner.run_loop` and :class:`mjatt.runner.VehicleRun`,
so a compiled run is the same bits as the Python loop."""

from __future__ import annotations

import functools

__all__ = ["bind", "compiled", "copy_row", "register", "step_and_check", "take_command"]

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


def take_command(j, u, demand, cmd, saturate, lo, hi, max_command, around=None, window=None):
    """Sample j's command from the law's ``u`` (n,): ``demand[j]``, then ``cmd[j]`` within [lo, hi] per
    component when the scenario saturates (``np.minimum(np.maximum(u, lo), hi)``; a NaN stays NaN); whether
    every component is within ±max_command (else the run diverges at sample j, as alone).  With ``around``
    and ``window`` ((n,) arrays) the saturation first clips to around ± window, with numpy's NaN rules (the
    winged cone's rate limit about its actual deflections)."""
    ok = True
    for a in range(demand.shape[1]):
        f = u[a]
        demand[j, a] = f
        if saturate:
            if around is not None:
                f = _numpy_min(_numpy_max(f, around[a] - window[a]), around[a] + window[a])
            if f < lo[a]:
                f = lo[a]
            if f > hi[a]:
                f = hi[a]
        cmd[j, a] = f
        if not -max_command < f < max_command:
            ok = False
    return ok


def _numpy_max(a, b):
    """``np.maximum(a, b)`` of two floats (a NaN operand gives NaN)."""
    return a if (a >= b or a != a) else b


def _numpy_min(a, b):
    """``np.minimum(a, b)`` of two floats (a NaN operand gives NaN)."""
    return a if (a <= b or a != a) else b


def copy_row(dst, j, src):
    """``dst[j, :] = src`` (e.g. the recorded qpos of sample j)."""
    for i in range(src.shape[0]):
        dst[j, i] = src[i]


_COMPILED: dict = {}


def compiled(periods, owner: str, dependencies: tuple = (), jitable: tuple = ()):
    """A vehicle's loop of periods ``periods`` compiled once per process (numba's cache on disk, dropped
    when ``owner``, the files of ``dependencies`` or this one change), with the plain functions
    ``jitable`` made callable from it; None without numba or MuJoCo's C library."""
    if periods not in _COMPILED:
        from mjatt import jit, mjc

        kernel = None
        if mjc.mj_step_address() is not None and register():
            from numba.extending import register_jitable

            for fn in jitable:
                register_jitable(fn)
            jit.drop_stale(owner, *dependencies, __file__)
            kernel = jit.njit(periods)
        _COMPILED[periods] = kernel
    return _COMPILED[periods]


def bind(kernel, m, d, steps: int, times, bad_warnings, *vehicle_args):
    """``(k0, k1) -> (k, stop)``: ``kernel`` (a vehicle's compiled loop, whose arguments after k0, k1 are
    steps, mj_step's address, the model's and data's, the sample times, half a timestep, d.qpos, d->time,
    the bad-warning counts, then its own ``vehicle_args``) bound to this run; compiled (or loaded from
    numba's cache) now, by a call that runs no period."""
    from mjatt import mjc

    args = (steps, mjc.mj_step_address(), m._address, d._address, times, 0.5 * m.opt.timestep, d.qpos,
            mjc.time_view(d), bad_warnings, *vehicle_args)
    kernel(0, 0, *args)

    def run_periods(k0: int, k1: int) -> tuple[int, int]:
        return kernel(k0, k1, *args)

    run_periods.keep = (d, m)  # the time view and the addresses are valid while these live
    return run_periods


@functools.cache
def register() -> bool:
    """Make these callable from compiled code (numba); whether numba is there."""
    global call_c2
    from mjatt import jit

    if not jit.AVAILABLE:
        return False
    from numba.extending import register_jitable

    call_c2 = jit.call_c2
    for fn in (_numpy_max, _numpy_min, step_and_check, take_command, copy_row):
        register_jitable(fn)
    return True
