"""The simulate loop: physics at the model timestep, the controller at the scenario's control rate.

One control period is::

    sample k (t_k = k / control_rate):  adapter.read → controller.compute(t_k, state) → u_k
    adapter.limit(u_k) if the scenario enforces saturation
    adapter.command(u_k), disturbance ctrl ← T_d(t_k)                    zero-order hold
    mj_step(model, data, nstep = control_period / timestep)              in C, no Python per step
    divergence check (non-finite or exploding rate, MuJoCo's reset on instability)

The vehicle (:mod:`mjatt.vehicles`: its descriptor and adapter, contract
:class:`mjatt.vehicles.base.VehicleAdapter`) owns everything vehicle-specific: what it logs
(``SIGNALS``), the command (``COMMAND``, ``COMMAND_WIDTH``, ``limit``), the plant changes
(``apply_plant``), the initial state (``set_initial``), the derived error signals (``DERIVED``,
``derived``), the metrics (the descriptor's ``metrics``) and ``session(model, data)``, a context manager
held around the stepping (e.g. to install a MuJoCo callback for the run and remove it afterwards).
Samples are buffered in preallocated arrays and handed to the recorder in chunks.  The run logs
N + 1 samples (both ends); the command computed at the last sample is logged but never applied.

Time stamps are ``round(t_k · 1e9)`` ns, and the float times the metrics use are those integers / 1e9,
so the recording (which stores ns) reproduces them exactly.

Memory: a run's sample buffers hold every sample (the result hands them back as its signals), so a run
needs about :func:`bytes_per_sample` × (N + 1) bytes; a run whose buffers would not fit in the memory
available is refused before it starts (:class:`ScenarioError`, naming what it would need).  The
recording itself is written chunk by chunk and holds nothing back.  A run of a batch that keeps no
signals (a sweep's) holds only a window of samples instead (``VehicleRun(window=...)``): each full
window is folded into the vehicle's metrics, which are accumulated as the run goes
(:class:`mjatt.metrics.MetricStream`, the same bits as over the whole record).

Signals: SIGINT and SIGTERM stop the run between samples (:mod:`mjatt.interrupts`; never inside a chunk
write), the recording is closed with status "interrupted", and :class:`mjatt.errors.Interrupted` is
raised.  A recording that cannot be written (full disk) stops the run with
:class:`mjatt.errors.RecordingWriteError`; the file keeps its intact prefix.
"""

from __future__ import annotations

import contextlib
import copy
import os
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np
from threadpoolctl import threadpool_limits

from mjatt import interrupts, vehicles
from mjatt.disturbances import sample_all, split
from mjatt.errors import ModelError, RecordingWriteError, ScenarioError, SimulationDiverged
from mjatt.models import load_model, model_source
from mjatt.progress import Progress, slow_start, watch_start
from mjatt.controllers.trajectories import Tabulated
from mjatt.references import reference_signals
from mjatt.scenario import Scenario

__all__ = ["RunResult", "SimulationDiverged", "bytes_per_sample", "memory_available", "prepare_plant", "simulate"]

#: MuJoCo drops (zeroes, with a warning) any control beyond this magnitude (mjMAXVAL): a command that
#: large, or not finite, is a diverged run, stopped before MuJoCo sees it
MAX_COMMAND = float(mujoco.mjMAXVAL)
#: MuJoCo's warnings that mean the state or the controls were bad (it resets the data or drops the ctrl)
_BAD = sorted(int(w) for w in (mujoco.mjtWarning.mjWARN_BADQPOS, mujoco.mjtWarning.mjWARN_BADQVEL,
                                mujoco.mjtWarning.mjWARN_BADQACC, mujoco.mjtWarning.mjWARN_BADCTRL))


@dataclass
class RunResult:
    """What a run produced.  ``signals`` hold the logged samples (rows match ``times``); ``extra`` holds the
    law's and adapter's ``notes`` and the ``engine`` that ran it (a single run's control periods compiled or
    in the Python loop, or a batch's lane)."""

    scenario: Scenario
    times: np.ndarray
    signals: dict[str, np.ndarray]
    metrics: dict[str, float]
    status: str = "completed"  # or "diverged", "interrupted"
    message: str = ""
    recording: Path | None = None
    wall_time: float = 0.0
    extra: dict = field(default_factory=dict)


