"""MuJoCo versus the analytic model (paper 001 eq 1–6), for the Crazyflie 2.0.

Three cases, each run in MuJoCo (:func:`mjatt.runner.simulate`, no recording) and in
:func:`mjatt.vehicles.crazyflie.analytic.simulate_quadrotor` (scipy DOP853, rtol 1e-12) with the same sample
instants (``scenario.sample_times()``), initial state (``scenario.initial``; thrust lag state m g/4
per rotor unless the scenario sets it), a fresh controller of the same law (``scenario.make_controller()``
— the cascades keep backward differences of the desired angles, so each engine needs its own), the same
moment-disturbance table (``sample_all(scenario.make_disturbances(), times, scenario.seed)``, exactly as
the runner builds it) and the plant parameters read from the model the runner flies
(:func:`mjatt.runner.prepare_plant`, :func:`model_params`):

* ``open_loop``: the ``quad_open_loop`` rotor profile from hover (the amplitudes of
  ``tests/test_crazyflie.py``: ±1.5e-3, ∓1.2e-3, 0.8e-3, 0.4e-3 N about m g/4), 1 s — the open loop is
  unstable, so the horizon is short; in that second the vehicle travels ~1 m and tilts ~50°, so the
  nonlinear terms (R(q) e₃ U1, ω × Iω) are really exercised;
* ``closed_loop_pd_square``: the shipped ``crazyflie-pd-square`` (PD cascade, 1 m square, 30 s);
* ``closed_loop_smc_square_noise``: the shipped ``crazyflie-smc-square-noise`` (SMC under the paper's
  band-limited moment noise, seed of the scenario).

Per case: max over the samples of ‖Δp‖ [m], ‖Δv‖ [m/s], the angle of q_mj⁻¹ ⊗ q_an [rad], ‖Δω‖ [rad/s]
and max |Δf| of the actual (lagged) rotor thrusts [N].

**Targets** (:data:`TARGETS`, per case): :data:`mjatt.analytic.TARGET_RULE` applied to :data:`MEASURED`,
the shipped model's deviations.  Both engines integrate the same equations (the MJCF reproduces eq 4
exactly and lags thrust with ``dyntype="filter"``, which RK4 integrates at 4th order), so what is left is
integration error: MuJoCo's fixed-step RK4 at h = 1 ms against DOP853 at rtol 1e-12 (the SMC uses second
differences of the desired angles, ×1/h² = 1e6, and the noise drives rates of ~1 rad/s, so its deviation
is the largest).  Modelling errors tried on the open loop change it by far more: inertia +0.01 % → 1e-4 m,
mass +0.01 % → 4e-4 m, T_rot +0.1 % → 1.7e-4 m, and the paper's Ω lag (eq 6) instead of the MJCF's thrust
lag → 6e-4 m.  The open-loop case re-runs that last one (``sensitivity_omega_lag``) every time: it must
exceed the targets, or the cross-check fails.  ``perturb`` (CLI ``--perturb KEY=VALUE``) applies scenario
overrides to the MuJoCo side only (the analytic side keeps the nominal model's parameters).

**Any multirotor model** (CLI ``--set model=...``, :func:`crosscheck_crazyflie` ``overrides``): the analytic
side takes the model's 4×N allocation, full inertia, per-actuator lags (none for a plain motor) and
disturbance frame; targets follow :data:`MODEL_TARGET_RULE` (10 × the model's own integration error);
MuJoCo's fluid forces are switched off for the cross-check (a note says so).
"""

from __future__ import annotations

import copy
import time

import mujoco
import numpy as np

from mjatt.vehicles.crazyflie.analytic import simulate_quadrotor
from mjatt.vehicles.crazyflie.paper import HOVER_THRUST
from mjatt.analytic import TARGET_RULE, judge, mujoco_reference, perturbed, target_from
from mjatt.rotations import attitude_error, error_angle
from mjatt.models import load_model
from mjatt.runner import prepare_plant, simulate
from mjatt.scenario import load_scenario, scenario_from_dict

__all__ = ["TARGETS", "MEASURED", "UNITS", "OPEN_LOOP_AMPLITUDE", "open_loop_scenario", "model_params", "compare_crazyflie_engines",
           "crosscheck_crazyflie", "format_crosscheck_crazyflie"]

