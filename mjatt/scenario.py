"""Scenario files: TOML in, a validated :class:`Scenario` out, and back to TOML for the recording.

A scenario file (see ``mjatt/scenarios/satellite-pd.toml`` for a commented example)::

    name = "satellite-pd"          # free text id, used for the recording's file name
    description = "..."
    vehicle = "satellite"          # a registered vehicle (mjatt.vehicles; `mjatt list`), or an alias
    model = "satellite"            # shipped model name or a path to an MJCF file (relative to this file)
    duration = 200.0               # s
    control_rate = 100.0           # Hz; must divide the model's physics rate
    seed = 0                       # master seed for every random input
    saturation = false             # enforce the vehicle's actuator limits (satellite: ±1 N m wheels)

    extends = "satellite-pd"       # optional: start from another scenario (name or path), then
                                   # override; a [controller] with another name replaces the law
    [plant]     the vehicle's plant keys (its descriptor's ``plant``; satellite: inertia_scale = [sx, sy, sz]
                makes the simulated J diag(s) J_model, while the law keeps its own nominal values)
    [initial]   the vehicle's INITIAL keys (satellite: quat = [w, x, y, z], omega = [rad/s], h_w = [N m s])
    [reference] type = one of the vehicle's reference types (satellite: "constant", the default, with
                quat = [w, x, y, z], omega = [rad/s]) with its own keys
    [controller] name = "pd", then the law's own parameters (``mjatt list`` shows them)
    [[disturbances]] type = "constant" | "noise", ... (mjatt.disturbances)
    [metrics]   settling_band, settling_mode, settling_signal, reach_tol
    [limits]    max_rate (rad/s): stop the run as diverged beyond it; plus the vehicle's envelope keys
                (its descriptor's ``limits``; multirotor: max_position_error, floor, max_tilt)
    [recording] chunk (samples per chunk), every (record every k-th sample; default 1, all)

Every mistake raises :class:`ScenarioError` with one line naming the file, the key, the value and
what is allowed.  The CLI turns that into exit status 2.  Values that cannot be meant are mistakes too:
a number that is not finite or beyond :data:`mjatt.schema.MAX_MAGNITUDE` (1e15) anywhere, a duration over
1e8 s, a control rate over 1e6 Hz, a quaternion that does not normalise, an ``extends`` chain deeper than
:data:`MAX_EXTENDS` files (the runner adds: sample buffers that would not fit in memory).
"""

from __future__ import annotations

import copy
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from mjatt import controllers
from mjatt import disturbances as dist_mod
from mjatt import vehicles
from mjatt.errors import ParamError, ResourceError, ScenarioError
from mjatt.resources import scenario_path
from mjatt.schema import Field, check_table, plain, suggest, to_toml
from mjatt.schema import field as schema_field

__all__ = ["Scenario", "ScenarioError", "load_scenario", "scenario_from_dict", "scenario_from_toml", "to_toml",
           "parse_override"]




# ------------------------------------------------------------------ the schema
# key → (kind, default, doc) with the short kinds of mjatt.schema (str, float, pos = float > 0, nonneg, int,
# bool, quat, vec3, ...), or a mjatt.schema.Field
TOP = {
    "name": ("str", None, "scenario id"),
    "description": ("str", "", "free text"),
    # a file without `vehicle` is a satellite scenario: the project's first vehicle, kept so that older
    # scenario files still mean what they meant
    "vehicle": ("str", "satellite", "a registered vehicle (mjatt list) or one of its aliases"),
    "model": ("str", None, "shipped model name or MJCF path, relative to the scenario file (--set: to the "
              "working directory); default: the vehicle's own"),
    # bounds: a run longer than MAX_DURATION (~3 years) or sampled faster than MAX_RATE cannot be meant;
    # within them the runner still refuses a run whose sample buffers would not fit in memory
    "duration": Field("float", 200.0, "simulated time [s]", low=0.0, strict_low=True, high=1e8),
    "control_rate": Field("float", 100.0, "controller sample rate [Hz]", low=0.0, strict_low=True, high=1e6),
    "seed": Field("int", 0, "master seed", low=0, high=2**64 - 1),
    "saturation": ("bool", False, "enforce the vehicle's actuator limits"),
}
TABLES = {
    "metrics": {
        "settling_band": ("pos", 0.02, "settling band (fraction of the initial value, or rad)"),
        "settling_mode": Field("str", "relative", "'relative' (band × initial value) or 'absolute'",
                               choices=("relative", "absolute")),
        "settling_signal": Field("str", "error_angle", "'error_angle' or 'omega_error'",
                                 choices=("error_angle", "omega_error")),
        "reach_tol": ("pos", 0.02, "reaching tolerance on max|S_i| relative to its initial value"),
    },
    "limits": {
        "max_rate": ("pos", 5.0, "body rate [rad/s] beyond which the run counts as diverged"),
    },
    "recording": {
        # 4000: each chunk is flushed to disk before the run goes on, and with 1000 those waits cost ~15 µs
        # per sample at 1 kHz (4000: ~6, measured); a process killed without warning loses at most the
        # chunk in progress
        "chunk": Field("int", 4000, "samples per recording chunk (sent to the file's writer together)", low=1,
                       high=10**7),
        "every": Field("int", 1, "record every k-th control sample (1: all; metrics always use all)", low=1,
                       high=10**9),
    },
}

