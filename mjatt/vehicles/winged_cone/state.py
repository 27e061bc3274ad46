"""The winged cone's typed state (paper 004): what a winged-cone law reads at a sample instant.  Pure numpy.

The type itself lives in the neutral :mod:`mjatt.hypersonic` (the laws import it from there, so that
``mjatt.controllers`` does not import the vehicles); this module keeps the vehicle's name for it.
"""

from __future__ import annotations

import numpy as np

from mjatt.hypersonic import HypersonicState

__all__ = ["HypersonicState", "sample_state"]


def sample_state() -> HypersonicState:
    """A generic state of the paper's flight condition for protocol tests."""
    return HypersonicState(0.0, np.array([0.14, 0.0, 0.0]), np.zeros(3), 2500.0, 0.0, 0.0, 33528.0,
                           np.zeros(3), np.array([1.0, 0.0, 0.0, 0.0]))
