"""Rerun recordings of runs: columns sent in chunks (blueprint in `blueprint.py`, 3-D in `visuals.py`).

One run → one ``.rrd`` written through its own :class:`rerun.RecordingStream` (never the global one),
named after the scenario (the viewer's list of sources), timeline ``sim_time``.  Nothing is logged per physics step: the runner buffers samples in arrays and
calls :meth:`Recorder.write` once per chunk, which sends each signal as one column batch and flushes,
so a crash or Ctrl-C loses at most the chunk in progress and the file stays readable.

Layout (``V`` is the vehicle name, e.g. ``satellite``)::

    /scenario                      the resolved scenario, TOML (TextDocument, static)
    /model                         the MJCF the run compiled (TextDocument, static; see docs/recordings.md)
    /V/attitude/{quat,error_angle,q_e}   /V/rate/{omega,omega_error}
    /V/reference/{quat,omega}      /V/wheels/{speed,momentum}
    /V/control/{torque_demand,torque_cmd,torque_applied,<telemetry>}   /V/disturbance
    /world/V                       pose of the root body; child bodies nested below, geoms static
    /world/V_target, V_path, V_frame   target triad, flown path, velocity and label (mjatt.visuals.Overlays)
    /trajectory_km/V               the path in km from the start (a vehicle whose VIEW_3D is centred)
    properties: "environment" (what the run ran on: mjatt.provenance, written first), "metrics" and
                "run" (status, message, end time), "integrity" (digest, at close)

One writer per file: the recorder holds an exclusive ``flock`` on the output from before the file is
created until it is closed, and never follows a symlink at the output path (:class:`OutputError`).
A chunk is written and flushed inside :func:`mjatt.interrupts.deferred`, so SIGINT/SIGTERM never cut
it in two.  A write that fails (full disk, file size limit) raises :class:`RecordingWriteError`; the
file is then cut back to its intact prefix: the chunks written whole before the failure.

Integrity: at close the recorder stores ``integrity.digest``, the sha256 (:func:`samples_digest`) over
every column it sent with ``send_columns`` — the signals and the 3-D poses: per entity the int64 time
stamps, per component column its values as written — and the scenario documents it stored
(``integrity.covers``; the environment property counts as the document :data:`ENVIRONMENT_DOCUMENT`, its
:func:`environment_text`), keyed as listed in ``integrity.columns``.  :mod:`mjatt.inspect` recomputes it
from the file over exactly those columns and documents.  Static data (geometry, the blueprint) and
anything logged around the recorder's channels are not covered.

Quaternions are logged as scalar series in w-first order (w, x, y, z) and, for the 3-D pose, converted
to Rerun's xyzw at this boundary only.
"""

from __future__ import annotations

import errno
import fcntl
import hashlib
import json
import os
import resource
import threading
import tomllib
from pathlib import Path

import mujoco
import numpy as np
import rerun as rr

from mjatt import interrupts, provenance
from mjatt.blueprint import SCENARIO_ENTITY, blueprint, entity_of, series_lines
from mjatt.errors import OutputError, RecordingWriteError
from mjatt.rrd_frames import whole_frames
from mjatt.visuals import BodyVisuals, Overlays

__all__ = ["Recorder", "SCENARIO_ENTITY", "MODEL_ENTITY", "ENVIRONMENT_DOCUMENT", "entity_of", "environment_text",
           "leaf_values", "samples_digest", "series_names"]

#: where a run's MJCF text is stored (``mjatt inspect FILE --model``; ``mjatt run --from FILE``)
MODEL_ENTITY = "/model"

#: the environment property's entity, the name under which the integrity digest covers it
ENVIRONMENT_DOCUMENT = "/__properties/environment"


def environment_text(env: dict[str, str]) -> str:
    """The environment property as the digest covers it (what the writer sent; what the reader read back)."""
    return json.dumps(env, sort_keys=True, ensure_ascii=False)


def leaf_values(array) -> np.ndarray:
    """The values of an arrow column (lists of lists of numbers) as one flat, contiguous numpy array
    (a view where arrow allows it: hashed through the buffer protocol, not copied)."""
    while hasattr(array, "flatten") and hasattr(array.type, "value_type"):
        array = array.flatten()
    return np.ascontiguousarray(array.to_numpy(zero_copy_only=False))


