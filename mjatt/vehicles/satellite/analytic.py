"""Independent reference for the satellite: thesis eq 11 integrated with scipy (no MuJoCo).

The plant (paper 000, Chakrabarti 2019, eq 7–11), for N wheels with spin axes a_i (the columns of A,
bus frame) and torque map B = A diag(s) (s_i: the actuator's gear × gain; A = B = I for the thesis)::

    J ω̇     = −ω × (J ω + A h) − B f + T_d                          (eq 11, −B f = T_c: wheels on the bus)
    q̇       = ½ q ⊗ (0, ω)                                         (eq 8, w-first, body → world)
    ḣ       = diag(s) f                                             (each wheel's absolute spin momentum)
    τ_w ḟ   = −f + u,   u = −B⁺ T                                    (wheel lag, eq 10; T_w = −T for B = I)

with ω the body rate, h the N *absolute* wheel spin momenta, f the wheels' lag states (MuJoCo's actuator
activations; a wheel without lag, τ_w = 0, applies f = u at once) and u the wheel commands.  T is the
controller's body torque after the wheels' limits when the scenario enforces them
(:meth:`mjatt.vehicles.satellite.allocation.Allocation.limit`), and u the minimum-norm allocation of the
same module (the sign convention of :func:`mjatt.vehicles.satellite.adapter.wheel_command`).  The laws
read the bus-frame momentum A h.

This form is exact for rigid axisymmetric wheels when J is the bus inertia *including* the wheels'
transverse inertia but *not* their spin-axis inertia.  **J and τ_w are parameters here**: the
cross-check (:mod:`mjatt.vehicles.satellite.crosscheck`) takes them from the MJCF through
``SatelliteAdapter(model).inertia()``, ``.wheel_tau``, ``.axes`` and ``.allocation``, so the analytic model
follows the model file rather than the thesis's rounded diag(50, 75, 100) and three wheels.  This module itself imports no simulator.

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
from mjatt.vehicles.satellite.allocation import Allocation
from mjatt.vehicles.satellite.state import AttitudeState

__all__ = ["AnalyticResult", "simulate_analytic", "eq11_rhs"]


@dataclass
class AnalyticResult:
    """Samples at the control instants (K + 1 rows, both ends, like ``RunResult.signals``); N wheels."""

    times: np.ndarray
    quat: np.ndarray        # (K+1, 4) w-first
    omega: np.ndarray       # (K+1, 3) rad/s, body frame
    h_w: np.ndarray         # (K+1, N) N m s, absolute momentum of each wheel about its axis
    hdot_w: np.ndarray      # (K+1, N) lag states f (= MuJoCo act; N m for unit gear and gain)
    torque_cmd: np.ndarray  # (K+1, 3) N m, body torque T after the limits (last row never applied)
    quat_norm_error: float = 0.0  # max | |q| − 1 | over the samples
    nfev: int = 0

    @property
    def signals(self) -> dict[str, np.ndarray]:
        return {"quat": self.quat, "omega": self.omega, "h_w": self.h_w, "hdot_w": self.hdot_w,
                "torque_cmd": self.torque_cmd}


def eq11_rhs(J: np.ndarray, tau_w: np.ndarray, axes: np.ndarray | None = None, torque_map: np.ndarray | None = None):
    """Right-hand side f(t, y, u, T_d) of eq 11 for y = (ω, q, h, f) (7 + 2N values); ``axes`` A and
    ``torque_map`` B (3 × N) default to the thesis's triad (I); a wheel with τ_w = 0 holds f (set to u)."""
    J = np.asarray(J, float)
    J_inv = np.linalg.inv(J)
    A = np.eye(3) if axes is None else np.asarray(axes, float)
    B = A if torque_map is None else np.asarray(torque_map, float)
    n = A.shape[1]
    scale = np.einsum("ij,ij->j", A, B) / np.einsum("ij,ij->j", A, A)  # s_i = gear × gain (signed)
    tau = np.broadcast_to(np.asarray(tau_w, float), (n,))
    lagged = tau > 0
    inv_tau = np.where(lagged, 1.0 / np.where(lagged, tau, 1.0), 0.0)
    triad = axes is None or (np.array_equal(A, np.eye(3)) and np.array_equal(B, A))

    def f(t, y, u, T_d):
        w, q, h, hd = y[0:3], y[3:7], y[7:7 + n], y[7 + n:7 + 2 * n]
        wx, wy, wz = w
        qw, qx, qy, qz = q
        if triad:  # the thesis's arithmetic
            w_dot = J_inv @ (-np.cross(w, J @ w + h) - hd + T_d)
            h_dot = hd
        else:
            w_dot = J_inv @ (-np.cross(w, J @ w + A @ h) - B @ hd + T_d)
            h_dot = scale * hd
        q_dot = 0.5 * np.array([-qx * wx - qy * wy - qz * wz,   # ½ q ⊗ (0, ω)
                                qw * wx + qy * wz - qz * wy,
                                qw * wy - qx * wz + qz * wx,
                                qw * wz + qx * wy - qy * wx])
        return np.concatenate([w_dot, q_dot, h_dot, (u - hd) * inv_tau])

    return f


