"""Independent reference for the satellite: thesis eq 11 integrated with scipy (no MuJoCo).

The plant (paper 000, Chakrabarti 2019, eq 7–11)::

    J ω̇     = −ω × (J ω + h_w) + T_c + T_d,      T_c = −ḣ_w       (eq 11, T_c: wheels on the bus)
    q̇       = ½ q ⊗ (0, ω)                                         (eq 8, w-first, body → world)
    τ_w ḧ_w = −ḣ_w + T_w,                          T_w = −T        (wheel lag, eq 10)

with ω the body rate, h_w the *absolute* wheel spin momentum and ḣ_w its rate (the lag state, which
is MuJoCo's actuator activation).  T is the controller's body torque after the saturation clip when
the scenario enforces one; T_w = −T is the wheel motor command (the sign convention of
:func:`mjatt.vehicles.satellite.wheel_command`).

This form is exact for rigid axisymmetric wheels when J is the bus inertia *including* the wheels'
transverse inertia but *not* their spin-axis inertia.  **J and τ_w are parameters here**: the
cross-check (:mod:`mjatt.vehicles.satellite.crosscheck`) takes them from the MJCF through
``SatelliteAdapter(model).inertia()`` and ``.wheel_tau``, so the analytic model follows the model
file rather than the thesis's rounded diag(50, 75, 100).  This module itself imports no simulator.

The run mirrors :func:`mjatt.runner.simulate`: the controller (a fresh instance, ``reset()``) is
sampled at the scenario's control instants (:meth:`mjatt.scenario.Scenario.sample_times`) with :class:`mjatt.vehicles.satellite.state.AttitudeState`, its
torque and the disturbance table (:func:`mjatt.disturbances.sample_all`, the scenario's seed) are
held over each control period, and eq 11 is integrated segment by segment with DOP853.  The
quaternion is *not* renormalised (its norm error is reported in ``AnalyticResult.quat_norm_error``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mjatt.analytic import hold_step
from mjatt.disturbances import sample_all, split
from mjatt.vehicles.satellite.state import AttitudeState

__all__ = ["AnalyticResult", "simulate_analytic", "eq11_rhs"]


@dataclass
class AnalyticResult:
    """Samples at the control instants (N + 1 rows, both ends, like ``RunResult.signals``)."""

    times: np.ndarray
    quat: np.ndarray        # (N+1, 4) w-first
    omega: np.ndarray       # (N+1, 3) rad/s, body frame
    h_w: np.ndarray         # (N+1, 3) N m s, absolute wheel momentum
    hdot_w: np.ndarray      # (N+1, 3) N m, lag state (= MuJoCo act); T_c = −hdot_w
    torque_cmd: np.ndarray  # (N+1, 3) N m, body torque T after the clip (last row never applied)
    quat_norm_error: float = 0.0  # max | |q| − 1 | over the samples
    nfev: int = 0

    @property
    def signals(self) -> dict[str, np.ndarray]:
        return {"quat": self.quat, "omega": self.omega, "h_w": self.h_w, "hdot_w": self.hdot_w,
                "torque_cmd": self.torque_cmd}


def eq11_rhs(J: np.ndarray, tau_w: np.ndarray):
    """Right-hand side f(t, y, T_w, T_d) of eq 11 for y = (ω, q, h_w, ḣ_w) (13 values)."""
    J = np.asarray(J, float)
    J_inv = np.linalg.inv(J)
    inv_tau = 1.0 / np.asarray(tau_w, float)

    def f(t, y, T_w, T_d):
        w, q, h, hd = y[0:3], y[3:7], y[7:10], y[10:13]
        wx, wy, wz = w
        qw, qx, qy, qz = q
        w_dot = J_inv @ (-np.cross(w, J @ w + h) - hd + T_d)
        q_dot = 0.5 * np.array([-qx * wx - qy * wy - qz * wz,   # ½ q ⊗ (0, ω)
                                qw * wx + qy * wz - qz * wy,
                                qw * wy - qx * wz + qz * wx,
                                qw * wz + qx * wy - qy * wx])
        return np.concatenate([w_dot, q_dot, hd, (T_w - hd) * inv_tau])

    return f


def simulate_analytic(scenario, controller=None, *, inertia, wheel_tau, torque_limit=None,
                      rtol: float = 1e-12, atol: float = 1e-14) -> AnalyticResult:
    """Integrate thesis eq 11 for ``scenario`` with the same sampling, hold and inputs as the runner.

    Args:
        scenario: a :class:`mjatt.scenario.Scenario` (initial state, duration, control rate, seed,
            disturbances, saturation flag, controller).
        controller: overrides the scenario's law; it is ``reset()`` here.  Pass a *fresh* object, not
            the one a MuJoCo run used, if the law has memory.
        inertia: J (3×3) [kg m²] — the bus inertia the MJCF implies (``SatelliteAdapter.inertia``).
        wheel_tau: τ_w per wheel (3,) [s] (``SatelliteAdapter.wheel_tau``).
        torque_limit: (3, 2) [lo, hi] body-torque clip [N m]; required when ``scenario.saturation``
            (``SatelliteAdapter.torque_limit``).  ``limits.max_rate`` is checked as in the runner.
        rtol, atol: DOP853 tolerances for each control segment.
    """
    f = eq11_rhs(inertia, np.broadcast_to(np.asarray(wheel_tau, float), (3,)))
    ctrl = controller if controller is not None else scenario.make_controller()
    ctrl.reset()
    if scenario.saturation:
        if torque_limit is None:
            raise ValueError("scenario enforces saturation: pass torque_limit (3, 2)")
        lo, hi = np.asarray(torque_limit, float)[:, 0], np.asarray(torque_limit, float)[:, 1]

    n = scenario.n_samples
    _, times = scenario.sample_times()  # exactly the runner's sample instants
    disturbances = scenario.make_disturbances()
    dist = sample_all(disturbances, times, scenario.seed)  # time-only part
    _, state_dist = split(disturbances)
    for sd in state_dist:
        sd.bind(inertia)

    max_rate = scenario.limits["max_rate"]
    init = scenario.initial
    y = np.concatenate([init["omega"], init["quat"], init["h_w"], np.zeros(3)]).astype(float)
    out = np.zeros((n + 1, 13))
    torque_cmd = np.zeros((n + 1, 3))
    nfev = 0
    for k in range(n + 1):
        out[k] = y
        state = AttitudeState(times[k], y[3:7].copy(), y[0:3].copy(), y[7:10].copy())
        T = np.asarray(ctrl.compute(times[k], state), float)
        if scenario.saturation:
            T = np.minimum(np.maximum(T, lo), hi)
        torque_cmd[k] = T
        if k == n:
            break
        if state_dist:  # held over the period, evaluated at the sample as in the runner
            dist[k] += sum(sd.torque(times[k], state.quat) for sd in state_dist)
        y, used = hold_step(f, times[k], times[k + 1], y, (-T, dist[k]), rtol, atol)  # T_w = −T, T_d held
        nfev += used
        if not np.all(np.abs(y[0:3]) <= max_rate):  # the runner's divergence limit (NaN fails too)
            raise RuntimeError(f"analytic run diverged at t = {times[k + 1]:.3f} s: body rate beyond "
                               f"limits.max_rate = {max_rate:g} rad/s")
    norm_err = float(np.max(np.abs(np.linalg.norm(out[:, 3:7], axis=1) - 1.0)))
    return AnalyticResult(times, out[:, 3:7], out[:, 0:3], out[:, 7:10], out[:, 10:13], torque_cmd,
                          norm_err, nfev)
