"""The vehicle registry: every vehicle is one folder whose ``__init__`` declares ``VEHICLE``
(:class:`mjatt.vehicles.base.Vehicle`).

Where vehicles come from, in this order:

1. the folders of this package (``mjatt/vehicles/<name>/``): the shipped vehicles;
2. plug-in folders named in the environment variable ``MJATT_VEHICLE_PATH`` (paths separated by
   ``os.pathsep``; each a vehicle folder with an ``__init__.py``, its MJCF and optionally a
   ``scenarios/`` folder);
3. installed packages that declare an entry point in the group ``mjatt.vehicles``
   (``name = "package.module:VEHICLE"``);
4. :func:`register` (a vehicle built in code, e.g. by a test).

Everything else in mjatt (CLI, scenario validation, runner, recorder, inspect, sweeps, scenes,
environments, tests) iterates :func:`registry` and never names a vehicle.  Importing this package loads
no mujoco: the descriptors resolve their parts on first use.
"""

from __future__ import annotations

import importlib
import importlib.util
import os
import pkgutil
import sys
from pathlib import Path

from mjatt.errors import ScenarioError
from mjatt.vehicles.base import Vehicle

__all__ = ["Vehicle", "registry", "get", "names", "register", "load_plugin", "UnknownVehicle", "metrics_of"]

_REGISTRY: dict[str, Vehicle] = {}
_ALIASES: dict[str, str] = {}
_LOADED = False
_PLUGIN_PATHS: set[str] = set()


class UnknownVehicle(ScenarioError):
    """A vehicle name that no registered vehicle has."""


def register(vehicle: Vehicle) -> Vehicle:
    """Add ``vehicle`` (and its laws) to the registry; a second vehicle with a taken name is refused."""
    _ensure_loaded()
    return _add(vehicle)


def _add(vehicle: Vehicle) -> Vehicle:
    taken = {*_REGISTRY, *_ALIASES}
    for n in (vehicle.name, *vehicle.aliases):
        if n in taken and _REGISTRY.get(_ALIASES.get(n, n)) is not vehicle:
            raise ValueError(f"vehicle name {n!r} is already registered")
    _REGISTRY[vehicle.name] = vehicle
    for alias in vehicle.aliases:
        _ALIASES[alias] = vehicle.name
    if vehicle.laws is not None:
        from mjatt import controllers

        for law, (cls, doc) in vehicle.get("laws").items():
            controllers.register(law, cls, doc)
    return vehicle


def load_plugin(folder: str | Path) -> Vehicle:
    """Import the vehicle folder ``folder`` (a package with ``VEHICLE`` in its ``__init__``) and register it."""
    folder = Path(folder).resolve()
    key = str(folder)
    if key in _PLUGIN_PATHS:
        return next(v for v in _REGISTRY.values() if v.folder == folder)
    init = folder / "__init__.py"
    if not init.is_file():
        raise ScenarioError(f"vehicle plug-in {str(folder)!r}: no __init__.py (a vehicle folder declares VEHICLE there)")
    module_name = f"mjatt_vehicle_{folder.name}"
    spec = importlib.util.spec_from_file_location(module_name, init, submodule_search_locations=[str(folder)])
    module = importlib.util.module_from_spec(spec)
    sys.modules[module_name] = module
    spec.loader.exec_module(module)
    vehicle = getattr(module, "VEHICLE", None)
    if not isinstance(vehicle, Vehicle):
        raise ScenarioError(f"vehicle plug-in {str(folder)!r}: __init__.py declares no VEHICLE = Vehicle(...)")
    if vehicle.folder is None:
        object.__setattr__(vehicle, "folder", folder)
    _PLUGIN_PATHS.add(key)
    _ensure_loaded()
    return _add(vehicle)


def _ensure_loaded() -> None:
    global _LOADED
    if _LOADED:
        return
    _LOADED = True
    for info in sorted(pkgutil.iter_modules(__path__), key=lambda i: i.name):
        if info.ispkg:
            vehicle = getattr(importlib.import_module(f"{__name__}.{info.name}"), "VEHICLE", None)
            if isinstance(vehicle, Vehicle):
                _add(vehicle)
    for entry in filter(None, os.environ.get("MJATT_VEHICLE_PATH", "").split(os.pathsep)):
        load_plugin(entry)
    from importlib.metadata import entry_points

    for ep in entry_points(group="mjatt.vehicles"):
        _add(ep.load())


def registry() -> dict[str, Vehicle]:
    """name → descriptor of every registered vehicle."""
    _ensure_loaded()
    return dict(_REGISTRY)


def names() -> list[str]:
    return list(registry())


def canonical(name: str) -> str | None:
    """The registered name for ``name`` or one of its aliases (``-`` and ``_`` alike); None if unknown."""
    _ensure_loaded()
    for n in (name, name.replace("-", "_")):
        if n in _REGISTRY:
            return n
        if n in _ALIASES:
            return _ALIASES[n]
    return None


def get(name: str) -> Vehicle:
    """The descriptor of vehicle ``name`` (or an alias); :class:`UnknownVehicle` names the allowed ones."""
    found = canonical(name) if isinstance(name, str) else None
    if found is None:
        from mjatt.schema import suggest

        hint = suggest(str(name), [*_REGISTRY, *_ALIASES])
        raise UnknownVehicle(f"vehicle {name!r} is not known{hint}; allowed: {', '.join(_REGISTRY)}"
                             + (f" (aliases: {', '.join(sorted(_ALIASES))})" if _ALIASES else ""))
    return _REGISTRY[found]


def adapter(name: str) -> type:
    """The adapter class of vehicle ``name``."""
    return get(name).adapter_cls


def metrics_of(name: str, times, signals: dict, scenario: dict) -> dict[str, float]:
    """The metrics of vehicle ``name`` (its descriptor's function) from logged samples and the resolved
    scenario table — what a run reports (:mod:`mjatt.runner`) and what ``mjatt inspect`` recomputes from a
    recording (:mod:`mjatt.inspect`): one function, so the two agree."""
    return get(name).get("metrics")(times, signals, scenario)