def bytes_per_sample(adapter, reference_widths: int, nq: int) -> int:
    """Bytes the run's buffers take per control sample: the logged signals, demand and command, the
    derived errors, the reference, the tabulated disturbance, both time columns and the poses (float64
    each), and the list of Python-float sample times the loop hands to the laws (32 bytes a sample); a
    law's telemetry comes on top."""
    a = adapter
    outputs = sum(a.SIGNALS.values()) + 2 * a.COMMAND_WIDTH + sum(a.DERIVED.values()) + nq
    return 8 * outputs + input_bytes_per_sample(reference_widths)


def input_bytes_per_sample(reference_widths: int) -> int:
    """The part of :func:`bytes_per_sample` a run holds for every sample even when its outputs are windowed:
    the reference, the tabulated disturbance, both time columns and the Python-float sample times."""
    return 8 * (reference_widths + 3 + 2) + 32


def memory_available() -> int | None:
    """Bytes this process can still allocate: the kernel's MemAvailable, or less under a cgroup limit
    (None where neither is known)."""
    avail = None
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    avail = int(line.split()[1]) * 1024
    except OSError:
        pass
    try:
        with open("/sys/fs/cgroup/memory.max") as fh:
            limit = fh.read().strip()
        with open("/sys/fs/cgroup/memory.current") as fh:
            used = int(fh.read().strip())
        if limit != "max":
            avail = min(avail if avail is not None else 1 << 62, int(limit) - used)
    except (OSError, ValueError):
        pass
    if avail is None and hasattr(os, "sysconf"):
        try:
            avail = os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
        except (OSError, ValueError):
            pass
    return avail


def _gib(n: float) -> str:
    return f"{n / 2**30:.3g} GiB" if n >= 2**30 else f"{n / 2**20:.3g} MiB"


#: a run's peak memory over its sample buffers: 1.23 measured by benchmarks/bench_soak.py (10^6 samples,
#: satellite-pd at 1 kHz with recording: the buffers 420 MiB, the peak 517 MiB over the baseline)
PEAK_OVER_BUFFERS = 1.25


def check_memory(scenario: Scenario, adapter, nq: int, window: int | None = None) -> None:
    """Refuse (ScenarioError) a run whose sample buffers would not fit in the memory available.  A windowed
    run (``window`` output rows, a batch's streaming metrics) still holds its inputs for every sample: the
    sample times, the reference and the tabulated disturbance."""
    rows = scenario.n_samples + 1
    ref = reference_signals(scenario.make_reference(), np.array([0.0, scenario.control_period]))  # the widths
    ref_width = sum(v.shape[1] if v.ndim == 2 else 1 for v in ref.values())
    per = bytes_per_sample(adapter, ref_width, nq)
    total = rows * per
    if window is not None:
        per_input = input_bytes_per_sample(ref_width)
        total = rows * per_input + min(rows, window) * (per - per_input)
    need, avail = int(PEAK_OVER_BUFFERS * total), memory_available()
    if avail is not None and need > avail:
        raise ScenarioError(f"{scenario.source}: duration = {scenario.duration:g} s at control_rate = "
                            f"{scenario.control_rate:g} Hz is {rows:,} samples: the run would need about {_gib(need)} "
                            f"of memory ({per} bytes per sample in its buffers, x {PEAK_OVER_BUFFERS:g} at the peak), "
                            f"more than the {_gib(avail)} available; shorten the run or lower control_rate")


def command_text(cmd: list[float]) -> str:
    """Why a command ends a run: it is not finite or beyond what MuJoCo accepts."""
    return f"the law's command {cmd} is not finite or beyond ±{MAX_COMMAND:g} (MuJoCo would drop it)"


def warning_text(counts) -> str:
    """MuJoCo's warnings that fired, from their counts (one per mjtWarning, as MjData.warning.number)."""
    hits = [f"{name.removeprefix('mjWARN_')} ({counts[int(w)]}×)"
            for name, w in mujoco.mjtWarning.__members__.items()
            if int(w) < len(counts) and counts[int(w)] > 0]
    return "MuJoCo warnings: " + ", ".join(hits) if hits else ""


