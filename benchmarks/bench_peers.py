"""mjatt against bare ``mj_step`` and peers (Basilisk; RotorPy, single and batched), interleaved in one process.

    python benchmarks/bench_peers.py [--repeat 3] [--cases satellite-100hz ...] [--quick] [--json]
                                     [--batch-drones 256] [--batch-duration 10] [--batch-threads T]

A benchmark, not a test: it asserts nothing about time.  Every case below runs each of its columns once
per round, round-robin over all cases and columns (one untimed warm-up round first), ``--repeat`` rounds;
the medians are reported.  A column's speed is **sim-seconds per wall-second** (simulated time / wall time).

Cases (``--cases`` takes these ids; ``--quick`` shortens every duration for a smoke check):

  satellite-100hz   satellite-pd, 150 s, control 100 Hz: mjatt with a Rerun recording, without one,
                    bare mj_step (10-step batches), Basilisk with a 10 ms flight-software task
  satellite-1khz    the same at control_rate = 1000: bare mj_step in 1-step batches, Basilisk FSW 1 ms
  crazyflie-1khz    crazyflie-lqr-square, 10 s, its shipped 1 kHz control: mjatt rec / no rec, bare mj_step
  crazyflie-100hz   the same at control_rate = 100, and RotorPy (SE3 controller, 100 Hz loop, same square)
  hypersonic        hypersonic-ippdsc-small-platform, 10 s: mjatt rec / no rec, bare mj_step on the same
                    model with NO passive callback (the aerodynamics are what mjatt adds there)
  crazyflie-batch   --batch-drones cases (default 256) of crazyflie-lqr-square, --batch-duration s each
                    (default 10 s, --quick 0.5 s), its shipped 1 kHz, initial position ±0.1 m: mjatt's
                    batched engine and RotorPy's batched simulator, both on --batch-threads threads;
                    speeds in drone-seconds per wall-second

What each column times:
  * mjatt: one whole ``mjatt.runner.simulate(scenario, model=compiled, out=...)`` call (controller, reference
    tabulation, metrics and, with recording, writing and closing the .rrd in a temporary folder); the
    model is compiled once per case, as in benchmarks/bench_satellite.py.
  * bare: ``mujoco.mj_step(m, d, nstep)`` on the same compiled model after the scenario's [plant] changes
    (``prepare_plant``), from the scenario's initial state, zero controls, nstep = control period / timestep,
    as many batches as mjatt has control periods.
  * Basilisk: only ``ExecuteSimulation()``; building the simulation and ``InitializeSimulation()`` are
    reported separately as its setup time.  Closed loop on the same satellite (see ``basilisk_satellite``).
  * RotorPy: only its ``rotorpy.simulate.simulate`` loop (what ``Environment.run`` calls, minus the
    plotting helper); building vehicle, controller and environment is its setup time (see ``rotorpy_crazyflie``).
  * mjatt batch: one whole ``mjatt.batch.simulate_batch(scenarios, nthread=T, keep_signals=False)`` call,
    set-up included (each case's plant, law and reference, the ``mujoco.batch.Batch``) and each case's
    metrics.  Per 1 ms control period: the QuadLQR law (controllers/, numpy) on every case's state (per
    case in Python, or one evaluation over the case axis: the check line prints the engine's word),
    then ``Batch.step`` of all cases, one MuJoCo RK4 step of the model's 1 ms timestep
    (models_xml/crazyflie.xml: rotor speeds as first-order actuator lags), in C on T threads; then the
    divergence checks and the streaming metrics.
  * RotorPy batch: only the ``rotorpy.simulate.simulate_batch`` call (``rotorpy_crazyflie_batch`` builds its
    arguments: setup time).  Per step of t_step = 1 ms (law and physics at one rate, so the law runs at
    1 kHz as mjatt's): safety checks (speed, rate, the ±3 m world box); ``BatchedMultirotor.step`` = one
    torchdiffeq ``rk4`` step of t_step over the 20-element state (position, velocity, quaternion, body
    rate, wind, rotor speeds with RotorPy's first-order motor lag), with ``aero=True`` as the single peer
    (every aero coefficient is 0, see ``rotorpy_params``: the drag terms are computed and add zero);
    ``BatchedSE3Control`` on the mjatt square (``_MjattBatchReference``); one more derivative evaluation and
    two IMU samples (``statedot``, ``imu.measurement``: simulate_batch always does these) and the step's
    state, control, flat outputs and IMU samples appended to its history (it keeps the whole run: about
    0.15 MB per step at 256 drones, ~1.5 GB for 10 s, and as much again while it merges the
    history at the end; mjatt keeps none of it).  torch on the CPU, ``torch.set_num_threads(T)``
    (printed); float64 state, torch's default float32 for the derivative vector that RotorPy's
    ``_s_dot_fn`` packs (left as shipped).
    Differences that stay: the laws differ (RotorPy's SE3 geometric controller with its default gains,
    mjatt's QuadLQR of paper 001), so the rms tracking errors in the check line differ too; RotorPy's
    rotor speed is an ODE state in its RK4, mjatt's a MuJoCo filter actuator; RotorPy's law and physics
    are torch operations over the batch on CPU threads (per-operation overhead dominates at small
    batches), mjatt's physics is MuJoCo's C; and mjatt's wall includes its set-up while RotorPy's
    excludes it (so the printed ratio is, if anything, low for mjatt).

A peer whose package is absent (or fails to import) is skipped with the reason; ``pip install 'mjatt[bench]'``
would bring them (extra: bsk>=2.12, rotorpy[batched]>=3.0), after a CPU torch for the batched peer
(``pip install torch --index-url https://download.pytorch.org/whl/cpu``; a plain ``pip install torch`` brings
a CUDA build).  Per case the script prints each column, the ratios (mjatt/bare, mjatt/Basilisk,
mjatt/RotorPy, mjatt_batch/rotorpy_batch; > 1 means mjatt simulates faster) and a sanity line showing that
mjatt and the peer fly the same kind of manoeuvre; then one summary line with the load average.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import statistics
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np

from mjatt.models import load_model
from mjatt.runner import control_steps, prepare_plant, simulate
from mjatt.scenario import load_scenario

INSTALL_HINT = "pip install 'mjatt[bench]'"


# ---- peers: availability ------------------------------------------------------------------------------------
#: torch first, as a CPU build: a plain ``pip install torch`` on Linux brings a multi-GB CUDA build
TORCH_HINT = f"pip install torch --index-url https://download.pytorch.org/whl/cpu, then {INSTALL_HINT}"


def _probe(import_fn, top: str | tuple[str, ...], hint: str = INSTALL_HINT) -> str:
    """'' when the peer imports, else why not ('not installed (...)' or 'import failed: ...')."""
    tops = (top,) if isinstance(top, str) else top
    try:
        import_fn()
    except ModuleNotFoundError as e:
        if e.name and e.name.split(".")[0] in tops:
            return f"not installed: {e.name.split('.')[0]} ({hint})"
        return f"import failed: {e!r}"
    except Exception as e:  # a broken binary wheel, a missing shared library, ...
        return f"import failed: {e!r}"
    return ""


def _import_basilisk():
    from Basilisk.architecture import bskLogging, messaging  # noqa: F401
    from Basilisk.fswAlgorithms import attTrackingError, inertial3D, mrpFeedback, rwMotorTorque  # noqa: F401
    from Basilisk.simulation import reactionWheelStateEffector, simpleNav, spacecraft, svIntegrators  # noqa: F401
    from Basilisk.utilities import SimulationBaseClass, macros, simIncludeRW  # noqa: F401

    # Basilisk warns (once per build) that u_max <= 0 means unlimited wheel torque: that is the choice here.
    bskLogging.setDefaultLogLevel(bskLogging.BSK_ERROR)


def _import_rotorpy():
    from rotorpy.controllers.quadrotor_control import SE3Control  # noqa: F401
    from rotorpy.environments import Environment  # noqa: F401
    from rotorpy.simulate import simulate as _sim  # noqa: F401
    from rotorpy.vehicles.crazyflie_params import quad_params  # noqa: F401
    from rotorpy.vehicles.multirotor import Multirotor  # noqa: F401


def _import_rotorpy_batch():
    # rotorpy imports torch, torchdiffeq and roma inside a try (its single simulator runs without them):
    # import them here so that a missing one is named, not met as a NameError mid-run
    import roma  # noqa: F401
    import torch  # noqa: F401
    import torchdiffeq  # noqa: F401
    from rotorpy.controllers.quadrotor_control import BatchedSE3Control  # noqa: F401
    from rotorpy.sensors.imu import BatchedImu  # noqa: F401
    from rotorpy.simulate import simulate_batch as _sim  # noqa: F401
    from rotorpy.vehicles.multirotor import BatchedMultirotor, BatchedMultirotorParams  # noqa: F401
    from rotorpy.wind.default_winds import BatchedNoWind  # noqa: F401


PEERS = {"basilisk": ("Basilisk", _import_basilisk, "Basilisk", INSTALL_HINT),
         "rotorpy": ("RotorPy", _import_rotorpy, "rotorpy", INSTALL_HINT),
         "rotorpy_batch": ("RotorPy batched", _import_rotorpy_batch, ("rotorpy", "torch", "torchdiffeq", "roma"),
                           TORCH_HINT)}


def _version(dist: str) -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version(dist)
    except PackageNotFoundError:
        return "?"


# ---- Basilisk: the satellite-pd slew, closed loop -------------------------------------------------------------
#: thesis PD gains (controllers/pd.py), per axis
THESIS_KP = (16.6086, 20.9914, 43.3096)
THESIS_KD = (99.0545, 149.493, 196.867)


def basilisk_params(sc, model) -> dict:
    """Basilisk parameters for the satellite-pd scenario ``sc`` on its compiled ``model`` (documented in
    ``basilisk_satellite``)."""
    m, adapter = prepare_plant(sc, model)
    # bus + wheel transverse inertia (models_xml/satellite.xml), diag(50, 75, 100); bus_inertia() is its name
    # in mjatt before 0.2 (so that this script can also measure an older checkout: PYTHONPATH=<checkout>)
    J = adapter.inertia() if hasattr(adapter, "inertia") else adapter.bus_inertia()
    Is = adapter.spin_inertia  # 0.7259e-4 each
    kp = np.asarray(sc.controller.get("kp", THESIS_KP), float)
    kd = np.asarray(sc.controller.get("kd", THESIS_KD), float)
    q = np.asarray(sc.initial["quat"], float)  # w, x, y, z (body -> world)
    q = q / np.linalg.norm(q)
    if q[0] < 0:
        q = -q
    return {"J": J, "Is": Is, "I_hub": J + np.diag(Is), "sigma0": q[1:] / (1.0 + q[0]),
            "omega0": np.asarray(sc.initial["omega"], float), "h_w0": np.asarray(sc.initial["h_w"], float),
            "K": 4.0 * float(np.mean(kp)), "P": float(np.mean(kd)), "dt": float(m.opt.timestep)}


def basilisk_satellite(p: dict, duration: float, fsw_dt: float):
    """Build (not run) the Basilisk closed loop of satellite-pd (``p``: :func:`basilisk_params`); returns
    (sim, attitude-error log, keep-alive).

    Template: Basilisk's examples/scenarioAttitudeFeedbackRW.py (no gravity, no orbit, no voltage I/O).
      * Spacecraft hub, RK4 (svIntegratorRK4) at the model timestep (1 ms), mass 120 kg.
        Hub inertia I_hub = J + I_s·1 = diag(50.0000726, 75.0000726, 100.0000726) kg m².  Basilisk's
        *balanced* wheel adds no mass properties of its own (reactionWheelStateEffector.cpp: only the
        fully coupled jitter model adds effProps), and its equations (matrixD −= J_s ĝ ĝᵀ, h = J_s(ĝ·ω + Ω))
        take the hub inertia to hold the whole wheel inertia, spin axis included.  mjatt's J = bus + wheel
        transverse inertia (no spin inertia), so the hub gets J plus the spin inertia: the two then have the
        same total angular momentum J ω + Σ I_s (ĝ·ω + Ω) ĝ, i.e. the same rigid-body dynamics.
      * Three balanced wheels ("custom", J_s = 0.7259e-4 kg m²) along body x, y, z at the origin; no torque
        or speed limit (satellite-pd has saturation = false); initial wheel speeds Ω_i = h_w,i/I_s − ω_i
        relative to the bus (zero absolute wheel momentum for h_w = 0, as in mjatt's keyframe).
        mjatt's wheel motor has a 0.1 s first-order lag; Basilisk's wheel applies the command at once.
      * Initial attitude σ_BN = q_v/(1 + q_w) from mjatt's w-first body→world quaternion (0.5, 0.5, 0.5, 0.5)
        → σ = (1/3, 1/3, 1/3); ω_BN(0) from [initial] omega (body frame).
      * FSW task at ``fsw_dt``: simpleNav (no noise) → inertial3D (σ_R0N = 0: identity target) →
        attTrackingError → mrpFeedback → rwMotorTorque (control axes = body axes) → the RW effector.
      * mrpFeedback: L = −(K σ_BR + P ω_BR), Ki = −1 (no integral), controlLawType 0 (with ω_RN = 0 no
        gyroscopic feed-forward: a plain PD like the thesis's T = 2 K_P q_e + K_D ω_e).  Its K and P are
        scalars: K = 4 · mean(K_P) = 107.88 N m (2 K_P q_e ≈ 4 K_P σ for small errors, since q_v ≈ 2σ) and
        P = mean(K_D) = 148.47 N m s.  The per-axis thesis gains have no exact scalar equivalent, so the
        axes settle somewhat differently from mjatt's; both start from the same 120° error.
    """
    from Basilisk.architecture import messaging
    from Basilisk.fswAlgorithms import attTrackingError, inertial3D, mrpFeedback, rwMotorTorque
    from Basilisk.simulation import reactionWheelStateEffector, simpleNav, spacecraft, svIntegrators
    from Basilisk.utilities import SimulationBaseClass, macros, simIncludeRW

    sim = SimulationBaseClass.SimBaseClass()
    sim.SetProgressBar(False)
    proc = sim.CreateNewProcess("proc")
    proc.addTask(sim.CreateNewTask("dyn", macros.sec2nano(p["dt"])))
    proc.addTask(sim.CreateNewTask("fsw", macros.sec2nano(fsw_dt)))

    sat = spacecraft.Spacecraft()
    sat.ModelTag = "satellite"
    sat.hub.mHub = 120.0
    sat.hub.r_BcB_B = [[0.0], [0.0], [0.0]]
    sat.hub.IHubPntBc_B = p["I_hub"].tolist()
    sat.hub.sigma_BNInit = [[float(x)] for x in p["sigma0"]]
    sat.hub.omega_BN_BInit = [[float(x)] for x in p["omega0"]]
    integrator = svIntegrators.svIntegratorRK4(sat)
    sat.setIntegrator(integrator)
    sim.AddModelToTask("dyn", sat, 1)

    factory = simIncludeRW.rwFactory()
    for i in range(3):
        axis = [0.0, 0.0, 0.0]
        axis[i] = 1.0
        omega_rel = p["h_w0"][i] / p["Is"][i] - p["omega0"][i]  # rad/s, relative to the bus
        factory.create("custom", axis, Js=float(p["Is"][i]), Omega=float(omega_rel / macros.RPM),
                       useMaxTorque=False, RWModel=messaging.BalancedWheels)
    wheels = reactionWheelStateEffector.ReactionWheelStateEffector()
    wheels.ModelTag = "wheels"
    factory.addToSpacecraft(wheels.ModelTag, wheels, sat)
    sim.AddModelToTask("dyn", wheels, 2)

    nav = simpleNav.SimpleNav()
    nav.ModelTag = "nav"
    sim.AddModelToTask("fsw", nav)
    target = inertial3D.inertial3D()
    target.ModelTag = "target"
    target.sigma_R0N = [0.0, 0.0, 0.0]
    sim.AddModelToTask("fsw", target)
    err = attTrackingError.attTrackingError()
    err.ModelTag = "attError"
    sim.AddModelToTask("fsw", err)
    ctl = mrpFeedback.mrpFeedback()
    ctl.ModelTag = "mrpFeedback"
    ctl.K, ctl.P, ctl.Ki, ctl.integralLimit = p["K"], p["P"], -1.0, 0.0
    sim.AddModelToTask("fsw", ctl)
    motor = rwMotorTorque.rwMotorTorque()
    motor.ModelTag = "rwMotorTorque"
    motor.controlAxes_B = [1, 0, 0, 0, 1, 0, 0, 0, 1]
    sim.AddModelToTask("fsw", motor)

    vc_msg = messaging.VehicleConfigMsg().write(
        messaging.VehicleConfigMsgPayload(ISCPntB_B=p["I_hub"].flatten().tolist()))
    rw_msg = factory.getConfigMessage()
    nav.scStateInMsg.subscribeTo(sat.scStateOutMsg)
    err.attNavInMsg.subscribeTo(nav.attOutMsg)
    err.attRefInMsg.subscribeTo(target.attRefOutMsg)
    ctl.guidInMsg.subscribeTo(err.attGuidOutMsg)
    ctl.vehConfigInMsg.subscribeTo(vc_msg)
    ctl.rwParamsInMsg.subscribeTo(rw_msg)
    ctl.rwSpeedsInMsg.subscribeTo(wheels.rwSpeedOutMsg)
    motor.rwParamsInMsg.subscribeTo(rw_msg)
    motor.vehControlInMsg.subscribeTo(ctl.cmdTorqueOutMsg)
    wheels.rwMotorCmdInMsg.subscribeTo(motor.rwMotorTorqueOutMsg)

    # 30 samples of the attitude error over the run, for the sanity line (negligible next to the run)
    every = max(1, round(duration / 30 / fsw_dt)) * fsw_dt
    log = err.attGuidOutMsg.recorder(macros.sec2nano(every))
    sim.AddModelToTask("fsw", log)
    sim.InitializeSimulation()
    sim.ConfigureStopTime(macros.sec2nano(duration))
    return sim, log, (sat, integrator, factory, wheels, nav, target, err, ctl, motor, vc_msg, rw_msg)


# ---- RotorPy: the Crazyflie on the same square ------------------------------------------------------------------
def rotorpy_params() -> dict:
    """RotorPy quad_params with the paper-001 Crazyflie constants (mjatt/vehicles/crazyflie/paper.py).

    RotorPy's own Crazyflie dict (rotorpy.vehicles.crazyflie_params) is the base; replaced: mass 0.028 kg,
    inertia diag(16.571710e-6, 16.655602e-6, 29.261652e-6) kg m², rotor positions (±a, ±a, 0) with
    a = 0.046 m in the rotor order and spin directions of paper eq 4 (r1 = (a, −a), r2 = (−a, −a),
    r3 = (−a, a), r4 = (a, a); directions −1, +1, −1, +1), k_eta = K_F = 1.61e-8 N s², k_m = κ K_F =
    9.66e-11 N m s², motor time constant 0.05 s, rotor speed 0..3050 rad/s.  Rotor drag, induced inflow,
    flapping and translational drag are set to 0 (mjatt's Crazyflie model has none).  The SE3 controller's
    gains are RotorPy's defaults (kp_pos (6.5, 6.5, 15), kd_pos (4, 4, 9), kp_att 310, kd_att 57).
    """
    from mjatt.vehicles.crazyflie import paper as Q
    from rotorpy.vehicles.crazyflie_params import quad_params

    a = Q.ARM
    params = dict(quad_params)
    params.update(mass=Q.MASS, Ixx=Q.INERTIA[0], Iyy=Q.INERTIA[1], Izz=Q.INERTIA[2], Ixy=0.0, Iyz=0.0, Ixz=0.0,
                  rotor_pos={"r1": np.array([a, -a, 0.0]), "r2": np.array([-a, -a, 0.0]),
                             "r3": np.array([-a, a, 0.0]), "r4": np.array([a, a, 0.0])},
                  rotor_directions=np.array([-1, 1, -1, 1]), k_eta=Q.KF, k_m=Q.KAPPA * Q.KF, tau_m=Q.T_ROT,
                  rotor_speed_min=Q.OMEGA_MIN, rotor_speed_max=Q.OMEGA_MAX,
                  c_Dx=0.0, c_Dy=0.0, c_Dz=0.0, k_d=0.0, k_z=0.0, k_flap=0.0, k_h=0.0, motor_noise_std=0.0)
    return params


class _MjattReference:
    """mjatt's scenario reference (the 1 m minimum-jerk square) as a RotorPy trajectory (flat outputs)."""

    def __init__(self, ref):
        self.ref = ref

    def update(self, t):
        p = self.ref(float(t))
        zero = np.zeros(3)
        return {"x": p.pos, "x_dot": p.vel, "x_ddot": p.acc, "x_dddot": zero, "x_ddddot": zero,
                "yaw": p.yaw, "yaw_dot": p.yaw_rate, "yaw_ddot": p.yaw_acc}


def rotorpy_crazyflie(sc, rate: float):
    """Build RotorPy's Crazyflie (paper-001 constants), SE3Control and Environment at ``rate`` Hz, hovering
    at the scenario's start point (rotors at hover speed), tracking mjatt's own square reference."""
    from rotorpy.controllers.quadrotor_control import SE3Control
    from rotorpy.environments import Environment
    from rotorpy.vehicles.multirotor import Multirotor

    params = rotorpy_params()
    hover = math.sqrt(params["mass"] * 9.81 / (4 * params["k_eta"]))
    x0 = {"x": np.asarray(sc.initial["pos"], float), "v": np.asarray(sc.initial["vel"], float),
          "q": np.array([0.0, 0.0, 0.0, 1.0]), "w": np.asarray(sc.initial["omega"], float),
          "wind": np.zeros(3), "rotor_speeds": np.full(4, hover)}
    vehicle = Multirotor(params, initial_state=x0)
    controller = SE3Control(params)
    return Environment(vehicle=vehicle, controller=controller, trajectory=_MjattReference(sc.make_reference()),
                       sim_rate=rate)


class _MjattBatchReference:
    """mjatt's square for a batch of drones that fly it in step, as RotorPy's batched trajectory interface.

    simulate_batch starts every drone at t = 0 (no start_times), so the one reference is evaluated once per
    step and broadcast to (n, 3).  Each call returns new tensors: simulate_batch keeps every step's dict in
    its history, so a buffer reused between steps (as rotorpy's own BatchedTrajectory does) would be
    overwritten there."""

    def __init__(self, ref, n: int):
        self.ref, self.n = ref, n

    def update(self, t):
        import torch

        p = self.ref(float(np.max(t)))

        def rows(v):
            return torch.as_tensor(np.asarray(v, float)).expand(self.n, 3)

        def col(v):
            return torch.full((self.n,), float(v), dtype=torch.double)

        zero = rows(np.zeros(3))
        return {"x": rows(p.pos), "x_dot": rows(p.vel), "x_ddot": rows(p.acc), "x_dddot": zero, "x_ddddot": zero,
                "yaw": col(p.yaw), "yaw_dot": col(p.yaw_rate), "yaw_ddot": col(p.yaw_acc)}


def rotorpy_crazyflie_batch(scenarios) -> dict:
    """The arguments of ``rotorpy.simulate.simulate_batch`` (all but t_final, t_step, safety_margin) for one
    drone per scenario: :func:`rotorpy_params` for every drone, each case's initial state (rotors at hover
    speed), ``BatchedMultirotor(aero=True, integrator="rk4")`` on the CPU, ``BatchedSE3Control`` with
    RotorPy's default gains, its default ``BatchedImu``, no wind, and the free world that RotorPy's
    Environment builds (bounds ±3 m).  Every case must fly the same reference (checked)."""
    import torch
    from rotorpy.controllers.quadrotor_control import BatchedSE3Control
    from rotorpy.sensors.imu import BatchedImu
    from rotorpy.vehicles.multirotor import BatchedMultirotor, BatchedMultirotorParams
    from rotorpy.wind.default_winds import BatchedNoWind
    from rotorpy.world import World

    if len({json.dumps(sc.reference, sort_keys=True) for sc in scenarios}) != 1:
        raise ValueError("the batched RotorPy peer needs every case on the same reference")
    n, cpu = len(scenarios), torch.device("cpu")
    params = rotorpy_params()
    hover = math.sqrt(params["mass"] * 9.81 / (4 * params["k_eta"]))

    def rows(key, convert=np.asarray):
        return torch.tensor(np.array([convert(np.asarray(sc.initial[key], float)) for sc in scenarios]),
                            dtype=torch.double)

    x0 = {"x": rows("pos"), "v": rows("vel"), "w": rows("omega"),
          "q": rows("quat", lambda q: np.roll(q / np.linalg.norm(q), -1)),  # mjatt w-first → RotorPy's [i, j, k, w]
          "wind": torch.zeros(n, 3, dtype=torch.double), "rotor_speeds": torch.full((n, 4), hover, dtype=torch.double)}
    batch_params = BatchedMultirotorParams([params] * n, n, cpu)
    return {"world": World.empty((-3.0, 3.0, -3.0, 3.0, -3.0, 3.0)), "initial_states": x0,
            "vehicles": BatchedMultirotor(batch_params, n, x0, cpu, aero=True, integrator="rk4"),
            "controller": BatchedSE3Control(batch_params, n, cpu),
            "trajectories": _MjattBatchReference(scenarios[0].make_reference(), n),
            "wind_profile": BatchedNoWind(n), "imu": BatchedImu(n, device=cpu)}


def batch_scenarios(case, duration: float, drones: int) -> list:
    """``drones`` cases of ``case.scenario`` at ``duration``: initial position ±0.1 m (seed 1), as
    benchmarks/bench_sweep.py's crazyflie-1khz sweep."""
    from mjatt.sweep import sweep_from_dict

    spec = sweep_from_dict({"base": case.scenario, "cases": drones, "seed": 1,
                            "overrides": [f"duration={duration!r}", *case.overrides],
                            "dispersions": {"initial.pos": {"low": [-0.1, -0.1, 0.9], "high": [0.1, 0.1, 1.1]}}},
                           source=f"bench_peers:{case.id}")
    return [spec.scenario(i) for i in range(drones)]


# ---- columns ------------------------------------------------------------------------------------------------------
@dataclass
class Column:
    key: str  # "mjatt_rec", "mjatt", "bare", "basilisk", "rotorpy"
    label: str
    run: object  # () -> dict(wall, sim, setup?, check?)
    walls: list = field(default_factory=list)
    sims: list = field(default_factory=list)
    setups: list = field(default_factory=list)
    check: dict = field(default_factory=dict)


@dataclass
class Case:
    id: str
    title: str
    scenario: str
    duration: float
    quick: float
    overrides: tuple = ()
    basilisk_fsw: float | None = None
    rotorpy: bool = False
    batch: bool = False  # mjatt's batched engine against RotorPy's batched simulator (setup_batch_case)
    columns: list = field(default_factory=list)
    skipped: dict = field(default_factory=dict)
    info: str = ""


CASES = [
    Case("satellite-100hz", "satellite-pd, control 100 Hz", "satellite-pd", 150.0, 15.0, (), basilisk_fsw=0.01),
    Case("satellite-1khz", "satellite-pd, control 1 kHz", "satellite-pd", 150.0, 15.0, ("control_rate=1000.0",),
         basilisk_fsw=0.001),
    Case("crazyflie-1khz", "crazyflie-lqr-square, control 1 kHz (shipped)", "crazyflie-lqr-square", 10.0, 4.0),
    Case("crazyflie-100hz", "crazyflie-lqr-square, control 100 Hz", "crazyflie-lqr-square", 10.0, 4.0,
         ("control_rate=100.0",), rotorpy=True),
    Case("hypersonic", "hypersonic-ippdsc-small-platform", "hypersonic-ippdsc-small-platform", 10.0, 2.0),
    Case("crazyflie-batch", "crazyflie-lqr-square batched, control 1 kHz (shipped)", "crazyflie-lqr-square",
         10.0, 0.5, batch=True),
]


def _at(times, values, ts):
    return [float(values[min(np.searchsorted(times, t - 1e-9), len(values) - 1)]) for t in ts]


def setup_batch_case(case: Case, quick: bool, peers: dict, drones: int, threads: int,
                     duration: float | None = None) -> None:
    """Columns of the batched case: ``drones`` cases in mjatt's batched engine and in RotorPy's (one round
    each = one whole batch); a column's "sim" is drone-seconds (every case's simulated time, summed)."""
    from mjatt.batch import simulate_batch as mjatt_batch

    dur = duration if duration is not None else case.quick if quick else case.duration
    scenarios = batch_scenarios(case, dur, drones)
    sc = scenarios[0]
    model = load_model(sc.model)
    steps = control_steps(sc, model)
    case.info = (f"{drones} drones x {dur:g} s, law at {sc.control_rate:g} Hz, {steps} physics step"
                 f"{'s' if steps > 1 else ''} of {model.opt.timestep:g} s per period; sim-s = drone-seconds")

    def mjb():
        t0 = time.perf_counter()
        rs = mjatt_batch(scenarios, nthread=threads, progress=False, keep_signals=False)
        wall = time.perf_counter() - t0
        bad = [r for r in rs if r.status != "completed"]
        if bad:
            raise RuntimeError(f"{case.id}: {len(bad)} mjatt batch cases not completed: {bad[0].message}")
        rms = [r.metrics["rms_pos_error"] for r in rs]
        return {"wall": wall, "sim": sum(float(r.times[-1]) for r in rs),
                "check": {"rms_pos_error": float(np.mean(rms)), "rms_pos_error_max": float(np.max(rms)),
                          "engine": rs[0].extra.get("engine", "")}}

    case.columns = [Column("mjatt_batch", f"mjatt batch, MuJoCo RK4, nthread {threads}", mjb)]
    if peers["rotorpy_batch"]:
        case.skipped["rotorpy_batch"] = peers["rotorpy_batch"]
        return
    import torch

    torch.set_num_threads(threads)
    case.info += f"; torch {torch.__version__}, torch.get_num_threads() = {torch.get_num_threads()}"
    t_step = 1.0 / sc.control_rate  # RotorPy steps law and physics together: one rk4 step per law sample

    def rpb():
        from rotorpy.simulate import simulate_batch as rp_batch

        t0 = time.perf_counter()
        args = rotorpy_crazyflie_batch(scenarios)
        t1 = time.perf_counter()
        out = rp_batch(**args, t_final=np.full(drones, dur), t_step=t_step, safety_margin=0.25, terminate=False)
        t2 = time.perf_counter()
        tt, state, flat, exits = out[0], out[1], out[3], out[6]
        rms = np.sqrt(np.mean(np.linalg.norm(state["x"] - flat["x"], axis=-1) ** 2, axis=0))  # per drone
        names, counts = np.unique([e.name for e in exits], return_counts=True)
        return {"wall": t2 - t1, "setup": t1 - t0, "sim": float(np.sum(tt[-1])),
                "check": {"rms_pos_error": float(np.mean(rms)), "rms_pos_error_max": float(np.max(rms)),
                          "exit": ", ".join(f"{k} x{c}" for k, c in zip(names, counts))}}
    case.columns.append(Column("rotorpy_batch", f"RotorPy batch, torch rk4 {t_step * 1e3:g} ms, "
                                                f"{torch.get_num_threads()} thr", rpb))


def setup_case(case: Case, quick: bool, tmp: Path, peers: dict, drones: int = 256, threads: int = 1,
               batch_duration: float | None = None) -> None:
    if case.batch:
        setup_batch_case(case, quick, peers, drones, threads, batch_duration)
        return
    dur = case.quick if quick else case.duration
    sc = load_scenario(case.scenario, overrides=[f"duration={dur!r}", *case.overrides])
    model = load_model(sc.model)
    steps = control_steps(sc, model)
    n = sc.n_samples
    case.info = (f"{dur:g} s, {n} control periods of {steps} step{'s' if steps > 1 else ''} "
                 f"(dt = {model.opt.timestep:g} s)")
    rrd = tmp / f"{case.id}.rrd"
    check_times = [0.0, 0.1 * dur, 0.2 * dur, dur]

    def mjatt_run(out):
        def run():
            t0 = time.perf_counter()
            r = simulate(sc, model=model, out=out, progress=False)
            wall = time.perf_counter() - t0
            if r.status != "completed":
                raise RuntimeError(f"{case.id}: mjatt run {r.status}: {r.message}")
            chk = {k: r.metrics[k] for k in ("final_error_angle", "rms_pos_error", "rms_alpha") if k in r.metrics}
            if "error_angle" in r.signals:
                chk["error_deg_at"] = dict(zip([f"{t:g}" for t in check_times],
                                               np.degrees(_at(r.times, r.signals["error_angle"], check_times))))
            if out is not None:
                chk["rrd_bytes"] = Path(out).stat().st_size
            return {"wall": wall, "sim": float(r.times[-1]), "check": chk}
        return run

    m_bare, adapter = prepare_plant(sc, model)

    def bare():
        d = mujoco.MjData(m_bare)
        adapter.set_initial(d, sc.initial)
        mujoco.mj_forward(m_bare, d)
        t0 = time.perf_counter()
        for _ in range(n):
            mujoco.mj_step(m_bare, d, steps)
        wall = time.perf_counter() - t0
        return {"wall": wall, "sim": float(d.time), "check": {"finite": bool(np.all(np.isfinite(d.qvel)))}}

    cb = " (no passive callback)" if case.id == "hypersonic" else ""
    case.columns = [Column("mjatt_rec", "mjatt + recording", mjatt_run(rrd)),
                    Column("mjatt", "mjatt, no recording", mjatt_run(None)),
                    Column("bare", f"bare mj_step, {steps}-step batches{cb}", bare)]

    if case.basilisk_fsw is not None:
        if peers["basilisk"]:
            case.skipped["basilisk"] = peers["basilisk"]
        else:
            fsw = case.basilisk_fsw
            bsk_params = basilisk_params(sc, model)

            def bsk():
                t0 = time.perf_counter()
                sim, log, keep = basilisk_satellite(bsk_params, dur, fsw)
                t1 = time.perf_counter()
                sim.ExecuteSimulation()
                t2 = time.perf_counter()
                sig = np.array(log.sigma_BR)
                tt = np.asarray(log.times()) * 1e-9
                ang = np.degrees(4.0 * np.arctan(np.linalg.norm(sig, axis=1)))
                final = sim.TotalSim.CurrentNanos * 1e-9
                del keep
                return {"wall": t2 - t1, "setup": t1 - t0, "sim": final,
                        "check": {"final_error_angle": float(ang[-1]),
                                  "error_deg_at": dict(zip([f"{t:g}" for t in check_times], _at(tt, ang, check_times)))}}
            case.columns.append(Column("basilisk", f"Basilisk, RK4 1 ms, FSW {fsw * 1e3:g} ms", bsk))
    if case.rotorpy:
        if peers["rotorpy"]:
            case.skipped["rotorpy"] = peers["rotorpy"]
        else:
            rate = sc.control_rate

            def rp():
                from rotorpy.simulate import simulate as rp_simulate

                t0 = time.perf_counter()
                env = rotorpy_crazyflie(sc, rate)
                t1 = time.perf_counter()
                out = rp_simulate(env.world, env.vehicle.initial_state, env.vehicle, env.controller, env.trajectory,
                                  env.wind_profile, env.imu, env.mocap, env.estimator, dur, 1.0 / rate,
                                  env.safety_margin, False, terminate=False)
                t2 = time.perf_counter()
                tt, state, flat, status = out[0], out[1], out[3], out[8]
                e = np.linalg.norm(state["x"] - flat["x"], axis=1)
                return {"wall": t2 - t1, "setup": t1 - t0, "sim": float(tt[-1]),
                        "check": {"rms_pos_error": float(np.sqrt(np.mean(e ** 2))), "exit": status.name}}
            case.columns.append(Column("rotorpy", f"RotorPy SE3, {rate:g} Hz loop (RK45 per step)", rp))


def med(xs):
    return statistics.median(xs) if xs else float("nan")


def rate(col: Column) -> float:
    return med(col.sims) / med(col.walls)


def ratios(case: Case) -> dict:
    cols = {c.key: c for c in case.columns}
    out = {}
    if "mjatt_batch" in cols and "rotorpy_batch" in cols:
        out["mjatt_batch/rotorpy_batch"] = rate(cols["mjatt_batch"]) / rate(cols["rotorpy_batch"])
    for ref in ("bare", "basilisk", "rotorpy"):
        if ref in cols:
            for ours in ("mjatt", "mjatt_rec"):
                out[f"{ours}/{ref}"] = rate(cols[ours]) / rate(cols[ref])
    return out


def sanity(case: Case) -> str:
    cols = {c.key: c for c in case.columns}
    if "mjatt_batch" in cols:
        m = cols["mjatt_batch"].check
        s = (f"rms position error on the square, mean (max) over the drones: mjatt (quad_lqr; engine: "
             f"{m['engine']}) {1e3 * m['rms_pos_error']:.2f} ({1e3 * m['rms_pos_error_max']:.2f}) mm")
        if "rotorpy_batch" in cols:
            r = cols["rotorpy_batch"].check
            s += (f"; RotorPy (SE3) {1e3 * r['rms_pos_error']:.2f} ({1e3 * r['rms_pos_error_max']:.2f}) mm, "
                  f"exit {r['exit']}")
        return s
    m = cols["mjatt"].check
    if "error_deg_at" in m:
        def fmt(chk):
            return " / ".join(f"{v:.3g}" for v in chk["error_deg_at"].values())
        ts = " / ".join(f"{t} s" for t in m["error_deg_at"])
        s = f"attitude error at {ts} [deg]: mjatt {fmt(m)}"
        if "basilisk" in cols:
            b = cols["basilisk"].check
            vals = list(b["error_deg_at"].values())
            s += f"; Basilisk {fmt(b)} ({'decays' if vals[-1] < vals[0] else 'DOES NOT DECAY'})"
        return s
    if "rms_pos_error" in m:
        s = f"rms position error on the square: mjatt (quad_lqr) {1e3 * m['rms_pos_error']:.2f} mm"
        if "rotorpy" in cols:
            r = cols["rotorpy"].check
            s += f"; RotorPy (SE3) {1e3 * r['rms_pos_error']:.2f} mm, exit {r['exit']}"
        return s
    if "rms_alpha" in m:
        return f"mjatt rms alpha tracking error {m['rms_alpha']:.3g} rad; bare state finite: {cols['bare'].check['finite']}"
    return ""


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog="\n".join(__doc__.splitlines()[5:22]))
    ap.add_argument("--repeat", type=int, default=3, help="timed rounds (after one warm-up round); medians reported")
    ap.add_argument("--cases", nargs="+", choices=[c.id for c in CASES], default=None, metavar="CASE",
                    help="subset of: " + ", ".join(c.id for c in CASES))
    ap.add_argument("--quick", action="store_true",
                    help="short durations (satellite 15 s, crazyflie 4 s, hypersonic 2 s, crazyflie-batch 0.5 s): "
                         "a smoke check")
    ap.add_argument("--json", action="store_true", help="print one JSON document instead of the tables")
    ap.add_argument("--batch-drones", type=int, default=256, metavar="N",
                    help="drones (cases) of the crazyflie-batch case, on both sides (default 256)")
    ap.add_argument("--batch-duration", type=float, default=None, metavar="S",
                    help="simulated seconds of every crazyflie-batch case, on both sides (default 10; --quick 0.5)")
    ap.add_argument("--batch-threads", type=int, default=None, metavar="T",
                    help="threads of both batches: mjatt's nthread and torch.set_num_threads (default: the CPUs "
                         "this process may use)")
    args = ap.parse_args(argv)
    if args.repeat < 1:
        ap.error("--repeat must be >= 1")
    if args.batch_drones < 1:
        ap.error("--batch-drones must be >= 1")
    if args.batch_duration is not None and not 0 < args.batch_duration < math.inf:
        ap.error("--batch-duration must be a positive number of seconds")
    cpus = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1
    threads = cpus if args.batch_threads is None else args.batch_threads
    if threads < 1:
        ap.error("--batch-threads must be >= 1")

    load0 = os.getloadavg()
    peers = {key: _probe(fn, top, hint) for key, (_, fn, top, hint) in PEERS.items()}
    cases = [c for c in CASES if args.cases is None or c.id in args.cases]
    tmp = Path(tempfile.mkdtemp(prefix="bench-peers-"))
    for c in cases:
        setup_case(c, args.quick, tmp, peers, args.batch_drones, threads, args.batch_duration)

    log = sys.stderr
    for rnd in range(args.repeat + 1):  # round 0: warm-up (imports, first-call costs), not kept
        for c in cases:
            for col in c.columns:
                r = col.run()
                if rnd == 0:
                    continue
                col.walls.append(r["wall"])
                col.sims.append(r["sim"])
                if "setup" in r:
                    col.setups.append(r["setup"])
                col.check = r.get("check", {})
        print(f"  round {rnd}/{args.repeat}{' (warm-up)' if rnd == 0 else ''} done", file=log, flush=True)
    load1 = os.getloadavg()
    for p in tmp.iterdir():
        p.unlink()
    tmp.rmdir()

    doc = {"machine": {"python": platform.python_version(), "platform": platform.platform(),
                       "cpus": cpus,
                       "load_average_start": load0, "load_average_end": load1},
           "versions": {"mujoco": mujoco.__version__, "mjatt": _version("mjatt"), "bsk": _version("bsk"),
                        "rotorpy": _version("rotorpy"), "torch": _version("torch")},
           "repeat": args.repeat, "quick": args.quick,
           "batch": {"drones": args.batch_drones, "duration": args.batch_duration, "threads": threads},
           "peers": {k: (v or "ok") for k, v in peers.items()}, "cases": []}
    for c in cases:
        doc["cases"].append({
            "id": c.id, "title": c.title, "scenario": c.scenario, "detail": c.info, "skipped": c.skipped,
            "columns": {col.key: {"label": col.label, "sim_s": med(col.sims), "wall_s_median": med(col.walls),
                                  "walls": col.walls, "sim_per_wall": rate(col),
                                  **({"setup_s_median": med(col.setups)} if col.setups else {}), "check": col.check}
                        for col in c.columns},
            "ratios": ratios(c), "sanity": sanity(c)})
    summary = summary_line(doc)
    doc["summary"] = summary
    if args.json:
        print(json.dumps(doc, indent=1, default=float))
        return 0

    print(f"bench_peers: {args.repeat} interleaved rounds (+1 warm-up), medians; {doc['machine']['cpus']} CPUs; "
          f"mujoco {mujoco.__version__}, bsk {doc['versions']['bsk']}, rotorpy {doc['versions']['rotorpy']}, "
          f"torch {doc['versions']['torch']}"
          + ("; --quick durations" if args.quick else ""))
    for name, why in peers.items():
        if why:
            print(f"{PEERS[name][0]}: {why}")
    for c, d in zip(cases, doc["cases"]):
        print(f"\n[{c.id}] {c.title}: {c.info}")
        print(f"  {'column':<54} {'sim-s/wall-s':>12} {'wall [s]':>9} {'setup [s]':>9}")
        for col in c.columns:
            setup = f"{med(col.setups):9.3f}" if col.setups else f"{'':>9}"
            print(f"  {col.label:<54} {rate(col):12.1f} {med(col.walls):9.3f} {setup}")
        for key, why in c.skipped.items():
            print(f"  {PEERS[key][0]}: {why}")
        print("  ratios (sim-s/wall-s of mjatt over the reference; >1: mjatt faster): "
              + (", ".join(f"{k.replace('mjatt_rec', 'mjatt+rec')} {v:.3f}" for k, v in d["ratios"].items())
                 or "none (no reference column)"))
        if d["sanity"]:
            print(f"  check: {d['sanity']}")
    print()
    print(summary)
    return 0


def summary_line(doc) -> str:
    parts = []
    bare = [c["ratios"]["mjatt/bare"] for c in doc["cases"] if "mjatt/bare" in c["ratios"]]
    bare_rec = [c["ratios"]["mjatt_rec/bare"] for c in doc["cases"] if "mjatt_rec/bare" in c["ratios"]]
    if bare:
        parts.append(f"mjatt/bare {min(bare):.2f}-{max(bare):.2f} (with recording {min(bare_rec):.2f}-{max(bare_rec):.2f})")
    for c in doc["cases"]:
        if "mjatt_batch/rotorpy_batch" in c["ratios"]:
            parts.append(f"mjatt-batch/RotorPy-batch {c['ratios']['mjatt_batch/rotorpy_batch']:.2f} [{c['id']}]")
        elif "rotorpy_batch" in c["skipped"]:
            parts.append(f"RotorPy batched skipped [{c['id']}]")
        for peer, name in (("basilisk", "Basilisk"), ("rotorpy", "RotorPy")):
            if f"mjatt/{peer}" in c["ratios"]:
                parts.append(f"mjatt/{name} {c['ratios'][f'mjatt/{peer}']:.2f} [{c['id']}]")
            elif peer in c["skipped"]:
                parts.append(f"{name} skipped [{c['id']}]")
    la0, la1 = doc["machine"]["load_average_start"], doc["machine"]["load_average_end"]
    return (f"summary: {'; '.join(parts)}; load average (1/5/15 min) {la0[0]:.2f} {la0[1]:.2f} {la0[2]:.2f} at start, "
            f"{la1[0]:.2f} {la1[1]:.2f} {la1[2]:.2f} at end")


if __name__ == "__main__":
    sys.exit(main())
