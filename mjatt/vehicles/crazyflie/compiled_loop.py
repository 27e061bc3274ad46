"""A Crazyflie single run's control periods in one compiled loop (numba), the physics stepped from it.

The runner's loop (:func:`mjatt.runner.run_loop`) spends most of a 1 kHz Crazyflie run in Python between
the physics steps: reading the state, calling the law, logging, checking.  Where the whole period can be
compiled, :func:`periods` gives the runner a function that runs many periods in one call, doing per
period exactly what the Python loop does, in its order:

* hold sample k's command (and timed disturbance) and step the physics ``steps`` times (MuJoCo's C
  ``mj_step``, :mod:`mjatt.mjc`);
* the checks after a period: the body rate within ``limits.max_rate``, the vehicle's envelope (position
  error, floor, tilt), the clock (MuJoCo reset the data) and MuJoCo's bad-state warnings;
* sample k + 1: the state into the run's buffers (the adapter's fast path of ``read``), the law's row
  kernel (:func:`controllers.quadrotor._lqr_rows` or :func:`~controllers.quadrotor._cascade_rows`, the
  same compiled functions the law calls), the rotor range when the scenario saturates, the command bound,
  the law's packed telemetry and the recorded qpos.

It stops at the first failed check and says where; the runner then raises what its own loop raises,
with the message its own checks give (they read the same data).  So a run is the same bits either way
(tests/test_compiled_loop.py runs every shipped Crazyflie scenario both ways).  What this path does not
cover falls back to the Python loop: a law without a row kernel (open loop), a reference the law does
not read from the run's table, state-dependent disturbances, a vehicle off the adapter's fast path
(CoM offset, unlagged or scaled rotors), several vehicles in one world, no numba.
"""

from __future__ import annotations

import math

import numpy as np

from mjatt.controllers.quadrotor import _cascade_rows, _lqr_rows
from mjatt.period_kernels import copy_row, step_and_check, take_command
from mjatt.vehicles.crazyflie.envelope import envelope_measures, outside_envelope

__all__ = ["periods"]


def _periods(k0, k1, steps, step_fn, m, d, times, half_step, qpos_all, time_now, warnings, p, q, v, w, act, ctrl, dist,
             bp, bv, bq, bw, ba, demand, cmd, packed, qpos_rec, dist_table, has_dist, saturate, lo, hi, max_command,
             max_rate, envelope, bound, floor, min_cos, ref_pos, ref_vel, ref_acc, ref_yaw, ref_yaw_rate,
             ref_yaw_acc, cascade, P_lqr, P_cascade, flags, memory, out):
    """Periods k0 .. k1 - 1 (sample k0 taken): returns (k, 0) at k = k1, (k, 2) when the checks after
    period k failed, (k, 1) when sample k's command is beyond the bound."""
    n_act, n_tel = demand.shape[1], packed.shape[1]
    for k in range(k0, k1):
        for a in range(n_act):                                   # the zero-order hold of sample k
            ctrl[a] = cmd[k, a]
        if has_dist:
            for a in range(3):
                dist[a] = dist_table[k, a]
        if not step_and_check(k, steps, step_fn, m, d, w, max_rate, time_now, times, half_step, warnings):
            return k, 2
        if envelope and outside_envelope(p[0], p[1], p[2], q[0], q[1], q[2], q[3], ref_pos[k, 0], ref_pos[k, 1],
                                         ref_pos[k, 2], bound * bound, floor, min_cos):  # at sample k's reference
            return k, 2
        # sample j = k + 1: the state into the buffers (the adapter's read), the law, the command
        j = k + 1
        for i in range(3):
            bp[j, i], bv[j, i], bw[j, i] = p[i], v[i], w[i]
        for i in range(4):
            bq[j, i] = q[i]
        for a in range(act.shape[0]):
            ba[j, a] = act[a]
        s = slice(j, j + 1)
        if cascade:
            _cascade_rows(bp[s], bv[s], bq[s], bw[s], ref_pos[j], ref_vel[j], ref_acc[j], ref_yaw[j], ref_yaw_rate[j],
                          ref_yaw_acc[j], times[j], P_cascade, flags, memory, out)
        else:
            _lqr_rows(bp[s], bv[s], bq[s], bw[s], ref_pos[j], ref_vel[j], ref_yaw[j], ref_yaw_rate[j], P_lqr,
                      flags != 0, out)
        if not take_command(j, out[0], demand, cmd, saturate, lo, hi, max_command):
            return j, 1
        for c in range(n_tel):
            packed[j, c] = out[0, n_act + c]
        copy_row(qpos_rec, j, qpos_all)
    return k1, 0


def _kernel():
    """:func:`_periods` compiled (:func:`mjatt.period_kernels.compiled`; the laws' row kernels compiled in),
    or None."""
    from mjatt import period_kernels
    from mjatt.controllers import quadrotor

    from mjatt.vehicles.crazyflie import envelope

    return (period_kernels.compiled(_periods, __file__, (quadrotor.__file__, envelope.__file__),
                                    (envelope_measures, outside_envelope)) if quadrotor._compilable() else None)


def periods(run, m, d, steps: int, qpos_rec: np.ndarray, bad_warnings: np.ndarray):
    """For :func:`mjatt.runner.compiled_periods`: ``(k0, k1) -> (k, stop)`` running ``run``'s periods k0 ..
    k1 − 1 compiled (sample k0 taken), or None where this path does not cover the run."""
    from mjatt import period_kernels, runner
    from mjatt.controllers.quadrotor import MEMORY, QuadLQR, _Cascade
    from mjatt.controllers.trajectories import Tabulated

    a, law = run.adapter, run.ctrl
    fast = getattr(a, "_fast", None)
    kernel = _kernel() if fast is not None else None
    if (kernel is None or a._data is not d or run.state_dist or run.stream is not None or run._packed is None
            # the laws themselves, not a user's subclass (which may compute otherwise)
            or type(law) not in (QuadLQR, *_Cascade.__subclasses__()) or not isinstance(law.reference, Tabulated)
            or law.reference._t is not run.times or law._P is None):
        return None
    refs, limits = run.refs, run.scenario.limits
    cascade = isinstance(law, _Cascade)
    p, q, v, w, act, ctrl, dist, bp, bv, bq, bw, ba = fast
    lo, hi = (np.ascontiguousarray(a.thrust_range[:, i], float) for i in (0, 1))
    P_lqr = np.zeros((1, 1, 19)) if cascade else law._P
    P_cascade = law._P if cascade else np.zeros((1, 1))
    flags = law._flags() if cascade else int(bool(law.limits))
    memory = law._memory if cascade else np.zeros((1, MEMORY))
    out = np.empty((1, run.demand.shape[1] + run._packed.shape[1]))
    return period_kernels.bind(kernel, m, d, steps, run.times, bad_warnings, p, q, v, w, act, ctrl, dist, bp, bv, bq,
                               bw, ba, run.demand, run.cmd, run._packed, qpos_rec, run.dist, bool(run.has_dist),
                               bool(run.saturate), lo, hi, runner.MAX_COMMAND, float(run.max_rate),
                               run.envelope is not None, float(limits["max_position_error"]), float(limits["floor"]),
                               math.cos(limits["max_tilt"]), refs["ref_pos"], refs["ref_vel"], refs["ref_acc"],
                               refs["ref_yaw"], refs["ref_yaw_rate"], refs["ref_yaw_acc"], cascade, P_lqr, P_cascade,
                               flags, memory, out)
