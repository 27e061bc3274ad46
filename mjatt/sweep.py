"""Monte Carlo sweeps: one base scenario, N dispersed cases, run serially, on a local process pool or on Ray.

A sweep file (TOML)::

    base = "satellite-pd"          # shipped scenario name, or a path (relative to this file)
    cases = 200                    # N
    seed = 1                       # master seed (integer >= 0)
    overrides = ["duration=50"]    # applied to the base first, exactly like `mjatt run --set`
    success = "final_error_angle < 0.1 and settling_time < 40"     # see "Success" below
    worst = { metric = "final_error_angle", order = "max", count = 5 }   # optional
    backend = "local"              # "serial" | "local" (process pool, default) | "ray"
    workers = 2                    # local: processes (default: the CPUs this process may use);
                                   # ray: CPUs of the local Ray it starts / tasks in flight
    address = "auto"               # ray only: connect to this cluster; absent: start a local Ray
    record = false                 # true: one .rrd per case in OUT/recordings/
    results = "parquet"            # or "csv" (parquet needs pyarrow; csv is the fallback)

    [dispersions]
    inertia_scale = { low = [0.8, 0.8, 0.8], high = [1.2, 1.2, 1.2] }   # alias of "plant.inertia_scale"
    attitude = { kind = "uniform" }                     # initial.quat uniform (Haar) on SO(3)
    # attitude = { kind = "cone", half_angle_deg = 30 } # uniform among the rotations within 30° of the base's
    disturbance_seed = true                             # scenario `seed` drawn per case (noise disturbances)
    "controller.kp" = { low = 10.0, high = 20.0, scale = "log" }    # any scenario key (scalar or vector)
    "controller.kd" = { low = 0.8, high = 1.2, relative = true }    # factor on the base's value
    "disturbances[0].sigma" = { low = [0, 0, 0], high = [0.01, 0.01, 0.01] }   # a key of one disturbance
    saturation = { values = [true, false] }             # one of the listed values, equally likely

A range draws uniformly (``scale = "linear"``, default) or log-uniformly (``"log"``, needs low > 0) in
[low, high]; list bounds draw each component independently, scalar bounds draw one number (a scalar
for a vector key broadcasts, as ``--set controller.kp=12`` does).  ``relative = true`` multiplies the
base scenario's value by the draw.

**Seeds.**  Case ``i`` draws dispersion ``key`` from
``numpy.random.default_rng(SeedSequence(seed, spawn_key=(i, crc32(key))))``: the same case always gets
the same inputs whatever the backend, the worker count or the order the cases run in, and adding
a dispersion does not change the others' draws.  The inputs of each case are recorded as the
``--set`` list that produces it, so ``mjatt run BASE --set ...`` (printed for the worst cases, and
:func:`rerun_command`) re-runs any case alone, bit for bit.

**Success.**  A case succeeds when it completed (did not diverge, raised no error) *and* the
criterion holds.  The criterion is either a string in a tiny language — comparisons
``NAME OP VALUE`` with OP one of ``< <= > >= == !=``, NAME a metric (``mjatt run`` prints them) or
``status``, VALUE a number (or ``'completed'`` etc. for status), joined with ``and``/``or``/``not`` and
parentheses — or a list of tables ``[{metric = "final_error_angle", op = "<", value = 0.1}, ...]`` that
must all hold.  Nothing is evaluated as Python.  A metric a case lacks (or NaN, e.g. a settling time
never reached) fails every comparison except ``!=``.  Default: ``status == 'completed'``.

**Output folder** (``OUT``)::

    sweep.json      the spec, its hash and the resolved base scenario (resume refuses another spec)
    cases.jsonl     one JSON line per finished case, appended (flush + fsync) as the case finishes:
                    case, status, message, inputs, overrides, metrics (non-finite → null), end_time,
                    wall_time, environment (the fingerprint of what the case ran on).  Re-running the same
                    sweep skips the cases already there.
    results.parquet one row per case: case, status, success, message, the inputs, the metrics, end_time,
                    wall_time, overrides (a JSON list)  (results.csv when pyarrow is missing or asked for)
    summary.json    success rate, status counts, metric percentiles (completed cases), worst cases with
    summary.md      their seeds and re-run commands, the results digest (sha256 of every row without
                    wall_time: equal digests = bit-for-bit equal results), and what this run ran on
                    (``environment``, :mod:`mjatt.provenance`; a note counts the cases whose fingerprint
                    differs: resumed from a run elsewhere, or computed on another Ray node)
    plots/          metrics_hist.png, success_vs_inputs.png (when matplotlib is importable)
    recordings/     case-00012.rrd ... (``record = true``)

**Backends.**  ``serial`` runs the cases in this process; ``local`` on a process pool (``spawn``: each
worker builds its own MuJoCo objects from the base name and the override list — nothing compiled
crosses a process boundary; a script calling it needs ``if __name__ == "__main__":``); ``ray`` as Ray
tasks (one CPU each) on a local Ray it starts (``workers`` CPUs) or on the cluster at ``address``,
whose nodes need the same mjatt, numpy and mujoco versions for identical results.  Results are the
same bit for bit on every backend, worker count and completion order (the table is sorted by case).
A worker that dies (crash, OOM kill) costs nothing: the cases it held re-run, one at a time, and one
that kills its worker again is recorded as failed.  Ctrl-C stops submitting, lets the running cases
finish and keeps them.  Ray is first started (or connected to) in a child process that is ended after
``MJATT_RAY_START_TIMEOUT`` seconds (default 60): a Ray that cannot start — under an address-space
limit, ``ulimit -v``, its processes fail — would otherwise keep ``ray.init`` waiting without end; the
sweep then stops with one line (exit status 2) that says so and suggests ``--backend local``.

**Faults.**  A write that fails (a full disk, a file size limit, a quota) stops the sweep with
:class:`mjatt.errors.OutputWriteError` (exit status 4) naming the file; ``cases.jsonl`` keeps every case
written before it as whole lines, and the same command resumes once there is space.

Every mistake in a sweep file raises :class:`mjatt.scenario.ScenarioError` with one line naming the
file, the key, the value and what is allowed (the CLI turns it into exit status 2).
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
import math
import os
import re
import shlex
import sys
import time
import tomllib
import zlib
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from mjatt import provenance
from mjatt.errors import OutputWriteError, ParamError, ScenarioError
from mjatt.progress import status
from mjatt.scenario import load_scenario
from mjatt.schema import Field, plain, suggest, toml_value

__all__ = ["BACKENDS", "Case", "Criterion", "SweepSpec", "default_out_dir", "format_summary", "load_sweep",
           "read_cases", "rerun_command", "run_case", "run_sweep", "sweep_from_dict"]

BACKENDS = ("serial", "local", "ray")
FORMAT = 1  # of sweep.json / cases.jsonl
#: the most cases one sweep may have: 10 million cases of even 0.1 s each are ~12 days of one core, and the
#: results table and the to-do list grow with the count
MAX_CASES = 10**7
#: the sweep file's scalar keys (mjatt.schema); "success", "worst" and "dispersions" have their own parsers
TOP = {
    "name": Field("str", None, "sweep name (default: the file's stem)"),
    "description": Field("str", None, "free text"),
    "base": Field("str", "", "the base scenario: a shipped name or a path (relative to the sweep file)"),
    "cases": Field("int", None, "number of cases N", low=1, high=MAX_CASES),
    "seed": Field("int", 0, "master seed", low=0, high=2**64 - 1),
    "overrides": Field("strlist", [], 'applied to the base first, as `mjatt run --set`, e.g. ["duration=50"]'),
    "backend": Field("str", "local", "where the cases run", choices=BACKENDS),
    "workers": Field("int", None, "local: processes; ray: tasks in flight", low=1),
    "address": Field("str", None, "ray only: the cluster to connect to, e.g. \"auto\" or \"ray://host:10001\""),
    "record": Field("bool", False, "one .rrd per case"),
    "results": Field("str", "parquet", "results table format", choices=("parquet", "csv")),
}
TOP_KEYS = (*TOP, "success", "worst", "dispersions")
SPECIAL = {"inertia_scale": "plant.inertia_scale", "attitude": "initial.quat", "disturbance_seed": "seed"}
_DIST_KEY = re.compile(r"^disturbances\[(\d+)\]\.([A-Za-z_][A-Za-z0-9_]*)$")
_PLAIN_KEY = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*$")
PERCENTILES = (5, 25, 50, 75, 95)


def _number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _get_path(data: dict, key: str):
    node = data
    for p in key.split("."):
        if not isinstance(node, dict) or p not in node:
            return None
        node = node[p]
    return node


# ============================================================================ success criterion
_TOKEN = re.compile(r"""\s*(?:(?P<num>[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?|[-+]?inf\b|nan\b)
                         |(?P<str>'[^']*'|"[^"]*")
                         |(?P<op><=|>=|==|!=|<|>)
                         |(?P<paren>[()])
                         |(?P<name>[A-Za-z_][A-Za-z0-9_]*))""", re.VERBOSE)
_OPS = {"<": lambda a, b: a < b, "<=": lambda a, b: a <= b, ">": lambda a, b: a > b,
        ">=": lambda a, b: a >= b, "==": lambda a, b: a == b, "!=": lambda a, b: a != b}
STATUSES = ("completed", "diverged", "error")


def _known_metrics(vehicle: str | None = None) -> list[str]:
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
    """Parse the criterion language (see the module docstring); ScenarioError on any mistake.  Metric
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
    known = _known_metrics(vehicle)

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


def _criterion(value: Any, source: str, vehicle: str | None = None) -> Criterion:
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
            lit = f"'{v}'" if isinstance(v, str) else (toml_value(float(v)) if _number(v) else None)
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


# ============================================================================ dispersions
@dataclass(frozen=True)
class Dispersion:
    """One [dispersions] entry.  ``kind``: "range", "values", "attitude" or "seed"; ``target`` the
    scenario key it sets (``disturbances[i].key`` for one disturbance's key)."""

    name: str
    kind: str
    target: str
    params: dict

    def canonical(self) -> dict:
        return {"name": self.name, "kind": self.kind, "target": self.target, "params": self.params}


def _where(name: str) -> str:
    """How the key is written in the sweep file (TOML quotes a dotted key)."""
    return f"dispersions.{name}" if re.match(r"^[A-Za-z_][A-Za-z0-9_]*$", name) else f'dispersions."{name}"'


_ENTRY_KEYS = {"low", "high", "values", "kind", "scale", "relative"}


def _flatten(table: dict, prefix: str = ""):
    """[dispersions] entries by name: an unquoted ``controller.kp = {...}`` (which TOML reads as nested
    tables) counts as the key ``"controller.kp"``."""
    for k, v in table.items():
        name = f"{prefix}.{k}" if prefix else k
        if isinstance(v, dict) and v and all(isinstance(x, dict) for x in v.values()) and not set(v) & _ENTRY_KEYS:
            yield from _flatten(v, name)
        else:
            yield name, v


def _dispersion(name: str, table: Any, source: str, base_raw: dict) -> Dispersion:
    where = _where(name)
    if name == "disturbance_seed":
        if not isinstance(table, bool):
            raise ScenarioError(f"{source}: {where} = {table!r} is not allowed: expected true or false")
        return Dispersion(name, "seed", "seed", {"on": table})
    if name == "attitude":
        if not isinstance(table, dict) or table.get("kind") not in ("uniform", "cone"):
            raise ScenarioError(f"{source}: {where} = {table!r} is not allowed: expected {{kind = \"uniform\"}} or "
                                "{kind = \"cone\", half_angle_deg = DEG}")
        allowed = ("kind",) if table["kind"] == "uniform" else ("kind", "half_angle_deg")
        for k in table:
            if k not in allowed:
                raise ScenarioError(f"{source}: unknown key {where}.{k}{suggest(k, allowed)} for kind "
                                    f"{table['kind']!r}; allowed: {', '.join(allowed)}")
        params = {"kind": table["kind"]}
        if table["kind"] == "cone":
            a = table.get("half_angle_deg")
            if not _number(a) or not 0 < a <= 180:
                raise ScenarioError(f"{source}: {where}.half_angle_deg = {a!r} is not allowed: expected a number "
                                    "in (0, 180]")
            params["half_angle_deg"] = float(a)
        if "quat" not in base_raw.get("initial", {}):
            raise ScenarioError(f"{source}: {where}: the base scenario's vehicle has no initial.quat to disperse")
        return Dispersion(name, "attitude", "initial.quat", params)

    target = SPECIAL.get(name, name)
    m = _DIST_KEY.match(target)
    if m:
        idx = int(m.group(1))
        n = len(base_raw.get("disturbances", []))
        if idx >= n:
            raise ScenarioError(f"{source}: {where}: the base scenario has {n} disturbance(s) "
                                f"(disturbances[0..{n - 1}]), not disturbances[{idx}]" if n else
                                f"{source}: {where}: the base scenario has no disturbances")
    elif not _PLAIN_KEY.match(target):
        raise ScenarioError(f"{source}: {where}: key {name!r} is not allowed: expected a scenario key such as "
                            "controller.kp, plant.inertia_scale or disturbances[0].sigma, or one of "
                            + ", ".join(SPECIAL))
    if not isinstance(table, dict):
        raise ScenarioError(f"{source}: {where} = {table!r} is not allowed: expected {{low = ..., high = ...}} "
                            "or {values = [...]}")
    if "values" in table:
        for k in table:
            if k != "values":
                raise ScenarioError(f"{source}: {where}: {k!r} is not allowed beside values")
        vals = table["values"]
        if not isinstance(vals, list) or not vals:
            raise ScenarioError(f"{source}: {where}.values = {vals!r} is not allowed: expected a non-empty list")
        kinds = {"number" if _number(v) else type(v).__name__ for v in vals}
        if len(kinds) != 1 or any(isinstance(v, float) and not math.isfinite(v) for v in vals):
            raise ScenarioError(f"{source}: {where}.values = {vals!r} is not allowed: expected values of one type "
                                "(finite numbers, booleans, strings or lists)")
        return Dispersion(name, "values", target, {"values": vals})
    allowed = ("low", "high", "scale", "relative")
    for k in table:
        if k not in allowed:
            raise ScenarioError(f"{source}: unknown key {where}.{k}{suggest(k, allowed + ('values',))}; "
                                f"allowed: {', '.join(allowed)} (or values alone)")
    for k in ("low", "high"):
        v = table.get(k)
        ok = _number(v) or (isinstance(v, list) and v and all(_number(x) for x in v))
        if not ok:
            raise ScenarioError(f"{source}: {where}.{k} = {v!r} is not allowed: expected a number or a list of numbers")
    low, high = table["low"], table["high"]
    if isinstance(low, list) != isinstance(high, list) or (isinstance(low, list) and len(low) != len(high)):
        raise ScenarioError(f"{source}: {where}: low = {low!r} and high = {high!r} are not allowed: expected two "
                            "numbers or two lists of the same length")
    lo, hi = np.atleast_1d(np.asarray(low, float)), np.atleast_1d(np.asarray(high, float))
    if np.any(hi < lo):
        raise ScenarioError(f"{source}: {where}.high = {high!r} is not allowed: expected high >= low = {low!r}")
    scale = table.get("scale", "linear")
    if scale not in ("linear", "log"):
        raise ScenarioError(f"{source}: {where}.scale = {scale!r} is not allowed: expected 'linear' or 'log'")
    if scale == "log" and np.any(lo <= 0):
        raise ScenarioError(f"{source}: {where}.low = {low!r} is not allowed: expected low > 0 with scale = 'log'")
    relative = table.get("relative", False)
    if not isinstance(relative, bool):
        raise ScenarioError(f"{source}: {where}.relative = {relative!r} is not allowed: expected true or false")
    params = {"low": [float(x) for x in low] if isinstance(low, list) else float(low),
              "high": [float(x) for x in high] if isinstance(high, list) else float(high),
              "scale": scale, "relative": relative}
    if relative:
        base = _base_value(base_raw, target)
        if base is None or not (_number(base) or (isinstance(base, list) and base and all(_number(x) for x in base))):
            raise ScenarioError(f"{source}: {where}: relative = true needs a numeric base value, and the base "
                                f"scenario has {target} = {base!r}")
        if isinstance(low, list) and isinstance(base, list) and len(base) != len(low):
            raise ScenarioError(f"{source}: {where}: low/high have {len(low)} entries but the base value "
                                f"{target} = {base!r} has {len(base)}")
    return Dispersion(name, "range", target, params)


def _base_value(base_raw: dict, target: str):
    m = _DIST_KEY.match(target)
    if m:
        return base_raw["disturbances"][int(m.group(1))].get(m.group(2))
    return _get_path(base_raw, target)


def _cone_angle(u: float, alpha: float) -> float:
    """θ in [0, α] with P(angle ≤ θ) = u for the Haar measure restricted to angles ≤ α
    (density ∝ 1 − cos θ, so the CDF is (θ − sin θ) / (α − sin α)); bisection, deterministic."""
    target = u * (alpha - math.sin(alpha))
    lo, hi = 0.0, alpha
    for _ in range(64):
        mid = 0.5 * (lo + hi)
        if mid - math.sin(mid) < target:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def _angle_deg(q1, q2) -> float:
    from mjatt.rotations import error_angle, qconj, qmul

    return float(np.degrees(error_angle(qmul(qconj(np.asarray(q1, float)), np.asarray(q2, float)))))


# ============================================================================ the spec
@dataclass(frozen=True)
class Case:
    """The inputs of one case: ``overrides`` (its own ``--set`` list, applied after the spec's) and
    ``inputs`` (column → value: what the results table shows for it)."""

    index: int
    overrides: tuple[str, ...]
    inputs: dict


@dataclass
class SweepSpec:
    """A validated sweep file (see the module docstring)."""

    source: str
    base: str                       # as written
    base_ref: str                   # what load_scenario gets: a shipped name or a resolved path
    cases: int
    seed: int
    overrides: list[str]
    success: Criterion
    worst: dict
    backend: str
    workers: int | None
    address: str | None
    record: bool
    results: str
    dispersions: list[Dispersion]
    base_raw: dict = field(repr=False)
    name: str = ""
    description: str = ""
    #: path → sha256 of the files the cases read (base scenario chain, model); part of the hash
    files: dict = field(default_factory=dict)

    @property
    def hash(self) -> str:
        """sha256 of what decides the results: the resolved base, the overrides, the seed, the dispersions
        and the content of every file the cases read."""
        blob = json.dumps({"format": FORMAT, **self.identity()}, sort_keys=True, allow_nan=True, default=str)
        return hashlib.sha256(blob.encode()).hexdigest()

    def identity(self) -> dict:
        return {"base_raw": self.base_raw, "overrides": self.overrides, "seed": self.seed,
                "dispersions": [d.canonical() for d in self.dispersions], "files": self.files}

    def case(self, index: int) -> Case:
        """Case ``index``'s inputs: a pure function of (seed, index, dispersions)."""
        overrides: list[str] = []
        inputs: dict[str, Any] = {}
        dist_list = None
        dist_slot = None
        for d in self.dispersions:
            rng = np.random.default_rng(np.random.SeedSequence(self.seed, spawn_key=(index, zlib.crc32(d.name.encode()))))
            if d.kind == "seed":
                if not d.params["on"]:
                    continue
                value = int(rng.integers(0, 2**31 - 1))
                overrides.append(f"seed={value}")
                inputs["seed"] = value
                continue
            if d.kind == "attitude":
                base_q = np.asarray(self.base_raw["initial"]["quat"], float)
                if d.params["kind"] == "uniform":
                    q = rng.standard_normal(4)
                    q = q / np.linalg.norm(q)
                else:
                    from mjatt.rotations import from_axis_angle, qmul

                    axis = rng.standard_normal(3)
                    theta = _cone_angle(float(rng.random()), math.radians(d.params["half_angle_deg"]))
                    q = qmul(base_q, from_axis_angle(axis, theta))  # body-frame rotation of the base attitude
                if q[0] < 0:
                    q = -q
                q = [float(x) for x in q]
                overrides.append(f"initial.quat={toml_value(q)}")
                for j, c in enumerate("wxyz"):
                    inputs[f"initial.quat.{c}"] = q[j]
                inputs["initial.angle_from_base_deg"] = _angle_deg(base_q, q)
                ref = self.base_raw.get("reference", {})
                if ref.get("type") == "constant" and "quat" in ref:
                    inputs["initial.error_angle_deg"] = _angle_deg(q, ref["quat"])
                continue
            if d.kind == "values":
                vals = d.params["values"]
                value = copy.deepcopy(vals[int(rng.integers(len(vals)))])
            else:
                lo, hi = d.params["low"], d.params["high"]
                vector = isinstance(lo, list)
                lo_a, hi_a = np.atleast_1d(np.asarray(lo, float)), np.atleast_1d(np.asarray(hi, float))
                u = rng.random(lo_a.shape)
                if d.params["scale"] == "log":
                    draw = np.exp(np.log(lo_a) + u * (np.log(hi_a) - np.log(lo_a)))
                else:
                    draw = lo_a + u * (hi_a - lo_a)
                if d.params["relative"]:
                    base = np.asarray(_base_value(self.base_raw, d.target), float)
                    draw = base * (draw if vector else draw[0])
                    vector = np.ndim(draw) > 0
                value = [float(x) for x in np.atleast_1d(draw)] if vector else float(np.asarray(draw).reshape(-1)[0])
            if isinstance(value, list):
                for j, x in enumerate(value):
                    inputs[f"{d.target}[{j}]"] = x
            else:
                inputs[d.target] = value
            m = _DIST_KEY.match(d.target)
            if m:
                if dist_list is None:
                    dist_list = copy.deepcopy(self.base_raw["disturbances"])
                    dist_slot = len(overrides)
                    overrides.append("")
                dist_list[int(m.group(1))][m.group(2)] = value
            else:
                overrides.append(f"{d.target}={toml_value(value)}")
        if dist_list is not None:
            overrides[dist_slot] = f"disturbances={toml_value(dist_list)}"
        return Case(index, tuple(overrides), inputs)

    def all_overrides(self, case: Case) -> list[str]:
        return list(self.overrides) + list(case.overrides)

    def scenario(self, index: int):
        """The validated scenario of case ``index`` (what a worker runs)."""
        return load_scenario(self.base_ref, overrides=self.all_overrides(self.case(index)))


def load_sweep(path: str | Path) -> SweepSpec:
    """Read and validate a sweep file."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise ScenarioError(f"{path}: cannot read the sweep file ({e.__class__.__name__}: {e})") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise ScenarioError(f"{path}: not valid TOML: {e}") from None
    return sweep_from_dict(data, source=str(path), base_dir=path.parent)


def _resolve_base(base: str, base_dir: Path | None) -> str:
    if base_dir is not None and not Path(base).is_absolute() and (base_dir / base).is_file():
        return str((base_dir / base).resolve())
    if Path(base).is_file():
        return str(Path(base).resolve())
    return base


def sweep_from_dict(data: dict, source: str = "<dict>", base_dir: str | Path | None = None) -> SweepSpec:
    """Validate a sweep table (as parsed from TOML).  ``base_dir``: where a relative base path is looked for."""
    for k in data:
        if k not in TOP_KEYS:
            raise ScenarioError(f"{source}: unknown key {k!r}{suggest(k, TOP_KEYS)}; allowed: {', '.join(TOP_KEYS)}")
    try:
        top = {k: plain(f.coerce(k, data[k])) if k in data else copy.deepcopy(f.default) for k, f in TOP.items()}
    except ParamError as e:
        raise ScenarioError(f"{source}: {e}") from None
    base, cases, seed, overrides = top["base"], top["cases"], top["seed"], top["overrides"]
    backend, workers, address, record, results = (top[k] for k in ("backend", "workers", "address", "record", "results"))
    if not base:
        raise ScenarioError(f"{source}: base = {base!r} is not allowed: expected a scenario name (mjatt list) or path")
    if cases is None:
        raise ScenarioError(f"{source}: a sweep needs cases = N (an integer >= 1)")
    if address is not None and backend != "ray":
        raise ScenarioError(f"{source}: address = {address!r} is not allowed with backend = {backend!r}: "
                            "it is the Ray cluster to connect to (backend = \"ray\")")
    base_ref = _resolve_base(base, Path(base_dir) if base_dir is not None else None)
    try:
        base_sc = load_scenario(base_ref, overrides=overrides)
    except ScenarioError as e:
        raise ScenarioError(f"{source}: base = {base!r} with overrides {overrides!r}: {e}") from None
    base_raw = base_sc.raw
    files = _depends_on(base_ref, base_raw["model"])
    success = _criterion(data.get("success"), source, base_sc.vehicle)
    worst = _worst(data.get("worst", {}), source, base_sc.vehicle)

    disp_table = data.get("dispersions", {})
    if not isinstance(disp_table, dict):
        raise ScenarioError(f"{source}: [dispersions] must be a table, got {disp_table!r}")
    disps = [_dispersion(k, v, source, base_raw) for k, v in _flatten(disp_table)]
    seen: dict[str, str] = {}
    for d in disps:
        if d.kind == "seed" and not d.params["on"]:
            continue
        t = d.target
        if t in seen:
            raise ScenarioError(f"{source}: dispersions {seen[t]!r} and {d.name!r} both set {t}; keep one")
        seen[t] = d.name
    spec = SweepSpec(source=source, base=base, base_ref=base_ref, cases=cases, seed=seed, overrides=list(overrides),
                     success=success, worst=worst, backend=backend, workers=workers, address=address, record=record,
                     results=results, dispersions=disps, base_raw=base_raw, name=data.get("name", ""),
                     description=data.get("description", ""), files=files)
    _check_ends(spec, source)
    return spec


def _depends_on(base_ref: str, model: str) -> dict[str, str]:
    """path → sha256 of every file the cases read: the base scenario and its ``extends`` chain, and the
    model's MJCF (a shipped one too: an edited install must not mix with earlier cases)."""
    from mjatt.resources import model_path
    from mjatt.scenario import scenario_files

    paths = scenario_files(base_ref)
    try:
        paths.append(model_path(model).resolve())
    except Exception:  # noqa: BLE001  (load_scenario accepted it; a model that cannot be found fails its cases)
        pass
    out = {}
    for p in paths:
        try:
            out[str(p)] = hashlib.sha256(p.read_bytes()).hexdigest()
        except OSError as e:
            raise ScenarioError(f"{p}: cannot read it to hash it ({e.strerror})") from None
    return out


def _worst(table: Any, source: str, vehicle: str | None = None) -> dict:
    if not isinstance(table, dict):
        raise ScenarioError(f"{source}: worst = {table!r} is not allowed: expected a table "
                            "{metric = NAME, order = 'max', count = 5}")
    allowed = ("metric", "order", "count")
    for k in table:
        if k not in allowed:
            raise ScenarioError(f"{source}: unknown key worst.{k}{suggest(k, allowed)}; allowed: {', '.join(allowed)}")
    out = {"metric": table.get("metric"), "order": table.get("order"), "count": table.get("count", 5)}
    known = _known_metrics(vehicle)
    if out["metric"] is not None and out["metric"] not in known:
        raise ScenarioError(f"{source}: worst.metric = {out['metric']!r} is not a metric"
                            f"{suggest(str(out['metric']), known)}; known: {', '.join(known)}")
    if out["order"] not in (None, "max", "min"):
        raise ScenarioError(f"{source}: worst.order = {out['order']!r} is not allowed: expected 'max' (larger is "
                            "worse) or 'min' (smaller is worse)")
    c = out["count"]
    if isinstance(c, bool) or not isinstance(c, int) or c < 1:
        raise ScenarioError(f"{source}: worst.count = {c!r} is not allowed: expected an integer >= 1")
    return out


def _check_ends(spec: SweepSpec, source: str) -> None:
    """Each range's two ends (each listed value) must give a valid scenario: a typo'd key or an
    impossible gain is caught here, before any case runs."""
    for d in spec.dispersions:
        if d.kind in ("seed", "attitude"):
            continue
        if d.kind == "values":
            ends = [("value", v) for v in d.params["values"]]
        else:
            ends = []
            for which in ("low", "high"):
                v = d.params[which]
                if d.params["relative"]:
                    b = np.asarray(_base_value(spec.base_raw, d.target), float) * np.asarray(v, float)
                    v = [float(x) for x in b] if b.ndim else float(b)
                ends.append((which, v))
        for which, v in ends:
            m = _DIST_KEY.match(d.target)
            if m:
                lst = copy.deepcopy(spec.base_raw["disturbances"])
                lst[int(m.group(1))][m.group(2)] = v
                ov = f"disturbances={toml_value(lst)}"
            else:
                ov = f"{d.target}={toml_value(v)}"
            try:
                load_scenario(spec.base_ref, overrides=spec.overrides + [ov])
            except ScenarioError as e:
                where = _where(d.name)
                raise ScenarioError(f"{source}: {where}: the {which} {toml_value(v)} gives an invalid scenario: "
                                    f"{str(e).split(': ', 1)[-1]}") from None


# ============================================================================ running one case
def _clean_metrics(metrics: dict) -> dict:
    return {k: (float(v) if v is not None and math.isfinite(float(v)) else None) for k, v in metrics.items()}


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def _run_case(task: dict) -> dict:
    """Worker entry point (top-level, picklable): build the scenario from the base and the override
    list, simulate it, return status, metrics and timings.  Never raises for a case's own failure."""
    t0 = time.perf_counter()
    stamp = provenance.fingerprint(provenance.environment())  # the worker's, not the caller's
    try:
        from mjatt.runner import simulate

        scenario = load_scenario(task["base"], overrides=task["overrides"])
        out = task.get("record")
        if out:
            Path(out).parent.mkdir(parents=True, exist_ok=True)
        r = simulate(scenario, out=out, progress=False)
        return {"status": r.status, "message": r.message, "metrics": _clean_metrics(r.metrics),
                "end_time": float(r.times[-1]) if len(r.times) else 0.0, "wall_time": time.perf_counter() - t0,
                "environment": stamp}
    except Exception as e:  # noqa: BLE001  (the case failed; the sweep goes on)
        return {"status": "error", "message": _one_line(f"{type(e).__name__}: {e}"), "metrics": {},
                "end_time": None, "wall_time": time.perf_counter() - t0, "environment": stamp}


def run_case(spec: SweepSpec | str | Path, index: int, out: str | Path | None = None):
    """Re-run case ``index`` alone in this process; returns the :class:`mjatt.runner.RunResult`."""
    from mjatt.runner import simulate

    spec = spec if isinstance(spec, SweepSpec) else load_sweep(spec)
    return simulate(spec.scenario(index), out=out, progress=False)


def _display_base(spec: SweepSpec) -> str:
    p = Path(spec.base_ref)
    if p.is_absolute():
        try:
            return str(p.relative_to(Path.cwd()))
        except ValueError:
            return str(p)
    return spec.base_ref


def rerun_command(spec: SweepSpec, index: int, out: str | None = None) -> str:
    """The ``mjatt run`` command line that re-runs case ``index`` alone (bit for bit)."""
    parts = ["mjatt", "run", _display_base(spec)]
    for ov in spec.all_overrides(spec.case(index)):
        parts += ["--set", ov]
    parts += ["--out", out or f"case-{index:05d}.rrd"]
    return " ".join(shlex.quote(p) for p in parts)


# ============================================================================ backends
def _worker_init() -> None:
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's: it stops submitting and drains
    import mjatt.runner  # noqa: F401  (import once, at pool start, in every worker at the same time)


def _default_workers() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover (not Linux)
        return max(1, os.cpu_count() or 1)


def _run_serial(tasks: list[dict], emit: Callable) -> None:
    for t in tasks:
        emit(t, _run_case(t))


def _ping() -> int:
    return os.getpid()


def _drain_pool(tasks: list[dict], workers: int, emit: Callable, probe: bool = False,
                cap: int | None = None) -> tuple[list[dict], list[dict]]:
    """Run ``tasks`` on a fresh process pool, at most ``cap`` (2·workers) in flight.  If a worker dies (the pool
    breaks) return (the tasks that were in flight, the tasks not yet submitted); else ([], []).
    ``probe``: first check that a worker starts at all (else raise: no case is to blame)."""
    import multiprocessing
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
    from concurrent.futures.process import BrokenProcessPool

    ctx = multiprocessing.get_context("spawn")  # MuJoCo and BLAS state are built fresh in each worker
    queue = deque(tasks)
    inflight: dict = {}
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=_worker_init)
    try:
        if probe:
            try:
                pool.submit(_ping).result()
            except BrokenProcessPool:
                raise RuntimeError(
                    "the local sweep backend cannot start its worker processes (multiprocessing 'spawn'); "
                    "a script that calls run_sweep must do so under `if __name__ == \"__main__\":` — "
                    "or use backend 'serial'") from None
        while queue or inflight:
            while queue and len(inflight) < (cap or 2 * workers):
                t = queue.popleft()
                try:
                    inflight[pool.submit(_run_case, t)] = t
                except BrokenProcessPool:
                    queue.appendleft(t)
                    return list(inflight.values()), list(queue)
            done, _ = wait(list(inflight), return_when=FIRST_COMPLETED)
            broken = False
            for fut in done:
                t = inflight.pop(fut)
                try:
                    res = fut.result()
                except BrokenProcessPool:
                    inflight[fut] = t
                    broken = True
                    continue
                emit(t, res)
            if broken:  # keep what finished before the break; the rest are suspects
                for fut, t in list(inflight.items()):
                    if fut.done() and not fut.cancelled() and fut.exception() is None:
                        emit(t, fut.result())
                        del inflight[fut]
                return list(inflight.values()), list(queue)
        return [], []
    except KeyboardInterrupt:
        # stop submitting; the cases already running finish (workers ignore SIGINT) and are kept
        for fut in inflight:
            fut.cancel()
        for fut, t in list(inflight.items()):
            if not fut.cancelled():
                try:
                    emit(t, fut.result(timeout=60))
                except Exception:  # noqa: BLE001, S110  (it failed while stopping: recomputed on resume)
                    pass
        raise
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def _crash_result(t: dict) -> dict:
    return {"status": "error", "message": "the worker process died while running this case (crash or killed)",
            "metrics": {}, "end_time": None, "wall_time": 0.0}