@dataclass
class Scenario:
    """A validated scenario.  ``raw`` is the full resolved table (defaults filled in)."""

    name: str
    description: str
    vehicle: str
    model: str
    duration: float
    control_rate: float
    seed: int
    saturation: bool
    plant: dict[str, Any]
    initial: dict[str, Any]
    reference: dict[str, Any]
    controller: dict[str, Any]
    disturbances: list[dict[str, Any]]
    metrics: dict[str, Any]
    limits: dict[str, Any]
    recording: dict[str, Any]
    source: str = "<dict>"
    raw: dict[str, Any] = field(default_factory=dict, repr=False)
    #: the explicit name map of the vehicle's parts (``[parts]``, the descriptor's ``parts`` schema)
    parts: dict[str, Any] = field(default_factory=dict)

    @property
    def control_period(self) -> float:
        return 1.0 / self.control_rate

    @property
    def n_samples(self) -> int:
        """Control periods in the run (the run logs ``n_samples + 1`` samples, both ends included)."""
        return int(round(self.duration * self.control_rate))

    def sample_times(self) -> tuple[np.ndarray, np.ndarray]:
        """The control instants as integer ns ``round(k · period · 1e9)`` and as seconds (those / 1e9).

        Every engine (MuJoCo runner, analytic model) samples at exactly these times, and a recording
        (which stores ns) gives them back bit for bit.
        """
        ns = np.round(np.arange(self.n_samples + 1) * (self.control_period * 1e9)).astype(np.int64)
        return ns, ns / 1e9

    def make_reference(self):
        cls = vehicles.get(self.vehicle).get("references")[self.reference["type"]][0]
        return cls(**{k: (tuple(v) if isinstance(v, list) else v) for k, v in self.reference.items() if k != "type"})

    def make_controller(self, vehicle=None):
        """The scenario's law; ``vehicle``: the description of the model it flies (an adapter's
        ``law_model``), for laws that take their physical parameters from the model."""
        params = {k: v for k, v in self.controller.items() if k != "name"}
        if vehicle is not None:
            params["vehicle"] = vehicle
        return controllers.make(self.controller["name"], reference=self.make_reference(),
                                sample_time=self.control_period, **params)

    def make_disturbances(self) -> list:
        """Fresh disturbance objects (state-dependent ones still need ``bind(J)``)."""
        out = []
        for d in self.disturbances:
            cls = dist_mod.DISTURBANCES[d["type"]][0]
            out.append(cls(**{k: (tuple(v) if isinstance(v, list) else v) for k, v in d.items() if k != "type"}))
        return out

    def to_toml(self) -> str:
        return to_toml(self.raw)


# ------------------------------------------------------------------ loading
def load_scenario(name_or_path: str | Path, overrides: list[str] | tuple[str, ...] = (),
                  controller: str | None = None) -> Scenario:
    """Load a shipped scenario by name or a TOML file by path, apply CLI-style overrides
    (``"controller.kp=[1, 2, 3]"``; ``controller`` replaces the law and its parameters), validate."""
    return _from_table(*_read_table(name_or_path, chain=()), overrides, controller)


class ScenarioFile:
    """A scenario file read once (its table with the ``extends`` chain merged in) for many scenarios of it,
    each with its own overrides: a sweep's cases (reading the file, its chain and the shipped folders again
    for each case took ~7 ms of a case's ~9 ms of set-up)."""

    def __init__(self, name_or_path: str | Path):
        self.table, self.path = _read_table(name_or_path, chain=())

    def scenario(self, overrides: list[str] | tuple[str, ...] = (), controller: str | None = None) -> Scenario:
        """:func:`load_scenario` of the file with ``overrides`` (and ``controller``)."""
        return _from_table(copy.deepcopy(self.table), self.path, overrides, controller)


