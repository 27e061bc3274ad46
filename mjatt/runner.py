"""The simulate loop: physics at the model timestep, the controller at the scenario's control rate.

One control period is::

    sample k (t_k = k / control_rate):  adapter.read → controller.compute(t_k, state) → u_k
    adapter.limit(u_k) if the scenario enforces saturation
    adapter.command(u_k), disturbance ctrl ← T_d(t_k)                    zero-order hold
    mj_step(model, data, nstep = control_period / timestep)              in C, no Python per step
    divergence check (non-finite or exploding rate, MuJoCo's reset on instability)

The vehicle adapter (:mod:`mjatt.vehicles`) owns everything vehicle-specific: what it logs
(``SIGNALS``), the command (``COMMAND``, ``COMMAND_WIDTH``, ``limit``), the initial state
(``set_initial``), the derived error signals (``DERIVED``, ``derived``) and the metrics (``metrics``);
optionally ``session(model, data)``, a context manager held around the stepping (e.g. to install a
MuJoCo callback for the run and remove it afterwards).
Samples are buffered in preallocated arrays and handed to the recorder in chunks.  The run logs
N + 1 samples (both ends); the command computed at the last sample is logged but never applied.

Time stamps are ``round(t_k · 1e9)`` ns, and the float times the metrics use are those integers / 1e9,
so the recording (which stores ns) reproduces them exactly.
"""

from __future__ import annotations

import contextlib
import copy
import time
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np
from threadpoolctl import threadpool_limits

from mjatt.disturbances import sample_all, split
from mjatt.models import load_model
from mjatt.progress import Progress
from mjatt.references import reference_signals
from mjatt.scenario import Scenario, ScenarioError
from mjatt.vehicles import ADAPTERS

__all__ = ["RunResult", "SimulationDiverged", "prepare_plant", "simulate"]


class SimulationDiverged(RuntimeError):
    """The simulation blew up; ``time`` is the simulation time [s] of the failed control period."""

    def __init__(self, time: float, reason: str):
        super().__init__(f"simulation diverged at t = {time:.3f} s: {reason}")
        self.time = time
        self.reason = reason


@dataclass
class RunResult:
    """What a run produced.  ``signals`` hold the logged samples (rows match ``times``)."""

    scenario: Scenario
    times: np.ndarray
    signals: dict[str, np.ndarray]
    metrics: dict[str, float]
    status: str = "completed"  # or "diverged", "interrupted"
    message: str = ""
    recording: Path | None = None
    wall_time: float = 0.0
    extra: dict = field(default_factory=dict)


def _warning_text(data) -> str:
    hits = [f"{name.removeprefix('mjWARN_')} ({data.warning[int(w)].number}×)"
            for name, w in mujoco.mjtWarning.__members__.items()
            if int(w) < len(data.warning) and data.warning[int(w)].number > 0]
    return "MuJoCo warnings: " + ", ".join(hits) if hits else ""


def prepare_plant(scenario: Scenario, model: mujoco.MjModel | None = None):
    """(model, adapter) with the scenario's [plant] changes and saturation flag applied.

    ``model`` (optional) is copied first, so the changes never leak into the caller's model.  Every
    engine (the MuJoCo runner, the analytic cross-check) builds its plant here.
    """
    m = copy.copy(model) if model is not None else load_model(scenario.model)
    adapter = ADAPTERS[scenario.vehicle](m)
    adapter.set_saturation(scenario.saturation)
    plant = scenario.plant
    try:
        if plant.get("inertia") is not None:
            adapter.set_inertia(plant["inertia"])
        if plant["inertia_scale"] != [1.0, 1.0, 1.0]:
            adapter.scale_inertia(plant["inertia_scale"])
        if plant.get("wheel_tau") is not None:
            adapter.set_wheel_tau(plant["wheel_tau"])
        if plant.get("torque_limit") is not None:
            adapter.set_torque_limit(plant["torque_limit"])
    except ValueError as e:
        raise ScenarioError(f"{scenario.source}: [plant]: {e}") from None
    return m, adapter


