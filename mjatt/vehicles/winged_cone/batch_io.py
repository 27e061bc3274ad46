"""The winged cone's read, limit and command over a batch's case axis (:mod:`mjatt.batch`).

The same arithmetic as the adapter's single-run path (:meth:`WingedConeAdapter.read`, ``limit``,
``command``, ``set_disturbance``) on ``(N, ...)`` rows of every case at once: one compiled call reads every
case's flight state, logs its signals and aerodynamic outputs and flags the cases outside the flight
envelope (:func:`mjatt.vehicles.winged_cone.compiled.read_cases`).  A case outside the envelope stops at
that sample with the single run's message (``left``/``left_text``).  Only the compiled aerodynamics can
step in a batch at all, so this path needs nothing else.
"""

from __future__ import annotations

import numpy as np

from mjatt.vehicles.base import batch_columns as _columns
from mjatt.vehicles.winged_cone import compiled
from mjatt.vehicles.winged_cone.state import HypersonicState


def state_index(a) -> np.ndarray:
    """The element indices :func:`~mjatt.vehicles.winged_cone.compiled.read_cases` reads a case's state at
    (adapter ``a``): quat 4, pos 3 (z = H) of qpos, world velocity 3, FLU body rate 3 of qvel, surfaces 3 of act."""
    return np.concatenate([np.arange(v.start, v.stop) if isinstance(v, slice) else np.asarray(v)
                           for v in (a.qpos_quat, a.qpos_pos, a.qvel_vel, a.qvel_omega, a.act_adr)]).astype(np.int64)


_SIGNALS = ("attitude", "rates", "flight", "pos", "quat", "deflection", "aero_force", "aero_moment", "mach_qbar")


class WingedConeBatch:
    """Read/limit/command of N winged cones of one structure (their adapters ``adapters``) on the batch's
    state arrays ``arrays`` (``qpos``, ``qvel``, ``act``, ``ctrl``: (N, ...)) and sample buffers ``buffers``
    (signal → (rows, N, width))."""

    @classmethod
    def of(cls, adapters, arrays, buffers) -> "WingedConeBatch | None":
        if compiled.AVAILABLE and all(a.batchable for a in adapters):
            return cls(adapters, arrays, buffers)
        return None

    def __init__(self, adapters, arrays, buffers):
        a = adapters[0]
        self.adapters = list(adapters)
        self.handlers = [x.handler for x in adapters]
        self.qpos, self.qvel, self.act, self.ctrl = (arrays[k] for k in ("qpos", "qvel", "act", "ctrl"))
        self.idx = state_index(a)
        self.surface_act = _columns(a.surface_act)
        self.envelope = float(a.ENVELOPE)
        self.buffers = tuple(buffers[s] for s in _SIGNALS)
        self.airframes = [x.airframe for x in adapters]   # what each case's law may read of its airframe
        # the limits of :meth:`WingedConeAdapter.limit`, per case
        self.win = np.array([x.rate_limit * x.surface_tau for x in adapters])
        self.lo = np.array([x.surface_range[:, 0] for x in adapters])
        self.hi = np.array([x.surface_range[:, 1] for x in adapters])
        self.left = np.zeros(len(adapters), dtype=np.bool_)
        self._table = self._rows = None
        self._j = 0

    def _parameter_rows(self):
        """The published batch table and each case's row (looked up again only when the table changes)."""
        if self._table is None or self._table is not compiled.published_params():
            self._table, self._rows = compiled.batch_table(self.handlers)
        return self._table, self._rows

    def read(self, t: float, j: int) -> HypersonicState:
        """Every case's state at the sample of output row ``j``; writes that row of the logged signals and
        :attr:`left` (the cases outside the flight envelope, which a single run stops here)."""
        table, rows = self._parameter_rows()
        compiled.read_cases(float(t), j, self.qpos, self.qvel, self.act, self.idx, table, rows, self.envelope,
                            *self.buffers, self.left)
        b_att, b_rates, b_flight, _pos, b_quat, b_defl = self.buffers[:6]
        self._j = j
        flight = b_flight[j]
        return HypersonicState(t, b_att[j], b_rates[j], flight[:, 0].copy(), flight[:, 1], flight[:, 2],
                               flight[:, 3].copy(), b_defl[j], b_quat[j], self.airframes)

    def left_text(self, i: int) -> str:
        """Why case ``i`` stopped at the last read (the single run's words)."""
        alpha, beta = self.buffers[0][self._j, i, :2]
        return self.adapters[i].envelope_text(alpha, beta)

    def limit(self, u: np.ndarray) -> np.ndarray:
        """Each case's :meth:`WingedConeAdapter.limit`: act ± rate_limit · τ_a, then the ±20° range."""
        act = self.buffers[5][self._j]
        u = np.minimum(np.maximum(u, act - self.win), act + self.win)
        return np.minimum(np.maximum(u, self.lo), self.hi)

    def command(self, u: np.ndarray) -> None:
        self.ctrl[:, self.surface_act] = u

    def set_disturbance(self, moments: np.ndarray) -> None:
        for h, m in zip(self.handlers, moments):
            h.set_moment(m)