def simulate_analytic(scenario, controller=None, *, inertia, wheel_tau, torque_limit=None, axes=None,
                      allocation: Allocation | None = None, wheel_saturation: str = "auto",
                      rtol: float = 1e-12, atol: float = 1e-14) -> AnalyticResult:
    """Integrate thesis eq 11 for ``scenario`` with the same sampling, hold and inputs as the runner.

    Args:
        scenario: a :class:`mjatt.scenario.Scenario` (initial state, duration, control rate, seed,
            disturbances, saturation flag, controller).
        controller: overrides the scenario's law; it is ``reset()`` here.  Pass a *fresh* object, not
            the one a MuJoCo run used, if the law has memory.
        inertia: J (3×3) [kg m²] — the bus inertia the MJCF implies (``SatelliteAdapter.inertia``).
        wheel_tau: τ_w per wheel (N,) [s], 0 for a wheel without lag (``SatelliteAdapter.wheel_tau``).
        torque_limit: (N, 2) [lo, hi] wheel command limits [N m]; required when ``scenario.saturation``
            (``SatelliteAdapter.torque_limit``).  ``limits.max_rate`` is checked as in the runner.
        axes: A, the wheels' spin axes (3 × N, bus frame; default the triad I) (``SatelliteAdapter.axes``).
        allocation: the wheels' :class:`Allocation` (default: of A) (``SatelliteAdapter.allocation``).
        wheel_saturation: the scenario's rule ("auto", "clip", "scale").
        rtol, atol: DOP853 tolerances for each control segment.
    """
    A = np.eye(3) if axes is None else np.asarray(axes, float)
    alloc = allocation if allocation is not None else Allocation(A, [f"wheel {i + 1}" for i in range(A.shape[1])])
    n = A.shape[1]
    tau = np.broadcast_to(np.asarray(wheel_tau, float), (n,))
    f = eq11_rhs(inertia, tau, None if axes is None else A, None if axes is None else alloc.B)
    ctrl = controller if controller is not None else scenario.make_controller()
    ctrl.reset()
    if scenario.saturation:
        if torque_limit is None:
            raise ValueError("scenario enforces saturation: pass torque_limit (N, 2)")
        lo, hi = np.asarray(torque_limit, float)[:, 0], np.asarray(torque_limit, float)[:, 1]
        rule = alloc.rule(wheel_saturation)

    k_last = scenario.n_samples
    _, times = scenario.sample_times()  # exactly the runner's sample instants
    disturbances = scenario.make_disturbances()
    dist = sample_all(disturbances, times, scenario.seed)  # time-only part
    _, state_dist = split(disturbances)
    for sd in state_dist:
        sd.bind(inertia)

    max_rate = scenario.limits["max_rate"]
    init = scenario.initial
    h0 = np.asarray(init["h_w"], float) if axes is None else np.linalg.pinv(A) @ np.asarray(init["h_w"], float)
    y = np.concatenate([init["omega"], init["quat"], h0, np.zeros(n)]).astype(float)
    out = np.zeros((k_last + 1, 7 + 2 * n))
    torque_cmd = np.zeros((k_last + 1, 3))
    instant = tau <= 0  # wheels without lag: their state is the command itself
    nfev = 0
    for k in range(k_last + 1):
        out[k] = y
        h_bus = y[7:7 + n].copy() if axes is None else A @ y[7:7 + n]
        state = AttitudeState(times[k], y[3:7].copy(), y[0:3].copy(), h_bus)
        T = np.asarray(ctrl.compute(times[k], state), float)
        if scenario.saturation:
            T = alloc.limit(T, lo, hi, rule)
        torque_cmd[k] = T
        if k == k_last:
            break
        if state_dist:  # held over the period, evaluated at the sample as in the runner
            dist[k] += sum(sd.torque(times[k], state.quat) for sd in state_dist)
        u = alloc.command(T)  # T_w = −T for the triad
        if scenario.saturation:
            u = np.minimum(np.maximum(u, lo), hi)  # MuJoCo clamps an enforced ctrlrange too
        if instant.any():
            y[7 + n:][instant] = u[instant]
        y, used = hold_step(f, times[k], times[k + 1], y, (u, dist[k]), rtol, atol)  # u, T_d held
        nfev += used
        if not np.all(np.abs(y[0:3]) <= max_rate):  # the runner's divergence limit (NaN fails too)
            raise RuntimeError(f"analytic run diverged at t = {times[k + 1]:.3f} s: body rate beyond "
                               f"limits.max_rate = {max_rate:g} rad/s")
    norm_err = float(np.max(np.abs(np.linalg.norm(out[:, 3:7], axis=1) - 1.0)))
    return AnalyticResult(times, out[:, 3:7], out[:, 0:3], out[:, 7:7 + n], out[:, 7 + n:], torque_cmd,
                          norm_err, nfev)