def _run_local(tasks: list[dict], workers: int, emit: Callable) -> None:
    todo = list(tasks)
    while todo:
        suspects, rest = _drain_pool(todo, workers, emit)
        while suspects:  # one at a time in one fresh worker: the case in flight when it dies is the culprit
            culprit, suspects = _drain_pool(suspects, 1, emit, probe=True, cap=1)
            for t in culprit:
                emit(t, _crash_result(t))
        todo = rest


def _ray_missing(source: str) -> ScenarioError:
    return ScenarioError(f"{source}: backend = 'ray' needs Ray, which is not installed: "
                         "pip install 'mjatt[ray]' (or 'ray>=2.40'), or use backend = 'local'")


def _require_ray(source: str) -> None:
    """Ray is installed — checked without importing it: importing Ray starts threads and reserves address
    space, which under a tight ``ulimit -v`` can end this process before any line is printed."""
    import importlib.util

    if "ray" in sys.modules:
        if sys.modules["ray"] is None:
            raise _ray_missing(source)
        return
    if importlib.util.find_spec("ray") is None:
        raise _ray_missing(source)


def _import_ray(source: str):
    try:
        import ray
    except ImportError:
        raise _ray_missing(source) from None
    return ray


#: how long a Ray start or connection may take [s] (MJATT_RAY_START_TIMEOUT): a Ray whose processes cannot
#: start (e.g. under an address-space limit, ``ulimit -v``) or whose cluster does not answer otherwise
#: makes ``ray.init`` wait without end
RAY_START_TIMEOUT = 60.0


