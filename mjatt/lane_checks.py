"""The batch lane's checks of every case in one compiled call per control period (:mod:`mjatt.batch`).

Each period the lane asks, for all running cases at once, what a single run asks of its one case:

* :func:`bad_commands`: is a command component not finite or beyond MuJoCo's bound (``runner.MAX_COMMAND``)?
* :func:`gone_after_step`: after the physics stepped, is a body rate beyond ``limits.max_rate`` (or not
  finite), did the clock fall short of the period's end (MuJoCo reset the data), or did MuJoCo warn that
  the state or the controls were bad?

They are comparisons only (no arithmetic that could round otherwise), so they flag exactly the cases the
single run's checks flag; the lane then takes each flagged case's reason from its own check.  Written
as loops over the case axis and compiled by numba (:func:`mjatt.jit.njit`) because as numpy they were
some twenty array calls per period, about 1 µs per case-period of a 64-case batch; a kernel's first use
in a process loads it from numba's cache (compiled once per install).  Stopped cases are skipped.
"""

from __future__ import annotations

import functools

import numpy as np

__all__ = ["bad_commands", "gone_after_step"]


def _bad_commands(u, bound, alive, bad):
    """bad[i] = some |u[i, j]| is not below ``bound`` (NaN included), for the ``alive`` rows (else False);
    whether any is."""
    hit = False
    for i in range(u.shape[0]):
        b = False
        if alive[i]:
            for j in range(u.shape[1]):
                if not -bound < u[i, j] < bound:
                    b = True
        bad[i] = b
        hit |= b
    return hit


def _gone_after_step(qvel, w0, max_rate, time, t_min, warning, lo, hi, alive, gone):
    """gone[i] for the ``alive`` rows: the body rate qvel[i, w0:w0+3] has a component not within
    ±max_rate[i] (NaN included), time[i] < t_min, or some warning count warning[i, lo:hi, 1] is not 0;
    whether any is."""
    hit = False
    for i in range(qvel.shape[0]):
        g = False
        if alive[i]:
            lim = max_rate[i]
            if not (abs(qvel[i, w0]) <= lim and abs(qvel[i, w0 + 1]) <= lim and abs(qvel[i, w0 + 2]) <= lim):
                g = True
            elif time[i] < t_min:
                g = True
            else:
                for w in range(lo, hi):
                    if warning[i, w, 1] != 0:
                        g = True
        gone[i] = g
        hit |= g
    return hit


@functools.cache
def _compiled():
    from mjatt import jit  # numba's import only where a batch runs

    return jit.njit(_bad_commands), jit.njit(_gone_after_step)


def bad_commands(u: np.ndarray, bound: float, alive: np.ndarray, bad: np.ndarray) -> bool:
    """(N, m) commands ``u``: :func:`_bad_commands`, compiled."""
    return _compiled()[0](u, bound, alive, bad)


def gone_after_step(qvel, w0: int, max_rate, time, t_min: float, warning, lo: int, hi: int, alive, gone) -> bool:
    """The batch's ``(N, nv)`` velocities, ``(N,)`` clocks and ``(N, nwarning, 2)`` warning table:
    :func:`_gone_after_step`, compiled."""
    return _compiled()[1](qvel, w0, max_rate, time, t_min, warning, lo, hi, alive, gone)
