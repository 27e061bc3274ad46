"""The batched engine: N cases of one model structure step together in one :class:`mujoco.batch.Batch`.

Each case is what :func:`mjatt.runner.simulate` would run alone: its own scenario, plant (the model
with the scenario's ``[plant]`` changes), law, reference, disturbances, initial state and sample buffers
(:class:`mjatt.runner.VehicleRun`).  The batch holds the cases' models as compactly as is exact
(:attr:`Stepper.models`): one model when their plants are equal, else per-simulation values of the
fields that differ (:func:`differing_fields`, e.g. a dispersed inertia), else each case's own copy
(:meth:`mujoco.batch.Batch.set_models`), which costs ~25-40 % of the physics' speed because every
simulation's model then sits in its own cache lines.  One control period of the batch is::

    every running case:  adapter.read → law → limit → command, disturbance     (as a single run)
    batch.step(running, nstep = control_period / timestep)                       in C, on nthread threads
    every running case:  divergence check (body rate, envelope, MuJoCo's reset or warnings)

A case that diverges stops there and keeps its reason; a case whose law raises ends as ``"error"``;
the others go on.  Each case's status, message and metrics are exactly those of the single run:
MuJoCo's batch is bit-identical to a loop over one MjData per simulation, and every case's Python
(adapter, law, metrics) is the same code on the same numbers.  ``tests/test_batch.py`` checks it for
every vehicle in the registry.

**One law evaluation for all cases (the lane, :class:`_Lane`).**  Where the vehicle reads and commands
every case at once (its adapter's ``batch_io``: the satellite triad, the multirotor on its fast path, the
winged cone) and the law is written over a case axis (``CASE_AXIS``: the thesis PD and PD-SMC with either
reaching law, paper 002's three Euler-angle laws and paper 003's two H∞ laws, the Crazyflie's PD, SMC and
LQR, the winged cone's four laws; the compiled ones run every case in one call), a period is instead::

    batch_io.read (all cases) → law.compute once on (N, ...) states → limit → batch_io.command
    batch.step(running, nstep)
    body rate, MuJoCo's reset or warnings and the vehicle's envelope checked for all cases at once

The envelope's batched comparisons are the single run's; each case they flag is confirmed, and given
its reason, by its own check.  A vehicle whose read itself stops a run (the winged cone's flight envelope)
flags the cases in its batch IO's ``left``: they stop at that sample, with no command logged, as alone.
A law over the case axis may name the cases it failed for (``failed``) and skip the stopped ones
(``running``, kept up to date by the lane): those end as "error", the others go on.  Laws with memory
keep it per case; every other law runs case by case.

**Streaming metrics (``keep_signals=False``, a sweep's batches).**  Each case's output buffers then hold
:data:`WINDOW` samples; when a window is full, every case folds it into its vehicle's metric accumulators
(the descriptor's ``metric_stream``, :class:`mjatt.metrics.MetricStream`, whose values do not depend on
the chunking to the last bit) and the rows are reused.  The cases share their sample times, reference
tables and the zero disturbance where they are equal, so a batch's memory is about
:data:`CASE_BYTES` per case whatever the run's length (:func:`cases_per_batch`).

How the adapters see a simulation of the batch: :class:`SimulationView` has the MjData fields they
use (``qpos``, ``qvel``, ``act``, ``ctrl``, ``qfrc_applied``, ``xfrc_applied``) as live rows of the
batch's ``(nsim, ...)`` state arrays, so an adapter's ``read`` and ``command`` work on it unchanged.
The initial state is set in a real MjData (some adapters run ``mj_forward`` there) and copied into the
batch's state row.  A vehicle whose physics needs Python callbacks cannot step in a batch (MuJoCo's
batch takes C callbacks only): :func:`batch_blocker` says why, and the caller runs such cases alone.

The seam for another engine (e.g. MuJoCo Warp on a GPU) is :class:`Stepper`: the loop only calls its
``views``/``step``/``time``/``warnings``.
"""

from __future__ import annotations

import contextlib
import time
from dataclasses import dataclass

import mujoco
import numpy as np
from threadpoolctl import threadpool_limits

