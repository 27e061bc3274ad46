"""What a vehicle is to mjatt: a descriptor (:class:`Vehicle`), an adapter contract
(:class:`VehicleAdapter`) and a base class with the free-body helpers every adapter shares
(:class:`FreeBodyAdapter`).

A vehicle is one folder ``mjatt/vehicles/<name>/`` (or a plug-in folder anywhere, see
:mod:`mjatt.vehicles`) whose ``__init__`` declares ``VEHICLE = Vehicle(...)``.  The descriptor names its
parts as ``"module:attribute"`` strings, resolved on first use: importing a vehicle's folder (for
example for its typed state, which the laws read) never loads mujoco.

This module itself imports no mujoco at import time either; :class:`FreeBodyAdapter` needs it only
when an adapter is built.
"""

from __future__ import annotations

import contextlib
import importlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar, Protocol, runtime_checkable

import numpy as np

from mjatt.errors import ModelError

__all__ = ["Vehicle", "VehicleAdapter", "FreeBodyAdapter", "batch_columns", "resolve"]


def batch_columns(index) -> slice | np.ndarray:
    """Indices of a vehicle's columns in a batch's (N, width) state arrays: a slice where they are
    contiguous (``arrays[:, s]`` is then a view and a cheap copy), else the index array."""
    idx = np.asarray(index)
    if idx.ndim == 1 and idx.size and np.all(np.diff(idx) == 1):
        return slice(int(idx[0]), int(idx[-1]) + 1)
    if isinstance(index, slice):
        return index
    return idx


def resolve(ref: str | Any) -> Any:
    """``"package.module:attr"`` → that object (anything else is returned as it is)."""
    if not isinstance(ref, str):
        return ref
    module, _, attr = ref.partition(":")
    obj = importlib.import_module(module)
    for part in attr.split(".") if attr else ():
        obj = getattr(obj, part)
    return obj


