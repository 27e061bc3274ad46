"""One schema language for everything a user writes: scenario keys, law parameters, scene and sweep
files.  Pure Python and numpy (the laws declare their parameters with it).

A :class:`Field` is one declared value: its ``kind``, default, doc and bounds.  ``coerce(where, value)``
returns the value in canonical form or raises :class:`~mjatt.errors.ParamError` with the one line every
input error has::

    <where> = <value> is not allowed: expected <what is allowed>

Kinds: ``float``, ``int``, ``bool``, ``str`` (optionally one of ``choices``), ``vec`` (``size`` numbers;
``broadcast`` lets one number stand for all; the laws' ``vec3`` broadcasts, ``vec2`` does not), ``quat`` (4 numbers, not all 0, returned normalised),
``inertia`` (3 positive diagonal entries or a symmetric positive-definite 3×3), ``strlist`` (a list of
strings).  Bounds ``low``/``high`` apply to every component (``low`` exclusive if ``strict_low``).
Every number (``float``, ``int``, ``vec``) must be finite and, unless its field says otherwise, at most
:data:`MAX_MAGNITUDE` in size: no quantity of the shipped models (gains, inertias, rates, times, angles)
comes near it, so a value beyond it is a typo, not a request (and MuJoCo drops controls beyond 1e10).

Tables written as ``{key: (kind, default[, doc])}`` use short kind names (:data:`SHORT`): ``pos`` (a float
> 0), ``nonneg``, ``vec3``, ``vec3pos``, ``vec3nonneg``, ``vec2``, ``vec4nonneg``, ``int`` (>= 0), ...;
:func:`field` turns such a tuple into a :class:`Field`.

Also here, once: :func:`suggest` ("did you mean"), :func:`check_table` (unknown keys, defaults) and the
TOML writer (:func:`toml_value`, :func:`to_toml`).
"""

from __future__ import annotations

import difflib
import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from mjatt.errors import ParamError

__all__ = ["Field", "MAX_MAGNITUDE", "SHORT", "field", "finite_number", "suggest", "check_table", "toml_value", "to_toml"]


#: the largest magnitude of any number a user may write (see the module docstring)
MAX_MAGNITUDE = 1e15


def _number(v) -> bool:
    return isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, bool)


def finite_number(v) -> bool:
    """``v`` is a finite Python number, not a bool (what a number written in a TOML file reads as)."""
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


