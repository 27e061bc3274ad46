"""Read a run's ``.rrd`` back: scenario, entities, duration, signals per vehicle, and the metrics
recomputed from the logged signals (they equal the run's own: same arrays, same vehicle metrics function
:func:`mjatt.runner.vehicle_metrics`).

A single run stores its resolved scenario at ``/scenario`` and its vehicle's signals under
``/<vehicle>/...``; a scene stores the scene at ``/scenario`` and each vehicle's resolved scenario at
``/<name>/scenario`` with its signals under ``/<name>/...``.  Both read into one :class:`Recording`
with one :class:`Track` per vehicle.

Reads with :class:`rerun.chunk.RrdReader` and its chunk stream, which also works on a file whose
writer died before closing it (no footer) — every flushed chunk is there.
"""

from __future__ import annotations

import tomllib
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from mjatt import vehicles
from mjatt.errors import RecordingError
from mjatt.recording import SCENARIO_ENTITY, entity_of

__all__ = ["Recording", "RecordingError", "Track", "read_recording"]


@dataclass
class Track:
    """One vehicle of a recording: ``name`` (its entity prefix), the registered ``vehicle``, its resolved
    scenario table, its samples and the metrics stored at the end of the run."""

    name: str
    vehicle: str
    scenario: dict
    times: np.ndarray
    signals: dict[str, np.ndarray]
    stored_metrics: dict[str, float] = field(default_factory=dict)
    #: k when the run recorded every k-th sample only (``[recording] every``): the metrics recomputed from
    #: the file then approximate the run's (which used every sample)
    decimated: int = 1

    def recompute_metrics(self) -> dict[str, float]:
        """Metrics from the logged signals with the scenario's own configuration (the function the run used)."""
        from mjatt.runner import vehicle_metrics

        if len(self.times) < 2:
            return {}
        return vehicle_metrics(self.vehicle, self.times, self.signals, self.scenario)


@dataclass
class Recording:
    """A read recording: the stored document (``scenario_toml``, parsed as ``scenario``), every entity
    path, the run's status (``run_info``) and one :class:`Track` per vehicle.  For a single run the
    track's fields are also the recording's own (``vehicle``, ``times``, ``signals``, ...)."""

    path: Path
    scenario_toml: str
    scenario: dict
    entities: list[str]
    run_info: dict
    tracks: list[Track]
    #: every text document by entity path (``/scenario``, ``/model``, a scene's ``/<name>/scenario``)
    documents: dict[str, str] = field(default_factory=dict)

    @property
    def is_scene(self) -> bool:
        return "vehicles" in self.scenario and "vehicle" not in self.scenario

    def _single(self) -> Track:
        return self.tracks[0]

    @property
    def vehicle(self) -> str:
        return self._single().vehicle if not self.is_scene else "scene"

    @property
    def times(self) -> np.ndarray:
        return self._single().times

    @property
    def signals(self) -> dict[str, np.ndarray]:
        return self._single().signals

    @property
    def stored_metrics(self) -> dict[str, float]:
        return self._single().stored_metrics

    @property
    def decimated(self) -> int:
        return max(tr.decimated for tr in self.tracks)

    def recompute_metrics(self) -> dict[str, float]:
        return self._single().recompute_metrics()

    @property
    def duration(self) -> float:
        t = self.times
        return float(t[-1] - t[0]) if len(t) else 0.0


def _first(value):
    while isinstance(value, list) and len(value) == 1:
        value = value[0]
    return value


def _read_chunks(path: Path):
    import rerun as rr

    try:
        with warnings.catch_warnings():  # a file whose writer died has no footer: fine for stream()
            warnings.simplefilter("ignore")
            return list(rr.chunk.RrdReader(str(path)).stream().to_chunks())
    except Exception as e:  # rerun raises several types for a corrupt or foreign file
        raise RecordingError(f"{path}: not a readable Rerun recording ({' '.join(str(e).split())[:200]})") from None


def _parse(path: Path, text: str, where: str) -> dict:
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise RecordingError(f"{path}: the {where} document is not valid TOML ({e})") from None