def samples_digest(hashes: dict[str, str], documents: dict[str, str]) -> str:
    """sha256 over ``key → hex digest`` (``"<entity> sim_time"`` and ``"<entity> <column>"``) and the
    documents ``path → text``, in sorted order: the writer's and the reader's side of the check."""
    h = hashlib.sha256()
    for key in sorted(hashes):
        h.update(f"column {key} {hashes[key]}\n".encode())
    for path in sorted(documents):
        h.update(f"document {path} {hashlib.sha256(documents[path].encode()).hexdigest()}\n".encode())
    return h.hexdigest()


class _HashingStream:
    """The recording stream as the channels see it: ``send_columns`` also hashes what it sends (per
    chunk, not per sample); everything else goes to the stream unchanged."""

    def __init__(self, rec):
        self._rec = rec
        self.hashes: dict[str, object] = {}

    def __getattr__(self, name):
        return getattr(self._rec, name)

    def _update(self, key: str, data) -> None:
        h = self.hashes.get(key)
        if h is None:
            h = self.hashes[key] = hashlib.sha256()
        h.update(data)

    def send_columns(self, entity, indexes, columns):
        self._rec.send_columns(entity, indexes=indexes, columns=columns)
        times = indexes[0].times  # the rows this entity got (a decimated overlay gets fewer than the chunk)
        self._update(f"{entity} sim_time", np.ascontiguousarray(times).view(np.int64))
        for col in columns:
            self._update(f"{entity} {col.component_descriptor()}", leaf_values(col.as_arrow_array()))


def _lock(path: Path):
    """Open ``path`` (created if absent, never through a symlink, not truncated) and take an exclusive
    lock on it; the open file, which holds the lock until closed."""
    try:
        fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_NOFOLLOW | os.O_CLOEXEC, 0o644)
    except OSError as e:
        if e.errno == errno.ELOOP:
            raise OutputError(f"{path}: is a symlink; mjatt never writes through one (give the real path)") from None
        raise OutputError(f"{path}: cannot create the recording ({e.strerror})") from None
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        os.close(fd)
        raise OutputError(f"{path}: another run is writing this recording; wait for it or choose another --out") from None
    return fd


def _no_room(path: Path) -> str:
    """Why ``path`` cannot grow, in words, or "" (the file size limit or the disk's free space)."""
    try:
        size = path.stat().st_size
        soft = resource.getrlimit(resource.RLIMIT_FSIZE)[0]
        if soft != resource.RLIM_INFINITY and size >= soft - (1 << 20):
            return f"the file size limit ({soft} bytes) was reached"
        st = os.statvfs(path.parent)
        if st.f_bavail * st.f_frsize < (1 << 20):
            return "no space left on the device"
    except OSError:
        pass
    return ""


def _write_failure(path: Path, e: Exception) -> str:
    """Why writing ``path`` failed, in words (rerun's writer thread only says that it stopped)."""
    return _no_room(path) or f"the writer failed ({' '.join(str(e).split())})"


#: seconds between checks while a flush waits: rerun's file writer can die on a full disk without
#: waking a blocking flush (measured: 4 of 6 runs hung for good), so the wait is in slices, and between
#: them a file that cannot grow ends it
FLUSH_SLICE_S = 2.0


#: streams whose writer failed and whose disconnect did not return (kept referenced: collecting one waits too)
_ABANDONED: list = []


def _let_go(rec, seconds: float = 5.0) -> None:
    """Disconnect a stream whose file writer failed.  rerun can wait there for an acknowledgement that never
    comes, so the wait is bounded; a stream that does not let go is left to a daemon thread, and rerun's
    exit handler (which would wait on it as well) is unregistered."""
    t = threading.Thread(target=rec.disconnect, daemon=True, name="mjatt-let-go")
    t.start()
    t.join(seconds)
    if t.is_alive():
        _ABANDONED.append(rec)
        rr.unregister_shutdown()


def _flush(rec, path: Path) -> None:
    """``rec.flush()`` that returns when the data is on disk, or raises RuntimeError when it cannot get there."""
    while True:
        try:
            rec.flush(timeout_sec=FLUSH_SLICE_S)
            return
        except RuntimeError as e:
            if "timed out" not in str(e):
                raise
            if why := _no_room(path):
                raise RuntimeError(why) from None
            # not stuck, only slow (a busy disk): wait another slice


def series_names(entities: dict, signal: str, width: int) -> list[str]:
    if signal in entities:
        return entities[signal][1]
    return [f"{signal}[{i}]" for i in range(width)] if width > 1 else [signal]