def _address_space_limit() -> str | None:
    import resource

    soft, _ = resource.getrlimit(resource.RLIMIT_AS)
    return None if soft == resource.RLIM_INFINITY else f"{soft // 1024} kB"


def _ray_hint(otherwise: str) -> str:
    """Why Ray could not start, as far as this process can tell."""
    limit = _address_space_limit()
    if limit:
        return (f"this process's address space is limited (ulimit -v: {limit}) and Ray's processes need more; "
                "raise the limit")
    return otherwise


def _start_ray(kwargs: dict, address: str | None, source: str) -> None:
    """``ray.init(**kwargs)`` in bounded time.  A Ray that cannot start blocks inside its C++ core while
    holding the GIL, so no thread or signal handler of this process can time it out: the same start is
    first tried in a child process of its own session, which is ended (with every process it started)
    when it takes longer than the timeout.  That costs one extra Ray start or connection (~5 s)."""
    import subprocess

    timeout = float(os.environ.get("MJATT_RAY_START_TIMEOUT", RAY_START_TIMEOUT))
    what = f"connect to Ray at address = {address!r}" if address else "start a local Ray"
    probe = ("import ast, logging, ray, sys; kw = ast.literal_eval(sys.argv[1]); kw['logging_level'] = logging.WARNING; "
             "ray.init(**kw); ray.shutdown()")
    plain = {k: v for k, v in kwargs.items() if k != "logging_level"}
    child = subprocess.Popen([sys.executable, "-c", probe, repr(plain)], stdin=subprocess.DEVNULL,
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, start_new_session=True)
    try:
        _, err = child.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(child.pid, 9)  # the probe and the Ray processes it started share its session
        child.wait()
        raise ScenarioError(f"{source}: backend = 'ray': could not {what} within {timeout:g} s: "
                            f"{_ray_hint(f'no answer (MJATT_RAY_START_TIMEOUT={timeout:g} waits longer); check the cluster')}"
                            "; or run with --backend local") from None
    if child.returncode != 0:
        lines = [ln.strip() for ln in err.decode(errors="replace").splitlines() if ln.strip()]
        said = next((ln for ln in reversed(lines) if "Error" in ln or "error" in ln), lines[-1] if lines else "")
        raise ScenarioError(f"{source}: backend = 'ray': could not {what} (exit status {child.returncode}): "
                            f"{_ray_hint(_one_line(said)[:300])}; or run with --backend local")
    ray = _import_ray(source)  # only now: the probe showed that Ray can start here
    try:
        ray.init(**kwargs)
    except (ConnectionError, RuntimeError, ValueError) as e:
        raise ScenarioError(f"{source}: backend = 'ray': could not {what}: {_one_line(e)}; "
                            "run with --backend local") from None