def read_recording(path: str | Path) -> Recording:
    """Load every chunk of ``path``; signals are keyed by the names the runner uses."""
    path = Path(path)
    if not path.is_file():
        raise RecordingError(f"recording {str(path)!r} does not exist")
    docs: dict[str, str] = {}
    props: dict[str, dict] = {}
    series: dict[str, list[tuple[np.ndarray, np.ndarray]]] = {}
    entities: set[str] = set()
    for ch in _read_chunks(path):
        ent = str(ch.entity_path)
        entities.add(ent)
        batch = ch.to_record_batch()
        cols = {f.name: batch.column(i) for i, f in enumerate(batch.schema)}
        if "TextDocument:text" in cols:
            docs[ent] = _first(cols["TextDocument:text"].to_pylist())
        elif ent.startswith("/__properties/"):
            props[ent.removeprefix("/__properties/")] = {k: _first(v.to_pylist()) for k, v in cols.items()
                                                        if not k.startswith("rerun.")}
        elif "Scalars:scalars" in cols and "sim_time" in cols:
            ns = cols["sim_time"].cast("int64").to_numpy()
            values = np.array(cols["Scalars:scalars"].to_pylist(), dtype=float)
            series.setdefault(ent, []).append((ns, values))
    text = docs.get(SCENARIO_ENTITY)
    if text is None:
        raise RecordingError(f"{path}: no {SCENARIO_ENTITY} document — not an mjatt recording")
    scenario = _parse(path, text, SCENARIO_ENTITY)
    if "vehicle" in scenario:  # a single run: its vehicle's entities sit under /<vehicle name>
        members = [(None, scenario)]
    elif isinstance(scenario.get("vehicles"), list):  # a scene: each vehicle's scenario at /<name>/scenario
        members = []
        for v in scenario["vehicles"]:
            name = v.get("name") if isinstance(v, dict) else None
            doc = docs.get(f"/{name}/scenario")
            if doc is None:
                raise RecordingError(f"{path}: scene vehicle {name!r} has no /{name}/scenario document "
                                     "(written by an older mjatt?)")
            members.append((name, _parse(path, doc, f"/{name}/scenario")))
    else:
        raise RecordingError(f"{path}: the {SCENARIO_ENTITY} document names no vehicle (key 'vehicle') and no "
                             "[[vehicles]] — not an mjatt recording")
    single = len(members) == 1 and members[0][0] is None
    tracks = []
    for name, sc in members:
        try:
            desc = vehicles.get(str(sc.get("vehicle")))
        except vehicles.UnknownVehicle as e:
            raise RecordingError(f"{path}: recorded {e}") from None
        name = name or desc.adapter_cls.name
        metrics = props.get("metrics" if single else f"metrics_{name}", {})
        times, signals = _signals(desc, name, series)
        _restore_unrecorded(desc, sc, signals, len(times))
        every = int(sc.get("recording", {}).get("every", 1))
        tracks.append(Track(name, desc.name, sc, times, signals, {k: float(v) for k, v in metrics.items()}, every))
    return Recording(path, text, scenario, sorted(entities), props.get("run", {}), tracks, documents=docs)


def _restore_unrecorded(desc, scenario: dict, signals: dict, n: int) -> None:
    """What a run does not record because it is known without it (see ``VehicleRun.unrecorded``): the
    disturbance of a run without disturbances (zeros), and the demand of a run without saturation (it
    equals the command)."""
    command = desc.adapter_cls.COMMAND
    if "disturbance" not in signals and not scenario.get("disturbances"):
        signals["disturbance"] = np.zeros((n, 3))
    cmd = signals.get(f"{command}_cmd")
    if f"{command}_demand" not in signals and cmd is not None and not scenario.get("saturation", False):
        signals[f"{command}_demand"] = cmd.copy()


def _signals(desc, name: str, series: dict) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    adapter = desc.adapter_cls
    by_entity = {entity_of(name, adapter.ENTITIES, sig): sig for sig in adapter.ENTITIES}
    prefix = f"/{name}/control/"
    signals: dict[str, np.ndarray] = {}
    times_ns = None
    for ent, parts in series.items():
        sig = by_entity.get(ent) or (ent[len(prefix):] if ent.startswith(prefix) else None)
        if sig is None:
            continue
        ns = np.concatenate([p[0] for p in parts])
        vals = np.concatenate([p[1] for p in parts])
        order = np.argsort(ns, kind="stable")
        ns, vals = ns[order], vals[order]
        scalar = adapter.DERIVED.get(sig) == 1  # derived scalars are 1-D in the run too
        signals[sig] = vals[:, 0] if scalar else vals
        times_ns = ns if times_ns is None or len(ns) < len(times_ns) else times_ns
    times = (times_ns / 1e9) if times_ns is not None else np.zeros(0)
    n = len(times)
    return times, {k: v[:n] for k, v in signals.items()}  # a crash can leave one entity a chunk ahead