def prepare_plant(scenario: Scenario, model: mujoco.MjModel | None = None):
    """(model, adapter) with the scenario's [plant] changes and saturation flag applied.

    ``model`` (optional) is copied first, so the changes never leak into the caller's model.  Every
    engine (the MuJoCo runner, the analytic cross-check) builds its plant here.
    """
    m = copy.copy(model) if model is not None else load_model(scenario.model)
    try:
        cls = vehicles.adapter(scenario.vehicle)
        adapter = cls(m, parts=scenario.parts) if scenario.parts else cls(m)
    except ModelError as e:
        raise ModelError(f"{scenario.source}: model = {scenario.model!r}: {e}") from None
    adapter.set_saturation(scenario.saturation)
    apply_plant(scenario, adapter)
    return m, adapter


def apply_plant(scenario: Scenario, adapter) -> None:
    """The scenario's [plant] table on the adapter's vehicle (also one vehicle of a composed scene);
    a value the vehicle cannot take is an input error."""
    try:
        adapter.apply_plant(scenario.plant)
    except ValueError as e:
        raise ScenarioError(f"{scenario.source}: [plant]: {e}") from None


def simulate(scenario: Scenario, controller=None, out: str | Path | None = None,
             progress: bool | None = None, model: mujoco.MjModel | None = None,
             model_xml: str | None = None) -> RunResult:
    """Run ``scenario`` and return its samples and metrics; write a recording to ``out`` if given.

    Args:
        scenario: a validated scenario (:func:`mjatt.scenario.load_scenario`).
        controller: overrides the scenario's law (any object with ``reset``/``compute``).
        out: ``.rrd`` path, or None for no recording.
        progress: progress bar on stderr (None: only when stderr is a terminal).
        model: an already compiled model to use instead of ``scenario.model``.
        model_xml: the MJCF text the recording stores at ``/model`` (that of ``model``); default: the text
            of ``scenario.model`` when no ``model`` is given, else none.

    A divergence stops the run: the samples up to it are returned and recorded, ``status`` is
    ``"diverged"`` and ``message`` names the simulation time.  Ctrl-C, or an exception raised by the
    controller, closes the recording cleanly (status ``"interrupted"`` / ``"error"``) and re-raises.
    """
    with slow_start():  # where numba compiles a vehicle's kernels on their first use (then says so)
        m, adapter = prepare_plant(scenario, model)
        steps = control_steps(scenario, m)
        ctrl = controller if controller is not None else scenario.make_controller(getattr(adapter, "law_model", None))
        d = mujoco.MjData(m)
        vehicle = VehicleRun(scenario, adapter, ctrl, d)
    recorder = None
    with interrupts.handled():  # SIGINT/SIGTERM: close the file whole, then raise Interrupted
        if out is not None:
            from mjatt.recording import Recorder

            if model_xml is None and model is None:
                model_xml = model_source(scenario.model)
            recorder = Recorder(out, [vehicle.recording_spec()], scenario.to_toml(), m, model_xml=model_xml)
        status, message, done, wall = run_loop(m, d, [vehicle], scenario, steps, recorder, progress)
        with interrupts.deferred():  # the metrics and the close belong together
            result = vehicle.result(done, status, message, wall)
            result.extra["notes"] = notes = notes_of(adapter, ctrl)
            result.extra["engine"] = ("single run, control periods compiled" if vehicle.compiled
                                      else "single run, Python loop")
            if recorder is not None:
                recorder.close(result.metrics, {"status": status, "message": message,
                                                "end_time": float(result.times[-1]) if done else 0.0,
                                                **({"notes": "\n".join(notes)} if notes else {})})
                result.recording = Path(out)
    return result


def notes_of(*parts) -> list[str]:
    """What the adapter and the law say about the run before it starts (e.g. parameters taken from the model,
    a CoM off the body origin): their ``notes`` lists, in that order."""
    return [n for p in parts for n in getattr(p, "notes", ())]


def control_steps(scenario: Scenario, m: mujoco.MjModel) -> int:
    """Physics steps per control period; the period must be a whole number of model timesteps."""
    steps = scenario.control_period / m.opt.timestep
    if abs(steps - round(steps)) > 1e-6 or round(steps) < 1:
        rate = 1.0 / m.opt.timestep
        can = ", ".join(f"{rate / k:g}" for k in (1, 2, 4, 5, 10))
        raise ScenarioError(f"{scenario.source}: control_rate = {scenario.control_rate:g} is not allowed: the "
                            f"control period must be a whole number of model timesteps ({m.opt.timestep:g} s); "
                            f"rates that can: {rate:g} Hz divided by a whole number ({can}, ... Hz)")
    return int(round(steps))