class ScenarioFiles:
    """Scenarios of several files, each file read once (:class:`ScenarioFile`): a sweep worker's cases."""

    def __init__(self):
        self._files: dict[str, ScenarioFile] = {}

    def scenario(self, name_or_path: str | Path, overrides: list[str] | tuple[str, ...] = (),
                 controller: str | None = None) -> Scenario:
        """:func:`load_scenario` of ``name_or_path`` with ``overrides`` (and ``controller``)."""
        key = str(name_or_path)
        file = self._files.get(key)
        if file is None:
            file = self._files[key] = ScenarioFile(name_or_path)
        return file.scenario(overrides, controller)


def _from_table(data: dict, path: Path, overrides, controller) -> Scenario:
    if controller is not None:
        data["controller"] = {"name": controller}
    for item in overrides:
        key, value = parse_override(item, str(path))
        _set_path(data, key, value, str(path))
    return scenario_from_dict(data, source=str(path))


def scenario_from_toml(text: str, source: str, overrides: list[str] | tuple[str, ...] = (),
                       controller: str | None = None) -> Scenario:
    """A resolved scenario's TOML (e.g. a recording's ``/scenario``) with overrides, validated as
    :func:`load_scenario` does; ``source`` names the text in errors."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise ScenarioError(f"{source}: not valid TOML: {e}") from None
    if controller is not None:
        data["controller"] = {"name": controller}
    for item in overrides:
        key, value = parse_override(item, source)
        _set_path(data, key, value, source)
    return scenario_from_dict(data, source=source)


#: the longest ``extends`` chain read (deeper is a mistake, and Python's recursion limit is near)
MAX_EXTENDS = 64


def _read_table(name_or_path: str | Path, chain: tuple[str, ...], relative_to: Path | None = None,
                files: list | None = None) -> tuple[dict, Path]:
    """The raw table of a scenario file with its ``extends`` chain merged in (base first); ``files``
    (if given) collects the path of every file read, the first one first."""
    if len(chain) >= MAX_EXTENDS:
        raise ScenarioError(f"{chain[0]}: extends chain deeper than {MAX_EXTENDS} files (at {chain[-1]}); "
                            f"allowed: at most {MAX_EXTENDS} (a chain that long is a mistake, or a generated cycle)")
    candidate = Path(name_or_path)
    if relative_to is not None and not candidate.is_absolute() and (relative_to / candidate).is_file():
        candidate = relative_to / candidate
    try:
        path = scenario_path(candidate)
    except ResourceError as e:
        where = f"{chain[-1]}: extends: " if chain else ""
        raise ScenarioError(where + str(e)) from None
    if str(path.resolve()) in chain:
        raise ScenarioError(f"{path}: extends forms a cycle: {' -> '.join(chain + (str(path.resolve()),))}")
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise ScenarioError(f"{path}: cannot read the file ({e.__class__.__name__}: {e})") from None
    if files is not None:
        files.append(path.resolve())
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise ScenarioError(f"{path}: not valid TOML: {e}") from None
    _resolve_paths(data, path)
    base = data.pop("extends", None)
    if base is None:
        return data, path
    if not isinstance(base, str):
        raise ScenarioError(f"{path}: extends = {base!r} is not allowed: expected a scenario name or path")
    parent, _ = _read_table(base, chain + (str(path.resolve()),), relative_to=path.parent, files=files)
    return _merge(parent, data), path


#: keys of a scenario file that name files; a relative path is relative to the file's own folder
PATH_KEYS = ("model",)


def _resolve_paths(data: dict, path: Path) -> None:
    """Each :data:`PATH_KEYS` value of the file ``path`` made independent of the working directory: a
    relative path becomes ``path.parent / value``; a shipped name (no folder, not a file there) stays."""
    from mjatt.resources import model_names

    for key in PATH_KEYS:
        value = data.get(key)
        if not isinstance(value, str) or not value or Path(value).is_absolute():
            continue
        beside = path.parent / value
        if beside.is_file():
            data[key] = str(beside)
            continue
        v = Path(value)
        if v.parent == Path(".") and (v.stem if v.suffix == ".xml" else v.name) in model_names():
            continue  # a shipped (or plug-in) model's name
        hint = (" (there is one relative to the working directory, but a scenario file's paths are relative to "
                "its own folder: write the path from there, or an absolute one)" if v.is_file() else "")
        raise ScenarioError(f"{path}: {key} = {value!r}: no file {str(beside)!r}{hint}; expected a shipped model "
                            f"({', '.join(model_names())}) or an MJCF path relative to the scenario's folder "
                            f"{str(path.parent)!r}")


def scenario_files(name_or_path: str | Path) -> list[Path]:
    """Every file a scenario is read from: the file itself and its ``extends`` chain (resolved paths)."""
    files: list[Path] = []
    _read_table(name_or_path, chain=(), files=files)
    return files


def _merge(base: dict, over: dict) -> dict:
    """``over`` on top of ``base``: tables merge key by key, everything else is replaced; a
    [controller] naming another law, or a [reference] of another type, replaces the base's table."""
    out = copy.deepcopy(base)
    for k, v in over.items():
        tag = {"controller": "name", "reference": "type"}.get(k)
        if tag and isinstance(v, dict) and tag in v and v[tag] != out.get(k, {}).get(tag):
            out[k] = copy.deepcopy(v)
        elif isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = _merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def parse_override(item: str, source: str = "--set") -> tuple[str, Any]:
    """``"a.b=VALUE"`` → (``"a.b"``, value parsed as a TOML value, or the bare text as a string)."""
    if "=" not in item:
        raise ScenarioError(f"--set {item!r}: expected KEY=VALUE, e.g. controller.kp=[10, 20, 30]")
    key, text = item.split("=", 1)
    key = key.strip()
    if not key:
        raise ScenarioError(f"--set {item!r}: the key before '=' is empty")
    try:
        value = tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        value = text.strip()
    return key, value


