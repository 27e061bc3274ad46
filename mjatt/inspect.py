"""Read a run's ``.rrd`` back: scenario, entities, duration, signals per vehicle, and the metrics
recomputed from the logged signals (they equal the run's own: same arrays, same vehicle metrics function
:func:`mjatt.vehicles.metrics_of`).

A single run stores its resolved scenario at ``/scenario`` and its vehicle's signals under
``/<vehicle>/...``; a scene stores the scene at ``/scenario`` and each vehicle's resolved scenario at
``/<name>/scenario`` with its signals under ``/<name>/...``.  Both read into one :class:`Recording`
with one :class:`Track` per vehicle.

Reads with :class:`rerun.chunk.RrdReader` and its chunk stream, which also works on a file whose
writer died before closing it (no footer) — every flushed chunk is there.  A damaged file (cut in the
middle of a frame by a full disk or a kill, or corrupted) is read as far as it is intact: the longest
prefix of whole frames that reads (:func:`whole_frames`), and :attr:`Recording.damage` says where the
readable part stops.

Integrity (:attr:`Recording.integrity`): ``"intact"`` when the digest the writer stored at close
(:func:`mjatt.recording.samples_digest`) equals the one recomputed from the file's scalar series and
scenario documents (and its environment property, where the run stored one); ``"modified"`` when it
does not; ``"not closed"`` when the writer stopped before closing (no digest); ``"damaged"`` when only a
prefix could be read; ``"no digest"`` for a recording of an older mjatt.

:attr:`Recording.environment` is what the run ran on (:mod:`mjatt.provenance`), stored when the run
started, so a file whose writer stopped early has it too; ``{}`` for a recording of an older mjatt.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
import tomllib
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from mjatt import vehicles
from mjatt.errors import RecordingError
from mjatt.rrd_frames import whole_frames
from mjatt.recording import ENVIRONMENT_DOCUMENT, SCENARIO_ENTITY, entity_of, environment_text, leaf_values, samples_digest

__all__ = ["Recording", "RecordingError", "Track", "read_recording", "whole_frames"]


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
        if len(self.times) < 2:
            return {}
        try:
            return vehicles.metrics_of(self.vehicle, self.times, self.signals, self.scenario)
        except KeyError as e:
            raise RecordingError(f"{self.name}: cannot recompute the metrics: the recording has no signal "
                                 f"{e.args[0]!r} (recorded: {', '.join(sorted(self.signals)) or 'none'})") from None
        except (TypeError, ValueError, IndexError, AttributeError) as e:
            raise RecordingError(f"{self.name}: cannot recompute the metrics from the stored scenario "
                                 f"({type(e).__name__}: {' '.join(str(e).split())[:200]})") from None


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
    #: "intact", "modified", "not closed", "damaged" or "no digest" (see the module docstring)
    integrity: str = "no digest"
    #: None, or where the readable part of a damaged file stops, in words
    damage: str | None = None
    #: every text document by entity path (``/scenario``, ``/model``, a scene's ``/<name>/scenario``)
    documents: dict[str, str] = field(default_factory=dict)
    #: what the run ran on (:func:`mjatt.provenance.environment` of the writing process); {} when not stored
    environment: dict[str, str] = field(default_factory=dict)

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


def _stream(path: Path) -> list:
    import rerun as rr

    with warnings.catch_warnings():  # a file whose writer died has no footer: fine for stream()
        warnings.simplefilter("ignore")
        return list(rr.chunk.RrdReader(str(path)).stream().to_chunks())


def _read_prefix(path: Path, length: int) -> list:
    """The chunks of the first ``length`` bytes of ``path`` (copied to a temporary file)."""
    with open(path, "rb") as src, tempfile.TemporaryDirectory() as tmp:
        cut = Path(tmp) / "prefix.rrd"
        cut.write_bytes(src.read(length))
        return _stream(cut)


_CHILD = """
import sys, tempfile, warnings
from pathlib import Path
import rerun as rr
path, length = sys.argv[1], int(sys.argv[2])
with open(path, "rb") as src, tempfile.TemporaryDirectory() as tmp:
    cut = Path(tmp) / "prefix.rrd"
    cut.write_bytes(src.read(length))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for _ in rr.chunk.RrdReader(str(cut)).stream().to_chunks():
            pass
"""


def _decodes(path: Path, length: int) -> bool:
    """Whether the first ``length`` bytes of ``path`` decode, tried in a child process: on some damage
    (a corrupted schema) rerun's decoder panics and aborts the whole process instead of raising."""
    import subprocess
    import sys

    try:
        p = subprocess.run([sys.executable, "-c", _CHILD, str(path), str(length)], capture_output=True, timeout=600,
                           env=dict(os.environ, RUST_BACKTRACE="0", RUST_LOG="off"))
    except subprocess.TimeoutExpired:
        return False
    return p.returncode == 0