def _run_ray(tasks: list[dict], workers: int | None, address: str | None, emit: Callable, source: str) -> None:
    import logging

    _require_ray(source)
    started = False
    if "ray" not in sys.modules or not sys.modules["ray"].is_initialized():  # else: this process's Ray, as it is
        kw = {"include_dashboard": False, "log_to_driver": False, "logging_level": logging.WARNING}
        _start_ray(dict(kw, address=address) if address else dict(kw, num_cpus=workers), address, source)
        started = True
    ray = _import_ray(source)
    try:
        fn = ray.remote(num_cpus=1)(_run_case)
        cap = 2 * (workers or max(1, int(ray.cluster_resources().get("CPU", 1))))
        queue = deque(tasks)
        inflight: dict = {}
        try:
            while queue or inflight:
                while queue and len(inflight) < cap:
                    t = queue.popleft()
                    inflight[fn.remote(t)] = t
                done, _ = ray.wait(list(inflight), num_returns=1)
                for ref in done:
                    t = inflight.pop(ref)
                    try:
                        res = ray.get(ref)
                    except Exception as e:  # noqa: BLE001  (worker crash, node lost: recorded as failed)
                        res = {"status": "error", "message": _one_line(f"Ray task failed: {type(e).__name__}: {e}"),
                               "metrics": {}, "end_time": None, "wall_time": 0.0}
                    emit(t, res)
        except KeyboardInterrupt:
            for ref in inflight:
                ray.cancel(ref, force=True)
            raise
    finally:
        if started:
            ray.shutdown()