#: max deviation of the shipped model per case (`mjatt crosscheck crazyflie --json`, shipped durations)
MEASURED = {
    "open_loop": {"pos": 6.39e-13, "vel": 5.59e-12, "angle": 9.8e-12, "rate": 1.92e-10, "thrust": 6.77e-13},
    "closed_loop_pd_square": {"pos": 4.2e-13, "vel": 1.96e-12, "angle": 1.15e-12, "rate": 5.23e-12, "thrust": 1.15e-14},
    "closed_loop_smc_square_noise": {"pos": 1.7e-10, "vel": 3.11e-10, "angle": 2.38e-10, "rate": 4.74e-09,
                                     "thrust": 7.73e-11},
}
#: case → quantity → target (:data:`mjatt.analytic.TARGET_RULE`)
TARGETS = {case: {k: target_from(v) for k, v in m.items()} for case, m in MEASURED.items()}
UNITS = {"pos": "m", "vel": "m/s", "angle": "rad", "rate": "rad/s", "thrust": "N"}

#: rotor sinusoid amplitudes of the open-loop case [N] (as in tests/test_crazyflie.py)
OPEN_LOOP_AMPLITUDE = (1.5e-3, -1.2e-3, 0.8e-3, 0.4e-3)

#: case → (shipped scenario or None for the open loop, description)
CASES = {
    "open_loop": (None, "quad_open_loop rotor sinusoids from hover"),
    "closed_loop_pd_square": ("crazyflie-pd-square", "PD cascade, 1 m square"),
    "closed_loop_smc_square_noise": ("crazyflie-smc-square-noise", "SMC, 1 m square, moment noise"),
}


def open_loop_scenario(duration: float = 1.0):
    """Hover at (0, 0, 1) m, open-loop rotor sinusoids, thrust clip on, no disturbance."""
    return scenario_from_dict({
        "name": "crosscheck-crazyflie-open-loop", "vehicle": "crazyflie", "model": "crazyflie",
        "duration": duration, "control_rate": 1000.0, "saturation": True,
        "initial": {"pos": [0.0, 0.0, 1.0], "vel": [0.0, 0.0, 0.0], "quat": [1.0, 0.0, 0.0, 0.0],
                    "omega": [0.0, 0.0, 0.0]},
        "controller": {"name": "quad_open_loop", "amplitude": list(OPEN_LOOP_AMPLITUDE)},
        "limits": {"max_rate": 50.0},
    })


def model_params(model: mujoco.MjModel, adapter, saturation: bool = True) -> dict:
    """The analytic model's keyword arguments, read from a compiled (prepared) multirotor model.

    mass = the body's mass, inertia = the full 3×3 tensor about the CoM in the body frame, mixer = the
    adapter's 4×N allocation (eq 4's M on the shipped model, bit for bit), T_rot per actuator from
    ``dynprm[0]`` (0: no lag), g = −gravity_z, thrust clip = the actuators' ctrlranges (None without
    saturation).  On the shipped model ``arm`` and ``kappa`` are eq 4's (its allocation is eq 4's).
    """
    ids = adapter.rotor_act
    r = adapter.rotor
    lagged = r.lag >= 0
    dyn = {mujoco.mjtDyn(int(model.actuator_dyntype[a])).name.removeprefix("mjDYN_").lower() for a in ids[lagged]}
    if dyn - {"filter"}:
        raise ValueError(f"rotor lag dyntype {sorted(dyn)}: the analytic thrust lag matches 'filter' only")
    if not np.all(adapter.rotor_gain == 1.0):
        raise ValueError("the analytic model takes the actuator's control as its force (gain 1)")
    t_rot = np.where(lagged, model.actuator_dynprm[ids, 0], 0.0)
    rng = adapter.thrust_range
    out = {"mass": float(adapter.mass), "inertia": r.inertia.copy(), "mixer": adapter.mixer.copy(),
           "t_rot": t_rot, "gravity": float(adapter.gravity),
           # without disturbance actuators the adapter holds the moment in the world frame (xfrc_applied)
           "moment_frame": "body" if len(adapter.dist_act) else "world_held",
           "thrust_limit": (None if not saturation else
                            (float(rng[0, 0]), float(rng[0, 1])) if np.all(rng == rng[0]) else rng.copy())}
    if adapter.published:  # the shipped model: eq 4 itself, as the analytic model has always mixed
        c = adapter.law_model.published["constants"]
        out.update(arm=c["arm"], kappa=c["kappa"], mixer=None)
    return out


def _without_air(model: mujoco.MjModel) -> tuple[mujoco.MjModel, str]:
    """(model, '') or a copy without MuJoCo's fluid forces and the line that says so: eq 1–6 have no air."""
    if model.opt.density == 0 and model.opt.viscosity == 0:
        return model, ""
    dry = copy.copy(model)
    note = (f"the model's air (density {model.opt.density:g}, viscosity {model.opt.viscosity:g}) is switched off on "
            "the MuJoCo side: paper 001's eq 1-6 have no fluid forces")
    dry.opt.density, dry.opt.viscosity = 0.0, 0.0
    return dry, note


