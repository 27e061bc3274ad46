"""Rerun recordings of runs: columns sent in chunks, a blueprint that mirrors the thesis figures.

One run → one ``.rrd`` written through its own :class:`rerun.RecordingStream` (never the global one),
timeline ``sim_time``.  Nothing is logged per physics step: the runner buffers samples in arrays and
calls :meth:`Recorder.write` once per chunk, which sends each signal as one column batch and flushes,
so a crash or Ctrl-C loses at most the chunk in progress and the file stays readable.

Layout (``V`` is the vehicle name, e.g. ``satellite``)::

    /scenario                      the resolved scenario, TOML (TextDocument, static)
    /V/attitude/{quat,error_angle,q_e}   /V/rate/{omega,omega_error}
    /V/reference/{quat,omega}      /V/wheels/{speed,momentum}
    /V/control/{torque_demand,torque_cmd,torque_applied,<telemetry>}   /V/disturbance
    /world/V                       pose of the root body; child bodies nested below, geoms static
    properties: "metrics" and "run" (status, message, end time)

Quaternions are logged as scalar series in w-first order (w, x, y, z) and, for the 3-D pose, converted
to Rerun's xyzw at this boundary only.
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from mjatt.rotations import qmul, to_xyzw

__all__ = ["Recorder", "SCENARIO_ENTITY", "entity_of", "series_names"]

SCENARIO_ENTITY = "/scenario"

def series_names(entities: dict, signal: str, width: int) -> list[str]:
    if signal in entities:
        return entities[signal][1]
    return [f"{signal}[{i}]" for i in range(width)] if width > 1 else [signal]


def entity_of(vehicle: str, entities: dict, signal: str) -> str:
    """Entity path of a logged signal (the vehicle's ``ENTITIES`` table); controller telemetry and
    anything else unlisted goes under ``control/``."""
    sub = entities[signal][0] if signal in entities else f"control/{signal}"
    return f"/{vehicle}/{sub}"


def _blueprint(adapter, telemetry: list[str]) -> rrb.Blueprint:
    """The adapter's PANELS (time series, left) and SIDE_PANELS (right, under the 3-D view)."""
    v = f"/{adapter.name}"

    def views(panels):
        out = []
        for origin, title, contents in panels:
            if isinstance(contents, str) and contents.startswith("telemetry:"):
                if contents.split(":", 1)[1] not in telemetry:
                    continue
                contents = None
            kw = {"contents": [f"{v}/{c}" for c in contents]} if contents else {}
            out.append(rrb.TimeSeriesView(origin=f"{v}/{origin}", name=title, **kw))
        return out

    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(*views(adapter.PANELS)),
            rrb.Vertical(
                rrb.Spatial3DView(origin="/world", name="3-D"),
                *views(adapter.SIDE_PANELS),
                rrb.TextDocumentView(origin=SCENARIO_ENTITY, name="scenario"),
            ),
            column_shares=[2, 1],
        ),
        collapse_panels=True,
    )