def _set_path(data: dict, key: str, value: Any, source: str) -> None:
    if key in ("reference.type", "controller.name"):  # another law / reference type: start its table afresh
        table, tag = key.split(".")
        if isinstance(data.get(table), dict) and data[table].get(tag) != value:
            data[table] = {tag: value}
            return
    parts = key.split(".")
    node = data
    for p in parts[:-1]:
        nxt = node.setdefault(p, {})
        if not isinstance(nxt, dict):
            raise ScenarioError(f"{source}: --set {key}: {p!r} is not a table")
        node = nxt
    node[parts[-1]] = value


def check_value(spec, value: Any, where: str, source: str) -> Any:
    """``value`` checked against ``spec`` (a Field or a ``(kind, default[, doc])`` tuple), as plain Python;
    a ScenarioError naming the file, the key, the value and what is allowed."""
    try:
        return plain(schema_field(spec).coerce(where, value))
    except ParamError as e:
        raise ScenarioError(f"{source}: {e}") from None


def _table(data: dict, name: str, schema: dict, source: str) -> dict:
    """Table ``name`` of ``data`` validated against ``schema``; an optional key without a default that is
    absent stays absent ("keep the model's")."""
    try:
        return check_table(data.get(name, {}), schema, name)
    except ParamError as e:
        raise ScenarioError(f"{source}: {e}") from None


