"""The controller protocol and the declared-parameter machinery every law uses.

A controller is a plain object with

* ``reset()`` — forget all internal state (filters, memories) before a run;
* ``compute(t, state) -> np.ndarray`` — the command at sample time ``t`` [s] from a typed state
  (for attitude laws :class:`mjatt.spacecraft.AttitudeState`; the command is the desired body torque
  T [N m], body frame — the vehicle adapter turns it into actuator commands);
* ``telemetry`` — a dict of extra signals from the last ``compute`` (e.g. ``"sliding"`` for the sliding
  variable S), logged by the runner and used for reaching times.  Empty when there are none.
* optionally ``telemetry_packed`` and ``telemetry_columns`` — the same signals as one array whose last
  axis holds them side by side (``telemetry_columns``: name → slice of it, :func:`packed_columns`), so the
  runner logs a sample's telemetry in one copy instead of one per signal.  None until the first compute.

Controllers never import mujoco: they see numbers, not the simulator.

Each law declares its parameters in ``PARAMS`` (name → :class:`Param`), so scenario files can be
validated with one clear line per mistake and ``mjatt list`` can show what a law accepts.
"""

from __future__ import annotations

from typing import Any, ClassVar, Protocol, runtime_checkable

import numpy as np

from mjatt.errors import ParamError
from mjatt.schema import Field

__all__ = ["Controller", "Param", "ParamError", "DeclaredParams", "packed_columns", "same_reference"]


def packed_columns(widths: dict[str, int]) -> dict[str, slice]:
    """name → its columns in a packed telemetry row holding the signals of ``widths`` in that order."""
    out, start = {}, 0
    for name, w in widths.items():
        out[name], start = slice(start, start + w), start + w
    return out


@runtime_checkable
class Controller(Protocol):
    telemetry: dict[str, np.ndarray]

    def reset(self) -> None: ...

    def compute(self, t: float, state: Any) -> np.ndarray: ...




#: a declared law parameter: one field of the schema language every user input shares
#: (:class:`mjatt.schema.Field`: kind "float", "int", "bool", "str" with ``choices``, "vec3" (three
#: numbers; one number is broadcast), "vec2", or "vec" with ``size``; bounds ``low``/``high``; ``doc``
#: says what it is, with units)
Param = Field


class DeclaredParams:
    """Mixin: ``__init__(**params)`` validated against the class's ``PARAMS`` table.

    Unknown names raise :class:`ParamError` listing the allowed ones; missing names take defaults.
    Validated values become attributes of the same name.
    """

    PARAMS: ClassVar[dict[str, Param]] = {}
    #: True for a law whose ``compute`` is written over a leading case axis: the same code takes one
    #: state (arrays (3,), (4,)) or a batch's (arrays (N, 3), (N, 4)) with its parameters stacked (N, ...)
    #: by :meth:`stack`, so a batch of cases evaluates the law once per control period (a law may instead
    #: override :meth:`stack` to return an object that evaluates its cases together, as the winged cone's
    #: compiled laws do)
    CASE_AXIS: ClassVar[bool] = False

    def _init_params(self, params: dict[str, Any]) -> None:
        unknown = sorted(set(params) - set(self.PARAMS))
        if unknown:
            raise ParamError(
                f"unknown parameter {unknown[0]!r} for {type(self).__name__}; allowed: "
                + ", ".join(sorted(self.PARAMS))
            )
        for name, spec in self.PARAMS.items():
            value = params.get(name, spec.default)
            # a parameter without a default that is not given stays None: the law takes it from its vehicle
            setattr(self, name, None if value is None and spec.default is None else spec.coerce(name, value))

    @classmethod
    def stack(cls, laws: list) -> "DeclaredParams | None":
        """One law over the case axis of ``laws`` (instances of this class, just reset), or None when the
        class is not written over a case axis or the laws cannot share one evaluation (their references
        differ).  Parameters equal in every case stay as they are; the others become (N, ...) arrays, a
        scalar per case (N, 1), so that they broadcast against (N, 3) states."""
        import copy

        if not cls.CASE_AXIS or any(type(law) is not cls for law in laws):
            return None
        first = laws[0]
        if not same_reference(laws):
            return None
        law = copy.copy(first)
        for name in cls.PARAMS:
            values = [getattr(x, name) for x in laws]
            if all(_equal(v, values[0]) for v in values[1:]):
                continue
            arr = np.array([np.asarray(v, float) for v in values])
            setattr(law, name, arr.reshape(len(laws), -1) if arr.ndim == 1 else arr)
        return law

    def params(self) -> dict[str, Any]:
        """The parameter values in use, as plain Python (lists for vectors)."""
        out = {}
        for name in self.PARAMS:
            v = getattr(self, name)
            out[name] = v.tolist() if isinstance(v, np.ndarray) else v
        return out


def same_reference(laws: list) -> bool:
    """Whether ``laws`` follow one reference (as :meth:`DeclaredParams.stack` needs), seen through the
    runner's lookup tables (a :class:`Tabulated` gives the values of the trajectory it wraps)."""
    from mjatt.controllers.trajectories import Tabulated

    def trajectory(law):
        ref = getattr(law, "reference", None)
        return ref.ref if isinstance(ref, Tabulated) else ref

    ref = trajectory(laws[0])
    return all(trajectory(law) == ref for law in laws[1:])


def _equal(a, b) -> bool:
    return a is b or (np.shape(a) == np.shape(b) and bool(np.all(np.asarray(a) == np.asarray(b))))