class VehicleRun:
    """One vehicle of a run: its adapter, law, inputs (reference, disturbances) and sample buffers.

    :func:`simulate` flies one; :func:`mjatt.scene.simulate_scene` flies several in one MjData.
    """

    def __init__(self, scenario: Scenario, adapter, controller, data, window: int | None = None,
                 inputs: list | None = None):
        """``window``: the output buffers hold this many samples at a time, and each full window is folded
        into the vehicle's metrics (its descriptor's ``metric_stream``) and let go (:meth:`fold`); None: they
        hold the whole run (a recording, the result's signals).  ``inputs``: a list the runs of one batch
        share, so that runs with equal sample times and references share one table of them."""
        self.scenario, self.adapter, self.ctrl = scenario, adapter, controller
        check_memory(scenario, adapter, data.qpos.shape[0], window)  # before the buffers are allocated
        controller.reset()
        adapter.set_initial(data, scenario.initial)
        self.n = n = scenario.n_samples
        disturbances = scenario.make_disturbances()
        timed, self.state_dist = split(disturbances)
        for sd in self.state_dist:
            sd.bind(adapter.inertia())  # the plant's J, after the scenario's changes
        reference = scenario.make_reference()
        shared = _shared_inputs(inputs, scenario, reference)
        self.ns, self.times, self.refs = shared.ns, shared.times, shared.refs
        if timed or self.state_dist or inputs is None:
            self.dist = sample_all(disturbances, self.times, scenario.seed)  # time-only part, tabulated
        else:  # undisturbed: the batch's one table of zeros, which nothing writes
            self.dist = shared.zeros
        _share_reference(controller, reference, self.times, self.refs, shared)
        #: the sample output row 0 holds (a windowed run's buffers move on by whole windows)
        self.base = 0
        self.stream = vehicles.get(scenario.vehicle).get("metric_stream")(scenario.raw) if window else None
        rows = n + 1 if window is None else min(n + 1, window)
        self.rows = rows
        self.demand_name, self.cmd_name = f"{adapter.COMMAND}_demand", f"{adapter.COMMAND}_cmd"
        self.sig = {name: np.zeros((rows, w)) for name, w in adapter.SIGNALS.items()}
        self.sig[self.demand_name] = np.zeros((rows, adapter.COMMAND_WIDTH))
        self.sig[self.cmd_name] = np.zeros((rows, adapter.COMMAND_WIDTH))
        self.telemetry: dict[str, np.ndarray] = {}
        self._packed: np.ndarray | None = None  # a law's packed telemetry rows, if it packs them
        self.derived = {k: np.zeros((rows, w)) if w > 1 else np.zeros(rows) for k, w in adapter.DERIVED.items()}
        self.max_rate = scenario.limits["max_rate"]
        self._k = 0
        self.saturate = scenario.saturation
        self._state = None
        self._derived_upto = 0  # rows [0, this) hold their derived signals
        #: whether the run's periods ran in its vehicle's compiled loop (:func:`compiled_periods`), else Python's
        self.compiled = False
        # the hot path: buffers and views resolved once (no dict lookups or index arrays per period)
        self.demand, self.cmd = self.sig[self.demand_name], self.sig[self.cmd_name]
        self.omega = data.qvel[adapter.qvel_omega]  # a view: follows the MjData
        self.has_dist = bool(self.state_dist) or bool(np.any(self.dist))  # else the zeros set at start stay
        # what a recording leaves out because it is known without it (mjatt.inspect restores both): an
        # all-zero disturbance, and the demand when nothing limits it (then demand == command, exactly)
        self.unrecorded = ({"disturbance"} if not self.has_dist else set()) | ({self.demand_name}
                                                                              if not self.saturate else set())
        adapter.bind(data, self.sig)
        # the vehicle's own envelope (the [limits] keys its descriptor declares): a callable (data, k) -> ''
        # or why the vehicle left it, checked after each control period like the body rate
        envelope = getattr(adapter, "envelope", None)
        self.envelope = envelope(scenario.limits, self.refs) if envelope is not None else None

    def recording_spec(self):
        """(adapter, signal widths, reference path) for :class:`mjatt.recording.Recorder`."""
        a = self.adapter
        widths = dict(a.SIGNALS, **a.DERIVED, disturbance=3)
        widths.update({k: v.shape[1] if v.ndim == 2 else 1 for k, v in self.refs.items()})
        widths[self.demand_name] = widths[self.cmd_name] = a.COMMAND_WIDTH
        widths.update(getattr(self.ctrl, "TELEMETRY", {}))
        widths = {k: w for k, w in widths.items() if k not in self.unrecorded}
        return a, widths, self.refs.get("ref_pos")

    def recorded(self, logged: dict) -> dict:
        """The signals of ``logged`` a recording stores."""
        return {k: v for k, v in logged.items() if k not in self.unrecorded}

    def sample(self, data, k: int, t: float) -> None:
        """Sample k: the adapter logs its signals and hands back the state; the law's command."""
        j = k - self.base  # the output row of sample k
        state = self._state = self.adapter.read(data, t, self.sig, j)
        self._k = k
        u = self.ctrl.compute(t, state)
        self.demand[j] = u
        if self.saturate:
            u = self.adapter.limit(u)
        self.cmd[j] = u
        cmd = self.cmd[j].tolist()
        # Σ|c| < bound implies every |c| < bound (and finite: NaN fails every comparison); only when the
        # sum is not below it are the components checked one by one
        if not sum(map(abs, cmd)) < MAX_COMMAND and not all(-MAX_COMMAND < c < MAX_COMMAND for c in cmd):
            raise SimulationDiverged(t, command_text(cmd))
        telemetry = self.ctrl.telemetry
        packed = packed_telemetry(self.ctrl, self._packed is not None, self.telemetry)
        if packed is not None:  # the law's signals as one row: one copy
            if self._packed is None:
                self._packed = self._packed_buffers(packed.shape[-1])
            self._packed[j] = packed
        elif telemetry:
            for name, value in telemetry.items():
                buf = self.telemetry.get(name)
                if buf is None:
                    buf = self.telemetry[name] = np.full((self.rows, np.size(value)), np.nan)
                buf[j] = value

    def _packed_buffers(self, width: int) -> np.ndarray:
        """The (rows, width) buffer of a law's packed telemetry; :attr:`telemetry` gets its columns by name
        (views), in the order of the law's ``telemetry`` dict."""
        buf = np.full((self.rows, width), np.nan)
        columns = self.ctrl.telemetry_columns
        for name in self.ctrl.telemetry:
            self.telemetry[name] = buf[:, columns[name]]
        return buf

    def apply(self, data, k: int, t: float) -> None:
        """Hold sample k's command and disturbance over the coming control period."""
        self.adapter.command(data, self.cmd[k - self.base])
        if not self.has_dist:
            return
        if self.state_dist:
            self.dist[k] += sum(sd.torque(t, self._state.quat) for sd in self.state_dist)
        self.adapter.set_disturbance(data, self.dist[k])

    def diverged(self, data, k: int | None = None) -> str:
        """'' if the vehicle is fine after the period of sample ``k`` (default: the last one sampled), else
        why not (NaN fails every comparison)."""
        wx, wy, wz = self.omega.tolist()
        lim = self.max_rate
        if abs(wx) <= lim and abs(wy) <= lim and abs(wz) <= lim:
            return self.envelope(data, self._k if k is None else k) if self.envelope is not None else ""
        qv = self.omega
        return ("non-finite state" if not np.all(np.isfinite(qv)) else
                f"body rate {np.abs(qv).max():.3g} rad/s exceeds limits.max_rate = {lim:g}")

    def finish(self, s: slice) -> dict[str, np.ndarray]:
        """Derived signals for rows ``s``; the rows' logged signals.  Derived signals are row by row
        (each row from that row alone), so rows already derived for a recording chunk are not derived
        again at the end."""
        start = max(s.start, self._derived_upto)
        if s.stop > start:
            self._derive(self.refs, slice(start, s.stop))
            if start == self._derived_upto:
                self._derived_upto = s.stop
        return _logged(self.sig, self.derived, self.telemetry, self.refs, self.dist, s)

    def _derive(self, refs: dict, rows: slice) -> None:
        """The derived signals of output ``rows`` (``refs`` indexed as the rows)."""
        for k, v in self.adapter.derived(self.sig, refs, rows).items():
            self.derived[k][rows] = v

    def fold(self, upto: int) -> None:
        """A windowed run: samples [base, upto) go into the metrics (their derived signals first), and the
        output rows are free for the samples from ``upto`` on."""
        m = upto - self.base
        if m <= 0:
            return
        s, rows = slice(self.base, upto), slice(0, m)
        self._derive({name: v[s] for name, v in self.refs.items()}, rows)
        logged = _logged(self.sig, self.derived, self.telemetry, self.refs, self.dist, s, rows)
        self.stream.update(self.times[s], ContiguousOnRead(logged))
        for buf in self.telemetry.values():  # a row a law leaves out stays NaN, as in a whole run's buffer
            buf[rows] = np.nan
        self.base = upto

    def result(self, done: int, status: str, message: str, wall: float) -> "RunResult":
        if self.stream is not None:  # windowed: the metrics were accumulated; only the last time is kept
            self.fold(done)
            metrics = self.stream.result() if done >= 2 else {}
            return RunResult(self.scenario, self.times[done - 1:done].copy(), {}, metrics, status, message, None, wall)
        t_out = self.times[:done]
        signals = self.finish(slice(0, done))
        metrics = vehicle_metrics(self.scenario.vehicle, t_out, signals, self.scenario.raw) if done >= 2 else {}
        return RunResult(self.scenario, t_out, signals, metrics, status, message, None, wall)