# ============================================================================ persistence
def default_out_dir(spec_path: str | Path) -> Path:
    return Path("mjatt-sweeps") / Path(spec_path).stem


def read_cases(path: str | Path, repair: bool = False) -> dict[int, dict]:
    """The rows of a ``cases.jsonl`` by case index.  A last line cut short (the writer was killed
    mid-write) is dropped — and cut from the file when ``repair``; a bad line elsewhere is an error."""
    path = Path(path)
    rows: dict[int, dict] = {}
    if not path.exists():
        return rows
    data = path.read_bytes()
    lines = data.split(b"\n")
    tail = lines.pop()  # after the last newline: empty, or a record cut short by a kill
    offset = 0
    for n, line in enumerate(lines):
        if line.strip():
            try:
                row = json.loads(line)
                idx = int(row["case"])
            except (ValueError, KeyError, TypeError):
                raise ScenarioError(f"{path}: line {n + 1} is not a case record; the file was edited or damaged "
                                    "(delete that line, or the output folder)") from None
            rows.setdefault(idx, row)
        offset += len(line) + 1
    if tail.strip() and repair:
        with open(path, "r+b") as f:
            f.truncate(offset)
    return rows


def _os_reason(e: OSError) -> str:
    import errno

    known = {errno.ENOSPC: "the disk is full", errno.EFBIG: "the file size limit is reached",
             errno.EDQUOT: "the disk quota is exhausted"}
    return known.get(e.errno, e.strerror or str(e))


def _cut_back(fh, path: Path, whole: int) -> None:
    """After a failed append: drop the part of the line that reached the file (the file ends with whole
    lines, as a resume expects) and let the handle go without flushing it again."""
    try:
        fh.close()  # may write more of the failed line: the cut below comes after it
    except OSError:
        pass
    try:
        with open(path, "r+b") as f:
            f.truncate(whole)
    except OSError:  # cannot even truncate: read_cases(repair=True) drops a cut last line on resume
        pass


def _write_atomic(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + ".tmp")
    try:
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, path)
    except OSError as e:
        tmp.unlink(missing_ok=True)
        raise _unwritable(path, e) from None


def _unwritable(path: Path, e: OSError) -> OutputWriteError:
    return OutputWriteError(f"{path}: cannot write it: {_os_reason(e)}; every finished case is kept in "
                            f"{path.parent / 'cases.jsonl'} — run the same command again to write it once there is "
                            "space")


