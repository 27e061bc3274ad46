"""The satellite's typed state and constant reference (thesis): what a spacecraft law reads.  Pure numpy.

The types themselves live in the neutral :mod:`mjatt.spacecraft` (the laws import them from there, so that
``mjatt.controllers`` does not import the vehicles); this module keeps the vehicle's names for them.
"""

from __future__ import annotations

import numpy as np

from mjatt.spacecraft import AttitudeState, ConstantAttitude

__all__ = ["AttitudeState", "ConstantAttitude", "sample_state"]


def sample_state() -> AttitudeState:
    """A generic state (thesis Table 1 attitude and rate, no wheel momentum) for protocol tests."""
    return AttitudeState(0.0, np.array([0.5, 0.5, 0.5, 0.5]), np.array([0.02, -0.07, 0.05]), np.zeros(3))
