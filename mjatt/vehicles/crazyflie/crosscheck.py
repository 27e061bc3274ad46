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
"""

from __future__ import annotations

import time

import mujoco
import numpy as np

from mjatt.controllers.quadrotor import mixer_matrix
from mjatt.vehicles.crazyflie.analytic import simulate_quadrotor
from mjatt.analytic import TARGET_RULE, judge, mujoco_reference, perturbed, target_from
from mjatt.rotations import attitude_error, error_angle
from mjatt.runner import prepare_plant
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
    """The analytic model's keyword arguments, read from a compiled (prepared) Crazyflie model.

    mass = the body subtree's mass, inertia = the full 3×3 tensor about the CoM in the body frame
    (``adapter.inertia()``; diagonal for the shipped model), arm = |x| = |y| of the rotor sites,
    κ = |gear[5]|, T_rot per rotor from ``dynprm[0]``, g = −gravity_z, thrust clip = the rotors'
    ctrlrange (None without saturation).  Raises ValueError if the model is not the symmetric eq 4
    layout the analytic mixer assumes (checked against the adapter's mixer built from sites and gears).
    """
    ids = adapter.rotor_act
    xy = model.site_pos[model.actuator_trnid[ids, 0], :2]
    arm = float(abs(xy[0, 0]))
    kappa = float(abs(model.actuator_gear[ids[0], 5]))
    dM = float(np.abs(adapter.mixer - mixer_matrix(arm, kappa)).max())
    if dM > 1e-12:
        raise ValueError(f"the model's rotor layout is not eq 4's (max |ΔM| = {dM:.3g}): the analytic "
                         "model cannot represent it")
    dyn = {mujoco.mjtDyn(int(model.actuator_dyntype[a])).name.removeprefix("mjDYN_").lower() for a in ids}
    if dyn != {"filter"}:
        raise ValueError(f"rotor lag dyntype {sorted(dyn)}: the analytic thrust lag matches 'filter' only")
    rng = model.actuator_ctrlrange[ids]
    if saturation and not np.allclose(rng, rng[0]):
        raise ValueError("rotor ctrlranges differ: the analytic model takes one thrust clip")
    return {"mass": float(adapter.mass), "inertia": adapter.inertia(), "arm": arm, "kappa": kappa,
            "t_rot": model.actuator_dynprm[ids, 0].copy(), "gravity": float(adapter.gravity),
            "thrust_limit": (float(rng[0, 0]), float(rng[0, 1])) if saturation else None}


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
    an = simulate_quadrotor(scenario.make_controller(), times, pos0=ini["pos"], vel0=ini["vel"], quat0=ini["quat"],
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
        "params": {"mass": params["mass"], "inertia": np.asarray(params["inertia"]).tolist(), "arm": params["arm"],
                   "kappa": params["kappa"], "t_rot": np.asarray(params["t_rot"]).tolist(),
                   "gravity": params["gravity"],
                   "thrust_limit": list(params["thrust_limit"]) if params["thrust_limit"] is not None else None},
        "wall_mujoco_s": mj_wall, "wall_analytic_s": t2 - t1,
    }
    return row


def crosscheck_crazyflie(open_loop_duration: float = 1.0, closed_loop_duration: float | None = None,
                         sensitivity: bool = True, perturb=()) -> dict:
    """All three cases; ``{"vehicle", "passed", "targets", "cases": {name: {...}}}`` (JSON-serialisable).

    ``closed_loop_duration``: shorten both closed-loop scenarios [s] (None: as shipped, 30 s — about
    45 s of analytic integration each).  ``sensitivity``: also run the open loop with the paper's Ω lag
    in the analytic model (it must exceed the targets, or the case fails).  ``perturb``: MuJoCo-side
    overrides (a deliberate modelling error).  Targets hold for the shipped durations.
    """
    cases = {}
    for name, (scn, desc) in CASES.items():
        if scn is None:
            sc = open_loop_scenario(open_loop_duration)
        else:
            sc = load_scenario(scn, overrides=[] if closed_loop_duration is None
                               else [f"duration={float(closed_loop_duration)!r}"])
        row = compare_crazyflie_engines(sc, perturb=perturb)
        row["description"] = desc
        tg = TARGETS[name]
        judge(row, tg)
        if name == "open_loop" and sensitivity:
            om = compare_crazyflie_engines(sc, lag="omega", perturb=perturb)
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
    return {"vehicle": "crazyflie", "passed": all(c["passed"] for c in cases.values()),
            "targets": {k: TARGETS[k] for k in cases}, "measured_reference": {k: MEASURED[k] for k in cases},
            "units": dict(UNITS), "target_rule": TARGET_RULE, "perturb": list(perturb), "cases": cases}


def format_crosscheck_crazyflie(result: dict) -> str:
    """A plain-text table of :func:`crosscheck_crazyflie`'s result: per case each figure beside its target."""
    keys = list(UNITS)
    head = f"{'case':<30}{'T [s]':>6} {'':<8}" + "".join(f"{k + ' [' + UNITS[k] + ']':>13}" for k in keys) + "  result"
    lines = ["cross-check crazyflie: MuJoCo vs analytic paper 001 eq 1-6 (scipy DOP853); max |difference| over "
             "the samples (norms for pos, vel, rate; attitude error angle; max rotor for thrust)",
             result.get("target_rule", TARGET_RULE)]
    if result.get("perturb"):
        lines.append("MuJoCo side perturbed: " + "; ".join(result["perturb"]))
    lines += [head, "-" * len(head)]
    for name, c in result["cases"].items():
        lines.append(f"{name:<30}{c['duration']:>6g} {'figure':<8}" + "".join(f"{c[f'max_{k}_diff']:>13.2e}" for k in keys)
                     + "  " + ("pass" if c["passed"] else "FAIL (" + ", ".join(c["failures"]) + ")"))
        lines.append(f"{'':<37}{'target':<8}" + "".join(f"{c['targets'][k]:>13.2g}" for k in keys))
        sens = c.get("sensitivity_omega_lag")
        if sens:
            lines.append(f"{'':<37}{'Ω lag':<8}" + "".join(f"{sens[f'max_{k}_diff']:>13.2e}" for k in keys if k != "thrust")
                         + f"{'':>13}  " + ("detected (required)" if sens["detected"] else "NOT detected: FAIL"))
    ol = result["cases"].get("open_loop", {})
    c = next(iter(result["cases"].values()))
    lines.append(f"MuJoCo {c['integrator']}, h = {c['timestep']:g} s, control {c['control_rate']:g} Hz, rotor lag "
                 f"dyntype {c['rotor_dyntype']}; open loop: excursion {ol.get('excursion', float('nan')):.2f} m, "
                 f"max tilt {ol.get('max_tilt_deg', float('nan')):.0f} deg")
    lines.append("Ω lag: the analytic model with the paper's eq 6 rotor lag, a modelling error the targets must detect")
    lines.append("overall: " + ("pass" if result["passed"] else "FAIL"))
    return "\n".join(lines)