@dataclass(frozen=True)
class Field:
    """One declared value (see the module docstring for the kinds)."""

    kind: str
    default: Any = None
    doc: str = ""
    low: float | None = None
    high: float | None = None
    strict_low: bool = False
    choices: tuple = ()
    size: int = 0
    broadcast: bool = False

    def __post_init__(self):  # the law tables' spellings "vec3" (one number broadcasts) and "vec2"
        if self.kind in ("vec3", "vec2"):
            object.__setattr__(self, "size", int(self.kind[-1]))
            object.__setattr__(self, "broadcast", self.kind == "vec3" or self.broadcast)

    @property
    def is_vector(self) -> bool:
        return self.kind in ("vec", "vec2", "vec3")

    # ---- words ------------------------------------------------------------------------------------
    def _bounds(self) -> str:
        lo = "" if self.low is None else (f" > {self.low:g}" if self.strict_low else f" >= {self.low:g}")
        hi = "" if self.high is None else f" <= {self.high:g}"
        return lo + (" and" if lo and hi else "") + hi

    def allowed(self) -> str:
        """What is allowed, in words (the end of every error line)."""
        if self.kind == "str":
            return "one of " + ", ".join(repr(c) for c in self.choices) if self.choices else "a string"
        if self.kind == "bool":
            return "true or false"
        if self.kind == "quat":
            return "a list of 4 numbers (w, x, y, z), not all 0"
        if self.kind == "inertia":
            return "3 positive numbers (diagonal) or a symmetric positive-definite 3×3 list of lists"
        if self.kind == "strlist":
            return 'a list of strings'
        if self.is_vector:
            what = (f"a number or a list of {self.size} numbers" if self.broadcast
                    else f"a list of {self.size} numbers")
            return what + (f", each{self._bounds()}" if self._bounds() else "")
        what = {"float": "a number", "int": "an integer"}[self.kind]
        return what + self._bounds()

    # ---- checking ---------------------------------------------------------------------------------
    def coerce(self, where: str, value: Any) -> Any:
        """``value`` in canonical form (float, int, bool, str, float ndarray for ``vec``, list for
        ``quat`` / ``inertia`` / ``strlist``), or :class:`ParamError` naming ``where``."""
        bad = ParamError(f"{where} = {value!r} is not allowed: expected {self.allowed()}")
        kind = self.kind
        if kind == "bool":
            if not isinstance(value, bool):
                raise bad
            return value
        if kind == "str":
            if not isinstance(value, str) or (self.choices and value not in self.choices):
                hint = suggest(value, self.choices) if self.choices and isinstance(value, str) else ""
                raise ParamError(f"{where} = {value!r} is not allowed{hint}: expected {self.allowed()}")
            return value
        if kind == "strlist":
            if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
                raise bad
            return list(value)
        if kind == "quat":
            return self._quat(value, bad)
        if kind == "inertia":
            return self._inertia(value, bad)
        if kind == "int":
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
                raise bad
            out, comps = int(value), [float(value)]
        elif kind == "float":
            if not _number(value):
                raise bad
            out = float(value)
            comps = [out]
        elif self.is_vector:
            if self.broadcast and _number(value):
                value = [value] * self.size
            if (not isinstance(value, (list, tuple, np.ndarray)) or len(value) != self.size
                    or not all(_number(v) for v in value)):
                raise bad
            out = np.array(value, dtype=float)
            comps = list(out)
        else:  # pragma: no cover - a programming error in a schema table
            raise TypeError(f"unknown field kind {kind!r}")
        for c in comps:
            if not math.isfinite(c):
                raise bad
            if (c > MAX_MAGNITUDE and self.high is None) or (c < -MAX_MAGNITUDE and self.low is None):
                raise ParamError(f"{where} = {value!r} is not allowed: expected {self.allowed()}, of magnitude "
                                 f"<= {MAX_MAGNITUDE:g} (a larger value cannot be meant)")
            if self.low is not None and (c <= self.low if self.strict_low else c < self.low):
                raise bad
            if self.high is not None and c > self.high:
                raise bad
        return out

    @staticmethod
    def _quat(value, bad) -> list[float]:
        if not isinstance(value, list) or len(value) != 4 or not all(_number(v) and math.isfinite(v) for v in value):
            raise bad
        out = [float(v) for v in value]
        norm = math.sqrt(sum(v * v for v in out))
        if not 0.0 < norm < math.inf:  # squares overflow (|v| ~ 1e308) or underflow: scale first
            big = max(abs(v) for v in out)
            if big == 0.0:
                raise bad
            out = [v / big for v in out]
            norm = math.sqrt(sum(v * v for v in out))
        return [v / norm for v in out]

    @staticmethod
    def _inertia(value, bad) -> list[list[float]]:
        def ok(v):
            return _number(v) and math.isfinite(v)

        if isinstance(value, list) and len(value) == 3 and all(isinstance(r, list) for r in value):
            if not all(len(r) == 3 and all(ok(v) for v in r) for r in value):
                raise bad
            J = np.array(value, dtype=float)
        elif isinstance(value, list) and len(value) == 3 and all(ok(v) for v in value):
            J = np.diag(np.array(value, dtype=float))
        else:
            raise bad
        if not np.allclose(J, J.T) or np.linalg.eigvalsh(J).min() <= 0:
            raise bad
        return J.tolist()


#: the short kind names of ``(kind, default[, doc])`` tables → the field they mean
SHORT = {
    "str": Field("str"), "bool": Field("bool"), "float": Field("float"), "quat": Field("quat"),
    "inertia": Field("inertia"), "strlist": Field("strlist"),
    "int": Field("int", low=0),
    "pos": Field("float", low=0.0, strict_low=True),
    "nonneg": Field("float", low=0.0),
    "vec2": Field("vec", size=2),
    "vec3": Field("vec", size=3),
    "vec6": Field("vec", size=6),
    "vec3pos": Field("vec", size=3, low=0.0, strict_low=True),
    "vec3nonneg": Field("vec", size=3, low=0.0),
    "vec4nonneg": Field("vec", size=4, low=0.0),
}


