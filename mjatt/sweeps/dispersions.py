"""The ``[dispersions]`` of a sweep file: each entry's parsing and validation (ranges, value lists,
attitudes, the disturbance seed) and the per-case draws (see :mod:`mjatt.sweeps`, "Seeds")."""

from __future__ import annotations

import copy
import math
import re
import zlib
from dataclasses import dataclass
from typing import Any

import numpy as np

from mjatt.errors import ParamError, ScenarioError
from mjatt.schema import Field, finite_number, suggest, toml_value

SPECIAL = {"inertia_scale": "plant.inertia_scale", "attitude": "initial.quat", "disturbance_seed": "seed"}
DISTURBANCE_KEY = re.compile(r"^disturbances\[(\d+)\]\.([A-Za-z_][A-Za-z0-9_]*)$")
_PLAIN_KEY = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*$")


def _get_path(data: dict, key: str):
    node = data
    for p in key.split("."):
        if not isinstance(node, dict) or p not in node:
            return None
        node = node[p]
    return node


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


def key_as_written(name: str) -> str:
    """How the key is written in the sweep file (TOML quotes a dotted key)."""
    return f"dispersions.{name}" if re.match(r"^[A-Za-z_][A-Za-z0-9_]*$", name) else f'dispersions."{name}"'


_ENTRY_KEYS = {"low", "high", "values", "kind", "scale", "relative"}


def dispersion_entries(table: dict, prefix: str = ""):
    """[dispersions] entries by name: an unquoted ``controller.kp = {...}`` (which TOML reads as nested
    tables) counts as the key ``"controller.kp"``."""
    for k, v in table.items():
        name = f"{prefix}.{k}" if prefix else k
        if isinstance(v, dict) and v and all(isinstance(x, dict) for x in v.values()) and not set(v) & _ENTRY_KEYS:
            yield from dispersion_entries(v, name)
        else:
            yield name, v


_FLAG = Field("bool")


def _flag(where: str, value: Any, source: str) -> bool:
    """A true/false entry, checked as every boolean input is (:mod:`mjatt.schema`)."""
    try:
        return _FLAG.coerce(where, value)
    except ParamError as e:
        raise ScenarioError(f"{source}: {e}") from None


def parse_dispersion(name: str, table: Any, source: str, base_raw: dict) -> Dispersion:
    where = key_as_written(name)
    if name == "disturbance_seed":
        return Dispersion(name, "seed", "seed", {"on": _flag(where, table, source)})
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
            if not finite_number(a) or not 0 < a <= 180:
                raise ScenarioError(f"{source}: {where}.half_angle_deg = {a!r} is not allowed: expected a number "
                                    "in (0, 180]")
            params["half_angle_deg"] = float(a)
        if "quat" not in base_raw.get("initial", {}):
            raise ScenarioError(f"{source}: {where}: the base scenario's vehicle has no initial.quat to disperse")
        return Dispersion(name, "attitude", "initial.quat", params)

    target = SPECIAL.get(name, name)
    m = DISTURBANCE_KEY.match(target)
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
        kinds = {"number" if finite_number(v) else type(v).__name__ for v in vals}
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
        ok = finite_number(v) or (isinstance(v, list) and v and all(finite_number(x) for x in v))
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
    relative = _flag(f"{where}.relative", table.get("relative", False), source)
    params = {"low": [float(x) for x in low] if isinstance(low, list) else float(low),
              "high": [float(x) for x in high] if isinstance(high, list) else float(high),
              "scale": scale, "relative": relative}
    if relative:
        base = base_value(base_raw, target)
        if base is None or not (finite_number(base) or (isinstance(base, list) and base and all(finite_number(x) for x in base))):
            raise ScenarioError(f"{source}: {where}: relative = true needs a numeric base value, and the base "
                                f"scenario has {target} = {base!r}")
        if isinstance(low, list) and isinstance(base, list) and len(base) != len(low):
            raise ScenarioError(f"{source}: {where}: low/high have {len(low)} entries but the base value "
                                f"{target} = {base!r} has {len(base)}")
    return Dispersion(name, "range", target, params)


def base_value(base_raw: dict, target: str):
    """The base scenario's value of ``target`` (``disturbances[i].key`` too); None where it has none."""
    m = DISTURBANCE_KEY.match(target)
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


def draw_case(dispersions: list[Dispersion], seed: int, index: int, base_raw: dict) -> tuple[list[str], dict]:
    """Case ``index``'s ``--set`` list and inputs (column → value): a pure function of (seed, index,
    dispersions) and the base scenario."""
    overrides: list[str] = []
    inputs: dict[str, Any] = {}
    dist_list = None
    dist_slot = None
    for d in dispersions:
        rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(index, zlib.crc32(d.name.encode()))))
        if d.kind == "seed":
            if not d.params["on"]:
                continue
            value = int(rng.integers(0, 2**31 - 1))
            overrides.append(f"seed={value}")
            inputs["seed"] = value
            continue
        if d.kind == "attitude":
            base_q = np.asarray(base_raw["initial"]["quat"], float)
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
            ref = base_raw.get("reference", {})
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
                base = np.asarray(base_value(base_raw, d.target), float)
                draw = base * (draw if vector else draw[0])
                vector = np.ndim(draw) > 0
            value = [float(x) for x in np.atleast_1d(draw)] if vector else float(np.asarray(draw).reshape(-1)[0])
        if isinstance(value, list):
            for j, x in enumerate(value):
                inputs[f"{d.target}[{j}]"] = x
        else:
            inputs[d.target] = value
        m = DISTURBANCE_KEY.match(d.target)
        if m:
            if dist_list is None:
                dist_list = copy.deepcopy(base_raw["disturbances"])
                dist_slot = len(overrides)
                overrides.append("")
            dist_list[int(m.group(1))][m.group(2)] = value
        else:
            overrides.append(f"{d.target}={toml_value(value)}")
    if dist_list is not None:
        overrides[dist_slot] = f"disturbances={toml_value(dist_list)}"
    return overrides, inputs