def _deviations(s: dict, an) -> dict:
    d = {
        "pos": np.linalg.norm(s["pos"] - an.pos, axis=1),
        "vel": np.linalg.norm(s["vel"] - an.vel, axis=1),
        "angle": error_angle(attitude_error(s["quat"], an.quat)),
        "rate": np.linalg.norm(s["omega"] - an.omega, axis=1),
        "thrust": np.abs(s["thrust_applied"] - an.thrust).max(axis=1),
    }
    return d


def compare_crazyflie_engines(scenario, model: mujoco.MjModel | None = None, *, lag: str = "thrust",
                              perturb=()) -> dict:
    """Run ``scenario`` in MuJoCo and in the analytic model; the maximum deviations and the setup.

    ``model``: an already compiled model instead of ``scenario.model`` (parameters come from it after
    the scenario's [plant] changes).  ``lag``: the analytic rotor lag ("omega" = the paper's eq 6, a
    sensitivity check; MuJoCo always lags thrust).  ``perturb``: scenario overrides for the MuJoCo side only.
    """
    if scenario.vehicle != "crazyflie":
        raise ValueError(f"scenario {scenario.name!r} flies the {scenario.vehicle}, not the crazyflie")
    prepared, adapter = prepare_plant(scenario, model)
    params = model_params(prepared, adapter, scenario.saturation)
    mj, mj_wall, times, dist = mujoco_reference(perturbed(scenario, perturb), model)
    t1 = time.perf_counter()
    ini = scenario.initial
    law = scenario.make_controller(adapter.law_model)
    an = simulate_quadrotor(law, times, pos0=ini["pos"], vel0=ini["vel"], quat0=ini["quat"],
                            omega0=ini["omega"], thrust0=ini.get("thrust"), moment_disturbance=dist, lag=lag,
                            **params)
    t2 = time.perf_counter()
    s = mj.signals
    if len(mj.times) != len(times) or np.any(mj.times != times):
        raise RuntimeError("MuJoCo and analytic sample instants differ")
    dev = _deviations(s, an)
    k_pos = int(np.argmax(dev["pos"]))
    row = {
        "scenario": scenario.name, "controller": scenario.controller["name"], "duration": float(scenario.duration),
        "samples": int(len(times)), "seed": int(scenario.seed), "lag": lag,
        **{f"max_{k}_diff": float(v.max()) for k, v in dev.items()},
        "t_max_pos_diff": float(times[k_pos]),
        # the same table reached both engines: the runner logs what it applied
        "disturbance_table_diff": float(np.abs(s["disturbance"] - dist).max()),
        "peak_disturbance": float(np.abs(dist).max()),
        "excursion": float(np.linalg.norm(s["pos"] - s["pos"][0], axis=1).max()),
        "max_tilt_deg": float(np.degrees(np.max(s["tilt"]))),
        "max_rate": float(np.linalg.norm(s["omega"], axis=1).max()),
        "quat_norm_error_analytic": float(an.quat_norm_error),
        "analytic_nfev": int(an.nfev),
        "integrator": mujoco.mjtIntegrator(prepared.opt.integrator).name.removeprefix("mjINT_"),
        "timestep": float(prepared.opt.timestep),
        "control_rate": float(scenario.control_rate),
        "rotor_dyntype": mujoco.mjtDyn(int(prepared.actuator_dyntype[adapter.rotor_act[0]])).name
        .removeprefix("mjDYN_").lower(),
        "params": {"mass": params["mass"], "inertia": np.asarray(params["inertia"]).tolist(),
                   "allocation": (adapter.mixer if params["mixer"] is None else params["mixer"]).tolist(),
                   "t_rot": np.asarray(params["t_rot"]).tolist(), "gravity": params["gravity"],
                   "thrust_limit": (np.asarray(params["thrust_limit"]).tolist()
                                    if params["thrust_limit"] is not None else None)},
        "wall_mujoco_s": mj_wall, "wall_analytic_s": t2 - t1,
    }
    return row


def _case_scenario(name: str | None, overrides, open_loop_duration: float, closed_loop_duration):
    """The case's scenario with the ``--set`` overrides; on a model whose timestep the scenario's control
    rate does not fit, the model's own physics rate (so the same cases run on any model)."""
    sc = open_loop_scenario(open_loop_duration) if name is None else load_scenario(
        name, overrides=[] if closed_loop_duration is None else [f"duration={float(closed_loop_duration)!r}"])
    if not overrides:
        return sc, None
    sc = perturbed(sc, overrides)
    model = load_model(sc.model)
    steps = sc.control_period / model.opt.timestep
    if abs(steps - round(steps)) > 1e-6 or round(steps) < 1:
        sc = perturbed(sc, [f"control_rate={1.0 / model.opt.timestep!r}"])
    return sc, model