class ContiguousOnRead(Mapping):
    """A window's logged signals as the metrics read them: each one made contiguous (a whole run's
    arithmetic, to the last bit) when it is first read.  A batch's buffers hold a window of every case, so a
    case's signals are strided columns there, and its vehicle's metrics read a few of its ~20 signals."""

    def __init__(self, logged: dict[str, np.ndarray]):
        self._logged, self._read = logged, {}

    def __getitem__(self, name: str) -> np.ndarray:
        arr = self._read.get(name)
        if arr is None:
            arr = self._read[name] = np.ascontiguousarray(self._logged[name])
        return arr

    def __iter__(self):
        return iter(self._logged)

    def __len__(self) -> int:
        return len(self._logged)

    def __contains__(self, name) -> bool:
        return name in self._logged


@dataclass
class _Inputs:
    """What runs of equal sample times and reference share: the times, the reference table, a table of
    zero disturbance, the law's tabulated trajectory."""

    key: tuple
    reference: object
    ns: np.ndarray
    times: np.ndarray
    refs: dict
    zeros: np.ndarray | None = None
    tabulated: object = None


def _shared_inputs(inputs: list | None, scenario: Scenario, reference) -> _Inputs:
    """A run's sample times and reference table: those of an earlier run in ``inputs`` (a batch's list)
    with the same sample count and period and an equal reference, else its own (added to ``inputs``)."""
    key = (scenario.n_samples, scenario.control_period)
    for entry in inputs or ():
        if entry.key == key and entry.reference == reference:
            return entry
    ns, times = scenario.sample_times()
    entry = _Inputs(key, reference, ns, times, reference_signals(reference, times))  # e.g. ref_quat, ref_omega
    if inputs is not None:
        entry.zeros = np.zeros((len(times), 3))
        inputs.append(entry)
    return entry


