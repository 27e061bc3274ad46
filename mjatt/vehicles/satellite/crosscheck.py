"""MuJoCo versus the analytic model (thesis eq 11), for the satellite.

Two cases, each run in MuJoCo (:func:`mjatt.runner.simulate`, no recording) and in
:func:`mjatt.vehicles.satellite.analytic.simulate_analytic` with the same sample instants, controller type,
disturbance table and limits, and with J and τ_w taken from the compiled MJCF through the adapter:

* ``open_loop``: thesis Table 1 initial state, the default sinusoids of ``controllers/open_loop.py``;
* ``closed_loop_pd``: the shipped scenario ``satellite-pd`` (thesis PD law, eq 18).

Per case: max over the samples of |ω_mj − ω_an| [rad/s], of the angle of q_mj⁻¹ ⊗ q_an [rad] and of
|h_w,mj − h_w,an| [N m s], each against its target (:data:`TARGETS`: :data:`mjatt.analytic.TARGET_RULE`
applied to :data:`MEASURED`, the shipped model's deviations).  The result is a plain JSON-serialisable dict.
``perturb`` (CLI ``--perturb KEY=VALUE``) applies scenario overrides to the MuJoCo side only while the
analytic model keeps the nominal J and τ_w: e.g. the wheels' spin inertia 0.7259e-4 kg m² left inside J,
``--perturb plant.inertia=[50.00007259,75.00007259,100.00007259]``, fails the closed-loop case.

Another spacecraft model (``--set model=PYRAMID.xml``, any number of wheels) is judged by the same targets:
the rule is 10 × what the shipped model measured, and the deviations come from the integrators (MuJoCo's RK4
at the model's timestep against DOP853 at 1e-12), not from the wheel geometry.  Measured on the four-wheel
pyramid of tests/models (RK4, 1 ms, filter lags): open loop 1.5e-15 rad/s, 2.0e-14 rad, 3.1e-14 N m s; PD
closed loop 1.1e-11 rad/s, 1.6e-11 rad, 6.8e-9 N m s per wheel — each inside the shipped targets (margins 4
to 70).  A model with another integrator or timestep can miss them: that is a finding about the model's
numerics, and the report says which integrator and timestep it ran.

Each case also records MuJoCo's integrator, timestep and the wheel lag's ``dyntype``, because they
decide the result: under RK4, MuJoCo 4.0.1 advances a ``filterexact`` activation with the RK4-averaged
derivative times τ(1 − e^(−h/τ)), a first-order scheme (effective lag ≈ τ + h/2), while ``filter``
gets the plain RK4 update (4th order).  Measured (h = 1 ms): PD closed loop max |Δω| = 1.9e-4 rad/s with
``filterexact``, 2.8e-11 with ``filter``; open loop 2.6e-7 and 1e-15.  The shipped model therefore
uses ``filter`` (see the header of ``models_xml/satellite.xml``).
"""

from __future__ import annotations

import time

import mujoco
import numpy as np

from mjatt.analytic import TARGET_RULE, judge, mujoco_reference, perturbed, target_from
from mjatt.vehicles.satellite.analytic import simulate_analytic
from mjatt.models import load_model
from mjatt.rotations import error_angle, qconj, qmul
from mjatt.runner import prepare_plant
from mjatt.scenario import _set_path, load_scenario, parse_override, scenario_from_dict

__all__ = ["TARGETS", "MEASURED", "UNITS", "crosscheck_satellite", "format_crosscheck", "compare_satellite"]

UNITS = {"omega": "rad/s", "angle": "rad", "h_w": "N m s"}
#: max deviation of the shipped model per case (`mjatt crosscheck satellite --json`; open loop 20 s, PD 200 s)
MEASURED = {
    "open_loop": {"omega": 9.67e-16, "angle": 2.83e-14, "h_w": 3.58e-14},
    "closed_loop_pd": {"omega": 2.76e-11, "angle": 1.85e-11, "h_w": 2.57e-9},
}
#: case → quantity → target (:data:`mjatt.analytic.TARGET_RULE`)
TARGETS = {case: {k: target_from(v) for k, v in m.items()} for case, m in MEASURED.items()}


def open_loop_scenario(duration: float = 20.0, overrides=()):
    """Thesis Table 1 state, open-loop sinusoidal body torque, no disturbance, no saturation (``overrides``:
    ``--set``-style changes, e.g. another model)."""
    data = {
        "name": "crosscheck-open-loop", "duration": duration,
        "initial": {"quat": [0.5, 0.5, 0.5, 0.5], "omega": [0.02, -0.07, 0.05], "h_w": [0.0, 0.0, 0.0]},
        "controller": {"name": "open_loop"},
    }
    for item in overrides:
        key, value = parse_override(item, "--set")
        _set_path(data, key, value, "--set")
    return scenario_from_dict(data, source="--set" if overrides else "<dict>")


