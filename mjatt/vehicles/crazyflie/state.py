"""The Crazyflie's typed state (paper 001): what a quadrotor law reads at a sample instant.  Pure numpy."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["QuadrotorState", "sample_state"]


@dataclass(slots=True)
class QuadrotorState:
    """What a quadrotor law may read at a sample instant (MuJoCo free joint: qpos, qvel).

    Attributes:
        t: simulation time [s].
        pos: CoM position (3,) [m], world frame (qpos[0:3]).
        vel: CoM velocity (3,) [m/s], world frame (qvel[0:3]).
        quat: attitude (4,) w-first, body → world (qpos[3:7]).
        omega: body rate (p, q, r) (3,) [rad/s], body frame (qvel[3:6]).
    """

    t: float
    pos: np.ndarray
    vel: np.ndarray
    quat: np.ndarray
    omega: np.ndarray


def sample_state() -> QuadrotorState:
    """A generic state near hover (tilted, offset, turning) for protocol tests."""
    return QuadrotorState(0.0, np.array([0.1, -0.1, 0.9]), np.zeros(3), np.array([0.99, 0.05, -0.05, 0.1]),
                          np.array([0.1, -0.2, 0.05]))
