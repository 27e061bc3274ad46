"""Read a run's ``.rrd`` back: scenario, entities, duration, signals, and the metrics recomputed from the
logged signals (they equal the run's own: same arrays, same :func:`mjatt.metrics.compute_all`).

Reads with :class:`rerun.chunk.RrdReader` and its chunk stream, which also works on a file whose
writer died before closing it (no footer) — every flushed chunk is there.
"""

from __future__ import annotations

import tomllib
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from mjatt.recording import SCENARIO_ENTITY

__all__ = ["Recording", "RecordingError", "read_recording"]


class RecordingError(ValueError):
    """The file is missing or is not an mjatt recording; the message says which."""


@dataclass
class Recording:
    path: Path
    scenario_toml: str
    scenario: dict
    vehicle: str
    entities: list[str]
    times: np.ndarray
    signals: dict[str, np.ndarray]
    stored_metrics: dict[str, float] = field(default_factory=dict)
    run_info: dict = field(default_factory=dict)

    @property
    def duration(self) -> float:
        return float(self.times[-1] - self.times[0]) if len(self.times) else 0.0

    def recompute_metrics(self) -> dict[str, float]:
        """Metrics from the logged signals, with the scenario's own [metrics] configuration — the
        vehicle adapter's ``metrics``, the function the run itself used."""
        from mjatt.vehicles import ADAPTERS

        if len(self.times) < 2:
            return {}
        return ADAPTERS[self.vehicle].metrics(self.times, self.signals, self.scenario["metrics"])


def _first(value):
    while isinstance(value, list) and len(value) == 1:
        value = value[0]
    return value


def read_recording(path: str | Path) -> Recording:
    """Load every chunk of ``path``; signals are keyed by the names the runner uses."""
    import rerun as rr

    path = Path(path)
    if not path.is_file():
        raise RecordingError(f"recording {str(path)!r} does not exist")
    try:
        with warnings.catch_warnings():  # a file whose writer died has no footer: fine for stream()
            warnings.simplefilter("ignore")
            chunks = list(rr.chunk.RrdReader(str(path)).stream().to_chunks())
    except Exception as e:  # rerun raises several types for a corrupt or foreign file
        raise RecordingError(f"{path}: not a readable Rerun recording ({' '.join(str(e).split())[:200]})") from None

    text, stored, info = None, {}, {}
    series: dict[str, list[tuple[np.ndarray, np.ndarray]]] = {}
    entities: set[str] = set()
    for ch in chunks:
        ent = str(ch.entity_path)
        entities.add(ent)
        batch = ch.to_record_batch()
        cols = {f.name: batch.column(i) for i, f in enumerate(batch.schema)}
        if ent == SCENARIO_ENTITY and "TextDocument:text" in cols:
            text = _first(cols["TextDocument:text"].to_pylist())
        elif ent == "/__properties/metrics":
            stored = {k: float(_first(v.to_pylist())) for k, v in cols.items() if not k.startswith("rerun.")}
        elif ent == "/__properties/run":
            info = {k: _first(v.to_pylist()) for k, v in cols.items() if not k.startswith("rerun.")}
        elif "Scalars:scalars" in cols and "sim_time" in cols:
            ns = cols["sim_time"].cast("int64").to_numpy()
            values = np.array(cols["Scalars:scalars"].to_pylist(), dtype=float)
            series.setdefault(ent, []).append((ns, values))
    if text is None:
        raise RecordingError(f"{path}: no {SCENARIO_ENTITY} document — not an mjatt recording")
    scenario = tomllib.loads(text)
    vehicle = scenario["vehicle"]
    from mjatt.vehicles import ADAPTERS

    if vehicle not in ADAPTERS:
        raise RecordingError(f"{path}: recorded vehicle {vehicle!r} is unknown to this mjatt")
    by_entity = {f"/{vehicle}/{sub}": name for name, (sub, _names) in ADAPTERS[vehicle].ENTITIES.items()}
    prefix = f"/{vehicle}/control/"

    signals: dict[str, np.ndarray] = {}
    times_ns = None
    for ent, parts in series.items():
        name = by_entity.get(ent) or (ent[len(prefix):] if ent.startswith(prefix) else None)
        if name is None:
            continue
        ns = np.concatenate([p[0] for p in parts])
        vals = np.concatenate([p[1] for p in parts])
        order = np.argsort(ns, kind="stable")
        ns, vals = ns[order], vals[order]
        scalar = ADAPTERS[vehicle].DERIVED.get(name) == 1  # derived scalars are 1-D in the run too
        signals[name] = vals[:, 0] if scalar else vals
        times_ns = ns if times_ns is None or len(ns) < len(times_ns) else times_ns
    times = (times_ns / 1e9) if times_ns is not None else np.zeros(0)
    n = len(times)
    signals = {k: v[:n] for k, v in signals.items()}  # a crash can leave one entity a chunk ahead
    return Recording(path, text, scenario, vehicle, sorted(entities), times, signals, stored, info)