def compare_satellite(scenario, model=None, perturb=()) -> dict:
    """Run ``scenario`` in MuJoCo and in the analytic model; return the maximum deviations.

    ``model``: an already compiled model instead of ``scenario.model`` (J and τ_w come from it).
    ``perturb``: scenario overrides for the MuJoCo side only (:func:`mjatt.analytic.perturbed`).
    """
    base = model if model is not None else load_model(scenario.model)
    model, adapter = prepare_plant(scenario, base)  # the same plant the runner builds from `base`
    mj, mj_wall, _times, _dist = mujoco_reference(perturbed(scenario, perturb), base)
    t1 = time.perf_counter()
    triad = adapter.triad
    an = simulate_analytic(scenario, inertia=adapter.inertia(), wheel_tau=adapter.wheel_tau,
                           torque_limit=adapter.torque_limit, axes=None if triad else adapter.axes,
                           allocation=None if triad else adapter.allocation,
                           wheel_saturation=adapter.wheel_saturation)
    t2 = time.perf_counter()
    s = mj.signals
    d_omega = np.linalg.norm(s["omega"] - an.omega, axis=1)
    d_angle = error_angle(qmul(qconj(s["quat"]), an.quat))
    # each wheel's own momentum I_s,i (ω·a_i + Ω_i) from the logged rates (for the triad: the logged h_w)
    h_mj = s["h_w"] if triad else adapter.spin_inertia * (s["omega"] @ adapter.axes + s["wheel_speed"])
    d_h = np.linalg.norm(h_mj - an.h_w, axis=1)
    return {
        "scenario": scenario.name, "model": str(scenario.model), "wheels": len(adapter.wheel_act),
        "duration": float(scenario.duration),
        "samples": int(len(mj.times)),
        "max_omega_diff": float(d_omega.max()),
        "max_angle_diff": float(d_angle.max()),
        "max_h_w_diff": float(d_h.max()),
        "t_max_omega_diff": float(mj.times[int(np.argmax(d_omega))]),
        "quat_norm_error_analytic": float(an.quat_norm_error),
        "integrator": mujoco.mjtIntegrator(model.opt.integrator).name.removeprefix("mjINT_"),
        "timestep": float(model.opt.timestep),
        "wheel_dyntype": mujoco.mjtDyn(int(model.actuator_dyntype[adapter.wheel_act[0]])).name
        .removeprefix("mjDYN_").lower(),
        "wall_mujoco_s": mj_wall, "wall_analytic_s": t2 - t1,
    }


def crosscheck_satellite(open_loop_duration: float = 20.0, closed_loop_duration: float = 200.0, perturb=(),
                         overrides=()) -> dict:
    """Both cases; a JSON-serialisable dict ``{"vehicle", "passed", "targets", "units", "target_rule", "cases"}``.
    Targets hold for the default durations; ``perturb``: MuJoCo-side overrides (a deliberate modelling error);
    ``overrides``: scenario overrides for both sides (CLI ``--set``), e.g. ``model=PYRAMID.xml``: another
    spacecraft model, judged by the same targets (:data:`TARGETS`)."""
    pd = load_scenario("satellite-pd", overrides=[f"duration={closed_loop_duration!r}", *overrides])
    cases = {}
    for name, scenario in (("open_loop", open_loop_scenario(open_loop_duration, overrides)), ("closed_loop_pd", pd)):
        row = compare_satellite(scenario, perturb=perturb)
        judge(row, TARGETS[name])
        cases[name] = row
    return {"vehicle": "satellite", "model": pd.model, "overrides": list(overrides),
            "passed": all(c["passed"] for c in cases.values()),
            "targets": {k: TARGETS[k] for k in cases}, "measured_reference": {k: MEASURED[k] for k in cases},
            "units": dict(UNITS), "target_rule": TARGET_RULE, "perturb": list(perturb), "cases": cases}


def format_crosscheck(result: dict) -> str:
    """A plain-text table of :func:`crosscheck_satellite`'s result: each figure beside its target."""
    cols = [(k, f"{k} [{u}]") for k, u in UNITS.items()]
    head = f"{'case':<16}{'T [s]':>7}" + "".join(f"{t:>16}{'target':>10}" for _, t in cols) + "  result"
    lines = [f"cross-check {result['vehicle']}: MuJoCo vs analytic thesis eq 11 (max |difference| over the samples)",
             result.get("target_rule", TARGET_RULE)]
    if result.get("overrides"):
        lines.append("both sides: " + "; ".join(result["overrides"]))
    if result.get("perturb"):
        lines.append("MuJoCo side perturbed: " + "; ".join(result["perturb"]))
    lines += [head, "-" * len(head)]
    for name, c in result["cases"].items():
        lines.append(f"{name:<16}{c['duration']:>7g}" + "".join(f"{c[f'max_{k}_diff']:>16.3e}{c['targets'][k]:>10.2g}"
                                                           for k, _ in cols) + "  "
                     + ("pass" if c["passed"] else "FAIL (" + ", ".join(c["failures"]) + ")"))
    c = next(iter(result["cases"].values()))
    lines.append(f"MuJoCo {c['integrator']}, h = {c['timestep']:g} s, wheel lag dyntype {c['wheel_dyntype']}")
    lines.append("overall: " + ("pass" if result["passed"] else "FAIL"))
    return "\n".join(lines)