def _read_chunks(path: Path, isolated: bool = False) -> tuple[list, str | None]:
    """The file's chunks and None; or, for a damaged file, those of its longest readable prefix of whole
    frames and where that prefix stops, in words.  ``isolated``: every trial decode runs in a child
    process first (see :func:`_decodes`), and only a prefix that decodes there is read here."""
    size = os.path.getsize(path)
    first_error = "it does not decode"
    if not isolated or _decodes(path, size):
        try:
            return _stream(path), None
        except Exception as e:  # rerun raises several types for a corrupt, cut or foreign file
            first_error = " ".join(str(e).split())[:200]
    length, ends, size, _ = whole_frames(path)
    lo, hi, best = 0, len(ends), None  # the most whole frames that still read (bisection on the count)
    while lo < hi:
        mid = (lo + hi + 1) // 2
        try:
            if isolated and not _decodes(path, ends[mid - 1]):
                raise RecordingError("does not decode")
            chunks = _read_prefix(path, ends[mid - 1])
            lo, best = mid, chunks
        except Exception:  # noqa: BLE001  (damage inside the first mid frames)
            hi = mid - 1
    if best is None:
        raise RecordingError(f"{path}: not a readable Rerun recording ({first_error})")
    stop = ends[lo - 1]
    return best, (f"damaged: the readable part stops at byte {stop} of {size} (after {lo} whole frames; "
                  f"{'a frame is cut short there' if stop == length and length < size else 'the next frame does not decode'})")


def _parse(path: Path, text: str, where: str) -> dict:
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise RecordingError(f"{path}: the {where} document is not valid TOML ({e})") from None


def read_recording(path: str | Path, isolated: bool = False) -> Recording:
    """Load every chunk of ``path``; signals are keyed by the names the runner uses.  ``isolated``: decode
    in a child process first, so that a file whose damage makes rerun's decoder abort (a Rust panic, which
    no Python code can catch) is read as far as it is intact instead (``mjatt inspect`` does this)."""
    path = Path(path)
    if not path.is_file():
        raise RecordingError(f"recording {str(path)!r} does not exist")
    docs: dict[str, str] = {}
    props: dict[str, dict] = {}
    series: dict[str, list[tuple[np.ndarray, np.ndarray]]] = {}
    entities: set[str] = set()
    hashes: dict[str, object] = {}  # what the writer hashed: every temporal column, in file order
    chunks, damage = _read_chunks(path, isolated)
    for ch in chunks:
        ent = str(ch.entity_path)
        entities.add(ent)
        batch = ch.to_record_batch()
        cols = {f.name: batch.column(i) for i, f in enumerate(batch.schema)}
        if "sim_time" in cols:
            _hash_columns(hashes, ent, cols)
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
        rec_table = sc.get("recording", {})
        every = rec_table.get("every", 1) if isinstance(rec_table, dict) else 1
        every = every if isinstance(every, int) and not isinstance(every, bool) and every >= 1 else 1
        try:
            stored = {k: float(v) for k, v in metrics.items()}
        except (TypeError, ValueError):
            stored = {}
        tracks.append(Track(name, desc.name, sc, times, signals, stored, every))
    env = {k: str(v) for k, v in props.get("environment", {}).items()}
    covered = {**docs, ENVIRONMENT_DOCUMENT: environment_text(env)} if "environment" in props else docs
    integrity = _integrity(hashes, covered, props, damage)
    return Recording(path, text, scenario, sorted(entities), props.get("run", {}), tracks, integrity, damage,
                     documents=docs, environment=env)


def _hash_columns(hashes: dict, ent: str, cols: dict) -> None:
    for name, col in cols.items():
        if name.startswith("rerun."):
            continue
        data = np.ascontiguousarray(col.cast("int64").to_numpy()) if name == "sim_time" else leaf_values(col)
        h = hashes.get(f"{ent} {name}")
        if h is None:
            h = hashes[f"{ent} {name}"] = hashlib.sha256()
        h.update(data)


def _integrity(hashes: dict, docs: dict, props: dict, damage: str | None) -> str:
    """Compare the digest stored at close with the file's columns and documents (see the module docstring)."""
    stored = props.get("integrity", {})
    if damage is not None:
        return "damaged"
    if not stored:
        return "not closed" if "run" not in props else "no digest"
    covers = stored.get("covers") or []
    covers = [covers] if isinstance(covers, str) else list(covers)
    columns = stored.get("columns")
    columns = [columns] if isinstance(columns, str) else list(columns or hashes)  # the writer's list
    if any(c not in docs for c in covers) or any(k not in hashes for k in columns):
        return "modified"
    digest = samples_digest({k: hashes[k].hexdigest() for k in columns}, {c: docs[c] for c in covers})
    return "intact" if digest == stored.get("digest") else "modified"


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
