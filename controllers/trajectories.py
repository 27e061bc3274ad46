"""Position/yaw references for the quadrotor laws (paper 001): hover, step and the horizontal square.

Pure numpy.  A reference is a frozen dataclass called as ``ref(t) -> TrajectoryPoint`` (position,
velocity, acceleration [world frame, m, m/s, m/s²], yaw ψ_d, ψ̇_d, ψ̈_d [rad, rad/s, rad/s²]);
``ref.sample(times)`` gives the same as arrays for recordings and metrics.

**The square** (paper section IV: "square trajectory in the horizontal plane", ψ_d = 0; the LQR runs use
a 1 m² square, the PD/SMC side length and timing are not printed).  Our choice, identical for every
controller: side ``side`` = 1 m at ``altitude`` = 1 m (the hover keyframe's height), corners
origin + (0, 0) → (L, 0) → (L, L) → (0, L) → (0, 0) (counter-clockwise seen from above), starting at
``start`` = 2 s after a hover at the first corner; each side takes ``leg_time`` = 5 s and the vehicle
*stops* at every corner for ``hold`` = 2 s (so the corners are reached with zero velocity and no
corner is cut by the reference itself).  Along a side the progress is

* ``profile = "min_jerk"`` (default): s(τ) = 10τ³ − 15τ⁴ + 6τ⁵, τ = (t − t_leg)/leg_time — position,
  velocity and acceleration continuous, zero velocity and acceleration at the corners; peak speed
  1.875 L/T (0.375 m/s), peak acceleration 5.77 L/T² (0.23 m/s²);
* ``profile = "linear"``: s = τ, constant speed L/T along a side, velocity steps at the corners (the
  reported acceleration is 0; the corner impulses are not representable).

With the defaults one lap ends at 2 + 4·(5 + 2) = 30 s (:attr:`Square.duration`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

__all__ = ["TrajectoryPoint", "Hover", "Step", "Square", "Tabulated", "TRAJECTORIES"]


@dataclass(frozen=True, slots=True)
class TrajectoryPoint:
    """The reference at one instant: world-frame pos/vel/acc (3,) and yaw ψ_d with its rates."""

    pos: np.ndarray
    vel: np.ndarray
    acc: np.ndarray
    yaw: float = 0.0
    yaw_rate: float = 0.0
    yaw_acc: float = 0.0


def _sample(ref, times) -> dict[str, np.ndarray]:
    pts = [ref(float(t)) for t in np.asarray(times, float)]
    return {"pos": np.array([p.pos for p in pts]).reshape(-1, 3),
            "vel": np.array([p.vel for p in pts]).reshape(-1, 3),
            "acc": np.array([p.acc for p in pts]).reshape(-1, 3),
            "yaw": np.array([p.yaw for p in pts]),
            "yaw_rate": np.array([p.yaw_rate for p in pts]),
            "yaw_acc": np.array([p.yaw_acc for p in pts])}


_ZERO3 = np.zeros(3)


class Tabulated:
    """A reference evaluated once at a run's sample times, then read back by lookup.

    ``table`` is ``ref.sample(times)``; a call at one of ``times`` (the exact float) returns that row, any
    other time falls through to ``ref`` itself, so the values are those of ``ref`` in every case.  The
    runner hands a law this in place of its trajectory: one evaluation per sample instead of two (one for
    the recording, one for the law), and a row lookup in the loop.  The rows are read-only views.
    """

    __slots__ = ("ref", "_t", "_inv_dt", "_rows", "_n")
    KEYS = ("pos", "vel", "acc", "yaw", "yaw_rate", "yaw_acc")

    def __init__(self, ref, times, table: dict[str, np.ndarray]):
        self.ref = ref
        self._t = np.asarray(times, float)
        self._n = len(self._t)
        self._inv_dt = 1.0 / (self._t[1] - self._t[0]) if self._n > 1 else 0.0
        rows = {}
        for key in self.KEYS:
            arr = np.array(table[key], float)
            arr.setflags(write=False)
            rows[key] = arr if arr.ndim == 2 else arr.tolist()
        self._rows = (rows["pos"], rows["vel"], rows["acc"], rows["yaw"], rows["yaw_rate"], rows["yaw_acc"])

    def __call__(self, t: float) -> TrajectoryPoint:
        k = int(t * self._inv_dt + 0.5)
        if 0 <= k < self._n and self._t[k] == t:
            pos, vel, acc, yaw, yaw_rate, yaw_acc = self._rows
            return TrajectoryPoint(pos[k], vel[k], acc[k], yaw[k], yaw_rate[k], yaw_acc[k])
        return self.ref(t)

    def sample(self, times) -> dict[str, np.ndarray]:
        return self.ref.sample(times)

    def __getattr__(self, name):  # the trajectory's own attributes (corners, duration, ...)
        if name == "ref":  # not set yet (copy, unpickling): no recursion
            raise AttributeError(name)
        return getattr(self.ref, name)


@dataclass(frozen=True)
class Hover:
    """Constant position ``pos`` [m] and yaw ``yaw`` [rad]."""

    pos: tuple[float, float, float] = (0.0, 0.0, 1.0)
    yaw: float = 0.0

    def __call__(self, t: float) -> TrajectoryPoint:
        return TrajectoryPoint(np.asarray(self.pos, float), _ZERO3.copy(), _ZERO3.copy(), float(self.yaw))

    def sample(self, times) -> dict[str, np.ndarray]:
        return _sample(self, times)


@dataclass(frozen=True)
class Step:
    """Position (and yaw) step from ``start`` to ``stop`` at ``t_step`` [s]; velocity/acceleration 0.

    A true step (discontinuous reference), as for the paper's "step reference signal" on which the
    settling times of the laws were matched.
    """

    start: tuple[float, float, float] = (0.0, 0.0, 1.0)
    stop: tuple[float, float, float] = (0.5, 0.5, 1.5)
    t_step: float = 1.0
    yaw_start: float = 0.0
    yaw_stop: float = 0.0

    def __call__(self, t: float) -> TrajectoryPoint:
        after = t >= self.t_step
        return TrajectoryPoint(np.asarray(self.stop if after else self.start, float), _ZERO3.copy(),
                               _ZERO3.copy(), float(self.yaw_stop if after else self.yaw_start))

    def sample(self, times) -> dict[str, np.ndarray]:
        return _sample(self, times)


@dataclass(frozen=True)
class Square:
    """Horizontal square with stops at the corners (module docstring: the choice and its defaults)."""

    side: float = 1.0
    altitude: float = 1.0
    origin: tuple[float, float] = (0.0, 0.0)
    start: float = 2.0
    leg_time: float = 5.0
    hold: float = 2.0
    laps: int = 1
    profile: str = "min_jerk"
    yaw: float = 0.0

    def __post_init__(self):
        if self.profile not in ("min_jerk", "linear"):
            raise ValueError(f"Square.profile = {self.profile!r}: expected 'min_jerk' or 'linear'")
        if not (self.side > 0 and self.leg_time > 0 and self.hold >= 0 and self.start >= 0 and self.laps >= 1):
            raise ValueError("Square needs side > 0, leg_time > 0, hold >= 0, start >= 0, laps >= 1")

    @cached_property
    def corners(self) -> np.ndarray:
        """The 4 corners (4, 3) in visiting order, the first being the start/end point."""
        L = self.side
        ox, oy = self.origin
        return np.array([[ox, oy], [ox + L, oy], [ox + L, oy + L], [ox, oy + L]]) @ np.eye(2, 3) \
            + np.array([0.0, 0.0, self.altitude])

    @property
    def duration(self) -> float:
        """Time at which the last side has been flown and held [s]."""
        return self.start + 4 * self.laps * (self.leg_time + self.hold)

    def _progress(self, tau):
        """s(τ), ṡ, s̈ (floats or arrays alike)."""
        T = self.leg_time
        if self.profile == "linear":
            return tau, 1.0 / T + 0.0 * tau, 0.0 * tau
        t2, t3 = tau * tau, tau * tau * tau
        return (10 * t3 - 15 * t3 * tau + 6 * t3 * t2,
                (30 * t2 - 60 * t3 + 30 * t2 * t2) / T,
                (60 * tau - 180 * t2 + 120 * t3) / (T * T))

    def __call__(self, t: float) -> TrajectoryPoint:
        c = self.corners
        period = self.leg_time + self.hold
        u = t - self.start
        if u <= 0.0 or u >= 4 * self.laps * period:
            return TrajectoryPoint(c[0].copy(), _ZERO3.copy(), _ZERO3.copy(), float(self.yaw))
        leg = int(math.floor(u / period))
        r = u - leg * period
        a, b = c[leg % 4], c[(leg + 1) % 4]
        if r >= self.leg_time:  # holding at the corner reached
            return TrajectoryPoint(b.copy(), _ZERO3.copy(), _ZERO3.copy(), float(self.yaw))
        s, sd, sdd = self._progress(r / self.leg_time)
        d = b - a
        return TrajectoryPoint(a + s * d, sd * d, sdd * d, float(self.yaw))

    def sample(self, times) -> dict[str, np.ndarray]:
        """``__call__`` at every time, as arrays: the same IEEE operations element-wise (equal bit for bit,
        tested), without a Python call per sample."""
        t = np.asarray(times, float)
        n = len(t)
        c = self.corners
        period = self.leg_time + self.hold
        u = t - self.start
        pos, vel, acc = np.tile(c[0], (n, 1)), np.zeros((n, 3)), np.zeros((n, 3))
        inside = ~((u <= 0.0) | (u >= 4 * self.laps * period))
        leg = np.floor(u[inside] / period)
        r = u[inside] - leg * period
        legi = leg.astype(np.int64)
        a, b = c[legi % 4], c[(legi + 1) % 4]
        moving = r < self.leg_time
        rows = np.flatnonzero(inside)
        pos[rows[~moving]] = b[~moving]  # holding at the corner reached
        s, sd, sdd = self._progress(r[moving] / self.leg_time)
        d = b[moving] - a[moving]
        m = rows[moving]
        pos[m], vel[m], acc[m] = a[moving] + s[:, None] * d, sd[:, None] * d, sdd[:, None] * d
        return {"pos": pos, "vel": vel, "acc": acc, "yaw": np.full(n, float(self.yaw)),
                "yaw_rate": np.zeros(n), "yaw_acc": np.zeros(n)}


#: scenario name → reference class
TRAJECTORIES = {"hover": Hover, "step": Step, "square": Square}