@dataclass(frozen=True)
class Vehicle:
    """Everything mjatt knows about one vehicle; the CLI, scenarios, runner, recorder, inspect, sweeps,
    scenes, environments and tests read it from here.

    Args:
        name: the one name (scenario ``vehicle =``, CLI arguments, recordings' ``/<name>/...``).
        title: one line: what the vehicle is and which paper it comes from.
        adapter: ``"module:Class"`` of its :class:`VehicleAdapter`.
        model: the shipped model name (``models_xml/<model>.xml``) or, for a plug-in, an MJCF path.
        controller: the law a scenario gets when it names none.
        reference: the ``[reference] type`` a scenario gets when it names none.
        references: ``"module:attr"`` of ``{type: (class, {key: (kind, default)}, required keys)}``.
        metrics: ``"module:function"``, ``f(times, signals, scenario) -> {name: value}`` where
            ``scenario`` is the resolved scenario table (as stored in recordings).
        metric_docs: ``"module:attr"`` of ``{metric: (definition, unit)}``.
        metric_stream: ``"module:Class"`` of the same metrics accumulated as the run goes (a
            :class:`mjatt.metrics.MetricStream`: ``cls(scenario)``, ``update(times, signals)`` with consecutive
            chunks, ``result()``), giving ``metrics``' values to the last bit however the samples are
            chunked; a batch that keeps no signals then holds a window of samples per case, not the whole
            run.  None: such batches hold every case's whole run.
        plant: the ``[plant]`` schema ``{key: (kind, default, doc)}`` (kinds of :mod:`mjatt.scenario`),
            or ``"module:attr"`` of it; the adapter's ``apply_plant`` applies the validated table.
        limits: the vehicle's envelope keys of the scenario's ``[limits]`` (schema as ``plant``), which its
            adapter's optional ``envelope(limits, refs)`` turns into a per-period check ``(data, k) -> ''``
            or why the vehicle left it (the run then ends as diverged).
        parts: the scenario's ``[parts]`` schema, an explicit name map for models whose structure is
            ambiguous (handed to the adapter as ``parts=``), or a ref.
        moved_keys: accepted old spellings ``{"initial.key": "plant.key"}`` of scenario keys (or a ref).
        aliases: other accepted names (CLI and scenarios).
        laws: ``"module:attr"`` of extra laws ``{name: (class, description)}`` the vehicle brings
            (plug-ins; the shipped laws are in :mod:`mjatt.controllers`).
        sample_state: ``"module:function"`` → a typed state the vehicle's laws accept (protocol tests).
        law_model: ``"module:function"`` → the description a law of this vehicle is built for when no
            compiled model hands it one (its adapter's ``law_model``; studies, protocol tests).
        crosscheck: ``"module:function"`` → the analytic cross-check's result dict (``"passed"``).
        crosscheck_format: ``"module:function"`` → the cross-check's text report.
        env: ``"module:function"`` → ``(physics, task, time_limit, control_timestep)`` of its dm_env task.
        law_defaults: ``"module:function"``, ``f(model) -> {quantity: value}`` for a scenario's ``model``
            (name or path): what the compiled model says of the quantities a law takes from the model by
            default (the law's ``FROM_MODEL`` table, ``{param: quantity}``); explicit ``[controller]`` values win.
        folder: a plug-in's folder (its model file and ``scenarios/`` are found there).
    """

    name: str
    title: str
    adapter: str
    model: str
    controller: str
    reference: str
    references: str
    metrics: str
    metric_docs: str
    metric_stream: str | None = None
    plant: dict | str = field(default_factory=dict)
    moved_keys: dict | str = field(default_factory=dict)
    limits: dict | str = field(default_factory=dict)
    parts: dict | str = field(default_factory=dict)
    aliases: tuple[str, ...] = ()
    laws: str | None = None
    sample_state: str | None = None
    law_model: str | None = None
    crosscheck: str | None = None
    crosscheck_format: str | None = None
    env: str | None = None
    law_defaults: str | None = None
    folder: Path | None = None

    def get(self, part: str) -> Any:
        """The resolved object of field ``part`` (e.g. ``"adapter"``, ``"metrics"``), None if absent."""
        ref = getattr(self, part)
        return None if ref is None else resolve(ref)

    @property
    def adapter_cls(self) -> type:
        return self.get("adapter")

    def scenarios_dir(self) -> Path | None:
        """A plug-in's own scenario folder, if it has one."""
        if self.folder is not None and (self.folder / "scenarios").is_dir():
            return self.folder / "scenarios"
        return None


@runtime_checkable
class VehicleAdapter(Protocol):
    """Everything the runner, the recorder and inspect use of an adapter (and nothing else).

    Class-level tables:
        SIGNALS: signal → width, logged by :meth:`read` at every control sample.
        COMMAND, COMMAND_WIDTH: the law's output name and width (logged as ``<COMMAND>_demand`` and
            ``<COMMAND>_cmd``, before and after :meth:`limit`).
        DERIVED: signal → width, computed from the logged samples by :meth:`derived` (width 1: 1-D).
        INITIAL: the scenario's ``[initial]`` schema ``{key: (kind, default, doc)}``.
        ENTITIES: signal → (entity path below ``/<name>``, series names) in recordings.
        UNITS (optional): signal → unit of each component, for docs/recordings.md (:mod:`mjatt.entities`).
        PANELS, SIDE_PANELS: the default blueprint's time-series panels, ``(origin, title, contents)``
            below ``/<name>``: contents None (all below origin) or a list of paths, ``"telemetry:NAME"``
            (the law's telemetry, at ``control/NAME``), either with ``[i,j]`` for some components only;
            a panel appears only when the run logged some of it (see :mod:`mjatt.blueprint`).
        VIEW_3D (optional): the 3-D views, a dict: ``grid`` (ground grid, default True; False in
            space), ``eye`` ((position, look_target) of the camera [m]), ``path`` (draw the flown
            path), ``centred`` (a vehicle-centred attitude view beside a trajectory view in km, framed
            for ``km_per_s``), ``velocity`` (a velocity arrow at the vehicle; see
            :class:`mjatt.visuals.Overlays`).
    Instance attributes: ``model``, ``name``, ``prefix`` (name prefix inside a scene), ``root_body``
    (the free-jointed body whose pose is ``/world/<name>``), ``qvel_omega`` (the body rate's dofs).
    """

    SIGNALS: ClassVar[dict[str, int]]
    COMMAND: ClassVar[str]
    COMMAND_WIDTH: ClassVar[int]
    DERIVED: ClassVar[dict[str, int]]
    INITIAL: ClassVar[dict[str, tuple]]
    ENTITIES: ClassVar[dict[str, tuple[str, list[str]]]]
    PANELS: ClassVar[list]
    SIDE_PANELS: ClassVar[list]
    model: Any
    name: str
    prefix: str
    root_body: str
    qvel_omega: slice

    def set_saturation(self, enabled: bool) -> None: ...
    def apply_plant(self, plant: dict) -> None: ...
    def bind(self, data, buffers: dict) -> None: ...
    def inertia(self) -> np.ndarray: ...
    def set_initial(self, data, initial: dict) -> None: ...
    def read(self, data, t: float, buffers: dict, k: int) -> Any: ...
    def limit(self, u: np.ndarray) -> np.ndarray: ...
    def command(self, data, u) -> None: ...
    def set_disturbance(self, data, value) -> None: ...
    def derived(self, sig: dict, refs: dict, s: slice) -> dict[str, np.ndarray]: ...
    def session(self, model, data) -> contextlib.AbstractContextManager: ...


