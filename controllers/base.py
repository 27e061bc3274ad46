"""The controller protocol and the declared-parameter machinery every law uses.

A controller is a plain object with

* ``reset()`` — forget all internal state (filters, memories) before a run;
* ``compute(t, state) -> np.ndarray`` — the command at sample time ``t`` [s] from a typed state
  (for attitude laws :class:`mjatt.vehicles.satellite.state.AttitudeState`; the command is the desired body torque
  T [N m], body frame — the vehicle adapter turns it into actuator commands);
* ``telemetry`` — a dict of extra signals from the last ``compute`` (e.g. ``"sliding"`` for the sliding
  variable S), logged by the runner and used for reaching times.  Empty when there are none.

Controllers never import mujoco: they see numbers, not the simulator.

Each law declares its parameters in ``PARAMS`` (name → :class:`Param`), so scenario files can be
validated with one clear line per mistake and ``mjatt list`` can show what a law accepts.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar, Protocol, runtime_checkable

import numpy as np

from mjatt.errors import ParamError

__all__ = ["Controller", "Param", "ParamError", "DeclaredParams"]


@runtime_checkable
class Controller(Protocol):
    telemetry: dict[str, np.ndarray]

    def reset(self) -> None: ...

    def compute(self, t: float, state: Any) -> np.ndarray: ...




@dataclass(frozen=True)
class Param:
    """One declared controller parameter.

    kind: ``"float"`` (a number), ``"vec3"`` (three numbers; a single number is broadcast),
    ``"vec2"`` (two numbers), ``"int"``, ``"bool"`` or ``"str"`` (one of ``choices``).  ``low``/``high`` bound every component (inclusive unless
    ``strict_low``).  ``doc`` says what it is, with units.
    """

    kind: str
    default: Any
    doc: str
    low: float | None = None
    high: float | None = None
    strict_low: bool = False
    choices: tuple[str, ...] = ()

    def allowed(self) -> str:
        if self.kind == "str":
            return "one of " + ", ".join(repr(c) for c in self.choices)
        what = {"float": "a number", "vec3": "a number or a list of 3 numbers", "vec2": "a list of 2 numbers",
                "int": "an integer", "bool": "true or false"}[self.kind]
        lo = "" if self.low is None else (f" > {self.low:g}" if self.strict_low else f" >= {self.low:g}")
        hi = "" if self.high is None else f" <= {self.high:g}"
        bounds = (lo + (" and" if lo and hi else "") + hi) if (lo or hi) else ""
        return what + (f", each{bounds}" if bounds and self.kind.startswith("vec") else bounds)

    def coerce(self, name: str, value: Any) -> Any:
        """Check ``value`` and return it in canonical form (vec3 → float ndarray (3,))."""
        bad = ParamError(f"{name} = {value!r} is not allowed: expected {self.allowed()}")
        if self.kind == "bool":
            if not isinstance(value, bool):
                raise bad
            return value
        if self.kind == "str":
            if value not in self.choices:
                raise bad
            return value
        if self.kind == "int":
            if isinstance(value, bool) or not isinstance(value, int):
                raise bad
            out = value
            comps = [float(value)]
        elif self.kind == "float":
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise bad
            out = float(value)
            comps = [out]
        elif self.kind in ("vec3", "vec2"):
            size = int(self.kind[-1])
            if self.kind == "vec3" and isinstance(value, (int, float)) and not isinstance(value, bool):
                value = [value] * 3
            if (not isinstance(value, (list, tuple, np.ndarray)) or len(value) != size
                    or any(isinstance(v, bool) or not isinstance(v, (int, float, np.floating)) for v in value)):
                raise bad
            out = np.array(value, dtype=float)
            comps = list(out)
        else:  # pragma: no cover - a programming error in a PARAMS table
            raise TypeError(f"unknown parameter kind {self.kind!r}")
        for c in comps:
            if not np.isfinite(c):
                raise bad
            if self.low is not None and (c <= self.low if self.strict_low else c < self.low):
                raise bad
            if self.high is not None and c > self.high:
                raise bad
        return out


class DeclaredParams:
    """Mixin: ``__init__(**params)`` validated against the class's ``PARAMS`` table.

    Unknown names raise :class:`ParamError` listing the allowed ones; missing names take defaults.
    Validated values become attributes of the same name.
    """

    PARAMS: ClassVar[dict[str, Param]] = {}

    def _init_params(self, params: dict[str, Any]) -> None:
        unknown = sorted(set(params) - set(self.PARAMS))
        if unknown:
            raise ParamError(
                f"unknown parameter {unknown[0]!r} for {type(self).__name__}; allowed: "
                + ", ".join(sorted(self.PARAMS))
            )
        for name, spec in self.PARAMS.items():
            setattr(self, name, spec.coerce(name, params.get(name, spec.default)))

    def params(self) -> dict[str, Any]:
        """The parameter values in use, as plain Python (lists for vectors)."""
        out = {}
        for name in self.PARAMS:
            v = getattr(self, name)
            out[name] = v.tolist() if isinstance(v, np.ndarray) else v
        return out