def _open_out(spec: SweepSpec, out: Path) -> None:
    meta_path, cases_path = out / "sweep.json", out / "cases.jsonl"
    if meta_path.exists():
        try:
            meta = json.loads(meta_path.read_text(encoding="utf-8"))
        except (OSError, ValueError) as e:
            raise ScenarioError(f"{meta_path}: cannot read it ({e}); delete the output folder to start afresh") from None
        if meta.get("spec_hash") != spec.hash:
            old = meta.get("identity", {})
            new = spec.identity()
            changed = [k for k in new if k != "files" and json.dumps(old.get(k), sort_keys=True, default=str)
                       != json.dumps(new[k], sort_keys=True, default=str)]
            old_files = old.get("files") or {}
            changed += [f"file {p} ({'content changed' if p in old_files else 'new'})" for p, h in new["files"].items()
                        if old_files.get(p) != h]
            changed += [f"file {p} (no longer read)" for p in old_files if p not in new["files"]]
            raise ScenarioError(f"{out}: holds the cases of another sweep (spec hash {str(meta.get('spec_hash'))[:12]}, "
                                f"this spec {spec.hash[:12]}; changed: {', '.join(changed or ['format'])}); resuming needs "
                                "the same base, overrides, seed, dispersions and files: use another output folder or "
                                "delete this one")
        return
    if cases_path.exists() and cases_path.stat().st_size > 0:
        raise ScenarioError(f"{out}: has cases.jsonl but no sweep.json, so it cannot be checked against this spec; "
                            "use another output folder or delete this one")
    from mjatt import __version__

    meta = {"format": FORMAT, "spec_hash": spec.hash, "source": spec.source, "base": spec.base,
            "base_ref": spec.base_ref, "mjatt_version": __version__, "created": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
            "identity": spec.identity()}
    _write_atomic(meta_path, json.dumps(meta, indent=2, allow_nan=True, default=str) + "\n")


# ============================================================================ progress
class _Bar:
    """Sweep progress on stderr: done/total, throughput (cases/min, this run) and ETA; only on a tty."""

    def __init__(self, total: int, done: int, enabled: bool | None, stream=None):
        self.stream = stream or sys.stderr
        self.enabled = self.stream.isatty() if enabled is None else enabled
        self.total, self.done0 = total, done
        self.start = time.perf_counter()
        self.last = 0.0
        self.shown = False

    def update(self, done: int, failed: int, force: bool = False) -> None:
        status(f"{done}/{self.total} cases" + (f", {failed} failed" if failed else ""))  # the heartbeat's line
        if not self.enabled:
            return
        now = time.perf_counter()
        if not force and now - self.last < 0.2 and done < self.total:
            return
        self.last = now
        elapsed = now - self.start
        new = done - self.done0
        rate = 60.0 * new / elapsed if elapsed > 0 and new else 0.0
        eta = (self.total - done) / (rate / 60.0) if rate else float("nan")
        frac = done / self.total if self.total else 1.0
        bar = "#" * int(30 * frac)
        eta_s = "--" if math.isnan(eta) else (f"{eta / 60:.0f}m{eta % 60:02.0f}s" if eta >= 60 else f"{eta:.0f}s")
        fail = f", {failed} failed" if failed else ""
        self.stream.write(f"\rsweep [{bar:<30}] {done}/{self.total} cases  {rate:6.1f} cases/min  "
                          f"ETA {eta_s}{fail}   ")
        self.stream.flush()
        self.shown = True

    def close(self) -> None:
        if self.shown:
            self.stream.write("\n")
            self.stream.flush()


# ============================================================================ the sweep
def run_sweep(spec: SweepSpec | str | Path, out_dir: str | Path | None = None, *, backend: str | None = None,
              workers: int | None = None, address: str | None = None, progress: bool | None = None,
              record: bool | None = None, limit: int | None = None) -> dict:
    """Run (or resume) a sweep and write its results; returns the summary (see :func:`format_summary`).

    Args:
        spec: a sweep file path or a :class:`SweepSpec`.
        out_dir: the output folder (default ``mjatt-sweeps/<spec file stem>``).  If it holds earlier
            cases of the same spec they are kept and not recomputed; another spec is refused.
        backend, workers, address, record: override the spec's values (None: the spec's).
        progress: progress bar on stderr (None: only when stderr is a terminal).
        limit: compute at most this many new cases, then write a partial summary (``complete`` false).

    Raises ScenarioError for bad input (exit status 2 in the CLI).  Ctrl-C stops the sweep: the cases
    finished so far are on disk, and the same command resumes.
    """
    spec = spec if isinstance(spec, SweepSpec) else load_sweep(spec)
    src = spec.source
    backend = backend if backend is not None else spec.backend
    if backend not in BACKENDS:
        raise ScenarioError(f"--backend {backend!r} is not allowed{suggest(str(backend), BACKENDS)}; "
                            f"expected one of: {', '.join(BACKENDS)}")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise ScenarioError(f"--workers {workers!r} is not allowed: expected an integer >= 1")
    if limit is not None and (isinstance(limit, bool) or not isinstance(limit, int) or limit < 0):
        raise ScenarioError(f"limit = {limit!r} is not allowed: expected an integer >= 0")
    workers = workers if workers is not None else spec.workers
    address = address if address is not None else spec.address
    if address is not None and backend != "ray":
        raise ScenarioError(f"--address {address!r} is not allowed with backend {backend!r}: it is for backend 'ray'")
    record = spec.record if record is None else record
    if backend == "ray":
        _require_ray(src)
    out = Path(out_dir) if out_dir is not None else default_out_dir(src if src != "<dict>" else "sweep")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise ScenarioError(f"--out {str(out)!r}: cannot create the folder ({e.strerror})") from None
    if not os.access(out, os.W_OK):
        raise ScenarioError(f"--out {str(out)!r}: the folder is not writable")
    _open_out(spec, out)
    cases_path = out / "cases.jsonl"
    rows = read_cases(cases_path, repair=True)
    reused = sum(1 for i in rows if i < spec.cases)
    todo = list(itertools.islice((i for i in range(spec.cases) if i not in rows), limit))
    rec_dir = out / "recordings"
    tasks = []
    for i in todo:
        c = spec.case(i)
        tasks.append({"case": i, "base": spec.base_ref, "overrides": spec.all_overrides(c),
                      "record": str(rec_dir / f"case-{i:05d}.rrd") if record else None})

    n_workers = workers if workers is not None else (_default_workers() if backend == "local" else None)
    if backend == "serial":
        n_workers = 1
    failed = sum(1 for i, r in rows.items() if i < spec.cases and r.get("status") != "completed")
    bar = _Bar(spec.cases, reused, progress)
    computed = 0
    fh = open(cases_path, "a", encoding="utf-8")  # noqa: SIM115  (closed in the finally below)

    def emit(task: dict, res: dict) -> None:
        nonlocal computed, failed
        i = task["case"]
        c = spec.case(i)
        row = {"case": i, "status": res["status"], "message": res["message"], "inputs": c.inputs,
               "overrides": list(c.overrides), "metrics": res["metrics"], "end_time": res["end_time"],
               "wall_time": res["wall_time"], "environment": res.get("environment")}
        line = json.dumps(row, allow_nan=False) + "\n"
        try:
            whole = fh.tell()
            fh.write(line)
            fh.flush()
            os.fsync(fh.fileno())
        except OSError as e:
            _cut_back(fh, cases_path, whole)
            raise OutputWriteError(f"{cases_path}: cannot write case {i}: {_os_reason(e)}; the "
                                   f"{len(rows)} cases written before it are kept — run the same command again "
                                   "to go on once there is space") from None
        rows[i] = json.loads(json.dumps(row))
        computed += 1
        failed += res["status"] != "completed"
        bar.update(reused + computed, failed)

    t0 = time.perf_counter()
    try:
        bar.update(reused, failed, force=True)
        if tasks:
            if backend == "serial":
                _run_serial(tasks, emit)
            elif backend == "local":
                _run_local(tasks, max(1, min(n_workers, len(tasks))), emit)
            else:
                _run_ray(tasks, workers, address, emit, src)
    finally:
        fh.close()
        bar.close()
    wall = time.perf_counter() - t0
    run_info = {"backend": backend, "workers": n_workers, "address": address, "computed": computed, "reused": reused,
                "wall_time": wall, "cases_per_min": 60.0 * computed / wall if computed and wall > 0 else None}
    return _finish(spec, out, rows, run_info, record)


# ============================================================================ results and summary
def _metric_names(rows: list[dict]) -> list[str]:
    known = _known_metrics()
    seen: list[str] = []
    for r in rows:
        for k in r.get("metrics", {}):
            if k not in seen:
                seen.append(k)
    return sorted(seen, key=lambda k: (known.index(k) if k in known else len(known), seen.index(k)))


def _input_names(rows: list[dict]) -> list[str]:
    seen: list[str] = []
    for r in rows:
        for k in r.get("inputs", {}):
            if k not in seen:
                seen.append(k)
    return seen


def _nan(v):
    return math.nan if v is None else float(v)


