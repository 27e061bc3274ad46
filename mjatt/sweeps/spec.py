"""The validated sweep file (:class:`SweepSpec`): its top-level keys, the base scenario, the worst-case
choice, the check of every range's ends, each case's inputs and the command that re-runs one case."""

from __future__ import annotations

import copy
import hashlib
import json
import shlex
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from mjatt.errors import ParamError, ScenarioError
from mjatt.scenario import ScenarioFile, load_scenario
from mjatt.schema import Field, plain, suggest, toml_value
from mjatt.sweeps.backends import BACKENDS
from mjatt.sweeps.batching import ENGINES
from mjatt.sweeps.criterion import Criterion, criterion_from_toml, known_metrics
from mjatt.sweeps.dispersions import (DISTURBANCE_KEY, Dispersion, base_value, dispersion_entries, draw_case,
                                      key_as_written, parse_dispersion)

FORMAT = 1  # of sweep.json / cases.jsonl
#: the most cases one sweep may have: 10 million cases of even 0.1 s each are ~12 days of one core, and the
#: results table and the to-do list grow with the count
MAX_CASES = 10**7
#: the sweep file's scalar keys (mjatt.schema); "success", "worst", "dispersions" and "record_cases" have
#: their own parsers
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
    "record": Field("bool", False, "one .rrd per case (each case then runs alone; see worst.record)"),
    "engine": Field("str", "batch", "how the cases step: 'batch' (cases of one model structure together in "
                    "mujoco.batch, mjatt.batch) or 'single' (each case alone)", choices=ENGINES),
    "results": Field("str", "parquet", "results table format", choices=("parquet", "csv")),
}
TOP_KEYS = (*TOP, "success", "worst", "dispersions", "record_cases")


@dataclass(frozen=True)
class Case:
    """The inputs of one case: ``overrides`` (its own ``--set`` list, applied after the spec's) and
    ``inputs`` (column → value: what the results table shows for it)."""

    index: int
    overrides: tuple[str, ...]
    inputs: dict


@dataclass
class SweepSpec:
    """A validated sweep file (the format: :mod:`mjatt.sweeps`)."""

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
    engine: str
    results: str
    dispersions: list[Dispersion]
    base_raw: dict = field(repr=False)
    #: the cases named for a recording each (re-run alone after the sweep, as worst.record does)
    record_cases: tuple[int, ...] = ()
    name: str = ""
    description: str = ""
    #: path → sha256 of the files the cases read (base scenario chain, model); part of the hash
    files: dict = field(default_factory=dict)
    _file: ScenarioFile | None = field(default=None, repr=False, compare=False)  # base_ref, once read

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
        overrides, inputs = draw_case(self.dispersions, self.seed, index, self.base_raw)
        return Case(index, tuple(overrides), inputs)

    def all_overrides(self, case: Case) -> list[str]:
        return list(self.overrides) + list(case.overrides)

    def scenario(self, index: int):
        """The validated scenario of case ``index`` (what a worker runs): the base file's table (read once
        per process: ~7 ms a case, its file lookups and TOML, for what is the same table) with the case's
        overrides, as :func:`mjatt.scenario.load_scenario` would build it."""
        if self._file is None:
            self._file = ScenarioFile(self.base_ref)
        return self._file.scenario(self.all_overrides(self.case(index)))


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
    backend, workers, address, record, results, engine = (top[k] for k in ("backend", "workers", "address", "record",
                                                                            "results", "engine"))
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
    success = criterion_from_toml(data.get("success"), source, base_sc.vehicle)
    worst = _worst(data.get("worst", {}), source, base_sc.vehicle)
    named = record_cases_of(data.get("record_cases", []), cases, f"{source}: record_cases")

    disp_table = data.get("dispersions", {})
    if not isinstance(disp_table, dict):
        raise ScenarioError(f"{source}: [dispersions] must be a table, got {disp_table!r}")
    disps = [parse_dispersion(k, v, source, base_raw) for k, v in dispersion_entries(disp_table)]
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
                     results=results, engine=engine, dispersions=disps, base_raw=base_raw, name=data.get("name", ""),
                     description=data.get("description", ""), files=files, record_cases=named)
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


def record_cases_of(value: Any, cases: int, where: str) -> tuple[int, ...]:
    """The case numbers of ``value`` (a list of integers in [0, cases)), in order, each once."""
    if not isinstance(value, (list, tuple)) or any(isinstance(i, bool) or not isinstance(i, int) for i in value):
        raise ScenarioError(f"{where} = {value!r} is not allowed: expected a list of case numbers, e.g. [0, 17]")
    for i in value:
        if not 0 <= i < cases:
            raise ScenarioError(f"{where}: case {i} is not allowed: this sweep's cases are 0 to {cases - 1}")
    return tuple(dict.fromkeys(value))


def _worst(table: Any, source: str, vehicle: str | None = None) -> dict:
    if not isinstance(table, dict):
        raise ScenarioError(f"{source}: worst = {table!r} is not allowed: expected a table "
                            "{metric = NAME, order = 'max', count = 5}")
    allowed = ("metric", "order", "count", "record")
    for k in table:
        if k not in allowed:
            raise ScenarioError(f"{source}: unknown key worst.{k}{suggest(k, allowed)}; allowed: {', '.join(allowed)}")
    out = {"metric": table.get("metric"), "order": table.get("order"), "count": table.get("count", 5),
           "record": table.get("record", False)}
    if not isinstance(out["record"], bool):
        raise ScenarioError(f"{source}: worst.record = {out['record']!r} is not allowed: expected true (re-run the "
                            "worst cases alone with a recording each, in OUT/recordings/) or false")
    known = known_metrics(vehicle)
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
                    b = np.asarray(base_value(spec.base_raw, d.target), float) * np.asarray(v, float)
                    v = [float(x) for x in b] if b.ndim else float(b)
                ends.append((which, v))
        for which, v in ends:
            m = DISTURBANCE_KEY.match(d.target)
            if m:
                lst = copy.deepcopy(spec.base_raw["disturbances"])
                lst[int(m.group(1))][m.group(2)] = v
                ov = f"disturbances={toml_value(lst)}"
            else:
                ov = f"{d.target}={toml_value(v)}"
            try:
                load_scenario(spec.base_ref, overrides=spec.overrides + [ov])
            except ScenarioError as e:
                where = key_as_written(d.name)
                raise ScenarioError(f"{source}: {where}: the {which} {toml_value(v)} gives an invalid scenario: "
                                    f"{str(e).split(': ', 1)[-1]}") from None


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
