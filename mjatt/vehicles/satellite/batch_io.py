"""The thesis triad's read, limit and command over a batch's case axis (:mod:`mjatt.batch`).

The same arithmetic as the adapter's single-run fast path (:meth:`SatelliteAdapter.read`,
``limit``, ``command``, ``set_disturbance``), on ``(N, ...)`` rows of every case at once, so a batch
of cases reads and commands its spacecraft with a handful of numpy calls per control period:

    h_w,i = I_s,i (ω_i + Ω_i)            the wheels' momenta (triad: wheel i along bus axis i)
    T_c = −ḣ_w = −act                    the torque the wheels apply (their lag states)
    u = −T                               the wheel motor torque (one place: adapter.wheel_command)

Only the triad with disturbance actuators has this path (as in a single run); any other wheel array
steps in the batch through the adapter's per-case read and command.
"""

from __future__ import annotations

import numpy as np

from mjatt.spacecraft import AttitudeState
from mjatt.vehicles.base import batch_columns as _columns


class TriadBatch:
    """Read/limit/command of N triad spacecraft of one structure (their adapters ``adapters``) on the
    batch's state arrays ``arrays`` (``qpos``, ``qvel``, ``act``, ``ctrl``: (N, ...)) and the batch's sample
    buffers ``buffers`` (signal → (rows, N, width))."""

    @classmethod
    def of(cls, adapters, arrays, buffers) -> "TriadBatch | None":
        if all(a.triad and a.dist_act is not None for a in adapters):
            return cls(adapters, arrays, buffers)
        return None

    def __init__(self, adapters, arrays, buffers):
        a = adapters[0]
        self.qpos, self.qvel, self.act, self.ctrl = (arrays[k] for k in ("qpos", "qvel", "act", "ctrl"))
        self.quat, self.omega = a.qpos_quat, a.qvel_omega
        self.wheel, self.act_adr = _columns(a.wheel_qvel), _columns(a.act_adr)
        self.wheel_act, self.dist_act = _columns(a.wheel_act), _columns(a.dist_act)
        self.spin = np.array([x.spin_inertia for x in adapters])                  # (N, 3)
        # u = −T ∈ [lo, hi]  ⇔  T ∈ [−hi, −lo]
        self.t_min = np.array([-x.torque_limit[:, 1] for x in adapters])
        self.t_max = np.array([-x.torque_limit[:, 0] for x in adapters])
        self.clip = all(x.allocation.rule(x.wheel_saturation) == "clip" for x in adapters)
        self.buffers = tuple(buffers[s] for s in ("quat", "omega", "h_w", "wheel_speed", "torque_applied"))

    def read(self, t: float, k: int) -> AttitudeState:
        """Every case's state at sample ``k``; writes row ``k`` of the logged signals."""
        bq, bw, bh, bs, ba = (b[k] for b in self.buffers)
        bq[:] = self.qpos[:, self.quat]
        bw[:] = self.qvel[:, self.omega]
        bs[:] = self.qvel[:, self.wheel]
        np.multiply(self.spin, bw + bs, out=bh)       # h_w,i = I_s (ω·a_i + Ω_i)
        np.negative(self.act[:, self.act_adr], out=ba)  # T_c = −ḣ_w
        return AttitudeState(t, bq, bw, bh)

    def limit(self, torque: np.ndarray) -> np.ndarray | None:
        """Each axis clipped to its wheel's range (the triad's rule, as ``Allocation.limit``), or None when
        some case scales instead (then the engine limits case by case)."""
        if not self.clip:
            return None
        return np.minimum(np.maximum(torque, self.t_min), self.t_max)

    def command(self, torque: np.ndarray) -> None:
        self.ctrl[:, self.wheel_act] = -torque         # = wheel_command(T) for the triad

    def set_disturbance(self, torque: np.ndarray) -> None:
        self.ctrl[:, self.dist_act] = torque
