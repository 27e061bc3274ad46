"""Vehicle adapters: one module per vehicle, each turning MjData into typed states and commands into
actuator inputs.  ``ADAPTERS`` maps a scenario's ``vehicle`` name to its adapter class."""

from mjatt.vehicles.crazyflie import CrazyflieAdapter
from mjatt.vehicles.satellite import SatelliteAdapter
from mjatt.vehicles.winged_cone import WingedConeAdapter

ADAPTERS = {"satellite": SatelliteAdapter, "crazyflie": CrazyflieAdapter, "winged_cone": WingedConeAdapter}
#: per vehicle: the model, law and reference type a scenario gets when it names none
DEFAULTS = {
    "satellite": {"model": "satellite", "controller": "pd", "reference": "constant"},
    "crazyflie": {"model": "crazyflie", "controller": "quad_pd", "reference": "hover"},
    "winged_cone": {"model": "winged_cone", "controller": "ippdsc_ndo", "reference": "hypersonic_attitude"},
}

__all__ = ["ADAPTERS", "DEFAULTS", "SatelliteAdapter", "CrazyflieAdapter", "WingedConeAdapter"]
