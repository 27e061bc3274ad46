"""The success-criterion language of a sweep file (``success = ...``): parsed into a small AST, never
evaluated as Python (see :mod:`mjatt.sweeps` for the language)."""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Any

from mjatt.errors import ScenarioError
from mjatt.schema import finite_number, suggest, toml_value

_TOKEN = re.compile(r"""\s*(?:(?P<num>[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?|[-+]?inf\b|nan\b)
                         |(?P<str>'[^']*'|"[^"]*")
                         |(?P<op><=|>=|==|!=|<|>)
                         |(?P<paren>[()])
                         |(?P<name>[A-Za-z_][A-Za-z0-9_]*))""", re.VERBOSE)
_OPS = {"<": lambda a, b: a < b, "<=": lambda a, b: a <= b, ">": lambda a, b: a > b,
        ">=": lambda a, b: a >= b, "==": lambda a, b: a == b, "!=": lambda a, b: a != b}
STATUSES = ("completed", "diverged", "error")


def known_metrics(vehicle: str | None = None) -> list[str]:
    """The metric names of ``vehicle`` (its descriptor's ``metric_docs``), or of every registered vehicle."""
    from mjatt import vehicles

    chosen = [vehicles.get(vehicle)] if vehicle is not None else list(vehicles.registry().values())
    return list(dict.fromkeys(k for v in chosen for k in v.get("metric_docs")))


@dataclass(frozen=True)
class Criterion:
    """A parsed success criterion: ``text`` as stated, ``tree`` the AST
    (``("cmp", name, op, value)``, ``("and", [...])``, ``("or", [...])``, ``("not", node)``)."""

    text: str
    tree: tuple

    def holds(self, status: str, metrics: dict) -> bool:
        """The criterion alone (without the implicit "status is completed")."""
        def ev(node):
            tag = node[0]
            if tag == "cmp":
                _, name, op, value = node
                if name == "status":
                    return _OPS[op](status, value)
                v = metrics.get(name)
                v = math.nan if v is None else float(v)
                return bool(_OPS[op](v, value))
            if tag == "and":
                return all(ev(n) for n in node[1])
            if tag == "or":
                return any(ev(n) for n in node[1])
            return not ev(node[1])
        return ev(self.tree)

    def success(self, status: str, metrics: dict) -> bool:
        return status == "completed" and self.holds(status, metrics)

    def comparisons(self) -> list[tuple[str, str, Any]]:
        out = []

        def walk(node):
            if node[0] == "cmp":
                out.append(node[1:])
            elif node[0] == "not":
                walk(node[1])
            else:
                for n in node[1]:
                    walk(n)
        walk(self.tree)
        return out


def parse_criterion(text: str, where: str = "success", vehicle: str | None = None) -> Criterion:
    """Parse the criterion language (see :mod:`mjatt.sweeps`, "Success"); ScenarioError on any mistake.  Metric
    names are those of ``vehicle`` (default: any registered vehicle's)."""
    def bad(msg):
        return ScenarioError(f"{where} = {text!r} is not allowed: {msg}")

    tokens, pos = [], 0
    text_s = text.rstrip()
    while pos < len(text_s):
        m = _TOKEN.match(text_s, pos)
        if not m or m.end() == pos:
            raise bad(f"cannot read {text_s[pos:].strip()[:20]!r}; expected NAME OP VALUE joined with and/or/not")
        kind = m.lastgroup
        val = m.group(kind)
        if kind == "name" and val in ("and", "or", "not"):
            kind = val
        tokens.append((kind, val))
        pos = m.end()
    tokens.append(("end", ""))
    i = 0
    known = known_metrics(vehicle)

    def peek():
        return tokens[i][0]

    def take(kind=None):
        nonlocal i
        k, v = tokens[i]
        if kind is not None and k != kind:
            raise bad(f"expected {kind} but found {v or 'the end'!r}")
        i += 1
        return v

    def atom():
        if peek() == "paren" and tokens[i][1] == "(":
            take()
            node = disj()
            if tokens[i] != ("paren", ")"):
                raise bad("a '(' is not closed")
            take()
            return node
        if peek() == "not":
            take()
            return ("not", atom())
        if peek() != "name":
            raise bad(f"expected a metric name or 'status' but found {tokens[i][1] or 'the end'!r}")
        name = take()
        if name != "status" and name not in known:
            raise bad(f"unknown metric {name!r}{suggest(name, known + ['status'])}; known: status, "
                      + ", ".join(known))
        if peek() != "op":
            raise bad(f"expected one of < <= > >= == != after {name!r}")
        op = take()
        kind, raw = tokens[i]
        take()
        if name == "status":
            if kind != "str" or op not in ("==", "!="):
                raise bad("status compares with == or != to a quoted word: " + ", ".join(repr(s) for s in STATUSES))
            value = raw[1:-1]
            if value not in STATUSES:
                raise bad(f"status {value!r} does not exist; allowed: " + ", ".join(repr(s) for s in STATUSES))
        else:
            if kind != "num":
                raise bad(f"{name} compares with a number, not {raw or 'nothing'!r}")
            value = float(raw)
        return ("cmp", name, op, value)

    def conj():
        items = [atom()]
        while peek() == "and":
            take()
            items.append(atom())
        return items[0] if len(items) == 1 else ("and", items)

    def disj():
        items = [conj()]
        while peek() == "or":
            take()
            items.append(conj())
        return items[0] if len(items) == 1 else ("or", items)

    if not text.strip():
        raise bad("the criterion is empty")
    tree = disj()
    if peek() != "end":
        raise bad(f"unexpected {tokens[i][1]!r}; join comparisons with and/or")
    return Criterion(text.strip(), tree)


def criterion_from_toml(value: Any, source: str, vehicle: str | None = None) -> Criterion:
    if value is None:
        return parse_criterion("status == 'completed'")
    if isinstance(value, str):
        try:
            return parse_criterion(value, vehicle=vehicle)
        except ScenarioError as e:
            raise ScenarioError(f"{source}: {e}") from None
    if isinstance(value, list) and value and all(isinstance(x, dict) for x in value):
        parts = []
        for j, item in enumerate(value):
            where = f"success[{j}]"
            for k in item:
                if k not in ("metric", "op", "value"):
                    raise ScenarioError(f"{source}: unknown key {where}.{k}{suggest(k, ('metric', 'op', 'value'))}; "
                                        "allowed: metric, op, value")
            if set(item) != {"metric", "op", "value"}:
                raise ScenarioError(f"{source}: {where} = {item!r} is not allowed: expected "
                                    "{metric = NAME, op = '<', value = NUMBER}")
            if not isinstance(item["metric"], str) or item["op"] not in _OPS:
                raise ScenarioError(f"{source}: {where} = {item!r} is not allowed: metric is a name, op one of "
                                    + " ".join(_OPS))
            v = item["value"]
            lit = f"'{v}'" if isinstance(v, str) else (toml_value(float(v)) if finite_number(v) else None)
            if lit is None:
                raise ScenarioError(f"{source}: {where}.value = {v!r} is not allowed: expected a number "
                                    "(or a quoted status)")
            parts.append(f"{item['metric']} {item['op']} {lit}")
        try:
            return parse_criterion(" and ".join(parts), vehicle=vehicle)
        except ScenarioError as e:
            raise ScenarioError(f"{source}: {e}") from None
    raise ScenarioError(f"{source}: success = {value!r} is not allowed: expected a criterion string, e.g. "
                        "\"final_error_angle < 0.1\", or a list of {metric, op, value} tables")