class FreeBodyAdapter:
    """Shared helpers of an adapter whose vehicle is one free-jointed body (``BODY``) with actuators.

    Resolves, once: the body, its free joint (on the body or, for a vehicle attached into a scene,
    on the attachment frame above it), and the slices ``qpos_pos``, ``qpos_quat``, ``qvel_vel``,
    ``qvel_omega`` of that joint.  Every missing or wrong element raises :class:`ModelError` naming the
    vehicle, the element and what is expected.
    """

    #: the vehicle's name (recordings, errors); subclasses set it
    name: ClassVar[str] = "vehicle"
    #: the name of the free-jointed vehicle body in the MJCF
    BODY: ClassVar[str] = ""
    #: subclasses set the rest of the :class:`VehicleAdapter` tables
    SIGNALS: ClassVar[dict[str, int]] = {}
    DERIVED: ClassVar[dict[str, int]] = {}
    INITIAL: ClassVar[dict[str, tuple]] = {}

    def __init__(self, model, prefix: str = "", name: str | None = None):
        """``prefix``: the name prefix of a vehicle attached into a scene (e.g. ``"sat3/"``);
        ``name``: the vehicle's name in recordings (default: the class's ``name``)."""
        import mujoco

        self.model = model
        self.prefix = prefix
        self.vehicle = type(self).name  # the kind of vehicle, for messages (``name`` may be a scene's)
        if name is not None:
            self.name = name
        self.body = self.element(mujoco.mjtObj.mjOBJ_BODY, self.BODY)
        free, root = self.free_joint_of(self.body)
        #: the body that carries the free joint (its pose is /world/<name> in recordings)
        self.root_body = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, root)
        self.free_joint = free
        q0, v0 = model.jnt_qposadr[free], model.jnt_dofadr[free]
        self.qpos_pos, self.qpos_quat = slice(q0, q0 + 3), slice(q0 + 3, q0 + 7)
        self.qvel_vel, self.qvel_omega = slice(v0, v0 + 3), slice(v0 + 3, v0 + 6)
        self._data = self._buffers = self._fast = None  # set by bind() for a run

    # ---- model lookups ------------------------------------------------------------------------
    def fail(self, what: str) -> ModelError:
        return ModelError(f"{self.vehicle} model: {what}")

    def element(self, kind, name: str) -> int:
        """Id of the element ``prefix + name`` of ``kind`` (an ``mjtObj``), or a ModelError naming it."""
        import mujoco

        i = mujoco.mj_name2id(self.model, kind, self.prefix + name)
        if i < 0:
            noun = kind.name.removeprefix("mjOBJ_").lower()
            raise self.fail(f"no {noun} named {self.prefix + name!r} (the {self.vehicle} needs it; see docs/models.md)"
                            + (self._other_vehicle() if kind == mujoco.mjtObj.mjOBJ_BODY else ""))
        return i

    def _other_vehicle(self) -> str:
        """A hint when the model is another registered vehicle's (it has that vehicle's body)."""
        import mujoco

        from mjatt import vehicles

        for v in vehicles.registry().values():
            body = getattr(v.adapter_cls, "BODY", "")
            if v.name != self.vehicle and body and mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY,
                                                                     self.prefix + body) >= 0:
                return (f"; this is a {v.name} model (it has body {self.prefix + body!r}): a {self.vehicle} "
                        f"scenario needs a {self.vehicle} model, e.g. model = {vehicles.get(self.vehicle).model!r}")
        return ""

    def actuators(self, names) -> np.ndarray:
        import mujoco

        return np.array([self.element(mujoco.mjtObj.mjOBJ_ACTUATOR, n) for n in names])

    def lag_states(self, actuators, names, hint: str) -> np.ndarray:
        """Activation addresses of ``actuators``; each must have a first-order lag (an activation)."""
        adr = np.array([self.model.actuator_actadr[a] for a in actuators])
        if np.any(adr < 0):
            missing = [n for n, a in zip(names, adr) if a < 0]
            raise self.fail(f"actuator(s) {', '.join(map(repr, missing))} need a first-order lag ({hint})")
        return adr

    def free_joint_of(self, body: int) -> tuple[int, int]:
        """(joint id, body id) of the free joint that moves ``body``: on the body itself or, for a vehicle
        attached into a scene (dm_control.mjcf adds the free joint to the attachment frame), on the nearest
        ancestor, whose frame must then coincide with the body's."""
        import mujoco

        m = self.model
        label = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, body)
        b = body
        while b > 0:
            for j in range(m.body_jntadr[b], m.body_jntadr[b] + m.body_jntnum[b]):
                if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE:
                    if b != body and not (np.allclose(m.body_pos[body], 0) and np.allclose(m.body_quat[body], [1, 0, 0, 0])):
                        raise self.fail(f"body {label!r} must coincide with the frame of its free joint")
                    return j, b
                raise self.fail(f"body {label!r} needs a free joint (found another joint type)")
            b = m.body_parentid[b]
        raise self.fail(f"body {label!r} needs a free joint")

    # ---- the hot path ---------------------------------------------------------------------------
    def bind(self, data, buffers: dict) -> None:
        """Called once per run before the first sample: ``data`` is the MjData the run steps and
        ``buffers`` the run's sample buffers (signal → (rows, width) array).  Adapters resolve views
        into both here so that :meth:`read` and :meth:`command` touch no dicts and build no index
        arrays per control period (MuJoCo's arrays keep their addresses for the life of the MjData)."""
        self._data, self._buffers = data, buffers

    @staticmethod
    def view(array: np.ndarray, index) -> np.ndarray | None:
        """``array[index]`` as a view that follows ``array`` when the indices are contiguous, else None."""
        idx = np.asarray(index)
        if idx.ndim == 1 and idx.size and np.all(np.diff(idx) == 1):
            return array[int(idx[0]):int(idx[-1]) + 1]
        return None

    # ---- capabilities every adapter has (override where the vehicle differs) -------------------
    def inertia(self) -> np.ndarray:
        """The vehicle body's inertia tensor about its centre of mass, body frame, 3×3 [kg m²] (what
        state-dependent disturbances such as the gravity gradient use)."""
        import mujoco

        R = np.empty(9)
        mujoco.mju_quat2Mat(R, self.model.body_iquat[self.body])
        R = R.reshape(3, 3)
        return R @ np.diag(self.model.body_inertia[self.body]) @ R.T

    def apply_plant(self, plant: dict) -> None:
        """The scenario's validated ``[plant]`` table (the vehicle's descriptor declares its keys)."""

    def session(self, model, data) -> contextlib.AbstractContextManager:
        """A context held around the run's stepping (e.g. a per-run MuJoCo callback); none by default."""
        return contextlib.nullcontext()

    def derived(self, sig: dict, refs: dict, s: slice) -> dict[str, np.ndarray]:
        return {}