def _open_loop_amplitude(adapter) -> np.ndarray:
    """:data:`OPEN_LOOP_AMPLITUDE` as fractions of the paper's hover thrust, applied to each actuator's own
    scale: its hover control or, for one that gives no thrust at hover, half its range."""
    hover = adapter.hover_thrust()
    lo, hi = adapter.thrust_range.T
    scale = np.where(np.abs(hover) > 1e-9 * np.abs(hover).max(), np.abs(hover),
                     np.where(np.isfinite(hi - lo), 0.5 * (hi - lo), np.abs(hover).max()))
    if len(scale) != len(OPEN_LOOP_AMPLITUDE):
        raise ValueError(f"the open-loop case drives 4 actuators; the model has {len(scale)}")
    return np.asarray(OPEN_LOOP_AMPLITUDE) / HOVER_THRUST * scale


def _mujoco_deviation(scenario, model, other) -> dict:
    """max deviations (the cross-check's five) between two MuJoCo runs of ``scenario`` on two models."""
    a, b = (simulate(scenario, model=m, progress=False) for m in (model, other))
    for r in (a, b):
        if r.status != "completed":
            raise RuntimeError(f"MuJoCo run of {scenario.name!r} did not complete: {r.message}")
    sb = b.signals

    class _Other:  # the refined run in the analytic result's shape
        pos, vel, quat, omega, thrust = sb["pos"], sb["vel"], sb["quat"], sb["omega"], sb["thrust_applied"]

    return {k: float(v.max()) for k, v in _deviations(a.signals, _Other).items()}


def _refined(model: mujoco.MjModel) -> mujoco.MjModel:
    """The model under RK4 at a tenth of its timestep: its own integration error made ~10⁴× smaller."""
    fine = copy.copy(model)
    fine.opt.timestep = model.opt.timestep / 10.0
    fine.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
    return fine


#: how targets are set for a model that is not the shipped one (see crosscheck_crazyflie)
MODEL_TARGET_RULE = ("targets for this model: 10 × the deviation between MuJoCo as the model integrates it and "
                     "MuJoCo under RK4 at a tenth of its timestep (the integration error the analytic model "
                     "cannot share; measured each time, independent of the analytic model), rounded up to 2 digits")


def crosscheck_crazyflie(open_loop_duration: float = 1.0, closed_loop_duration: float | None = None,
                         sensitivity: bool = True, perturb=(), overrides=()) -> dict:
    """All three cases; ``{"vehicle", "passed", "targets", "cases": {name: {...}}}`` (JSON-serialisable).

    ``closed_loop_duration``: shorten both closed-loop scenarios [s] (None: as shipped, 30 s — about
    45 s of analytic integration each).  ``sensitivity``: also run the open loop with the paper's Ω lag
    in the analytic model (it must exceed the targets, or the case fails; only for a model with a thrust
    lag).  ``perturb``: MuJoCo-side overrides (a deliberate modelling error).  ``overrides``: ``--set``
    overrides of every case (e.g. ``model=x2.xml``: any multirotor model).  The shipped model is judged
    by :data:`TARGETS` (:data:`mjatt.analytic.TARGET_RULE`); another model by :data:`MODEL_TARGET_RULE`,
    the same rule (10 × a measured deviation) applied to a reference measured on that model: its own
    integration error (MuJoCo against MuJoCo at a tenth of the timestep under RK4), so an explicit-Euler
    10 ms model gets targets as wide as its integrator is coarse and an RK4 1 ms one stays as tight as the
    shipped model's.  A model with air runs without it (both sides; the note says so).
    """
    cases, targets, measured, notes = {}, {}, {}, []
    for name, (scn, desc) in CASES.items():
        sc, model = _case_scenario(scn, overrides, open_loop_duration, closed_loop_duration)
        prepared, adapter = prepare_plant(sc, model)
        if scn is None and not adapter.published:  # the open loop's excitation in this model's own scale
            sc = perturbed(sc, [f"controller.amplitude={_open_loop_amplitude(adapter).tolist()!r}"])
        if model is not None:
            model, note = _without_air(model)
            if note and note not in notes:
                notes.append(note)
        shipped = adapter.published
        try:
            row = compare_crazyflie_engines(sc, model, perturb=perturb)
        except RuntimeError as e:  # e.g. the vehicle cannot fly the case (it left its envelope): a failed case
            if shipped:
                raise
            cases[name] = {"scenario": sc.name, "description": desc, "duration": float(sc.duration), "passed": False,
                           "failures": [" ".join(str(e).split())], "targets": {}}
            continue
        row["description"] = desc
        if shipped:
            measured[name], tg = MEASURED[name], TARGETS[name]
        else:
            measured[name] = _mujoco_deviation(sc, model if model is not None else prepared,
                                               _refined(model if model is not None else prepared))
            tg = {k: target_from(v) for k, v in measured[name].items()}
        targets[name] = tg
        judge(row, tg)
        if name == "open_loop" and sensitivity and adapter.lagged:
            om = compare_crazyflie_engines(sc, model, lag="omega", perturb=perturb)
            detected = bool(any(om[f"max_{k}_diff"] > tg[k] for k in ("pos", "vel", "angle", "rate")))
            row["sensitivity_omega_lag"] = {
                **{f"max_{k}_diff": om[f"max_{k}_diff"] for k in tg if k != "thrust"}, "detected": detected,
                "note": "analytic model with the paper's eq 6 (lag on Ω, f = K_F Ω²) against MuJoCo's thrust "
                        "lag: a modelling difference the targets must detect (the case fails if they do not)",
            }
            if not detected:
                row["failures"].append("Omega lag not detected")
                row["passed"] = False
        cases[name] = row
    rule = TARGET_RULE if measured == {k: MEASURED[k] for k in cases} else MODEL_TARGET_RULE
    return {"vehicle": "crazyflie", "passed": all(c["passed"] for c in cases.values()),
            "targets": targets, "measured_reference": measured, "units": dict(UNITS), "target_rule": rule,
            "perturb": list(perturb), "overrides": list(overrides), "notes": notes, "cases": cases}


