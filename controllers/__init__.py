"""Attitude-control laws of the mjatt papers: plain numpy/scipy, no simulator imports.

``REGISTRY`` maps the names used in scenario files to the law classes; see
:mod:`controllers.base` for the protocol (``reset()``, ``compute(t, state)``, ``telemetry``).
"""

from controllers.base import Controller, Param, ParamError
from controllers.open_loop import OpenLoopTorque
from controllers.pd import QuaternionPD

#: scenario name → (class, one-line description with the paper reference)
REGISTRY = {
    "pd": (QuaternionPD, "quaternion PD, thesis eq 18 (paper 000)"),
    "open_loop": (OpenLoopTorque, "open-loop sinusoidal body torque (cross-checks)"),
}

__all__ = ["REGISTRY", "Controller", "Param", "ParamError", "QuaternionPD", "OpenLoopTorque", "make"]


def make(name: str, reference=None, **params):
    """Construct the law registered as ``name`` with validated ``params``."""
    try:
        cls = REGISTRY[name][0]
    except KeyError:
        raise ParamError(f"unknown controller {name!r}; allowed: {', '.join(sorted(REGISTRY))}") from None
    return cls(reference=reference, **params)