class _Channel:
    """One vehicle's part of a recording: series names, its bodies and geoms, its columns."""

    def __init__(self, rec, model: mujoco.MjModel, adapter, widths: dict[str, int], reference_path=None,
                 duration: float = 1.0, label: bool = False):
        self.rec, self.model = rec, model
        self.vehicle = adapter.name
        self.prefix = getattr(adapter, "prefix", "")
        self.entities = adapter.ENTITIES
        self.widths = dict(widths)
        for sig, w in self.widths.items():
            self.rec.log(entity_of(self.vehicle, self.entities, sig),
                         series_lines(sig, series_names(self.entities, sig, w)), static=True)
        self.visuals = BodyVisuals(rec, model, self.vehicle, adapter.root_body, self.prefix)
        self.overlays = Overlays(rec, self.visuals, adapter, self.widths, duration, label)
        if reference_path is not None and len(reference_path) > 1:
            self.rec.log(f"/world/{self.vehicle}_reference", rr.LineStrips3D(
                [np.asarray(reference_path, float)], colors=[[255, 140, 0]], radii=[0.003]), static=True)

    # ---- columns --------------------------------------------------------------------------------
    def write(self, times_ns: np.ndarray, signals: dict[str, np.ndarray], qpos: np.ndarray) -> None:
        """Send this vehicle's rows at ``times_ns`` (integer ns): every signal and the body poses."""
        index = _index(times_ns)
        for sig, arr in signals.items():
            if sig not in self.widths:  # telemetry the controller did not declare up front
                self.widths[sig] = arr.shape[1] if arr.ndim == 2 else 1
                self.rec.log(entity_of(self.vehicle, self.entities, sig),
                             series_lines(sig, series_names(self.entities, sig, self.widths[sig])), static=True)
            col = arr if arr.ndim == 2 else arr[:, None]
            self.rec.send_columns(entity_of(self.vehicle, self.entities, sig), indexes=index,
                                  columns=rr.Scalars.columns(scalars=col))
        self.visuals.write(index, qpos)
        self.overlays.write(index, times_ns, signals, qpos)


def _index(times_ns):
    return [rr.TimeColumn("sim_time", duration=np.asarray(times_ns, dtype=np.int64).astype("timedelta64[ns]"))]