def scenario_from_dict(data: dict, source: str = "<dict>") -> Scenario:
    """Validate a scenario table (as parsed from TOML) and fill in defaults."""
    data = copy.deepcopy(data)
    allowed = set(TOP) | set(TABLES) | {"controller", "disturbances", "reference", "initial", "plant", "parts"}
    for k in data:
        if k not in allowed:
            raise ScenarioError(f"{source}: unknown key {k!r}{suggest(k, allowed)}; "
                                f"allowed: {', '.join(sorted(allowed))}")
    if isinstance(data.get("name"), str) and not _plain_name(data["name"]):
        raise ScenarioError(f"{source}: name = {data['name']!r} is not allowed: expected a plain name (letters, "
                            "digits, '-', '_', '.'; no path separators, not '.' or '..'): it names the recording")
    top = {}
    for k, spec in TOP.items():
        default = schema_field(spec).default
        if k in data:
            top[k] = check_value(spec, data[k], k, source)
        elif k == "name":
            top[k] = Path(source).stem if source != "<dict>" else "scenario"
        elif default is None:
            top[k] = None  # filled in per vehicle below
        else:
            top[k] = default
    try:
        vehicle = vehicles.get(top["vehicle"])
    except vehicles.UnknownVehicle as e:
        raise ScenarioError(f"{source}: {e}") from None
    top["vehicle"] = vehicle.name  # one name everywhere (an alias resolves here)
    _move_keys(data, vehicle.get("moved_keys"))
    tables = {name: _table(data, name, schema, source) for name, schema in TABLES.items() if name != "limits"}
    # [limits]: the shared keys plus the vehicle's own envelope (its descriptor's ``limits``)
    tables["limits"] = _table(data, "limits", {**TABLES["limits"], **vehicle.get("limits")}, source)
    tables["plant"] = _table(data, "plant", vehicle.get("plant"), source)
    parts = _table(data, "parts", vehicle.get("parts"), source)  # the explicit name map, if any
    tables["initial"] = _table(data, "initial", vehicle.adapter_cls.INITIAL, source)
    if top["model"] is None:
        top["model"] = vehicle.model

    period = 1.0 / top["control_rate"]
    n = top["duration"] * top["control_rate"]
    if abs(n - round(n)) > 1e-6 * max(1.0, n) or round(n) < 1:
        raise ScenarioError(f"{source}: duration = {top['duration']:g} is not allowed: expected a whole, "
                            f"non-zero number of control periods ({period:g} s at control_rate "
                            f"{top['control_rate']:g} Hz)")

    ctrl = _controller(data.get("controller", {"name": vehicle.controller}), source, vehicle, top["model"])
    ref = _reference(data.get("reference", {}), source, vehicle)
    dists = [_disturbance(i, d, period, source) for i, d in enumerate(_list(data, "disturbances", source))]

    raw = dict(top)
    raw.update(tables)
    raw["reference"] = ref
    raw["controller"] = ctrl
    raw["disturbances"] = dists
    if parts:
        raw["parts"] = parts
    return Scenario(**top, **tables, reference=ref, controller=ctrl, disturbances=dists, source=source, raw=raw,
                    parts=parts)


def _plain_name(name: str) -> bool:
    return bool(name) and name not in (".", "..") and not any(c in name for c in "/\\\0") and name.strip() == name


def _move_keys(data: dict, moved: dict) -> None:
    """Older spellings of keys (``{"initial.k": "plant.k"}``) move to their table (the old place wins:
    it is what the file or ``--set`` said last)."""
    for old, new in moved.items():
        (t0, k0), (t1, k1) = old.split("."), new.split(".")
        if isinstance(data.get(t0), dict) and k0 in data[t0]:
            target = data.setdefault(t1, {})
            if isinstance(target, dict):
                target[k1] = data[t0].pop(k0)


def _reference(table: Any, source: str, vehicle) -> dict:
    if not isinstance(table, dict):
        raise ScenarioError(f"{source}: [reference] must be a table, got {table!r}")
    kind = table.get("type", vehicle.reference)
    table_of_vehicle = vehicle.get("references")
    fits = list(table_of_vehicle)
    if kind not in fits:
        raise ScenarioError(f"{source}: reference.type = {kind!r} is not allowed for vehicle {vehicle.name!r}"
                            f"{suggest(str(kind), fits)}; expected one of: {', '.join(fits)}")
    _cls, schema, required = table_of_vehicle[kind]
    for k in table:
        if k != "type" and k not in schema:
            raise ScenarioError(f"{source}: unknown key reference.{k}{suggest(k, schema)} for a {kind!r} "
                                f"reference; allowed: {', '.join(schema)}")
    for k in required:
        if k not in table:
            raise ScenarioError(f"{source}: reference ({kind}) needs {k!r}")
    out = {"type": kind}
    for k, (key_kind, default) in schema.items():
        out[k] = check_value((key_kind, default), table[k], f"reference.{k}", source) if k in table else copy.deepcopy(default)
    cls = table_of_vehicle[kind][0]
    try:  # the reference's own checks (e.g. a command through the Euler singularity) are input errors too
        cls(**{k: (tuple(v) if isinstance(v, list) else v) for k, v in out.items() if k != "type"})
    except (ValueError, TypeError) as e:
        raise ScenarioError(f"{source}: [reference] ({kind}): {' '.join(str(e).split())}") from None
    return out


def _list(data, key, source):
    v = data.get(key, [])
    if not isinstance(v, list) or not all(isinstance(x, dict) for x in v):
        raise ScenarioError(f"{source}: {key} must be an array of tables ([[{key}]]), got {v!r}")
    return v