def field(spec) -> Field:
    """A :class:`Field` from a Field, a :data:`SHORT` kind name, or a ``(kind, default[, doc])`` tuple."""
    if isinstance(spec, Field):
        return spec
    if isinstance(spec, str):
        return SHORT[spec]
    kind, default, *doc = spec
    return replace(SHORT[kind], default=default, doc=doc[0] if doc else "")


def plain(value: Any) -> Any:
    """A coerced value as plain Python (ndarrays → lists), for tables and TOML."""
    return value.tolist() if isinstance(value, np.ndarray) else value


def suggest(key: str, allowed) -> str:
    """`` (did you mean 'x'?)`` for the closest of ``allowed``, or ``""``."""
    close = difflib.get_close_matches(str(key), [str(a) for a in allowed], n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


def check_table(given: dict, schema: dict, where: str, *, keep_absent: bool = False) -> dict:
    """Validate table ``given`` against ``schema`` (``{key: Field or tuple}``): unknown keys (with "did you
    mean") and bad values raise :class:`ParamError` naming ``<where>.<key>``; missing keys take their
    defaults, except optional keys without one (default None), which stay absent unless ``keep_absent``."""
    if not isinstance(given, dict):
        raise ParamError(f"[{where}] must be a table, got {given!r}")
    for k in given:
        if k not in schema:
            raise ParamError(f"unknown key {where}.{k}{suggest(k, schema)}; allowed in [{where}]: "
                             f"{', '.join(schema) or 'none'}")
    out = {}
    for k, spec in schema.items():
        f = field(spec)
        if k in given:
            out[k] = plain(f.coerce(f"{where}.{k}", given[k]))
        elif f.default is not None or keep_absent:
            out[k] = plain(f.default) if not isinstance(f.default, (list, dict)) else _copy(f.default)
    return out


def _copy(v):
    return [_copy(x) for x in v] if isinstance(v, list) else dict(v) if isinstance(v, dict) else v


# ------------------------------------------------------------------ TOML out
def toml_value(v: Any) -> str:
    """A TOML value that :func:`tomllib.loads` (and so ``mjatt run --set``) reads back equal (floats via
    repr; nan and ±inf as TOML spells them)."""
    if isinstance(v, (bool, np.bool_)):
        return "true" if v else "false"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        v = float(v)
        return repr(v) if math.isfinite(v) else ("nan" if math.isnan(v) else ("inf" if v > 0 else "-inf"))
    if isinstance(v, str):
        return '"' + "".join(_ESCAPES.get(c) or (f"\\u{ord(c):04x}" if ord(c) < 0x20 or ord(c) == 0x7F else c)
                             for c in v) + '"'
    if isinstance(v, (list, tuple, np.ndarray)):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_key(k)} = {toml_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(f"cannot write {type(v).__name__} to TOML")


_ESCAPES = {"\\": "\\\\", '"': '\\"', "\n": "\\n", "\t": "\\t", "\r": "\\r"}


def _key(k: str) -> str:
    return k if k.replace("_", "").replace("-", "").isalnum() else toml_value(str(k))


def to_toml(data: dict) -> str:
    """A table (scalars, lists, tables, arrays of tables) as TOML that :func:`tomllib.loads` reads back
    equal."""
    def is_table_array(v):
        return isinstance(v, list) and any(isinstance(x, dict) for x in v)

    lines = [f"{_key(k)} = {toml_value(v)}" for k, v in data.items() if not isinstance(v, dict) and not is_table_array(v)]
    for k, v in data.items():
        if isinstance(v, dict):
            lines += ["", f"[{_key(k)}]"] + [f"{_key(kk)} = {toml_value(vv)}" for kk, vv in v.items()]
    for k, v in data.items():
        if is_table_array(v):
            for item in v:
                lines += ["", f"[[{_key(k)}]]"] + [f"{_key(kk)} = {toml_value(vv)}" for kk, vv in item.items()]
    return "\n".join(lines) + "\n"