from mjatt import interrupts, lane_checks
from mjatt.errors import SimulationDiverged
from mjatt.models import load_model
from mjatt.progress import Progress, slow_start, watch_start
from mjatt.runner import (_BAD, MAX_COMMAND, RunResult, VehicleRun, command_text, control_steps, notes_of,
                          packed_telemetry, prepare_plant, warning_text)
from mjatt.scenario import Scenario
from mjatt.vehicles.base import FreeBodyAdapter

__all__ = ["BatchError", "SimulationView", "Stepper", "WINDOW", "batch_blocker", "batch_key", "cases_per_batch",
           "simulate_batch", "streaming_window"]

#: the MjData fields an adapter may touch on a simulation of a batch (state rows of the batch)
VIEW_FIELDS = ("qpos", "qvel", "act", "ctrl", "qfrc_applied", "xfrc_applied")
_INTEGRATION = mujoco.mjtState.mjSTATE_INTEGRATION


class BatchError(ValueError):
    """The cases cannot share one batch (another model structure, sample times or vehicle)."""


class SimulationView:
    """Simulation ``i`` of a batch as the adapters see an MjData: the fields of :data:`VIEW_FIELDS` are
    live views of its state rows (a write is the simulation's state at its next step).  Any other field
    is an AttributeError that names what the view has, so an adapter needing more fails loudly."""

    __slots__ = (*VIEW_FIELDS, "_time", "_i")

    def __init__(self, arrays: dict[str, np.ndarray], i: int):
        for name in VIEW_FIELDS:
            object.__setattr__(self, name, arrays[name][i])
        self._time, self._i = arrays["time"], i

    @property
    def time(self) -> float:
        return float(self._time[self._i])

    def __getattr__(self, name: str):
        raise AttributeError(f"a simulation of a batch has no field {name!r} here (it has: time, "
                             f"{', '.join(VIEW_FIELDS)})")


