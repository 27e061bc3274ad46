"""Vehicle adapters: one module per vehicle, each turning MjData into typed states and commands into
actuator inputs.  ``ADAPTERS`` maps a scenario's ``vehicle`` name to its adapter class."""

from mjatt.vehicles.satellite import SatelliteAdapter

ADAPTERS = {"satellite": SatelliteAdapter}

__all__ = ["ADAPTERS", "SatelliteAdapter"]
