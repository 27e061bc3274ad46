"""A winged-cone single run's control periods in one compiled loop (numba), the physics stepped from it.

The counterpart of :mod:`mjatt.vehicles.crazyflie.compiled_loop` for paper 004's laws (IPPDSC-NDO,
PPDSC-NDO, DSC-NDO, PPSMC: :func:`controllers.hypersonic._law_step`).  Per period, in the runner's order:

* hold sample k's surface commands and the timed disturbance moment (the compiled aerodynamics read it
  from the handler's parameter row, ``P_EXT``), step the physics and check (:mod:`mjatt.period_kernels`);
* sample k + 1: the adapter's ``read`` (:func:`mjatt.vehicles.winged_cone.compiled.read_cases`, the batch's
  read on this run's one case: flight state, logged signals, aerodynamic outputs, the flight envelope),
  the law's own kernel on the run's reference table (the quintic ramp's values at the sample times, the
  same floats the law computes), the adapter's rate and range clips, the command bound, the law's packed
  telemetry and the recorded qpos.

Where a sample cannot be taken (outside the flight envelope, or the law fails: ρ0, a singular matrix, a
PPF expansion that cannot cover the error) the loop leaves that sample's law memory as it found it and
stops with :data:`mjatt.runner.STOP_SAMPLE`; the runner then takes the sample in Python, which raises
what the Python loop raises.  So a run is the same bits either way (tests/test_compiled_loop.py).  The
Python aerodynamics backend, a law that is not one of the four, another reference, state-dependent
disturbances and scenes stay in the Python loop.
"""

from __future__ import annotations

import numpy as np

from mjatt.controllers.hypersonic import _law_step
from mjatt.period_kernels import copy_row, step_and_check, take_command
from mjatt.vehicles.winged_cone.compiled import P_EXT, read_cases

__all__ = ["periods"]


def _periods(k0, k1, steps, step_fn, m, d, times, half_step, qpos_all, time_now, warnings, w, qpos1, qvel1, act1, ctrl,
             surface, idx, table, rows, envelope, b_att, b_rates, b_flight, b_pos, b_quat, b_defl, b_force, b_moment,
             b_mq, left, aero_par, demand, cmd, packed, qpos_rec, dist_table, has_dist, saturate, win, lo, hi,
             max_command, max_rate, ref_att, ref_rate, par, nom, mem, mem_before, u, tel):
    """Periods k0 .. k1 − 1 (sample k0 taken): (k1, 0), (k, 2) when the checks after period k failed, (k, 1)
    when sample k's command is beyond the bound, (k, 3) when sample k cannot be taken here."""
    n_tel = tel.shape[1]
    for k in range(k0, k1):
        for a in range(3):                                       # the zero-order hold of sample k
            ctrl[surface[a]] = cmd[k, a]
        if has_dist:
            for a in range(3):
                aero_par[P_EXT + a] = dist_table[k, a]
        if not step_and_check(k, steps, step_fn, m, d, w, max_rate, time_now, times, half_step, warnings):
            return k, 2
        j, t = k + 1, times[k + 1]
        read_cases(t, j, qpos1, qvel1, act1, idx, table, rows, envelope, b_att, b_rates, b_flight, b_pos, b_quat,
                   b_defl, b_force, b_moment, b_mq, left)        # the adapter's read (row j of every signal)
        if left[0]:
            return j, 3
        mem_before[:] = mem
        if _law_step(t, b_att[j, 0], b_rates[j, 0], b_flight[j, 0, 0], b_flight[j, 0, 3], b_defl[j, 0], ref_att[j],
                     ref_rate[j], par, nom, mem, u, tel) != 0:
            mem[:] = mem_before                                  # as before the sample: Python takes it again
            return j, 3
        # the adapter's limit (act ± rate_limit · τ_a, then ±20°), then the bound
        if not take_command(j, u, demand, cmd, saturate, lo, hi, max_command, b_defl[j, 0], win):
            return j, 1
        for r in range(tel.shape[0]):
            for c in range(n_tel):
                packed[j, r * n_tel + c] = tel[r, c]
        copy_row(qpos_rec, j, qpos_all)
    return k1, 0


def _kernel():
    """:func:`_periods` compiled (:func:`mjatt.period_kernels.compiled`; the law's and the read's kernels
    compiled in), or None."""
    from mjatt import period_kernels
    from mjatt.controllers import hypersonic
    from mjatt.vehicles.winged_cone import compiled

    return period_kernels.compiled(_periods, __file__, (hypersonic.__file__, compiled.__file__))


def periods(run, m, d, steps: int, qpos_rec: np.ndarray, bad_warnings: np.ndarray):
    """For :func:`mjatt.runner.compiled_periods`: ``(k0, k1) -> (k, stop)`` running ``run``'s periods k0 ..
    k1 − 1 compiled (sample k0 taken), or None where this path does not cover the run."""
    from mjatt import period_kernels, runner
    from mjatt.controllers.hypersonic import AttitudeCommand, _HypersonicLaw
    from mjatt.vehicles.winged_cone import compiled
    from mjatt.vehicles.winged_cone.batch_io import state_index

    a, law = run.adapter, run.ctrl
    handler = a.handler
    if (not isinstance(handler, compiled.CompiledWingedConeAero) or handler.data is not d or handler.row is None
            or run.state_dist or run.stream is not None or run.envelope is not None or run._packed is None
            # the laws themselves (a user's subclass may compute otherwise), on the scenario's own command
            or type(law) not in _HypersonicLaw.__subclasses__() or type(law.reference) is not AttitudeCommand
            or law.reference != run.scenario.make_reference() or law.telemetry_packed is None):
        return None
    kernel = _kernel()
    if kernel is None:
        return None
    # the run's (rows, width) buffers as the batch read's (rows, N, width), N = 1: views, no copy
    buffers = [run.sig[s][:, None, :] for s in ("attitude", "rates", "flight", "pos", "quat", "deflection",
                                                "aero_force", "aero_moment", "mach_qbar")]
    surface = np.ascontiguousarray(a.surface_act, np.int64)
    tel = np.empty((len(law.TELEMETRY), 3))
    stepped = period_kernels.bind(
        kernel, m, d, steps, run.times, bad_warnings, run.omega, d.qpos.reshape(1, -1), d.qvel.reshape(1, -1),
        d.act.reshape(1, -1), d.ctrl, surface, state_index(a), compiled._PAR, np.array([handler.row], np.int64),
        float(a.ENVELOPE), *buffers, np.zeros(1, np.bool_), handler.params, run.demand, run.cmd, run._packed,
        qpos_rec, run.dist, bool(run.has_dist), bool(run.saturate),
        np.full(3, a.rate_limit) * a.surface_tau, np.ascontiguousarray(a.surface_range[:, 0]),
        np.ascontiguousarray(a.surface_range[:, 1]), runner.MAX_COMMAND, float(run.max_rate),
        run.refs["ref_attitude"], run.refs["ref_attitude_rate"], law._par, law.nominal_model(a.airframe).packed,
        law._mem, np.empty_like(law._mem), np.empty(3), tel)

    def run_periods(k0: int, k1: int) -> tuple[int, int]:
        k, stop = stepped(k0, k1)
        if run.has_dist:  # the handler's held moment, as set_disturbance leaves it
            handler.moment_frd = handler.params[P_EXT:P_EXT + 3].copy()
        return k, stop

    run_periods.keep = stepped.keep
    return run_periods