def _from_model(cls, params: dict, vehicle, model) -> dict:
    """The law parameters the vehicle's model supplies (the law's ``FROM_MODEL``, the descriptor's
    ``law_defaults``) that the scenario does not set; none if the model cannot be read here (the run then
    reports why)."""
    wanted = {k: q for k, q in getattr(cls, "FROM_MODEL", {}).items() if k not in params}
    if not wanted or vehicle.law_defaults is None:
        return {}
    quantities = vehicle.get("law_defaults")(model)
    return {k: quantities[q] for k, q in wanted.items() if q in quantities}


def _controller(table: Any, source: str, vehicle, model: str | None = None) -> dict:
    if not isinstance(table, dict):
        raise ScenarioError(f"{source}: [controller] must be a table, got {table!r}")
    name = table.get("name", vehicle.controller)
    vehicle_spec, vehicle = vehicle, vehicle.name
    if not isinstance(name, str):
        raise ScenarioError(f"{source}: controller.name = {name!r} is not allowed: expected a string")
    if name not in controllers.REGISTRY:
        raise ScenarioError(f"{source}: controller.name = {name!r} is not a known controller"
                            f"{suggest(name, controllers.REGISTRY)}; allowed: "
                            f"{', '.join(sorted(controllers.REGISTRY))}")
    if controllers.vehicle_of(name) != vehicle:
        fits = sorted(n for n in controllers.REGISTRY if controllers.vehicle_of(n) == vehicle)
        raise ScenarioError(f"{source}: controller.name = {name!r} flies the {controllers.vehicle_of(name)}, not the "
                            f"{vehicle}; allowed for {vehicle!r}: {', '.join(fits)}")
    cls = controllers.REGISTRY[name][0]
    params = {k: v for k, v in table.items() if k != "name"}
    for k in params:
        if k not in cls.PARAMS:
            raise ScenarioError(f"{source}: unknown key controller.{k}{suggest(k, cls.PARAMS)} for "
                                f"controller {name!r}; allowed: {', '.join(sorted(cls.PARAMS)) or 'none'}")
    params.update(_from_model(cls, params, vehicle_spec, model))
    out = {"name": name}
    for k, spec in cls.PARAMS.items():
        if k not in params and spec.default is None:
            continue  # no default: absent means "from the model" (the law reads it from its vehicle)
        try:
            v = spec.coerce(f"controller.{k}", params.get(k, spec.default))
        except ParamError as e:
            raise ScenarioError(f"{source}: {e}") from None
        out[k] = v.tolist() if isinstance(v, np.ndarray) else v
    return out


def _on_grid(value: float, period: float) -> bool:
    if math.isinf(value):
        return True
    k = value / period
    return abs(k - round(k)) < 1e-6


def _disturbance(i: int, table: dict, period: float, source: str) -> dict:
    where = f"disturbances[{i}]"
    kind = table.get("type")
    if kind not in dist_mod.DISTURBANCES:
        raise ScenarioError(f"{source}: {where}.type = {kind!r} is not allowed: expected one of "
                            + ", ".join(repr(k) for k in dist_mod.DISTURBANCES))
    _cls, schema, required = dist_mod.DISTURBANCES[kind]
    for k in table:
        if k != "type" and k not in schema:
            raise ScenarioError(f"{source}: unknown key {where}.{k}{suggest(k, schema)} for a {kind!r} "
                                f"disturbance; allowed: type, {', '.join(schema)}")
    for k in required:
        if k not in table:
            raise ScenarioError(f"{source}: {where} ({kind}) needs {k!r}")
    out = {"type": kind}
    for k, (key_kind, default) in schema.items():
        if k in table:
            out[k] = check_value((key_kind, default), table[k], f"{where}.{k}", source)
        elif default is not None and not (isinstance(default, float) and math.isinf(default)):
            out[k] = copy.deepcopy(default)
    if out.get("stop", math.inf) <= out["start"]:
        raise ScenarioError(f"{source}: {where}.stop = {out['stop']:g} is not allowed: expected a time after "
                            f"start = {out['start']:g}")
    for k in dist_mod.GRID_KEYS:
        if k in out and not _on_grid(out[k], period):
            raise ScenarioError(f"{source}: {where}.{k} = {out[k]:g} is not allowed: expected a multiple of the "
                                f"control period {period:g} s (disturbances are held between control samples)")
    return out


# ------------------------------------------------------------------ TOML out: mjatt.schema.to_toml