def format_crosscheck_crazyflie(result: dict) -> str:
    """A plain-text table of :func:`crosscheck_crazyflie`'s result: per case each figure beside its target."""
    keys = list(UNITS)
    head = f"{'case':<30}{'T [s]':>6} {'':<8}" + "".join(f"{k + ' [' + UNITS[k] + ']':>13}" for k in keys) + "  result"
    lines = ["cross-check crazyflie: MuJoCo vs analytic paper 001 eq 1-6 (scipy DOP853); max |difference| over "
             "the samples (norms for pos, vel, rate; attitude error angle; max rotor for thrust)",
             result.get("target_rule", TARGET_RULE)]
    if result.get("perturb"):
        lines.append("MuJoCo side perturbed: " + "; ".join(result["perturb"]))
    if result.get("overrides"):
        lines.append("every case with: " + "; ".join(result["overrides"]))
    lines += [f"note: {n}" for n in result.get("notes", [])]
    lines += [head, "-" * len(head)]
    for name, c in result["cases"].items():
        if "max_pos_diff" not in c:  # a case that could not be compared
            lines.append(f"{name:<30}{c['duration']:>6g} FAIL ({'; '.join(c['failures'])})")
            continue
        lines.append(f"{name:<30}{c['duration']:>6g} {'figure':<8}" + "".join(f"{c[f'max_{k}_diff']:>13.2e}" for k in keys)
                     + "  " + ("pass" if c["passed"] else "FAIL (" + ", ".join(c["failures"]) + ")"))
        lines.append(f"{'':<37}{'target':<8}" + "".join(f"{c['targets'][k]:>13.2g}" for k in keys))
        sens = c.get("sensitivity_omega_lag")
        if sens:
            lines.append(f"{'':<37}{'Ω lag':<8}" + "".join(f"{sens[f'max_{k}_diff']:>13.2e}" for k in keys if k != "thrust")
                         + f"{'':>13}  " + ("detected (required)" if sens["detected"] else "NOT detected: FAIL"))
    ol = result["cases"].get("open_loop", {})
    c = next(c for c in result["cases"].values() if "integrator" in c)
    lines.append(f"MuJoCo {c['integrator']}, h = {c['timestep']:g} s, control {c['control_rate']:g} Hz, rotor lag "
                 f"dyntype {c['rotor_dyntype']}; open loop: excursion {ol.get('excursion', float('nan')):.2f} m, "
                 f"max tilt {ol.get('max_tilt_deg', float('nan')):.0f} deg")
    if ol.get("sensitivity_omega_lag"):
        lines.append("Ω lag: the analytic model with the paper's eq 6 rotor lag, a modelling error the targets must detect")
    lines.append("overall: " + ("pass" if result["passed"] else "FAIL"))
    return "\n".join(lines)
