"""The multirotor's read, limit, command and envelope over a batch's case axis (:mod:`mjatt.batch`).

The same arithmetic as the adapter's single-run fast path (:meth:`CrazyflieAdapter.read`, ``limit``,
``command``, ``set_disturbance``, ``envelope``) on ``(N, ...)`` rows of every case at once:

    state = (p, v, q, ω) of the free joint        (the CoM is the body origin on this path)
    thrust_applied = act                          (the rotors' lag states, gain 1)
    ctrl[rotors] = f,  ctrl[disturbance_x/y/z] = d

Only vehicles with that fast path (every rotor lagged with gain 1, the CoM at the body origin, the
disturbance actuators present) have it; any other steps in the batch through the adapter's per-case
read and command.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from mjatt.multirotor import QuadrotorState
from mjatt.vehicles.crazyflie import envelope
from mjatt.vehicles.crazyflie.envelope import envelope_measures, outside_envelope
from mjatt.vehicles.base import batch_columns as _columns

__all__ = ["RotorBatch"]


class RotorBatch:
    """Read/limit/command of N multirotors of one structure (their adapters ``adapters``) on the batch's
    state arrays ``arrays`` (``qpos``, ``qvel``, ``act``, ``ctrl``: (N, ...)) and sample buffers
    ``buffers`` (signal → (rows, N, width))."""

    @classmethod
    def of(cls, adapters, arrays, buffers) -> "RotorBatch | None":
        if all(getattr(a, "_fast", None) is not None for a in adapters):
            return cls(adapters, arrays, buffers)
        return None

    def __init__(self, adapters, arrays, buffers):
        a = adapters[0]
        self.adapters = adapters
        self.qpos, self.qvel, self.act, self.ctrl = (arrays[k] for k in ("qpos", "qvel", "act", "ctrl"))
        self.pos, self.quat, self.vel, self.omega = a.qpos_pos, a.qpos_quat, a.qvel_vel, a.qvel_omega
        self.act_adr, self.rotor, self.dist = _columns(a.act_adr), _columns(a.rotor_act), _columns(a.dist_act)
        self.lo = np.array([x.thrust_range[:, 0] for x in adapters])               # (N, n)
        self.hi = np.array([x.thrust_range[:, 1] for x in adapters])
        self.buffers = tuple(buffers[s] for s in ("pos", "vel", "quat", "omega", "thrust_applied"))

    def read(self, t: float, k: int) -> QuadrotorState:
        """Every case's state at sample ``k``; writes row ``k`` of the logged signals."""
        bp, bv, bq, bw, ba = (b[k] for b in self.buffers)
        bp[:] = self.qpos[:, self.pos]
        bv[:] = self.qvel[:, self.vel]
        bq[:] = self.qpos[:, self.quat]
        bw[:] = self.qvel[:, self.omega]
        ba[:] = self.act[:, self.act_adr]
        return QuadrotorState(t, bp, bv, bq, bw)

    def limit(self, thrust: np.ndarray) -> np.ndarray:
        """Each actuator's range (as :meth:`CrazyflieAdapter.limit`)."""
        return np.minimum(np.maximum(thrust, self.lo), self.hi)

    def command(self, thrust: np.ndarray) -> None:
        self.ctrl[:, self.rotor] = thrust

    def set_disturbance(self, moment: np.ndarray) -> None:
        self.ctrl[:, self.dist] = moment

    def envelope(self, limits: list[dict], refs: list[dict]):
        """``outside(k, alive, out)`` → whether any: out[i] = running case i's vehicle left its envelope after
        period ``k``, by the comparisons of :meth:`CrazyflieAdapter.envelope` (the batch then takes each
        flagged case's reason from its own check), one compiled call (:func:`_outside_rows`); None when the
        cases' reference positions differ."""
        ref = refs[0]["ref_pos"]
        if any(r["ref_pos"] is not ref and not np.array_equal(r["ref_pos"], ref) for r in refs[1:]):
            return None
        bound = np.array([x["max_position_error"] for x in limits], float)
        bound2, floor = bound * bound, np.array([x["floor"] for x in limits], float)
        min_cos = np.array([math.cos(x["max_tilt"]) for x in limits])
        kernel = _outside_kernel()
        qpos, p0, q0 = self.qpos, self.pos.start, self.quat.start

        def outside(k: int, alive: np.ndarray, out: np.ndarray) -> bool:
            return kernel(qpos, p0, q0, ref[k], bound2, floor, min_cos, alive, out)

        return outside


def _outside_rows(qpos, p0, q0, ref, bound2, floor, min_cos, alive, out):
    """out[i] for the ``alive`` rows: the CoM (qpos[i, p0:p0+3], at the body origin on this path) is farther
    than sqrt(bound2[i]) from ``ref`` or below floor[i], or the tilt's cosine is below min_cos[i] (NaN
    included); whether any is (:func:`~mjatt.vehicles.crazyflie.envelope.outside_envelope` per row)."""
    hit = False
    for i in range(qpos.shape[0]):
        o = False
        if alive[i]:
            o = outside_envelope(qpos[i, p0], qpos[i, p0 + 1], qpos[i, p0 + 2], qpos[i, q0], qpos[i, q0 + 1],
                                 qpos[i, q0 + 2], qpos[i, q0 + 3], ref[0], ref[1], ref[2], bound2[i], floor[i],
                                 min_cos[i])
        out[i] = o
        hit |= o
    return hit


@functools.cache
def _outside_kernel():
    from mjatt import jit

    if jit.AVAILABLE:
        from numba.extending import register_jitable

        register_jitable(envelope_measures)
        register_jitable(outside_envelope)
        jit.drop_stale(__file__, envelope.__file__)  # it compiles outside_envelope in
    return jit.njit(_outside_rows)