class Recorder:
    """Writes one run to ``path``.

    Args:
        path: the ``.rrd`` to create (parent folders are created).
        adapter: the vehicle adapter: entity prefix (``name``), signal entities (``ENTITIES``),
            blueprint panels (``PANELS``, ``SIDE_PANELS``) and the free-jointed ``root_body`` whose
            pose is ``/world/<name>``.
        scenario_toml: the resolved scenario, stored as a text document.
        widths: signal name → number of components, for the static series names.
        model: the MjModel, whose bodies and geoms become the static 3-D visual.
        recording_id: a stable id (defaults to the file stem).
        reference_path: (N, 3) world positions of a trajectory reference, drawn once as a line
            (``/world/reference``) beside the vehicle.
    """

    def __init__(self, path, adapter, scenario_toml: str, widths: dict[str, int],
                 model: mujoco.MjModel, recording_id: str | None = None, reference_path=None):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.vehicle = vehicle = adapter.name
        self.entities = adapter.ENTITIES
        root_body = adapter.root_body
        self.widths = dict(widths)
        self.model = model
        telemetry = [s for s in widths if s not in self.entities]
        self.rec = rr.RecordingStream("mjatt", recording_id=recording_id or self.path.stem)
        self.rec.save(str(self.path), default_blueprint=_blueprint(adapter, telemetry))
        self.rec.log(SCENARIO_ENTITY, rr.TextDocument(scenario_toml, media_type="text/plain"), static=True)
        for sig, w in widths.items():
            self.rec.log(entity_of(vehicle, self.entities, sig),
                         rr.SeriesLines(names=series_names(self.entities, sig, w)), static=True)
        self._bodies = self._log_visual(root_body)
        if reference_path is not None and len(reference_path) > 1:
            self.rec.log("/world/reference", rr.LineStrips3D([np.asarray(reference_path, float)],
                                                             colors=[[255, 140, 0]], radii=[0.003]), static=True)
        self.rec.flush()

    # ---- 3-D: bodies as nested entities, geoms as static shapes ---------------------------------
    def _log_visual(self, root_body: str) -> list[tuple[int, str]]:
        m = self.model
        root = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, root_body)
        paths = {root: f"/world/{self.vehicle}"}
        order = [root]
        for b in range(root + 1, m.nbody):  # MuJoCo orders bodies parent-before-child
            p = int(m.body_parentid[b])
            if p in paths:
                paths[b] = f"{paths[p]}/{mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, b) or f'body{b}'}"
                order.append(b)
        for b in order:
            for g in range(m.body_geomadr[b], m.body_geomadr[b] + m.body_geomnum[b]):
                self._log_geom(paths[b], g)
        return [(b, paths[b]) for b in order]

    def _log_geom(self, body_path: str, g: int) -> None:
        m = self.model
        name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) or f"geom{g}"
        path = f"{body_path}/geom/{name}"
        color = (np.clip(m.geom_rgba[g], 0, 1) * 255).astype(np.uint8)
        size = m.geom_size[g]
        gtype = m.geom_type[g]
        self.rec.log(path, rr.Transform3D(translation=m.geom_pos[g], quaternion=rr.Quaternion(xyzw=to_xyzw(m.geom_quat[g]))),
                     static=True)
        if gtype == mujoco.mjtGeom.mjGEOM_BOX:
            shape = rr.Boxes3D(half_sizes=[size], colors=[color], fill_mode="solid")
        elif gtype == mujoco.mjtGeom.mjGEOM_CYLINDER:
            shape = rr.Cylinders3D(lengths=[2 * size[1]], radii=[size[0]], colors=[color], fill_mode="solid")
        elif gtype == mujoco.mjtGeom.mjGEOM_CAPSULE:
            shape = rr.Capsules3D(lengths=[2 * size[1]], radii=[size[0]], colors=[color])
        elif gtype in (mujoco.mjtGeom.mjGEOM_SPHERE, mujoco.mjtGeom.mjGEOM_ELLIPSOID):
            half = [size[0]] * 3 if gtype == mujoco.mjtGeom.mjGEOM_SPHERE else size
            shape = rr.Ellipsoids3D(half_sizes=[half], colors=[color], fill_mode="solid")
        else:  # meshes, planes: not drawn (the pose still is)
            return
        self.rec.log(path, shape, static=True)

    def _body_poses(self, qpos: np.ndarray) -> list[tuple[str, np.ndarray, np.ndarray]]:
        """Per body entity: translation and w-first quaternion relative to its parent entity, from
        qpos rows (free joint on the root, hinges below; other joints are drawn at their rest pose)."""
        m = self.model
        out = []
        n = len(qpos)
        for i, (b, path) in enumerate(self._bodies):
            pos = np.tile(m.body_pos[b], (n, 1))
            quat = np.tile(m.body_quat[b], (n, 1))
            for j in range(m.body_jntadr[b], m.body_jntadr[b] + m.body_jntnum[b]):
                adr = m.jnt_qposadr[j]
                if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE:
                    pos, quat = qpos[:, adr:adr + 3], qpos[:, adr + 3:adr + 7]
                elif m.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE:
                    ang = qpos[:, adr]
                    axis = m.jnt_axis[j]
                    rot = np.concatenate([np.cos(ang / 2)[:, None], np.sin(ang / 2)[:, None] * axis], axis=1)
                    quat = qmul(quat, rot)
            out.append((path, pos, quat))
        return out

    # ---- columns --------------------------------------------------------------------------------
    def write(self, times_ns: np.ndarray, signals: dict[str, np.ndarray], qpos: np.ndarray) -> None:
        """Send rows at ``times_ns`` (integer ns) of every signal and the body poses as one chunk, then
        flush.  Integer ns go in as they are, so the file holds exactly the run's time stamps."""
        if len(times_ns) == 0:
            return
        index = [rr.TimeColumn("sim_time", duration=np.asarray(times_ns, dtype=np.int64).astype("timedelta64[ns]"))]
        for sig, arr in signals.items():
            if sig not in self.widths:  # telemetry the controller did not declare up front
                self.widths[sig] = arr.shape[1] if arr.ndim == 2 else 1
                self.rec.log(entity_of(self.vehicle, self.entities, sig),
                             rr.SeriesLines(names=series_names(self.entities, sig, self.widths[sig])), static=True)
            col = arr if arr.ndim == 2 else arr[:, None]
            self.rec.send_columns(entity_of(self.vehicle, self.entities, sig), indexes=index,
                                  columns=rr.Scalars.columns(scalars=col))
        for path, pos, quat in self._body_poses(qpos):
            self.rec.send_columns(path, indexes=index,
                                  columns=rr.Transform3D.columns(translation=pos, quaternion=to_xyzw(quat)))
        self.rec.flush()

    def close(self, metrics: dict[str, float], run_info: dict) -> None:
        """Store the metrics and the run's status as properties, then close the file."""
        if metrics:
            self.rec.send_property("metrics", rr.AnyValues(**{k: float(v) for k, v in metrics.items()}))
        self.rec.send_property("run", rr.AnyValues(**run_info))
        self.rec.flush()
        self.rec.disconnect()

