"""What a spacecraft model file says of the quantities the attitude laws take from it by default
(:attr:`mjatt.vehicles.base.Vehicle.law_defaults`): the nominal J the laws design with.

Read from the model file as compiled, before a scenario's ``[plant]`` changes (those act on the plant
only, the law keeps its nominal values).  A model that cannot be read gives nothing here; the run then
refuses it with its own one-line error.
"""

from __future__ import annotations

import warnings
from pathlib import Path

from mjatt.errors import MjattInputError

__all__ = ["law_defaults"]

_CACHE: dict[tuple, dict] = {}


def law_defaults(model: str) -> dict:
    """``{"inertia": J (3×3 list), "inertia_diagonal": diag J, "spin_inertia": [I_s,i]}`` of ``model``
    (a shipped name or an MJCF path) [kg m²]; ``{}`` if it does not load as a spacecraft."""
    from mjatt.models import load_model
    from mjatt.resources import model_path
    from mjatt.vehicles.satellite.adapter import SatelliteAdapter

    try:
        path = Path(model_path(model))
        key = (str(path.resolve()), path.stat().st_mtime_ns, path.stat().st_size)
    except (MjattInputError, OSError):
        return {}
    if key not in _CACHE:
        try:
            with warnings.catch_warnings():  # the run warns once, when it builds its plant
                warnings.simplefilter("ignore")
                adapter = SatelliteAdapter(load_model(path))
                J = adapter.inertia()
            _CACHE[key] = {"inertia": J.tolist(), "inertia_diagonal": J.diagonal().tolist(),
                           "spin_inertia": adapter.spin_inertia.tolist()}
        except (MjattInputError, AttributeError):
            _CACHE[key] = {}
    return _CACHE[key]
