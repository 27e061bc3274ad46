"""What a winged-cone law and the winged-cone adapter share: the typed state a law reads (paper 004).
Pure numpy: the laws (``mjatt.controllers``) and the vehicles (``mjatt.vehicles``) both import this
module, and neither imports the other for it.  The aerodynamic model both use is the neutral
:mod:`mjatt.winged_cone_aero`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # a type only: the analytic model imports this module and must not import aero
    from mjatt import winged_cone_aero as aero

__all__ = ["HypersonicState"]


@dataclass(slots=True)
class HypersonicState:
    """What a winged-cone law may read at a sample instant.

    Attributes:
        t: simulation time [s].
        attitude: θ = (α, β, μ) [rad].
        rates: ω = (q, r, p) [rad/s] (the paper's order; FRD body axes).
        V: airspeed [m/s];  gamma: flight-path angle [rad];  chi: heading [rad];  H: altitude [m].
        deflection: the actual surface deflections (δe, δa, δr) [rad] (actuator states).
        quat: MuJoCo body (FLU) → world attitude, w-first (for state-dependent disturbances).
        airframe: the airframe's nominal configuration (α scale, transfer mode) — what the designer
            knows; never the plant's uncertainty.  Laws whose ``alpha_scale`` is 0 / ``transfer`` is
            "airframe" take theirs from here (None: physical degrees, "site").
    """

    t: float
    attitude: np.ndarray
    rates: np.ndarray
    V: float
    gamma: float
    chi: float
    H: float
    deflection: np.ndarray
    quat: np.ndarray
    airframe: aero.AeroConfig | None = None
