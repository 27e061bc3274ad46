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
    properties: "metrics" and "run" (status, message, end time)

Quaternions are logged as scalar series in w-first order (w, x, y, z) and, for the 3-D pose, converted
to Rerun's xyzw at this boundary only.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

import mujoco
import numpy as np
import rerun as rr

from mjatt.blueprint import SCENARIO_ENTITY, blueprint, series_lines
from mjatt.visuals import BodyVisuals, Overlays

__all__ = ["Recorder", "SCENARIO_ENTITY", "MODEL_ENTITY", "entity_of", "series_names"]

#: where a run's MJCF text is stored (``mjatt inspect FILE --model``; ``mjatt run --from FILE``)
MODEL_ENTITY = "/model"


def series_names(entities: dict, signal: str, width: int) -> list[str]:
    if signal in entities:
        return entities[signal][1]
    return [f"{signal}[{i}]" for i in range(width)] if width > 1 else [signal]


def entity_of(vehicle: str, entities: dict, signal: str) -> str:
    """Entity path of a logged signal (the vehicle's ``ENTITIES`` table); controller telemetry and
    anything else unlisted goes under ``control/``."""
    sub = entities[signal][0] if signal in entities else f"control/{signal}"
    return f"/{vehicle}/{sub}"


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
        adapters = [v[0] for v in vehicles]
        logged = [{entity_of(a.name, a.ENTITIES, s): w for s, w in v[1].items()} for a, v in zip(adapters, vehicles)]
        head = tomllib.loads(scenario_toml)  # the viewer lists the recording under the scenario's name
        duration = float(head.get("duration", 1.0))
        self.rec = rr.RecordingStream(str(head.get("name", "mjatt")), recording_id=recording_id or self.path.stem)
        self.rec.save(str(self.path), default_blueprint=blueprint(adapters, logged, duration, scene=len(vehicles) > 1))
        self.rec.log(SCENARIO_ENTITY, rr.TextDocument(scenario_toml, media_type="text/plain"), static=True)
        if model_xml is not None:
            self.rec.log(MODEL_ENTITY, rr.TextDocument(model_xml, media_type="text/plain"), static=True)
        for name, text in (vehicle_scenarios or {}).items():  # a scene: each vehicle's resolved scenario
            self.rec.log(f"/{name}/scenario", rr.TextDocument(text, media_type="text/plain"), static=True)
        self.channels = [_Channel(self.rec, model, a, w, ref, duration, label=len(vehicles) > 1)
                         for a, w, ref in vehicles]
        self.rec.flush()

    def write(self, times_ns: np.ndarray, signals, qpos: np.ndarray) -> None:
        """Send rows at ``times_ns`` (integer ns) of every vehicle's signals (a dict, or one dict per
        vehicle) and the body poses as one chunk, then flush.  Integer ns go in as they are, so the
        file holds exactly the run's time stamps."""
        if len(times_ns) == 0:
            return
        for channel, sig in zip(self.channels, [signals] if isinstance(signals, dict) else signals):
            channel.write(times_ns, sig, qpos)
        # wait until the chunk is on disk: a process killed without warning loses at most the chunk in
        # progress (the wait is what makes small chunks costly: see the default of [recording] chunk)
        self.rec.flush()

    def close(self, metrics, run_info: dict) -> None:
        """Store the metrics (a dict, or one per vehicle) and the run's status as properties, close."""
        per_vehicle = [metrics] if isinstance(metrics, dict) else metrics
        for channel, m in zip(self.channels, per_vehicle):
            if m:
                name = "metrics" if len(self.channels) == 1 else f"metrics_{channel.vehicle}"
                self.rec.send_property(name, rr.AnyValues(**{k: float(v) for k, v in m.items()}))
        self.rec.send_property("run", rr.AnyValues(**run_info))
        self.rec.flush()
        self.rec.disconnect()