def _table(spec: SweepSpec, rows: list[dict]) -> tuple[list[str], list[dict]]:
    metrics, inputs = _metric_names(rows), _input_names(rows)
    cols = ["case", "status", "success", "message"] + inputs + metrics + ["end_time", "wall_time", "overrides"]
    out = []
    for r in rows:
        flat = {"case": r["case"], "status": r["status"], "success": spec.success.success(r["status"], r["metrics"]),
                "message": r["message"]}
        for k in inputs:
            flat[k] = r["inputs"].get(k)
        for k in metrics:
            flat[k] = _nan(r["metrics"].get(k))
        flat["end_time"] = _nan(r.get("end_time"))
        flat["wall_time"] = float(r.get("wall_time") or 0.0)
        flat["overrides"] = json.dumps(r["overrides"])
        out.append(flat)
    return cols, out


def _write_results(spec: SweepSpec, out: Path, cols: list[str], table: list[dict], notes: list[str]) -> Path:
    if spec.results == "parquet":
        try:
            import pyarrow as pa
            import pyarrow.parquet as pq
        except ImportError:
            notes.append("pyarrow is not installed, so the results are in CSV (results.csv)")
        else:
            path = out / "results.parquet"
            tbl = pa.Table.from_pylist(table) if table else pa.table({c: [] for c in cols})
            tbl = tbl.select(cols) if table else tbl
            tmp = path.with_name(path.name + ".tmp")
            try:
                pq.write_table(tbl, tmp)
                os.replace(tmp, path)
            except OSError as e:
                tmp.unlink(missing_ok=True)
                raise _unwritable(path, e) from None
            return path
    import csv
    import io

    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=cols, lineterminator="\n")
    w.writeheader()
    for r in table:
        w.writerow({k: (repr(v) if isinstance(v, float) else v) for k, v in r.items()})
    path = out / "results.csv"
    _write_atomic(path, buf.getvalue())
    return path


def _digest(rows: list[dict]) -> str:
    det = [{k: r.get(k) for k in ("case", "status", "message", "inputs", "overrides", "metrics", "end_time")}
           for r in rows]
    return hashlib.sha256(json.dumps(det, sort_keys=True).encode()).hexdigest()


def _worst_choice(spec: SweepSpec, metrics: list[str]) -> tuple[str | None, str]:
    metric, order = spec.worst["metric"], spec.worst["order"]
    if metric is None:
        for name, op, _v in spec.success.comparisons():
            if name != "status" and name in metrics:
                metric = name
                order = order or ("min" if op in (">", ">=") else "max")
                break
    if metric is None:
        metric = "final_error_angle" if "final_error_angle" in metrics else (metrics[0] if metrics else None)
    return metric, order or "max"


def _json_safe(x):
    if isinstance(x, dict):
        return {k: _json_safe(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_json_safe(v) for v in x]
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, Path):
        return str(x)
    return x


def _finish(spec: SweepSpec, out: Path, rows_by: dict[int, dict], run_info: dict, record: bool) -> dict:
    rows = [rows_by[i] for i in sorted(rows_by) if i < spec.cases]
    notes: list[str] = []
    cols, table = _table(spec, rows)
    results_path = _write_results(spec, out, cols, table, notes)
    metrics = _metric_names(rows)
    n = len(rows)
    status_counts = {s: sum(1 for r in rows if r["status"] == s) for s in STATUSES}
    n_success = sum(1 for t in table if t["success"])
    pct = {}
    done_rows = [r for r in rows if r["status"] == "completed"]
    for m in metrics:
        vals = np.array([_nan(r["metrics"].get(m)) for r in done_rows], float)
        fin = vals[np.isfinite(vals)]
        entry = {"n": int(fin.size), "nan": int(vals.size - fin.size)}
        if fin.size:
            entry.update({"min": float(fin.min()), **{f"p{p}": float(np.percentile(fin, p)) for p in PERCENTILES},
                          "max": float(fin.max()), "mean": float(fin.mean())})
        pct[m] = entry
    w_metric, w_order = _worst_choice(spec, metrics)

    def badness(t):
        rank = {"error": 0, "diverged": 1}.get(t["status"], 3 if t["success"] else 2)
        v = t.get(w_metric, math.nan) if w_metric else math.nan
        v = -math.inf if (v is None or math.isnan(v)) else (-v if w_order == "max" else v)
        return (rank, v, t["case"])

    worst = []
    for t in sorted(table, key=badness)[: spec.worst["count"]]:
        i = t["case"]
        worst.append({"case": i, "status": t["status"], "success": t["success"], "message": t["message"],
                      "metric": w_metric, "value": t.get(w_metric) if w_metric else None,
                      "seed": {"master": spec.seed, "case": i, "scenario_seed": rows_by[i]["inputs"].get("seed")},
                      "inputs": rows_by[i]["inputs"], "command": rerun_command(spec, i)})
    try:
        plots, note = _plots(spec, out, table, metrics, _input_names(rows))
    except OSError as e:
        raise _unwritable(out / "plots", e) from None
    if note:
        notes.append(note)
    if record and not (out / "recordings").exists():
        notes.append("record was asked for but no case was computed in this run, so no recording was written")
    env = provenance.environment()
    notes += _environment_notes(rows, provenance.fingerprint(env))
    summary = {
        "spec": spec.source, "name": spec.name, "description": spec.description, "base": spec.base,
        "base_overrides": spec.overrides, "cases": spec.cases, "seed": spec.seed, "spec_hash": spec.hash,
        "dispersions": [d.canonical() for d in spec.dispersions],
        "out_dir": str(out), "complete": n == spec.cases, "done": n,
        "run": run_info,
        "environment": env,
        "status_counts": status_counts,
        "success": {"criterion": spec.success.text,
                    "rule": "status is 'completed' and the criterion holds",
                    "count": n_success, "rate": n_success / n if n else None, "of": n},
        "metrics": pct,
        "worst": {"metric": w_metric, "order": w_order, "cases": worst},
        "results_digest": _digest(rows),
        "files": {"cases": str(out / "cases.jsonl"), "results": str(results_path),
                  "summary_json": str(out / "summary.json"), "summary_md": str(out / "summary.md"),
                  "plots": [str(p) for p in plots],
                  "recordings": str(out / "recordings") if (out / "recordings").exists() else None},
        "notes": notes,
    }
    summary = _json_safe(summary)
    _write_atomic(out / "summary.json", json.dumps(summary, indent=2) + "\n")
    _write_atomic(out / "summary.md", _markdown(summary))
    return summary


def _environment_notes(rows: list[dict], here: str) -> list[str]:
    """Notes on cases that ran elsewhere than this run: another fingerprint (a resumed sweep's earlier run
    on another machine or version, a Ray node that differs), or none (written by an older mjatt).  A case
    whose worker died has none either and is not counted: it never ran."""
    other = sum(1 for r in rows if r.get("environment") not in (None, here))
    unknown = sum(1 for r in rows if "environment" not in r)
    notes = []
    if other:
        notes.append(f"{other} of {len(rows)} cases ran in another environment than this run's (resumed from a run "
                     "elsewhere, or on another Ray node; cases.jsonl's 'environment' fingerprints them): their "
                     "results may differ in the last digits from those computed here")
    if unknown:
        notes.append(f"{unknown} of {len(rows)} cases were computed by an older mjatt, which did not record what they "
                     "ran on")
    return notes


def _fmt(v) -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "—"
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


