"""Vehicle adapters: one module per vehicle, each turning MjData into typed states and commands into
actuator inputs.  ``ADAPTERS`` maps a scenario's ``vehicle`` name to its adapter class."""

from mjatt.vehicles.crazyflie import CrazyflieAdapter
from mjatt.vehicles.satellite import SatelliteAdapter

ADAPTERS = {"satellite": SatelliteAdapter, "crazyflie": CrazyflieAdapter}
#: per vehicle: the model, law and reference type a scenario gets when it names none
DEFAULTS = {
    "satellite": {"model": "satellite", "controller": "pd", "reference": "constant"},
    "crazyflie": {"model": "crazyflie", "controller": "quad_pd", "reference": "hover"},
}

__all__ = ["ADAPTERS", "DEFAULTS", "SatelliteAdapter", "CrazyflieAdapter"]