class Stepper:
    """The physics of a batch: :class:`mujoco.batch.Batch` over the cases' models, held as :attr:`models` says."""

    def __init__(self, models: list[mujoco.MjModel], nthread: int, distinct: bool = False):
        """``models``: case i's model (its ``[plant]`` changes applied); ``distinct``: every simulation must
        run on its own model object (a physics callback that finds its case by the model's address)."""
        from mujoco import batch

        self.batch = batch.Batch(models[0], len(models), nthread)
        #: how the cases' models are held: "one" model for all, per-simulation values of the "fields" that
        #: differ, or each case's "own" copy (the most memory, and 25-40 % slower physics: every
        #: simulation's model in its own cache lines; benchmarks/bench_batch_models.py)
        self.models = "one"
        if distinct:
            self.batch.set_models(models)
            self.models = "own"
        elif any(m is not models[0] for m in models):
            fields = differing_fields(models)
            if fields is None:
                self.batch.set_models(models)
                self.models = "own"
            elif fields:
                for name, values in fields.items():
                    self.batch.expand(name)[:] = values
                self.models = "fields"
        self.arrays = {name: self.batch.bind(name) for name in (*VIEW_FIELDS, "time")}
        self._bad = slice(_BAD[0], _BAD[-1] + 1)

    def set_state(self, i: int, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Case ``i`` starts from ``data``'s whole integration state."""
        state = np.empty(mujoco.mj_stateSize(model, _INTEGRATION))
        mujoco.mj_getState(model, data, state, _INTEGRATION)
        self.batch.state[i] = state

    def view(self, i: int) -> SimulationView:
        return SimulationView(self.arrays, i)

    def step(self, ids: np.ndarray, nstep: int) -> dict[int, str]:
        """Advance the simulations ``ids`` by ``nstep`` steps; {sim: MuJoCo's error} for any that raised."""
        from mujoco.batch import SimulationError

        try:
            self.batch.step(ids=ids, nstep=nstep)
        except SimulationError as e:
            return {int(i): self.batch.error(int(i)) for i in e.ids}
        return {}

    def time(self) -> np.ndarray:
        return self.arrays["time"]

    def bad_warnings(self, i: int) -> bool:
        """Whether MuJoCo flagged simulation ``i``'s state or controls as bad (it then resets or drops them)."""
        return bool(self.batch.warning[i, self._bad, 1].any())

    def gone(self, w0: int, max_rate: np.ndarray, t_min: float, alive: np.ndarray, out: np.ndarray) -> bool:
        """out[i] for the ``alive`` simulations: a body rate qvel[i, w0:w0+3] beyond ±max_rate[i] or not
        finite, a clock short of ``t_min`` (MuJoCo reset the data) or MuJoCo's warning that the state or
        controls were bad; whether any (one compiled call, :func:`mjatt.lane_checks.gone_after_step`)."""
        return lane_checks.gone_after_step(self.arrays["qvel"], w0, max_rate, self.arrays["time"], t_min,
                                           self.batch.warning, self._bad.start, self._bad.stop, alive, out)

    def warning_text(self, i: int) -> str:
        return warning_text(self.batch.warning[i, :, 1])


def differing_fields(models: list[mujoco.MjModel]) -> dict[str, np.ndarray] | None:
    """The model fields in which ``models`` differ from the first, {name: (N, ...) values}, when every
    difference is in a field a batch can hold per simulation (``mujoco.batch.MODEL_FIELDS``); None when
    some other part differs (a mesh, the statistics mj_setConst derives), so only own copies are exact.

    Fields are compared bit for bit: a -0.0 where the first model has 0.0 is a difference (the simulation
    then gets its own value), and a NaN equals the same NaN."""
    from mujoco import batch

    base = models[0]
    whole = _model_bytes(base)
    others = [m for m in models[1:] if m is not base and _model_bytes(m) != whole]
    if not others:  # every model saves to the same bytes (mj_saveModel: every field and statistic)
        return {}
    for other in _UNEXPANDABLE:
        ref = _field(base, other).tobytes()
        if any(_field(m, other).tobytes() != ref for m in others):
            return None
    out = {}
    for name in batch.MODEL_FIELDS:
        ref = _field(base, name).tobytes()
        if any(_field(m, name).tobytes() != ref for m in others):
            out[name] = np.stack([_field(m, name) for m in models])
    return out


def _model_bytes(m: mujoco.MjModel) -> bytes:
    """The model as MuJoCo saves it (an .mjb image)."""
    buf = np.empty(mujoco.mj_sizeModel(m), np.uint8)
    mujoco.mj_saveModel(m, None, buf)
    return buf.tobytes()


def _field(m: mujoco.MjModel, name: str) -> np.ndarray:
    obj, _, attr = name.rpartition(".")
    return np.ascontiguousarray(getattr(getattr(m, obj) if obj else m, attr))


def _unexpandable() -> tuple[str, ...]:
    """MjModel's array fields a batch shares among its simulations, and its statistics (mj_setConst)."""
    from mujoco import batch

    m = mujoco.MjModel.from_xml_string("<mujoco/>")
    arrays = [n for n in dir(m) if not n.startswith("_") and isinstance(getattr(m, n, None), np.ndarray)]
    return (*(n for n in arrays if n not in batch.MODEL_FIELDS),
            *(f"stat.{n}" for n in ("meaninertia", "meanmass", "meansize", "extent", "center")))


_UNEXPANDABLE = _unexpandable()


def batch_key(scenario: Scenario) -> tuple:
    """What cases must share to step in one batch: vehicle, model file, sample count and rate.  (The
    models' layouts are compared again once compiled: a ``[plant]`` change never alters it.)"""
    return (scenario.vehicle, str(scenario.model), scenario.n_samples, scenario.control_rate,
            tuple(sorted(scenario.parts.items())) if scenario.parts else ())


def batch_blocker(adapter) -> str:
    """'' when the adapter's vehicle can step in a batch, else why not.  A vehicle whose runs install a
    physics callback (its ``session``) steps in a batch only through its ``batch_session(adapters)`` (a C
    callback that finds each simulation's own parameters) and when its ``batchable`` says so."""
    if type(adapter).session is _NO_SESSION:
        return ""
    if not hasattr(type(adapter), "batch_session"):
        return (f"the {adapter.vehicle} installs a Python physics callback for its runs, which MuJoCo's batch "
                "cannot call")
    if not getattr(adapter, "batchable", True):
        return (f"this {adapter.vehicle} case's physics callback is Python (e.g. plant.aero = 'python'), which "
                "MuJoCo's batch cannot call")
    return ""


def _physics_session(adapters) -> contextlib.AbstractContextManager:
    """The cases' physics callbacks for the batch's stepping (their vehicle's ``batch_session``), if any."""
    cls = type(adapters[0])
    if cls.session is _NO_SESSION:
        return contextlib.nullcontext()
    return cls.batch_session(adapters)


_NO_SESSION = FreeBodyAdapter.session  # the base class's: nothing installed for a run


@dataclass
class _Case:
    index: int
    run: VehicleRun
    model: mujoco.MjModel
    view: SimulationView | None = None
    status: str = "completed"
    message: str = ""
    done: int | None = None  # samples it ran, once it ended (None: still running; 0: its law failed at once)
    error: BaseException | None = None  # what ended an "error" case (a single run raises it)


def _layout(m: mujoco.MjModel) -> tuple:
    return (m.nq, m.nv, m.nu, m.na, m.nbody, m.njnt, m.ngeom, m.nsite, m.nsensordata, m.nuserdata,
            mujoco.mj_stateSize(m, _INTEGRATION))


def simulate_batch(scenarios: list[Scenario], nthread: int = 1, progress: bool | None = None,
                   label: str | None = None, keep_signals: bool = True) -> list[RunResult]:
    """Run ``scenarios`` together in one batch; returns each case's :class:`mjatt.runner.RunResult`,
    in order, equal to what :func:`mjatt.runner.simulate` returns for it alone (without a recording).

    Args:
        scenarios: validated scenarios sharing :func:`batch_key` (else :class:`BatchError`).
        nthread: MuJoCo batch threads stepping the physics.
        progress: a progress bar over simulated time (None: only when stderr is a terminal).
        keep_signals: False: the results hold status, message, metrics and the last sample time only, and
            each case's sample buffers are let go as soon as its metrics are computed (a sweep's memory).

    A case whose law raises ends with status ``"error"`` and the exception in its message (a single run
    re-raises it); a case that diverges ends as ``"diverged"`` with the same message as alone.
    """
    if not scenarios:
        return []
    keys = {batch_key(s) for s in scenarios}
    if len(keys) > 1:
        raise BatchError(f"the cases differ in vehicle, model, sample count or rate: {sorted(map(str, keys))[:2]}")
    with slow_start():  # where numba compiles a vehicle's kernels on their first use (then says so)
        cases, stepper, lane, steps, window = _set_up(scenarios, nthread, keep_signals)
    loop = lane.loop if lane is not None else _loop
    with _physics_session([c.run.adapter for c in cases]):
        wall = loop(cases, stepper, steps, scenarios[0], progress, label)
    results = []
    for c in cases:
        run = c.run
        if window is None:  # each case's signals made contiguous: its metrics then do a single run's arithmetic
            run.sig = {k: np.ascontiguousarray(v) for k, v in run.sig.items()}
            run.dist = np.ascontiguousarray(run.dist)
            run.telemetry = {k: np.ascontiguousarray(v) for k, v in run.telemetry.items()}
        r = run.result(c.done, c.status, c.message, wall / len(cases))
        if not keep_signals:  # a sweep keeps the metrics: each case's samples go as soon as they are measured
            r.signals, r.times = {}, r.times[-1:].copy()
            c.run = None
        r.extra["notes"] = notes_of(run.adapter, run.ctrl)
        r.extra["engine"] = "batch, one law evaluation per period" if lane is not None else "batch, law per case"
        if c.error is not None:
            r.extra["error"] = c.error
        results.append(r)
    return results


def _set_up(scenarios: list[Scenario], nthread: int, keep_signals: bool):
    """The batch of ``scenarios``: (cases, stepper, lane or None, physics steps per period, output window)."""
    base_models: dict[str, mujoco.MjModel] = {}
    plants = []
    for sc in scenarios:
        base = base_models.get(str(sc.model))
        if base is None:
            base = base_models[str(sc.model)] = load_model(sc.model)
        m, adapter = prepare_plant(sc, base)
        why = batch_blocker(adapter)
        if why:
            raise BatchError(why)
        plants.append((sc, m, adapter))
    if len({_layout(m) for _, m, _ in plants}) > 1:
        raise BatchError("the cases' models differ in structure (sizes of the state or of the model)")
    steps = {control_steps(sc, m) for sc, m, _ in plants}
    if len(steps) > 1:
        raise BatchError("the cases' models have different timesteps")
    steps = steps.pop()
    # a vehicle's physics callback (its session: the winged cone's aerodynamics) finds each case by its
    # model's address, so those cases keep one model object each
    distinct = type(plants[0][2]).session is not _NO_SESSION
    stepper = Stepper([m for _, m, _ in plants], nthread, distinct)
    window = streaming_window(scenarios[0]) if not keep_signals else None
    inputs: list = []  # sample times and reference tables, one per distinct reference
    cases: list[_Case] = []
    for i, (sc, m, adapter) in enumerate(plants):
        d = mujoco.MjData(m)  # the initial state is set here (some adapters run mj_forward), then copied over
        run = VehicleRun(sc, adapter, sc.make_controller(getattr(adapter, "law_model", None)), d, window, inputs)
        stepper.set_state(i, m, d)
        c = _Case(i, run, m, view=stepper.view(i))
        _bind(c)  # nothing refers to d any more: one MjData at a time while a batch is set up
        cases.append(c)
    shared = _share_buffers(cases)
    for c in cases:
        _bind(c)  # the adapter's views of its buffers follow them into the shared arrays
    return cases, stepper, _Lane.of(cases, stepper, shared), steps, window


def _bind(c: _Case) -> None:
    """Case ``c``'s adapter and divergence check read and command its rows of the batch."""
    a = c.run.adapter
    a.bind(c.view, c.run.sig)
    c.run.omega = c.view.qvel[a.qvel_omega]


def _share_buffers(cases: list[_Case]) -> dict[str, np.ndarray]:
    """The cases' sample buffers (logged signals, demand, command, tabulated disturbance) as one (rows, N,
    width) array each; each case's buffers become its column views, so per-case and batched reads write
    the same memory."""
    shared = {}
    runs = [c.run for c in cases]
    for name in runs[0].sig:
        shared[name] = np.zeros((runs[0].rows, len(runs), runs[0].sig[name].shape[1]))
        for i, r in enumerate(runs):
            shared[name][:, i] = r.sig[name]
            r.sig[name] = shared[name][:, i]
    if any(r.has_dist for r in runs):
        shared["disturbance"] = np.stack([r.dist for r in runs], axis=1)
        for i, r in enumerate(runs):
            r.dist = shared["disturbance"][:, i]
    else:  # no case is disturbed: one table of zeros, read by all (nothing writes it)
        shared["disturbance"] = runs[0].dist[:, None]
        for r in runs:
            r.dist = runs[0].dist
    for r in runs:
        r.demand, r.cmd = r.sig[r.demand_name], r.sig[r.cmd_name]
    return shared


class _Lane:
    """Every case's read, law, limit and command as one evaluation over the case axis per control period:
    the vehicle's batch IO (its adapter's ``batch_io``) and a law written over a case axis
    (:meth:`mjatt.controllers.base.DeclaredParams.stack`).  Cases diverge and stop exactly as alone."""

    @classmethod
    def of(cls, cases: list[_Case], stepper: Stepper, shared: dict) -> "_Lane | None":
        runs = [c.run for c in cases]
        first = runs[0]
        batch_io = getattr(first.adapter, "batch_io", None)
        stack = getattr(type(first.ctrl), "stack", None)
        if batch_io is None or stack is None:
            return None
        io = batch_io([r.adapter for r in runs], stepper.arrays, shared)
        outside = None
        if io is not None and any(r.envelope is not None for r in runs):  # the vehicle's envelope, all at once
            if not hasattr(io, "envelope") or any(r.envelope is None for r in runs):
                return None
            outside = io.envelope([r.scenario.limits for r in runs], [r.refs for r in runs])
            if outside is None:
                return None
        law = stack([r.ctrl for r in runs]) if io is not None else None
        return cls(io, law, shared, runs, outside) if law is not None else None

    def __init__(self, io, law, shared, runs, outside=None):
        self.io, self.law, self.runs = io, law, runs
        #: (k, alive, out) -> whether any: out = the running cases outside their envelope after period k, or None
        self.outside = outside
        first = runs[0]
        self.demand, self.cmd = shared[first.demand_name], shared[first.cmd_name]
        self.dist = shared["disturbance"]
        self.saturate = np.array([r.saturate for r in runs])
        self.max_rate = np.array([r.max_rate for r in runs])
        self.with_dist = any(r.has_dist for r in runs)
        self.telemetry: dict[str, np.ndarray] = {}
        self._packed: np.ndarray | None = None  # (rows, N, width) of a law that packs its telemetry

    def loop(self, cases, stepper, steps, scenario, progress, label) -> float:
        n, t_list, times = self.runs[0].n, self.runs[0].times.tolist(), self.runs[0].times
        half_step = 0.5 * cases[0].model.opt.timestep
        alive = np.ones(len(cases), bool)
        bad, gone, out = (np.zeros(len(cases), bool) for _ in range(3))  # the checks' flags, written in place
        w0 = self.runs[0].adapter.qvel_omega.start  # the body rate: qvel[:, w0:w0 + 3]
        wall0 = time.perf_counter()

        def stop(mask, k, status, why) -> None:
            nonlocal all_alive
            for i in np.flatnonzero(mask & alive):
                cases[i].status, cases[i].done, cases[i].message = status, k + 1, why(i)
            alive[mask] = False
            all_alive = False

        all_alive, saturate = True, bool(self.saturate.any())
        if hasattr(self.law, "running"):  # a law that skips the stopped cases reads this mask (kept up to date)
            self.law.running = alive
        left = getattr(self.io, "left", None)  # the cases a read finds outside the vehicle's envelope

        with _stepping(cases, scenario, progress, label) as (bar, first):
            rows, base = len(self.demand), 0
            for k in range(n + 1):
                t = t_list[k]
                base, j = _window_row(cases, k, base, rows)
                state = self.io.read(t, j)
                gone_now = None
                if left is not None and (left & alive).any():  # as alone: the read stops it, no command logged
                    gone_now = left & alive
                    kept = self.demand[j, gone_now].copy(), self.cmd[j, gone_now].copy()
                    stop(gone_now, k, "diverged", lambda i: str(SimulationDiverged(t, self.io.left_text(i))))
                    if not alive.any():
                        break
                u = self.demand[j]
                try:
                    u[:] = self.law.compute(t, state)
                except Exception as e:  # noqa: BLE001  (one evaluation for all: every running case ends)
                    for i in np.flatnonzero(alive):
                        cases[i].error = e
                    stop(alive, k - 1, "error", lambda i, e=e: f"error at t = {times[k]:.3f} s: {e!r}")
                    break
                if k == 0:
                    first.cancel()
                failed = getattr(self.law, "failed", None)
                if failed:  # a law over the case axis that names the cases it failed for: those end, as alone
                    mask = np.zeros(len(cases), bool)
                    for i, e in failed.items():
                        cases[i].error, mask[i] = e, True
                    stop(mask, k - 1, "error", lambda i: f"error at t = {times[k]:.3f} s: {failed[i]!r}")
                    if not alive.any():
                        break
                if saturate:
                    u = self._limit(u)
                self.cmd[j] = u
                if gone_now is not None:
                    self.demand[j, gone_now], self.cmd[j, gone_now] = kept
                # as a single run: a command component not finite or beyond MuJoCo's bound ends the case
                any_bad = lane_checks.bad_commands(u, MAX_COMMAND, alive, bad)
                if any_bad:
                    stop(bad, k, "diverged", lambda i: str(SimulationDiverged(t, command_text(self.cmd[j, i].tolist()))))
                self._log_telemetry(j, any_bad or gone_now is not None, bad if gone_now is None else bad | gone_now,
                                    alive)
                if k == n or not alive.any():
                    break
                self.io.command(self.cmd[j])
                if self.with_dist:
                    self._disturb(k, t, state)
                ids = None if all_alive else np.flatnonzero(alive)
                failed = stepper.step(ids, steps)
                if failed:
                    mask = np.zeros(len(cases), bool)
                    mask[list(failed)] = True
                    for i in failed:
                        cases[i].error = mujoco.FatalError(failed[i])
                    stop(mask, k, "error", lambda i: f"error at t = {times[k]:.3f} s: MuJoCo: {failed[i]}")
                any_gone = stepper.gone(w0, self.max_rate, t_list[k + 1] - half_step, alive, gone)
                if self.outside is not None and self.outside(k, alive, out):
                    any_gone |= self._left_envelope(k, out, gone, cases)
                if any_gone:
                    stop(gone, k, "diverged", lambda i: str(SimulationDiverged(
                        times[k + 1], stepper.warning_text(i) or cases[i].run.diverged(cases[i].view, k)
                        or "MuJoCo reset the state")))
                    all_alive = bool(alive.all())
                    if not alive.any():
                        break
                if (k + 1) % 1000 == 0:
                    bar.update(times[k + 1])
        return time.perf_counter() - wall0

    def _left_envelope(self, k: int, flagged: np.ndarray, gone: np.ndarray, cases) -> bool:
        """Marks in ``gone`` the ``flagged`` cases (the batch's comparisons after period ``k``) whose own
        check (the single run's, which gives the reason) confirms they left their envelope; whether any did."""
        hit = False
        for i in np.flatnonzero(flagged):
            if cases[i].run.envelope(cases[i].view, k):
                gone[i] = hit = True
        return hit

    def _limit(self, u: np.ndarray) -> np.ndarray:
        limited = self.io.limit(u)
        if limited is None:  # some case's rule is not the batch IO's: each case limits its own
            limited = np.array([r.adapter.limit(x) if s else x for r, x, s in zip(self.runs, u, self.saturate)])
        return np.where(self.saturate[:, None], limited, u)

    def _log_telemetry(self, k: int, any_skip: bool, skip: np.ndarray, alive: np.ndarray) -> None:
        """Output row ``k`` of the law's telemetry; not for the cases ``skip`` (their command or read ended
        them at this sample, before a single run logs it; ``any_skip``: whether there are any).  A case has
        telemetry signals once it logged a row, as alone (``alive``: the cases that log this one)."""
        law = self.law
        packed = packed_telemetry(law, self._packed is not None, self.telemetry)
        if packed is not None:  # one copy for every case
            buf = self._packed
            if buf is None:
                buf = self._packed = np.full((len(self.demand), *packed.shape), np.nan)
                cols = law.telemetry_columns
                for name in law.telemetry:  # a sample the law logs by name after all writes the same rows
                    self.telemetry[name] = buf[:, :, cols[name]]
                for i, r in enumerate(self.runs):
                    if alive[i]:
                        r.telemetry.update({name: buf[:, i, cols[name]] for name in law.telemetry})
            buf[k] = packed
            if any_skip:
                buf[k, skip] = np.nan
            return
        for name, value in law.telemetry.items():
            buf = self.telemetry.get(name)
            if buf is None:
                value = np.asarray(value)
                buf = self.telemetry[name] = np.full((len(self.demand), len(self.runs), value[0].size), np.nan)
                for i, r in enumerate(self.runs):
                    if alive[i]:
                        r.telemetry[name] = buf[:, i]
            buf[k] = value if getattr(value, "ndim", 0) == 2 else np.reshape(value, (len(self.runs), -1))
            if any_skip:
                buf[k, skip] = np.nan

    def _disturb(self, k: int, t: float, state) -> None:
        """Row ``k`` of each case's disturbance (its state-dependent part from its own attitude), held."""
        for i, r in enumerate(self.runs):
            if r.state_dist:
                self.dist[k, i] += sum(sd.torque(t, state.quat[i]) for sd in r.state_dist)
        self.io.set_disturbance(self.dist[k])


def _loop(cases: list[_Case], stepper: Stepper, steps: int, scenario: Scenario, progress, label) -> float:
    """Step every case to its end (the last sample, a divergence or an error); returns the wall time."""
    v0 = cases[0].run
    n, t_list, times = v0.n, v0.times.tolist(), v0.times
    half_step = 0.5 * cases[0].model.opt.timestep
    running = list(cases)
    rows, base = v0.rows, 0
    wall0 = time.perf_counter()
    with _stepping(cases, scenario, progress, label) as (bar, first):
        for k in range(n + 1):
            t = t_list[k]
            base, _ = _window_row(cases, k, base, rows)
            for c in running:
                try:
                    c.run.sample(c.view, k, t)
                except SimulationDiverged as e:
                    c.status, c.message, c.done = "diverged", str(e), k + 1
                except Exception as e:  # noqa: BLE001  (this case's law failed; the others go on)
                    c.status, c.done, c.error = "error", k, e
                    c.message = f"error at t = {times[k]:.3f} s: {e!r}"
            running = [c for c in running if c.done is None]
            if k == 0:
                first.cancel()
            if k == n:
                break
            for c in running:
                c.run.apply(c.view, k, t)
            failed = stepper.step(np.array([c.index for c in running], dtype=np.int64), steps)
            t_next, now = t_list[k + 1], stepper.time()
            for c in running:
                if c.index in failed:
                    c.status, c.done, c.error = "error", k + 1, mujoco.FatalError(failed[c.index])
                    c.message = f"error at t = {times[k]:.3f} s: MuJoCo: {failed[c.index]}"
                    continue
                reason = c.run.diverged(c.view)
                if reason or now[c.index] < t_next - half_step or stepper.bad_warnings(c.index):
                    c.status, c.done = "diverged", k + 1
                    c.message = str(SimulationDiverged(times[k + 1], stepper.warning_text(c.index) or reason
                                                       or "MuJoCo reset the state"))
            running = [c for c in running if c.done is None]
            if not running:
                break
            if (k + 1) % 1000 == 0:
                bar.update(times[k + 1])
    return time.perf_counter() - wall0


def _window_row(cases: list[_Case], k: int, base: int, rows: int) -> tuple[int, int]:
    """(the sample output row 0 holds, the output row of sample ``k``): when the window of ``rows`` rows is
    full, its samples go into each case's metrics first and the rows start again."""
    if k - base == rows:
        _fold(cases, k)
        base = k
    return base, k - base


def _fold(cases: list[_Case], k: int) -> None:
    """Windowed runs at sample ``k``: every case's samples so far (a stopped case's up to its end) go into
    its metrics, and its output rows are free for the next window."""
    for c in cases:
        c.run.fold(k if c.done is None else min(k, c.done))


#: samples a case's output buffers hold at a time when a batch keeps no signals (streaming metrics)
WINDOW = 1024


def streaming_window(scenario: Scenario) -> int | None:
    """The output window of a batch of ``scenario``'s cases that keeps no signals: :data:`WINDOW` where
    the vehicle accumulates its metrics as the run goes (its descriptor's ``metric_stream``), else None
    (every case holds its whole run)."""
    from mjatt import vehicles

    return WINDOW if vehicles.get(scenario.vehicle).metric_stream else None


@contextlib.contextmanager
def _stepping(cases: list[_Case], scenario: Scenario, progress, label):
    """Around a batch's loop: its progress bar and the first period's :func:`mjatt.progress.watch_start`
    (yielded), Ctrl-C between periods, one BLAS thread (the laws make tiny BLAS calls, see
    mjatt.runner.run_loop); afterwards every case still running ran to its last sample."""
    bar = Progress(scenario.duration, label=label or f"{scenario.name} ×{len(cases)}", enabled=progress)
    # the first period is where numba compiles the laws' kernels on their first use: the loop cancels this
    # watch after it, its end at the latest
    first = watch_start()
    blas = threadpool_limits(limits=1, user_api="blas")
    try:
        with interrupts.handled(), np.errstate(all="ignore"):  # a diverging case's NaN is its own
            yield bar, first
    finally:
        first.cancel()
        blas.restore_original_limits()
        bar.close()
    for c in cases:
        if c.done is None:
            c.done = scenario.n_samples + 1


#: what a case of a batch holds besides its sample buffers (its law, adapter, plant copy, MjData rows,
#: metric accumulators) [bytes]: a batch of 1 kHz cases (``simulate_batch(keep_signals=False)``, peak RSS of
#: 32 against 160 cases) grew by 0.6 (satellite-pd) to 0.9 MiB (crazyflie-lqr-square) per case, buffers included
CASE_BYTES = 1 << 19


def cases_per_batch(scenario: Scenario, adapter_cls, nq: int, budget: int, window: int | None = None) -> int:
    """How many cases of ``scenario``'s length fit ``budget`` bytes (at least 1).  ``window``: the cases
    hold that many samples of output at a time (:func:`streaming_window`), plus their own disturbance
    table (if the scenario has disturbances) over the whole run; None: every sample of the run."""
    from mjatt.runner import PEAK_OVER_BUFFERS, bytes_per_sample

    rows = scenario.n_samples + 1
    per = bytes_per_sample(adapter_cls, 8, nq) * (rows if window is None else min(rows, window)) * PEAK_OVER_BUFFERS
    if window is not None:
        per += CASE_BYTES + (8 * 3 * rows if scenario.make_disturbances() else 0)
    return max(1, int(budget // per))