def _share_reference(controller, reference, times, refs: dict, shared: "_Inputs | None" = None) -> None:
    """Let a law whose trajectory equals the run's read it from the run's table (:class:`Tabulated`):
    the same values, evaluated once per sample instead of twice (one table for the runs that share
    ``shared``)."""
    law_ref = getattr(controller, "reference", None)
    if isinstance(law_ref, Tabulated):
        law_ref = law_ref.ref
    table = {k.removeprefix("ref_"): v for k, v in refs.items()}
    if law_ref is not None and set(Tabulated.KEYS) <= set(table) and law_ref == reference:
        if shared is not None and shared.tabulated is not None and shared.tabulated.ref == law_ref:
            controller.reference = shared.tabulated
        else:
            controller.reference = Tabulated(law_ref, times, table)
            if shared is not None:
                shared.tabulated = controller.reference


def run_loop(m, d, vehicles: list[VehicleRun], scenario: Scenario, steps: int, recorder, progress,
             label: str | None = None):
    """Step ``vehicles`` (sharing ``m``, ``d``) to the end: returns (status, message, samples, wall).

    The recording (if any) gets a chunk every ``scenario.recording["chunk"]`` samples; on divergence
    the samples up to it are kept; on Ctrl-C or an exception the file is closed readable and the
    exception re-raised.
    """
    ns, times = vehicles[0].ns, vehicles[0].times
    n, rows = vehicles[0].n, vehicles[0].n + 1
    chunk = scenario.recording["chunk"]
    flushed = 0

    every = scenario.recording.get("every", 1)

    def flush(upto: int, last: bool = False) -> None:
        nonlocal flushed
        if upto <= flushed or recorder is None:  # without a recording, result() derives all rows once
            return
        s = slice(flushed, upto)
        logged = [v.finish(s) for v in vehicles]
        rows = slice(None)
        if every > 1:  # every k-th sample, and the last one of the run
            idx = np.arange(flushed, upto)
            rows = (idx % every == 0) | (last & (idx == upto - 1))
        with interrupts.deferred():  # the chunk and the count of rows written change together
            recorder.write(ns[s][rows], [{k: a[rows] for k, a in v.recorded(sig).items()}
                                         for v, sig in zip(vehicles, logged)], qpos[s][rows])
            flushed = upto

    qpos = np.zeros((rows, m.nq))
    half_step = 0.5 * m.opt.timestep
    assert _BAD == list(range(_BAD[0], _BAD[-1] + 1))
    bad_warnings = d.warning.number[_BAD[0]:_BAD[-1] + 1]  # a view: MuJoCo counts into it
    bar = Progress(scenario.duration, label=label or scenario.name, enabled=progress)
    status, message, done = "completed", "", rows
    # The loop makes thousands of tiny BLAS calls (fractional memories, 3-vectors): a multithreaded
    # BLAS only adds wake-up latency there, and on a loaded machine it stalls badly (a 200 s PD^β run
    # took 40-110 s instead of 2.5 s).  One thread for the loop; restored on exit.
    blas = threadpool_limits(limits=1, user_api="blas")
    # Vehicles whose physics needs Python (e.g. aerodynamics in mjcb_passive) install it for the run
    # only, and always remove it again (also on errors): adapter.session(model, data) is a context manager.
    with contextlib.ExitStack() as sessions:
        sessions.enter_context(interrupts.handled())  # SIGINT/SIGTERM between samples, never mid-chunk
        for v in vehicles:
            sessions.enter_context(v.adapter.session(m, d))
        wall0 = time.perf_counter()
        k = 0
        first = watch_start()  # the first sample is where numba compiles the laws' kernels on first use
        try:
            t_list = times.tolist()  # Python floats: the same values, cheaper arithmetic in the laws
            d_qpos, mj_step = d.qpos, mujoco.mj_step  # (d.qpos builds a new array object per access)
            periods = None
            for k in range(rows):
                t = t_list[k]
                for v in vehicles:
                    v.sample(d, k, t)
                qpos[k] = d_qpos
                if k == n:
                    break
                if k == 0:  # sample 0 taken (the law's buffers made): from period 0 on compiled, where offered
                    periods = compiled_periods(vehicles, m, d, steps, qpos, bad_warnings)  # (compiled in the watch)
                    vehicles[0].compiled = periods is not None
                if first is not None:
                    first.cancel()
                    first = None
                if periods is not None:
                    break
                for v in vehicles:  # zero-order hold over one control period, stepped in C
                    v.apply(d, k, t)
                mj_step(m, d, steps)
                reason = ""
                for v in vehicles:
                    if r := v.diverged(d):
                        reason += f"{v.adapter.name}: {r}" if len(vehicles) > 1 else r
                # MuJoCo resets the data after a bad state or acceleration (the time then usually falls short
                # of t_k+1, but not when the reset is in the period's last step) and zeroes a bad control:
                # both leave a warning
                if reason or d.time < t_list[k + 1] - half_step or sum(bad_warnings.tolist()):
                    raise SimulationDiverged(times[k + 1], warning_text(d.warning.number) or reason or "MuJoCo reset the state")
                if (k + 1) % chunk == 0:
                    flush(k + 1)
                    bar.update(times[k + 1])
            v = vehicles[0]
            while periods is not None and k < n:  # whole chunks of periods in one compiled call each
                k, stop = periods(k, min(n, (k // chunk + 1) * chunk))
                if stop == STOP_COMMAND:  # as VehicleRun.sample raises at sample k
                    raise SimulationDiverged(times[k], command_text(v.cmd[k].tolist()))
                if stop == STOP_CHECK:  # as this loop's checks after period k
                    raise SimulationDiverged(times[k + 1], warning_text(d.warning.number) or v.diverged(d, k)
                                             or "MuJoCo reset the state")
                if stop == STOP_SAMPLE:  # taken in Python, which raises what this loop raises at sample k
                    v.sample(d, k, t_list[k])
                    raise RuntimeError(f"the compiled loop stopped at sample {k}, which Python takes without fault")
                if k % chunk == 0:
                    flush(k)
                    bar.update(times[k])
        except SimulationDiverged as e:
            status, message, done = "diverged", str(e), k + 1
        except RecordingWriteError:  # the disk is full: nothing more can be written; let the file go
            if recorder is not None:
                recorder.close([{}] * len(vehicles), {})
            bar.close()
            raise
        except BaseException as e:  # a signal or an error in a controller: close the file readable, re-raise
            status = "interrupted" if isinstance(e, KeyboardInterrupt) else "error"
            why = f" by {e}" if isinstance(e, KeyboardInterrupt) and str(e) else ""
            message = f"{status}{why} at t = {times[k]:.3f} s" + ("" if status == "interrupted" else f": {e!r}")
            with interrupts.deferred():  # a second Ctrl-C now waits until the file is closed (then is dropped)
                try:
                    flush(k, last=True)
                finally:
                    if recorder is not None:
                        recorder.close([{}] * len(vehicles), {"status": status, "message": message,
                                                              "end_time": float(times[max(k - 1, 0)])})
                bar.close()
            raise
        finally:
            blas.restore_original_limits()
            if first is not None:
                first.cancel()
        wall = time.perf_counter() - wall0
    flush(done, last=True)
    bar.close()
    return status, message, done, wall


#: whether a run's control periods may run compiled where its vehicle offers that (``compiled_periods`` of
#: its adapter, e.g. :mod:`mjatt.vehicles.crazyflie.compiled_loop`); the same bits as the Python loop
#: (tests/test_compiled_loop.py switches it off to compare)
COMPILED_PERIODS = True
#: why a compiled call of periods stopped early: a sample's command beyond the bound, the checks after a
#: period (the body rate, the envelope, the clock, MuJoCo's warnings), or a sample the compiled loop does
#: not take (e.g. the law fails there): the runner takes it in Python, which raises the loop's exception
STOP_COMMAND, STOP_CHECK, STOP_SAMPLE = 1, 2, 3


def compiled_periods(vehicles: list, m, d, steps: int, qpos: np.ndarray, bad_warnings: np.ndarray):
    """``(k0, k1) -> (k, stop)`` running periods k0 .. k1 − 1 of a run's one vehicle compiled (0: up to k1;
    else :data:`STOP_COMMAND` or :data:`STOP_SAMPLE` at sample k, :data:`STOP_CHECK` after period k), or None
    where its adapter offers no such path for this run."""
    if not COMPILED_PERIODS or len(vehicles) != 1:
        return None
    make = getattr(vehicles[0].adapter, "compiled_periods", None)
    return make(vehicles[0], m, d, steps, qpos, bad_warnings) if make is not None else None


def vehicle_metrics(vehicle: str, times: np.ndarray, signals: dict, scenario: dict) -> dict[str, float]:
    """The metrics of ``vehicle`` (:func:`mjatt.vehicles.metrics_of`, which ``mjatt inspect`` calls too)."""
    return vehicles.metrics_of(vehicle, times, signals, scenario)


def packed_telemetry(law, packing: bool, named: dict):
    """The law's telemetry as one row (``telemetry_packed``, :mod:`mjatt.controllers.base`) when this sample
    is to be logged from it, else None (log ``law.telemetry`` by name).  ``packing``: the run logs from the
    packed row already; ``named``: the run's telemetry buffers so far.  A row is used only while the law's
    dict holds the row's signals, and a law that logged by name first goes on by name."""
    packed = getattr(law, "telemetry_packed", None)
    if packed is None or len(law.telemetry) != len(law.telemetry_columns) or not (packing or not named):
        return None
    return packed


def _logged(sig, derived, telemetry, refs, dist, s, rows=None) -> dict[str, np.ndarray]:
    """Every logged signal of samples ``s``: the inputs (reference, disturbance) are indexed by sample, the
    outputs by their buffers' ``rows`` (default ``s``; a windowed run's rows hold a window of samples)."""
    rows = s if rows is None else rows
    out = {name: arr[rows] for name, arr in sig.items()}
    out.update({name: arr[rows] for name, arr in derived.items()})
    out.update({name: arr[s] for name, arr in refs.items()})
    out["disturbance"] = dist[s]
    out.update({name: arr[rows] for name, arr in telemetry.items()})
    return out
