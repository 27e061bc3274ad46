"""Independent reference for the Crazyflie: paper 001 eq 1–6 integrated with scipy (no MuJoCo).

The plant (paper 001, eq 1–6; J = 0, so eq 2's gyroscopic rotor term vanishes)::

    ṗ = v,   m v̇ = R(q) e₃ U1 − m g e₃                       (eq 1, world frame, z up; d_xyz = 0)
    I ω̇ = [U2 U3 U4]ᵀ − ω × I ω + d                          (eq 2 for diagonal I; any 3×3 I here)
    q̇ = ½ q ⊗ (0, ω)                                          (w-first, body → world; replaces eq 3)
    U = M f                                                   (eq 4: mixer with moment arm a and κ)

The attitude is integrated as a **quaternion** (not Euler angles: no singularity, and it is directly
MuJoCo's qpos[3:7]); ω is the body rate (MuJoCo's qvel[3:6]).  The quaternion is not renormalised
(its norm error is reported).  The rotor lag (eq 6) has two forms:

* ``lag = "thrust"`` (default, the MJCF's): τ ḟ = f_d − f, state f (4,) — what MuJoCo's
  ``dyntype="filter"`` actuator integrates;
* ``lag = "omega"`` (the paper's eq 6): τ Ω̇ = Ω_d − Ω, f = K_F Ω², Ω_d = sqrt(f_d / K_F) — to measure what
  lagging thrust instead of speed changes (same time constant about hover).

The run mirrors a sampled controller: at each sample instant ``times[k]`` the controller sees a
:class:`controllers.quadrotor.QuadrotorState`, its thrust command f_d (clipped to ``thrust_limit``
like MuJoCo's ctrlrange) and the moment disturbance row ``moment_disturbance[k]`` are held until
``times[k + 1]`` (zero-order hold), and the equations are integrated segment by segment with DOP853.
Parameters are explicit (mass, inertia, arm, κ, τ, g); a MuJoCo adapter should take them from the MJCF.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mjatt.analytic import hold_step
from mjatt.controllers.quadrotor import mixer_matrix, quat_to_euler_zyx
from mjatt.multirotor import QuadrotorState
from mjatt.vehicles.crazyflie.paper import ARM, GRAVITY, INERTIA, KAPPA, KF, MASS, T_ROT, THRUST_MAX

__all__ = ["QuadAnalyticResult", "quad_rhs", "simulate_quadrotor"]


@dataclass
class QuadAnalyticResult:
    """Samples at the control instants (N + 1 rows, both ends)."""

    times: np.ndarray
    pos: np.ndarray         # (N+1, 3) m, world
    vel: np.ndarray         # (N+1, 3) m/s, world
    quat: np.ndarray        # (N+1, 4) w-first, body → world
    omega: np.ndarray       # (N+1, 3) rad/s, body
    thrust: np.ndarray      # (N+1, 4) N, actual rotor thrusts (= MuJoCo act)
    thrust_cmd: np.ndarray  # (N+1, 4) N, commanded thrusts after the clip (last row never applied)
    quat_norm_error: float = 0.0
    nfev: int = 0

    @property
    def euler(self) -> np.ndarray:
        """(N+1, 3) roll, pitch, yaw [rad] (ZYX, eq 13)."""
        return quat_to_euler_zyx(self.quat)

    @property
    def signals(self) -> dict[str, np.ndarray]:
        return {"pos": self.pos, "vel": self.vel, "quat": self.quat, "omega": self.omega, "thrust": self.thrust,
                "thrust_cmd": self.thrust_cmd}


def quad_rhs(mass: float, inertia, mixer: np.ndarray, t_rot, gravity: float = GRAVITY, lag: str = "thrust",
             kf: float = KF, world_moment: bool = False):
    """Right-hand side f(t, y, f_cmd, d) for y = (p, v, q, ω, r) (13 + N values), r = f (thrust lag) or Ω.

    ``mixer``: the 4×N allocation (eq 4's M, or a model's B); ``inertia``: (3,) diagonal or 3×3; ``t_rot``:
    scalar or (N,), 0 for an actuator without a lag (its force is the held command; r is not integrated);
    ``d``: body moment (3,) [N m].
    """
    if lag not in ("thrust", "omega"):
        raise ValueError(f"lag = {lag!r}: expected 'thrust' or 'omega'")
    I = np.asarray(inertia, float)
    I = np.diag(I) if I.ndim == 1 else I
    I_inv = np.linalg.inv(I)
    M = np.asarray(mixer, float)
    n = M.shape[1]
    tau = np.broadcast_to(np.asarray(t_rot, float), (n,))
    lagged = tau > 0
    every_lagged = bool(np.all(lagged))
    inv_tau = 1.0 / np.where(lagged, tau, 1.0)
    omega_lag = lag == "omega"

    def f(t, y, f_cmd, d):
        v, q, w, r = y[3:6], y[6:10], y[10:13], y[13:]
        thrust = kf * r * r if omega_lag else r
        if not every_lagged:
            thrust = np.where(lagged, thrust, f_cmd)
        U = M @ thrust
        qw, qx, qy, qz = q
        # R(q) e3 (body z in the world) of the normalised q, as MuJoCo uses it; q stays unit to ~1e-13
        zb = np.array([2 * (qx * qz + qw * qy), 2 * (qy * qz - qw * qx), qw * qw - qx * qx - qy * qy + qz * qz])
        a = zb * (U[0] / (mass * (qw * qw + qx * qx + qy * qy + qz * qz)))
        a[2] -= gravity
        if world_moment:  # d is a world-frame torque held over the period: its body components turn with q
            d = _body_from_world(q, d)
        w_dot = I_inv @ (U[1:] + d - np.cross(w, I @ w))
        wx, wy, wz = w
        q_dot = 0.5 * np.array([-qx * wx - qy * wy - qz * wz,   # ½ q ⊗ (0, ω)
                                qw * wx + qy * wz - qz * wy,
                                qw * wy - qx * wz + qz * wx,
                                qw * wz + qx * wy - qy * wx])
        target = np.sqrt(np.maximum(f_cmd, 0.0) / kf) if omega_lag else f_cmd
        r_dot = (target - r) * inv_tau
        return np.concatenate([v, a, q_dot, w_dot, r_dot if every_lagged else np.where(lagged, r_dot, 0.0)])

    return f


def _rotation(q) -> np.ndarray:
    """Body → world rotation of a quaternion (normalised, as MuJoCo uses it)."""
    w, x, y, z = np.asarray(q, float) / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def _world_from_body(q, v) -> np.ndarray:
    return _rotation(q) @ np.asarray(v, float)


def _body_from_world(q, v) -> np.ndarray:
    return _rotation(q).T @ np.asarray(v, float)


def simulate_quadrotor(controller, times, *, pos0=(0.0, 0.0, 1.0), vel0=(0.0, 0.0, 0.0),
                       quat0=(1.0, 0.0, 0.0, 0.0), omega0=(0.0, 0.0, 0.0), thrust0=None,
                       moment_disturbance=None, mass: float = MASS, inertia=INERTIA, arm: float = ARM,
                       kappa: float = KAPPA, t_rot=T_ROT, gravity: float = GRAVITY, kf: float = KF,
                       thrust_limit=(0.0, THRUST_MAX), lag: str = "thrust", rtol: float = 1e-12,
                       atol: float = 1e-14, mixer=None, moment_frame: str = "body") -> QuadAnalyticResult:
    """Integrate eq 1–6 with ``controller`` sampled at ``times`` (zero-order hold in between).

    Args:
        controller: an object with ``compute(t, QuadrotorState) -> f_d (4,)`` [N] (``reset()`` is called
            here if it has one; pass a fresh object if the law has memory).
        times: sample instants (N + 1,), increasing; the run spans times[0] … times[-1].
        pos0, vel0, quat0, omega0: initial state (world pos/vel, w-first quat, body rate).
        thrust0: initial actual thrusts (4,) [N] (the lag state); default m g/4 each (hover).
        moment_disturbance: (N + 1, 3) body moments d [N m], row k held over [times[k], times[k+1]).
        mass, inertia ((3,) or 3×3), arm, kappa, t_rot, gravity, kf: the model (Table II by default).
        thrust_limit: (low, high) clip of the command (MuJoCo's ctrlrange), an (N, 2) array of them, or None.
        mixer: a model's 4×N allocation instead of eq 4's (then ``arm`` and ``kappa`` are unused).
        moment_frame: "body" (eq 2: d acts in the body frame, as the MJCF's disturbance actuators apply it)
            or "world_held" (d turned into the world frame at each sample and held there over the period:
            what a model without disturbance actuators gets through ``xfrc_applied``).
        lag: "thrust" (MJCF) or "omega" (paper eq 6).
    """
    times = np.asarray(times, float)
    n = len(times) - 1
    if n < 1 or np.any(np.diff(times) <= 0):
        raise ValueError("times must be increasing with at least 2 entries")
    M = mixer_matrix(arm, kappa) if mixer is None else np.asarray(mixer, float)
    n_act = M.shape[1]
    if moment_frame not in ("body", "world_held"):
        raise ValueError(f"moment_frame = {moment_frame!r}: expected 'body' or 'world_held'")
    world = moment_frame == "world_held"
    rhs = quad_rhs(mass, inertia, M, t_rot, gravity, lag, kf, world)
    lagged = np.broadcast_to(np.asarray(t_rot, float), (n_act,)) > 0
    if hasattr(controller, "reset"):
        controller.reset()
    dist = np.zeros((n + 1, 3)) if moment_disturbance is None else np.asarray(moment_disturbance, float)
    if dist.shape != (n + 1, 3):
        raise ValueError(f"moment_disturbance must be ({n + 1}, 3), got {dist.shape}")
    if thrust0 is None:
        f0 = (np.full(4, mass * gravity / 4.0) if mixer is None else
              np.linalg.pinv(M) @ np.array([mass * gravity, 0.0, 0.0, 0.0]))
    else:
        f0 = np.asarray(thrust0, float)
    r0 = np.sqrt(f0 / kf) if lag == "omega" else f0
    y = np.concatenate([pos0, vel0, quat0, omega0, r0]).astype(float)
    out = np.zeros((n + 1, 13 + n_act))
    cmd = np.zeros((n + 1, n_act))
    lim = None if thrust_limit is None else np.asarray(thrust_limit, float)
    nfev = 0
    for k in range(n + 1):
        out[k] = y
        state = QuadrotorState(times[k], y[0:3].copy(), y[3:6].copy(), y[6:10].copy(), y[10:13].copy())
        f_cmd = np.asarray(controller.compute(times[k], state), float)
        if lim is not None:
            f_cmd = np.clip(f_cmd, lim[0], lim[1]) if lim.ndim == 1 else np.clip(f_cmd, lim[:, 0], lim[:, 1])
        cmd[k] = f_cmd
        if k == n:
            break
        d_k = _world_from_body(y[6:10], dist[k]) if world else dist[k]
        y, used = hold_step(rhs, times[k], times[k + 1], y, (f_cmd, d_k), rtol, atol)
        if not np.all(lagged):  # an actuator without a lag gave the held command over the period
            y[13:][~lagged] = f_cmd[~lagged]
        nfev += used
    r = out[:, 13:]
    thrust = kf * r * r if lag == "omega" else r
    norm_err = float(np.max(np.abs(np.linalg.norm(out[:, 6:10], axis=1) - 1.0)))
    return QuadAnalyticResult(times, out[:, 0:3], out[:, 3:6], out[:, 6:10], out[:, 10:13], thrust, cmd, norm_err,
                              nfev)
