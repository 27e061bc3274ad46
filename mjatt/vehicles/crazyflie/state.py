"""The Crazyflie's typed state (paper 001): what a quadrotor law reads at a sample instant.  Pure numpy.

The type itself lives in the neutral :mod:`mjatt.multirotor` (the laws import it from there, so that
``mjatt.controllers`` does not import the vehicles); this module keeps the vehicle's name for it.
"""

from __future__ import annotations

import numpy as np

from mjatt.multirotor import QuadrotorState

__all__ = ["QuadrotorState", "sample_state"]


def sample_state() -> QuadrotorState:
    """A generic state near hover (tilted, offset, turning) for protocol tests."""
    return QuadrotorState(0.0, np.array([0.1, -0.1, 0.9]), np.zeros(3), np.array([0.99, 0.05, -0.05, 0.1]),
                          np.array([0.1, -0.2, 0.05]))