class Recorder:
    """Writes one run — one vehicle, or a scene of several — to ``path``.

    Args:
        path: the ``.rrd`` to create (parent folders are created).
        vehicles: per vehicle ``(adapter, widths, reference_path)``: the adapter gives the entity
            prefix (``name``), signal entities (``ENTITIES``), blueprint panels (``PANELS``,
            ``SIDE_PANELS``) and the free-jointed ``root_body`` whose pose is ``/world/<name>``;
            ``widths`` maps signal → components (for the series names); ``reference_path`` (N, 3) world
            positions of a trajectory reference (drawn once as a line) or None.
        scenario_toml: the resolved scenario (or scene), stored as a text document at ``/scenario``.
        model: the MjModel, whose bodies and geoms become the static 3-D visual.
        recording_id: a stable id (defaults to the file stem).
        vehicle_scenarios: a scene's per-vehicle resolved scenarios (name → TOML), stored at
            ``/<name>/scenario`` so that inspect can recompute each vehicle's metrics.
        model_xml: the MJCF text of the model the run compiled (:func:`mjatt.models.model_source`), stored
            at ``/model`` so that the file alone reproduces the run; None stores none.
    """

    def __init__(self, path, vehicles: list, scenario_toml: str, model: mujoco.MjModel,
                 recording_id: str | None = None, vehicle_scenarios: dict[str, str] | None = None,
                 model_xml: str | None = None):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._lock_fd = _lock(self.path)  # before rerun creates (truncates) the file: one writer per file
        self.broken: RecordingWriteError | None = None
        self.documents = {SCENARIO_ENTITY: scenario_toml, **{f"/{n}/scenario": t for n, t in
                                                              (vehicle_scenarios or {}).items()}}
        adapters = [v[0] for v in vehicles]
        logged = [{entity_of(a.name, a.ENTITIES, s): w for s, w in v[1].items()} for a, v in zip(adapters, vehicles)]
        try:  # the viewer lists the recording under the scenario's name
            head = tomllib.loads(scenario_toml)
        except tomllib.TOMLDecodeError:  # a document the caller made up (tests of damaged recordings)
            head = {}
        duration = float(head.get("duration", 1.0))
        self.rec = rr.RecordingStream(str(head.get("name", "mjatt")), recording_id=recording_id or self.path.stem)
        self.rec.save(str(self.path), default_blueprint=blueprint(adapters, logged, duration, scene=len(vehicles) > 1))
        env = provenance.environment()
        if env:  # first, so that a run cut short still says what it ran on
            self.rec.send_property("environment", rr.AnyValues(**env))
            self.documents[ENVIRONMENT_DOCUMENT] = environment_text(env)
        self.rec.log(SCENARIO_ENTITY, rr.TextDocument(scenario_toml, media_type="text/plain"), static=True)
        if model_xml is not None:
            self.rec.log(MODEL_ENTITY, rr.TextDocument(model_xml, media_type="text/plain"), static=True)
            self.documents[MODEL_ENTITY] = model_xml  # the digest covers the model the run compiled too
        for name, text in (vehicle_scenarios or {}).items():  # a scene: each vehicle's resolved scenario
            self.rec.log(f"/{name}/scenario", rr.TextDocument(text, media_type="text/plain"), static=True)
        self.hashing = _HashingStream(self.rec)  # the channels send through it: the integrity digest
        self.channels = [_Channel(self.hashing, model, a, w, ref, duration, label=len(vehicles) > 1)
                         for a, w, ref in vehicles]
        self.rec.flush()
        self.whole = self.path.stat().st_size

    def write(self, times_ns: np.ndarray, signals, qpos: np.ndarray) -> None:
        """Send rows at ``times_ns`` (integer ns) of every vehicle's signals (a dict, or one dict per
        vehicle) and the body poses as one chunk, then flush.  Integer ns go in as they are, so the
        file holds exactly the run's time stamps."""
        if len(times_ns) == 0:
            return
        if self.broken is not None:
            raise self.broken
        with interrupts.deferred():  # a signal waits until the chunk is on disk whole
            try:
                for channel, sig in zip(self.channels, [signals] if isinstance(signals, dict) else signals):
                    channel.write(times_ns, sig, qpos)
                # wait until the chunk is on disk: a process killed without warning loses at most the chunk in
                # progress (the wait is what makes small chunks costly: see the default of [recording] chunk)
                _flush(self.rec, self.path)
                self.whole = self.path.stat().st_size  # the file up to here holds whole chunks
            except RuntimeError as e:  # rerun's file writer stopped: the disk is full, or a size limit
                self.broken = RecordingWriteError(f"{self.path}: cannot write the recording: {_write_failure(self.path, e)}")
                raise self.broken from None

    def digest(self) -> str:
        """The integrity digest of everything written so far (see the module docstring)."""
        return samples_digest({k: h.hexdigest() for k, h in self.hashing.hashes.items()}, self.documents)

    def _release(self) -> None:
        if self._lock_fd is not None:
            os.close(self._lock_fd)  # releases the lock
            self._lock_fd = None

    def close(self, metrics, run_info: dict) -> None:
        """Store the metrics (a dict, or one per vehicle), the run's status and the integrity digest as
        properties, close, release the lock.  A recorder whose writes failed is only let go (the file
        keeps its intact prefix of whole frames; the error raised by the write is not raised again)."""
        broken_before = self.broken is not None
        with interrupts.deferred():  # the file is closed whole, whatever signal comes now
            try:
                if self.broken is None:
                    per_vehicle = [metrics] if isinstance(metrics, dict) else metrics
                    for channel, m in zip(self.channels, per_vehicle):
                        if m:
                            name = "metrics" if len(self.channels) == 1 else f"metrics_{channel.vehicle}"
                            self.rec.send_property(name, rr.AnyValues(**{k: float(v) for k, v in m.items()}))
                    self.rec.send_property("run", rr.AnyValues(**run_info))
                    self.rec.send_property("integrity", rr.AnyValues(
                        algorithm="sha256", digest=self.digest(), covers=sorted(self.documents),
                        columns=sorted(self.hashing.hashes)))
                    try:
                        _flush(self.rec, self.path)
                    except RuntimeError as e:
                        self.broken = RecordingWriteError(
                            f"{self.path}: cannot write the recording: {_write_failure(self.path, e)}")
                if self.broken is None:
                    self.rec.disconnect()
                else:
                    _let_go(self.rec)
                if self.broken is not None:  # cut back to the last chunk written whole (all its entities)
                    with open(self.path, "r+b") as fh:
                        fh.truncate(min(self.whole, whole_frames(self.path)[0]))
            finally:
                self._release()
        if self.broken is not None and not broken_before:
            raise self.broken
