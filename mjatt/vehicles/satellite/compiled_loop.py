"""A satellite single run's control periods in one compiled loop (numba), the physics stepped from it.

The counterpart of :mod:`mjatt.vehicles.crazyflie.compiled_loop` for the thesis's triad under the quaternion
PD of eq 18 (:class:`controllers.pd.QuaternionPD`): per period, in the runner's order, hold the wheel
commands (T_w = −T) and the timed disturbance, step the physics and check (:mod:`mjatt.period_kernels`),
then sample k + 1: the state into the run's buffers (the adapter's fast ``read``: q, ω, h_w = I_s (ω + Ω),
the wheel speeds, the applied torque −ḣ_w), eq 16's error (:func:`mjatt.rotations._inverse_times`) and eq 18
(:func:`controllers.pd.eq18`) — the functions the law itself calls —, the wheels' clip, the command bound
and the recorded qpos.  The same bits as the Python loop (tests/test_compiled_loop.py).

numba costs a satellite run ~1 s to load, and a satellite run otherwise never imports it: this path is
taken where that pays, in a process that has numba loaded already or for a run of at least
:data:`MIN_SAMPLES` samples (a 1 kHz run of 50 s; the Python loop costs ~30 µs a sample more).  Other
laws, references that move, state-dependent disturbances, other wheel arrays or saturation rules: the
Python loop.
"""

from __future__ import annotations

import sys

import numpy as np

from mjatt.controllers.pd import eq18
from mjatt.period_kernels import copy_row, step_and_check, take_command
from mjatt.rotations import _inverse_times, short_way

__all__ = ["MIN_SAMPLES", "periods"]

#: runs this long take the compiled path even where numba is not loaded yet (its import pays off)
MIN_SAMPLES = 50_000


def _periods(k0, k1, steps, step_fn, m, d, times, half_step, qpos_all, time_now, warnings, q, w, wheel, act, ctrl_w,
             ctrl_d, bq, bw, bh, bs, ba, demand, cmd, qpos_rec, dist_table, has_dist, saturate, lo, hi,
             max_command, max_rate, spin, q_r, w_r, kp, kd, out):
    """Periods k0 .. k1 − 1 (sample k0 taken): (k1, 0), (k, 2) when the checks after period k failed, or
    (k, 1) when sample k's command is beyond the bound."""
    for k in range(k0, k1):
        for a in range(3):                                       # the zero-order hold: T_w = −T (eq 10)
            ctrl_w[a] = -cmd[k, a]
        if has_dist:
            for a in range(3):
                ctrl_d[a] = dist_table[k, a]
        if not step_and_check(k, steps, step_fn, m, d, w, max_rate, time_now, times, half_step, warnings):
            return k, 2
        j = k + 1  # sample j: the adapter's read, then the law (eq 16, eq 18) and the command
        for i in range(4):
            bq[j, i] = q[i]
        for i in range(3):
            bw[j, i] = w[i]
            bh[j, i] = spin[i] * (w[i] + wheel[i])               # h_w,i = I_s (ω·a_i + Ω_i)
            bs[j, i] = wheel[i]
            ba[j, i] = -act[i]                                   # T_c = −ḣ_w
        e = short_way(_inverse_times((bq[j, 0], bq[j, 1], bq[j, 2], bq[j, 3]), (q_r[0], q_r[1], q_r[2], q_r[3])))
        out[0], out[1], out[2] = eq18(kp, kd, (e[1], e[2], e[3]), w_r, bw[j])
        if not take_command(j, out, demand, cmd, saturate, lo, hi, max_command):
            return j, 1
        copy_row(qpos_rec, j, qpos_all)
    return k1, 0


def _kernel():
    """:func:`_periods` compiled (:func:`mjatt.period_kernels.compiled`), or None."""
    from mjatt import period_kernels, rotations
    from mjatt.controllers import pd

    return period_kernels.compiled(_periods, __file__, (rotations.__file__, pd.__file__), (_inverse_times, short_way, eq18))


def periods(run, m, d, steps: int, qpos_rec: np.ndarray, bad_warnings: np.ndarray):
    """For :func:`mjatt.runner.compiled_periods`: ``(k0, k1) -> (k, stop)`` running ``run``'s periods k0 ..
    k1 − 1 compiled (sample k0 taken), or None where this path does not cover the run (or would not pay)."""
    from mjatt import period_kernels, runner
    from mjatt.controllers.pd import QuaternionPD
    from mjatt.spacecraft import ConstantAttitude

    a, law = run.adapter, run.ctrl
    fast = getattr(a, "_fast", None)
    if (fast is None or a._data is not d or run.state_dist or run.stream is not None or run.envelope is not None
            or type(law) is not QuaternionPD or type(law.reference) is not ConstantAttitude or run.telemetry
            or (run.saturate and not (a.allocation.identity and a.allocation.rule(a.wheel_saturation) == "clip"))
            or ("numba" not in sys.modules and run.n < MIN_SAMPLES)):
        return None
    kernel = _kernel()
    if kernel is None:
        return None
    q, w, wheel, act, ctrl_w, ctrl_d, bq, bw, bh, bs, ba = fast
    q_r, w_r = (np.ascontiguousarray(x, float) for x in law.reference(0.0))
    lo, hi = (np.ascontiguousarray(-a.torque_limit[:, i], float) for i in (1, 0))  # T ∈ [−hi, −lo] (clip rule)
    return period_kernels.bind(kernel, m, d, steps, run.times, bad_warnings, q, w, wheel, act, ctrl_w, ctrl_d, bq, bw,
                               bh, bs, ba, run.demand, run.cmd, qpos_rec, run.dist, bool(run.has_dist),
                               bool(run.saturate), lo, hi, runner.MAX_COMMAND, float(run.max_rate),
                               np.ascontiguousarray(a.spin_inertia, float), q_r, w_r,
                               np.ascontiguousarray(law.kp, float), np.ascontiguousarray(law.kd, float), np.empty(3))
