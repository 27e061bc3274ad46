"""MuJoCo versus the analytic model (thesis eq 11), for the satellite.

Two cases, each run in MuJoCo (:func:`mjatt.runner.simulate`, no recording) and in
:func:`mjatt.vehicles.satellite.analytic.simulate_analytic` with the same sample instants, controller type,
disturbance table and limits, and with J and τ_w taken from the compiled MJCF through the adapter:

* ``open_loop``: thesis Table 1 initial state, the default sinusoids of ``controllers/open_loop.py``;
* ``closed_loop_pd``: the shipped scenario ``satellite-pd`` (thesis PD law, eq 18).

Per case: max over the samples of |ω_mj − ω_an| [rad/s], of the angle of q_mj⁻¹ ⊗ q_an [rad] and of
|h_w,mj − h_w,an| [N m s], against the targets of issue "spine" §6.  The CLI lives elsewhere; the
result is a plain JSON-serialisable dict.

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

from mjatt.analytic import mujoco_reference
from mjatt.vehicles.satellite.analytic import simulate_analytic
from mjatt.models import load_model
from mjatt.rotations import error_angle, qconj, qmul
from mjatt.runner import prepare_plant
from mjatt.scenario import load_scenario, scenario_from_dict

__all__ = ["TARGETS", "crosscheck_satellite", "format_crosscheck", "compare_satellite"]

#: case → (max |Δω| [rad/s], max attitude angle [rad])
TARGETS = {"open_loop": (1e-6, 1e-5), "closed_loop_pd": (1e-5, 1e-4)}


def open_loop_scenario(duration: float = 20.0):
    """Thesis Table 1 state, open-loop sinusoidal body torque, no disturbance, no saturation."""
    return scenario_from_dict({
        "name": "crosscheck-open-loop", "duration": duration,
        "initial": {"quat": [0.5, 0.5, 0.5, 0.5], "omega": [0.02, -0.07, 0.05], "h_w": [0.0, 0.0, 0.0]},
        "controller": {"name": "open_loop"},
    })


def compare_satellite(scenario, model=None) -> dict:
    """Run ``scenario`` in MuJoCo and in the analytic model; return the maximum deviations.

    ``model``: an already compiled model instead of ``scenario.model`` (J and τ_w come from it).
    """
    base = model if model is not None else load_model(scenario.model)
    model, adapter = prepare_plant(scenario, base)  # the same plant the runner builds from `base`
    mj, mj_wall, _times, _dist = mujoco_reference(scenario, base)
    t1 = time.perf_counter()
    an = simulate_analytic(scenario, inertia=adapter.inertia(), wheel_tau=adapter.wheel_tau,
                           torque_limit=adapter.torque_limit)
    t2 = time.perf_counter()
    s = mj.signals
    d_omega = np.linalg.norm(s["omega"] - an.omega, axis=1)
    d_angle = error_angle(qmul(qconj(s["quat"]), an.quat))
    d_h = np.linalg.norm(s["h_w"] - an.h_w, axis=1)
    return {
        "scenario": scenario.name, "duration": float(scenario.duration),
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


def crosscheck_satellite(open_loop_duration: float = 20.0, closed_loop_duration: float = 200.0) -> dict:
    """Both cases; a JSON-serialisable dict ``{"vehicle", "passed", "cases": {name: {...}}}``."""
    pd = load_scenario("satellite-pd", overrides=[f"duration={closed_loop_duration!r}"])
    cases = {}
    for name, scenario in (("open_loop", open_loop_scenario(open_loop_duration)), ("closed_loop_pd", pd)):
        row = compare_satellite(scenario)
        tw, ta = TARGETS[name]
        row.update(target_omega=tw, target_angle=ta,
                   passed=bool(row["max_omega_diff"] <= tw and row["max_angle_diff"] <= ta))
        cases[name] = row
    return {"vehicle": "satellite", "passed": all(c["passed"] for c in cases.values()), "cases": cases}


def format_crosscheck(result: dict) -> str:
    """A plain-text table of :func:`crosscheck_satellite`'s result."""
    head = f"{'case':<16}{'T [s]':>7}{'max|dw| rad/s':>15}{'target':>9}{'max angle rad':>15}" \
           f"{'target':>9}{'max|dh_w| Nms':>15}  result"
    lines = [f"cross-check {result['vehicle']}: MuJoCo vs analytic thesis eq 11", head, "-" * len(head)]
    for name, c in result["cases"].items():
        lines.append(f"{name:<16}{c['duration']:>7g}{c['max_omega_diff']:>15.3e}{c['target_omega']:>9.0e}"
                     f"{c['max_angle_diff']:>15.3e}{c['target_angle']:>9.0e}{c['max_h_w_diff']:>15.3e}  "
                     + ("pass" if c["passed"] else "FAIL"))
    c = next(iter(result["cases"].values()))
    lines.append(f"MuJoCo {c['integrator']}, h = {c['timestep']:g} s, wheel lag dyntype {c['wheel_dyntype']}")
    lines.append("overall: " + ("pass" if result["passed"] else "FAIL"))
    return "\n".join(lines)