def simulate(scenario: Scenario, controller=None, out: str | Path | None = None,
             progress: bool | None = None, model: mujoco.MjModel | None = None) -> RunResult:
    """Run ``scenario`` and return its samples and metrics; write a recording to ``out`` if given.

    Args:
        scenario: a validated scenario (:func:`mjatt.scenario.load_scenario`).
        controller: overrides the scenario's law (any object with ``reset``/``compute``).
        out: ``.rrd`` path, or None for no recording.
        progress: progress bar on stderr (None: only when stderr is a terminal).
        model: an already compiled model to use instead of ``scenario.model``.

    A divergence stops the run: the samples up to it are returned and recorded, ``status`` is
    ``"diverged"`` and ``message`` names the simulation time.  Ctrl-C, or an exception raised by the
    controller, closes the recording cleanly (status ``"interrupted"`` / ``"error"``) and re-raises.
    """
    m, adapter = prepare_plant(scenario, model)
    steps = scenario.control_period / m.opt.timestep
    if abs(steps - round(steps)) > 1e-6 or round(steps) < 1:
        raise ScenarioError(f"{scenario.source}: control_rate = {scenario.control_rate:g} is not allowed: the "
                            f"control period must be a whole number of model timesteps ({m.opt.timestep:g} s)")
    steps = int(round(steps))
    ctrl = controller if controller is not None else scenario.make_controller()
    ctrl.reset()
    d = mujoco.MjData(m)
    adapter.set_initial(d, scenario.initial)

    n = scenario.n_samples
    ns, times = scenario.sample_times()
    disturbances = scenario.make_disturbances()
    dist = sample_all(disturbances, times, scenario.seed)  # time-only part, tabulated
    _, state_dist = split(disturbances)
    for sd in state_dist:
        sd.bind(adapter.bus_inertia())  # the plant's J, after the scenario's changes
    refs = reference_signals(scenario.make_reference(), times)  # e.g. ref_quat, ref_omega
    saturate = scenario.saturation
    limit = adapter.limit
    demand_name, cmd_name = f"{adapter.COMMAND}_demand", f"{adapter.COMMAND}_cmd"

    rows = n + 1
    sig = {name: np.zeros((rows, w)) for name, w in adapter.SIGNALS.items()}
    sig[demand_name] = np.zeros((rows, adapter.COMMAND_WIDTH))
    sig[cmd_name] = np.zeros((rows, adapter.COMMAND_WIDTH))
    demand, cmd = sig[demand_name], sig[cmd_name]
    qpos = np.zeros((rows, m.nq))
    telemetry: dict[str, np.ndarray] = {}
    derived = {name: np.zeros((rows, w)) if w > 1 else np.zeros(rows) for name, w in adapter.DERIVED.items()}

    recorder = None
    chunk = scenario.recording["chunk"]
    if out is not None:
        from mjatt.recording import Recorder

        widths = dict(adapter.SIGNALS, **adapter.DERIVED, disturbance=3)
        widths.update({k: v.shape[1] if v.ndim == 2 else 1 for k, v in refs.items()})
        widths[demand_name] = widths[cmd_name] = adapter.COMMAND_WIDTH
        widths.update(getattr(ctrl, "TELEMETRY", {}))
        recorder = Recorder(out, adapter, scenario.to_toml(), widths, m, reference_path=refs.get("ref_pos"))
    flushed = 0

    def finish_rows(upto: int) -> None:
        """Compute the derived signals for rows [flushed, upto) and send them to the recording."""
        nonlocal flushed
        if upto <= flushed:
            return
        s = slice(flushed, upto)
        for k, v in adapter.derived(sig, refs, s).items():
            derived[k][s] = v
        if recorder is not None:
            recorder.write(ns[s], _logged(sig, derived, telemetry, refs, dist, s), qpos[s])
        flushed = upto

    bar = Progress(scenario.duration, label=scenario.name, enabled=progress)
    status, message = "completed", ""
    # The loop makes thousands of tiny BLAS calls (fractional memories, 3-vectors): a multithreaded
    # BLAS only adds wake-up latency there, and on a loaded machine it stalls badly (a 200 s PD^β run
    # took 40-110 s instead of 2.5 s).  One thread for the loop; restored on exit.
    blas = threadpool_limits(limits=1, user_api="blas")
    # Vehicles whose physics needs Python (e.g. aerodynamics in mjcb_passive) install it for the run
    # only, and always remove it again (also on errors): adapter.session(model, data) is a context manager.
    session = adapter.session(m, d) if hasattr(adapter, "session") else contextlib.nullcontext()
    session.__enter__()
    wall0 = time.perf_counter()
    qp, qv = d.qpos, d.qvel
    ww = adapter.qvel_omega
    read = adapter.read
    max_rate = scenario.limits["max_rate"]
    done = rows
    try:
        for k in range(rows):
            t = times[k]
            # ---- sample k: the adapter logs its signals and hands back the typed state
            state = read(d, t, sig, k)
            qpos[k] = qp
            u = ctrl.compute(t, state)
            demand[k] = u
            if saturate:
                u = limit(u)
            cmd[k] = u
            if ctrl.telemetry:
                for name, value in ctrl.telemetry.items():
                    buf = telemetry.get(name)
                    if buf is None:
                        buf = telemetry[name] = np.full((rows, np.size(value)), np.nan)
                    buf[k] = value
            if k == n:
                break
            # ---- zero-order hold over one control period, stepped in C
            adapter.command(d, u)
            if state_dist:
                dist[k] += sum(sd.torque(t, state.quat) for sd in state_dist)
            adapter.set_disturbance(d, dist[k])
            mujoco.mj_step(m, d, steps)
            # ---- divergence: NaN/Inf or exploding rate (NaN fails every comparison), or MuJoCo's
            # own reset after a bad acceleration (time jumps back)
            wx, wy, wz = qv[ww]
            if not (abs(wx) <= max_rate and abs(wy) <= max_rate and abs(wz) <= max_rate) or d.time < t:
                reason = _warning_text(d) or (
                    "non-finite state" if not np.all(np.isfinite(qv)) else
                    f"body rate {np.abs(qv[ww]).max():.3g} rad/s exceeds limits.max_rate = {max_rate:g}")
                raise SimulationDiverged(times[k + 1], reason)
            if (k + 1) % chunk == 0:
                finish_rows(k + 1)
                bar.update(times[k + 1])
    except SimulationDiverged as e:
        status, message, done = "diverged", str(e), k + 1
    except BaseException as e:  # Ctrl-C or an error in a controller: close the file readable, re-raise
        status = "interrupted" if isinstance(e, KeyboardInterrupt) else "error"
        message = f"{status} at t = {times[k]:.3f} s" + ("" if status == "interrupted" else f": {e!r}")
        finish_rows(k)
        if recorder is not None:
            recorder.close({}, {"status": status, "message": message, "end_time": float(times[max(k - 1, 0)])})
        bar.close()
        raise
    finally:
        session.__exit__(None, None, None)
        blas.restore_original_limits()
    finish_rows(done)
    bar.close()
    wall = time.perf_counter() - wall0

    t_out = times[:done]
    signals = {k: v[:done] for k, v in _logged(sig, derived, telemetry, refs, dist, slice(0, done)).items()}
    result_metrics = adapter.metrics(t_out, signals, scenario.metrics) if done >= 2 else {}
    run_info = {"status": status, "message": message, "end_time": float(t_out[-1]) if done else 0.0}
    path = None
    if recorder is not None:
        recorder.close(result_metrics, run_info)
        path = Path(out)
    return RunResult(scenario, t_out, signals, result_metrics, status, message, path, wall)


def _logged(sig, derived, telemetry, refs, dist, s) -> dict[str, np.ndarray]:
    out = {name: arr[s] for name, arr in sig.items()}
    out.update({name: arr[s] for name, arr in derived.items()})
    out.update({name: arr[s] for name, arr in refs.items()})
    out["disturbance"] = dist[s]
    out.update({name: arr[s] for name, arr in telemetry.items()})
    return out