def _markdown(s: dict) -> str:
    L = [f"# Sweep {s['name'] or Path(s['spec']).stem}", ""]
    if s["description"]:
        L += [s["description"], ""]
    L += [f"- spec: `{s['spec']}` (hash `{s['spec_hash'][:12]}`), base `{s['base']}`"
          + (f" with `{' '.join(s['base_overrides'])}`" if s["base_overrides"] else ""),
          f"- cases: {s['done']} of {s['cases']}" + ("" if s["complete"] else " (**partial**: re-run to finish)")
          + f", master seed {s['seed']}",
          f"- this run: backend {s['run']['backend']}, workers {s['run']['workers'] or 'default'}, "
          f"{s['run']['computed']} computed, {s['run']['reused']} reused from earlier runs, "
          f"{s['run']['wall_time']:.1f} s wall"
          + (f", {s['run']['cases_per_min']:.1f} cases/min" if s["run"]["cases_per_min"] else ""),
          f"- results digest `{s['results_digest'][:16]}` (sha256 over every row except wall_time)",
          f"- environment: {provenance.summary(s.get('environment', {}))}", "",
          "## Success", "",
          f"Criterion: `{s['success']['criterion']}` (a case succeeds when it completed and the criterion holds).", "",
          f"**{s['success']['count']} of {s['success']['of']} cases succeed"
          + (f" ({100 * s['success']['rate']:.1f} %)" if s["success"]["rate"] is not None else "") + "**; status: "
          + ", ".join(f"{k} {v}" for k, v in s["status_counts"].items()), ""]
    if s["dispersions"]:
        L += ["## Dispersions", ""]
        for d in s["dispersions"]:
            L.append(f"- `{d['name']}` → `{d['target']}`: {d['kind']} {json.dumps(d['params'])}")
        L.append("")
    L += ["## Metrics (completed cases)", "",
          "| metric | n | not finite | min | " + " | ".join(f"p{p}" for p in PERCENTILES) + " | max | mean |",
          "|---|---|---|---|" + "---|" * len(PERCENTILES) + "---|---|"]
    for m, e in s["metrics"].items():
        L.append(f"| {m} | {e['n']} | {e['nan']} | {_fmt(e.get('min'))} | "
                 + " | ".join(_fmt(e.get(f"p{p}")) for p in PERCENTILES) + f" | {_fmt(e.get('max'))} | {_fmt(e.get('mean'))} |")
    w = s["worst"]
    L += ["", f"## Worst cases (failures first, then by {w['metric']}, {'largest' if w['order'] == 'max' else 'smallest'} first)", ""]
    for c in w["cases"]:
        L += [f"- case {c['case']} (seed: master {c['seed']['master']}, case {c['case']}"
              + (f", scenario seed {c['seed']['scenario_seed']}" if c["seed"]["scenario_seed"] is not None else "")
              + f"): {c['status']}, {'success' if c['success'] else 'FAIL'}, {c['metric']} = {_fmt(c['value'])}"
              + (f" — {c['message']}" if c["message"] else ""),
              f"  `{c['command']}`"]
    L += ["", "## Files", ""]
    for k, v in s["files"].items():
        if k == "plots":
            for p in v:
                L.append(f"![{Path(p).stem}]({Path(p).relative_to(s['out_dir']) if Path(p).is_relative_to(s['out_dir']) else p})")
        elif v:
            L.append(f"- {k}: `{v}`")
    if s["notes"]:
        L += ["", "Notes:", ""] + [f"- {n}" for n in s["notes"]]
    return "\n".join(L) + "\n"


def format_summary(summary: dict) -> str:
    """The summary as terminal text (what ``mjatt sweep`` prints)."""
    s = summary
    L = [f"sweep {s['name'] or Path(s['spec']).stem}: {s['done']} of {s['cases']} cases"
         + ("" if s["complete"] else " (partial: run again to finish)")
         + f", base {s['base']}, master seed {s['seed']}",
         f"this run: {s['run']['computed']} computed, {s['run']['reused']} reused, backend {s['run']['backend']}"
         + (f" ({s['run']['workers']} worker{'s' if s['run']['workers'] != 1 else ''})" if s["run"]["workers"] else "")
         + f", {s['run']['wall_time']:.1f} s wall"
         + (f", {s['run']['cases_per_min']:.1f} cases/min" if s["run"]["cases_per_min"] else ""),
         f"success: {s['success']['count']}/{s['success']['of']}"
         + (f" = {100 * s['success']['rate']:.1f} %" if s["success"]["rate"] is not None else "")
         + f"  (completed and {s['success']['criterion']})",
         "status: " + ", ".join(f"{k} {v}" for k, v in s["status_counts"].items()),
         f"environment: {provenance.summary(s.get('environment', {}))}", "",
         "metrics over completed cases:"]
    names = list(s["metrics"])
    if names:
        w = max(len(n) for n in names)
        hdr = ["n", "nan", "min"] + [f"p{p}" for p in PERCENTILES] + ["max"]
        L.append(f"  {'metric':<{w}}  " + "  ".join(f"{h:>10}" for h in hdr))
        for m in names:
            e = s["metrics"][m]
            vals = [str(e["n"]), str(e["nan"])] + [_fmt(e.get(k)) for k in ["min"] + [f"p{p}" for p in PERCENTILES] + ["max"]]
            L.append(f"  {m:<{w}}  " + "  ".join(f"{v:>10}" for v in vals))
    wst = s["worst"]
    order = "largest" if wst["order"] == "max" else "smallest"
    L += ["", f"worst cases (failures first, then {wst['metric']} {order} first); re-run one alone with the command shown:"]
    for c in wst["cases"]:
        L.append(f"  case {c['case']}: {c['status']}{'' if c['success'] else ', FAIL'}, {c['metric']} = {_fmt(c['value'])}"
                 + (f" — {c['message']}" if c["message"] else ""))
        L.append(f"    {c['command']}")
    L += ["", f"results: {s['files']['results']}", f"summary: {s['files']['summary_md']}"]
    if s["files"]["plots"]:
        L.append("plots: " + ", ".join(s["files"]["plots"]))
    if s["files"].get("recordings"):
        L.append(f"recordings: {s['files']['recordings']}")
    L += [f"note: {n}" for n in s["notes"]]
    return "\n".join(L)


# ============================================================================ plots
def _plots(spec: SweepSpec, out: Path, table: list[dict], metrics: list[str], inputs: list[str]) -> tuple[list[Path], str]:
    if not table:
        return [], ""
    try:
        from matplotlib.figure import Figure
    except ImportError:
        return [], "matplotlib is not installed, so there are no plots (`pip install matplotlib` and run again)"
    pdir = out / "plots"
    pdir.mkdir(exist_ok=True)
    paths = []
    done = [t for t in table if t["status"] == "completed"]
    thresholds: dict[str, list[float]] = {}
    for name, _op, v in spec.success.comparisons():
        if name != "status":
            thresholds.setdefault(name, []).append(v)
    shown = [m for m in metrics if any(math.isfinite(t[m]) for t in done)]
    if shown:
        ncol = min(3, len(shown))
        nrow = math.ceil(len(shown) / ncol)
        fig = Figure(figsize=(4.2 * ncol, 3.0 * nrow), layout="constrained")
        axes = np.atleast_1d(fig.subplots(nrow, ncol)).ravel()
        for ax, m in zip(axes, shown):
            vals = np.array([t[m] for t in done], float)
            fin = vals[np.isfinite(vals)]
            ax.hist(fin, bins=min(30, max(5, int(np.sqrt(fin.size)) + 1)), color="tab:blue", alpha=0.8)
            for thr in thresholds.get(m, []):
                ax.axvline(thr, color="tab:red", ls="--", lw=1, label="criterion")
            nn = vals.size - fin.size
            ax.set_title(m + (f"  ({nn} not finite)" if nn else ""), fontsize=9)
            ax.set_ylabel("cases")
            ax.grid(alpha=0.3)
        for ax in axes[len(shown):]:
            ax.set_visible(False)
        fig.suptitle(f"metric histograms, {len(done)} completed cases of {len(table)}")
        p = pdir / "metrics_hist.png"
        fig.savefig(p, dpi=90)
        paths.append(p)
    cols = [c for c in inputs if c != "seed" and not c.startswith("initial.quat.")
            and all(_number(t.get(c)) for t in table)]
    if cols:
        ncol = min(3, len(cols))
        nrow = math.ceil(len(cols) / ncol)
        fig = Figure(figsize=(4.2 * ncol, 3.0 * nrow), layout="constrained")
        axes = np.atleast_1d(fig.subplots(nrow, ncol)).ravel()
        succ = np.array([t["success"] for t in table], float)
        for ax, c in zip(axes, cols):
            x = np.array([t[c] for t in table], float)
            lo, hi = float(x.min()), float(x.max())
            nb = min(10, max(1, len(x) // 5))
            if hi > lo:
                edges = np.linspace(lo, hi, nb + 1)
                k = np.clip(np.searchsorted(edges, x, side="right") - 1, 0, nb - 1)
                rate = np.array([succ[k == b].mean() if np.any(k == b) else np.nan for b in range(nb)])
                ax.bar(0.5 * (edges[1:] + edges[:-1]), rate, width=np.diff(edges) * 0.9, color="tab:green", alpha=0.6)
            ax.scatter(x, succ + (np.arange(len(x)) % 7 - 3) * 0.01, s=6, color="k", alpha=0.5)
            ax.set_ylim(-0.08, 1.08)
            ax.set_title(c, fontsize=9)
            ax.set_ylabel("success rate")
            ax.grid(alpha=0.3)
        for ax in axes[len(cols):]:
            ax.set_visible(False)
        fig.suptitle(f"success over the dispersions ({spec.success.text}); bars: rate per bin, dots: cases")
        p = pdir / "success_vs_inputs.png"
        fig.savefig(p, dpi=90)
        paths.append(p)
    return paths, ""
