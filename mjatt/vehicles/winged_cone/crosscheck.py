"""MuJoCo versus the analytic flight-path 6-DOF (:mod:`mjatt.vehicles.winged_cone.analytic`) for the winged cone.

Each case is one scenario run in MuJoCo (:func:`mjatt.runner.simulate`: Cartesian Newton–Euler of a free
body, the aerodynamic force applied at the site ``aero_centre`` by the passive callback at every RK4
stage, gravity g(H) at the CoM, surfaces as ``dyntype="filter"`` activations) and in
:func:`mjatt.vehicles.winged_cone.analytic.simulate_hypersonic` (V, γ, χ, α, β, μ, p, q, r, position, deflections;
transfer moment r × F by hand, inertia uncertainty as J' in Euler's equations; scipy DOP853, rtol
1e-11), driven by a fresh controller of the same law at the same sample instants with the same
initial state, airframe configuration, uncertainty and disturbance table.

Cases (a manoeuvre: off-trim start with β, μ and rates, the α command ramp, and the *small* uncertainty
switched on inside the run so that every factor, the external moment and the inertia scaling are
exercised; IPPDSC-NDO, the authors' α factor 5 — the configuration that can hold the command):

* ``free``: 6-DOF free flight (V, γ, χ, H evolve);
* ``frozen``: the flight path held (V, γ, χ constant; MuJoCo: moment only, no force);
* ``free_eq1``: free flight with eq 1's transfer terms verbatim (force at the CoM, moments by hand).

Per case the maximum over the samples of |Δα|, |Δβ|, |Δμ| [rad], |Δq|, |Δr|, |Δp| [rad/s], |ΔV| [m/s],
|Δγ| [rad], |ΔH| [m] and |Δδ| [rad] of the actual deflections.

**Targets** (:data:`TARGETS`).  The two engines integrate the same physics in different variables, so
the difference is integration error: MuJoCo's fixed-step RK4 at h = 1 ms (the surface lag τ_a = 20 h;
the aerodynamics re-evaluated at every stage) against DOP853.  The targets sit well above the measured
deviations (see :func:`format_crosscheck_hypersonic` output and the report) and far below the effect
of a modelling change: the site on the wrong side of the CoM, x_cg ± 1 %, or the yaw transfer sign of
eq 1, each changes the trajectories by orders of magnitude more (``sensitivity`` runs the x_cg + 1 %
case every time to show the targets would catch it).
"""

from __future__ import annotations

import dataclasses
import time

import mujoco
import numpy as np

from mjatt.vehicles.winged_cone.analytic import simulate_hypersonic
from mjatt.analytic import mujoco_reference
from mjatt.vehicles.winged_cone import aero
from mjatt.runner import prepare_plant
from mjatt.scenario import scenario_from_dict

__all__ = ["crosscheck_hypersonic", "format_crosscheck_hypersonic", "compare_hypersonic_engines", "TARGETS",
           "UNITS", "manoeuvre_scenario"]

#: max |Δ| per quantity (every case)
TARGETS = {"alpha": 1e-7, "beta": 1e-7, "mu": 1e-7, "q": 1e-6, "r": 1e-6, "p": 1e-6, "V": 1e-5, "gamma": 1e-8,
           "H": 1e-3, "deflection": 1e-7}
UNITS = {"alpha": "rad", "beta": "rad", "mu": "rad", "q": "rad/s", "r": "rad/s", "p": "rad/s", "V": "m/s",
         "gamma": "rad", "H": "m", "deflection": "rad"}
CASES = {
    "free": ("free", "site", "6-DOF free flight, force at the site x_cg ahead of the CoM"),
    "frozen": ("frozen", "site", "flight path held (V, γ, χ constant), moment only"),
    "free_eq1": ("free", "eq1", "free flight, eq 1's transfer terms by hand (force at the CoM)"),
}


def manoeuvre_scenario(flight_mode: str = "free", transfer: str = "site", duration: float = 4.0,
                       controller: str = "ippdsc_ndo", control_rate: float = 1000.0):
    """The cross-check manoeuvre as a scenario (winged cone, α factor 5, small uncertainty on 1–3 s)."""
    return scenario_from_dict({
        "name": f"crosscheck-hypersonic-{flight_mode}-{transfer}", "vehicle": "winged_cone",
        "duration": float(duration), "control_rate": float(control_rate), "saturation": True,
        "initial": {"attitude": [0.14, 0.01, 0.02], "rates": [0.005, -0.005, 0.01]},
        "plant": {"flight_mode": flight_mode, "alpha_scale": aero.PLATFORM_ALPHA_SCALE, "transfer": transfer,
                  "uncertainty": "small", "uncertainty_start": 1.0, "uncertainty_stop": 3.0},
        "reference": {"type": "hypersonic_attitude", "alpha_start": 0.14, "alpha_end": 0.12, "t_start": 0.5,
                      "t_ramp": 2.0},
        "controller": {"name": controller},
        "limits": {"max_rate": 5.0},
    })


def _deviations(s: dict, an) -> dict:
    att, rates, fl = np.abs(s["attitude"] - an.attitude), np.abs(s["rates"] - an.rates), np.abs(s["flight"] - an.flight)
    return {"alpha": att[:, 0], "beta": att[:, 1], "mu": att[:, 2], "q": rates[:, 0], "r": rates[:, 1],
            "p": rates[:, 2], "V": fl[:, 0], "gamma": fl[:, 1], "H": fl[:, 3],
            "deflection": np.abs(s["deflection"] - an.deflection).max(axis=1)}


def compare_hypersonic_engines(scenario, *, x_cg_scale: float = 1.0) -> dict:
    """Run ``scenario`` in MuJoCo and in the analytic model; the maximum deviations and the setup.

    ``x_cg_scale`` ≠ 1 changes the analytic model's lever only (a sensitivity check)."""
    if scenario.vehicle != "winged_cone":
        raise ValueError(f"scenario {scenario.name!r} flies the {scenario.vehicle}, not the winged_cone")
    model, adapter = prepare_plant(scenario)
    d = mujoco.MjData(model)
    adapter.set_initial(d, scenario.initial)  # the configuration the run will use
    mj, mj_wall, times, dist = mujoco_reference(scenario)
    t1 = time.perf_counter()
    ini = scenario.initial
    config = adapter.config if x_cg_scale == 1.0 else dataclasses.replace(adapter.config,
                                                                           x_cg=adapter.config.x_cg * x_cg_scale)
    an = simulate_hypersonic(scenario.make_controller(), times, attitude=ini["attitude"], rates=ini["rates"],
                             speed=ini["speed"], altitude=ini["altitude"], gamma=ini["gamma"], chi=ini["chi"],
                             deflection=ini["deflection"], config=config, uncertainty=adapter.uncertainty,
                             flight_mode=adapter.flight_mode, mass=float(model.body_subtreemass[adapter.body]),
                             inertia=np.diag(adapter.inertia()), tau_a=adapter.surface_tau,
                             rate_limit=adapter.rate_limit, delta_max=float(adapter.surface_range[0, 1]),
                             saturation=scenario.saturation, moment_disturbance=dist)
    t2 = time.perf_counter()
    s = mj.signals
    if len(mj.times) != len(times) or np.any(mj.times != times):
        raise RuntimeError("MuJoCo and analytic sample instants differ")
    dev = _deviations(s, an)
    return {
        "scenario": scenario.name, "controller": scenario.controller["name"], "duration": float(scenario.duration),
        "samples": int(len(times)), "flight_mode": adapter.flight_mode, "aero": adapter.config.label,
        "uncertainty": f"{adapter.uncertainty.name} on [{adapter.uncertainty.start:g}, {adapter.uncertainty.stop:g}] s",
        **{f"max_{k}_diff": float(v.max()) for k, v in dev.items()},
        "excursion": {"alpha_range": [float(s["attitude"][:, 0].min()), float(s["attitude"][:, 0].max())],
                      "max_abs_beta": float(np.abs(s["attitude"][:, 1]).max()),
                      "max_abs_mu": float(np.abs(s["attitude"][:, 2]).max()),
                      "max_abs_rate": float(np.abs(s["rates"]).max()),
                      "V_change": float(s["flight"][-1, 0] - s["flight"][0, 0]),
                      "H_change": float(s["flight"][-1, 3] - s["flight"][0, 3]),
                      "deflection_range_deg": [float(np.degrees(s["deflection"].min())),
                                               float(np.degrees(s["deflection"].max()))]},
        "integrator": mujoco.mjtIntegrator(model.opt.integrator).name.removeprefix("mjINT_"),
        "timestep": float(model.opt.timestep), "control_rate": float(scenario.control_rate),
        "surface_tau": float(adapter.surface_tau[0]), "analytic_nfev": int(an.nfev),
        "wall_mujoco_s": mj_wall, "wall_analytic_s": t2 - t1,
    }


def _judge(row: dict) -> None:
    fails = [k for k, tgt in TARGETS.items() if not row[f"max_{k}_diff"] <= tgt]
    row["targets"] = dict(TARGETS)
    row["margins"] = {k: (tgt / row[f"max_{k}_diff"] if row[f"max_{k}_diff"] > 0 else None)
                      for k, tgt in TARGETS.items()}
    row["failures"] = fails
    row["passed"] = not fails


def crosscheck_hypersonic(duration: float = 4.0, sensitivity: bool = True, cases=None) -> dict:
    """Every case of :data:`CASES` (or those named in ``cases``);
    ``{"vehicle", "passed", "targets", "units", "cases": {name: {...}}}`` (JSON-serialisable)."""
    out = {}
    for name, (mode, transfer, desc) in CASES.items():
        if cases is not None and name not in cases:
            continue
        sc = manoeuvre_scenario(mode, transfer, duration)
        row = compare_hypersonic_engines(sc)
        row["description"] = desc
        _judge(row)
        if name == "free" and sensitivity:
            sens = compare_hypersonic_engines(sc, x_cg_scale=1.01)
            row["sensitivity_x_cg_plus_1pct"] = {
                **{f"max_{k}_diff": sens[f"max_{k}_diff"] for k in TARGETS},
                "detected": bool(any(sens[f"max_{k}_diff"] > TARGETS[k] for k in TARGETS)),
                "note": "analytic model with x_cg 1 % longer: a modelling difference the targets must detect",
            }
        out[name] = row
    return {"vehicle": "winged_cone", "passed": all(c["passed"] for c in out.values()), "targets": dict(TARGETS),
            "units": dict(UNITS), "cases": out}


def format_crosscheck_hypersonic(result: dict) -> str:
    """A plain-text table of :func:`crosscheck_hypersonic`'s result."""
    keys = list(TARGETS)
    head = f"{'case':<10}{'T [s]':>6}" + "".join(f"{k:>11}" for k in keys) + "  result"
    lines = ["cross-check winged cone: MuJoCo (Cartesian, RK4) vs analytic flight-path 6-DOF (scipy DOP853)",
             "max |difference| over the samples; units: " + ", ".join(f"{k} {u}" for k, u in UNITS.items()),
             head, "-" * len(head)]
    for name, c in result["cases"].items():
        lines.append(f"{name:<10}{c['duration']:>6g}" + "".join(f"{c[f'max_{k}_diff']:>11.2e}" for k in keys) + "  "
                     + ("pass" if c["passed"] else "FAIL (" + ", ".join(c["failures"]) + ")"))
    lines.append(f"{'target':<10}{'':>6}" + "".join(f"{result['targets'][k]:>11.0e}" for k in keys))
    free = result["cases"].get("free", {})
    sens = free.get("sensitivity_x_cg_plus_1pct")
    if sens:
        lines.append(f"{'x_cg+1%':<10}{'':>6}" + "".join(f"{sens[f'max_{k}_diff']:>11.2e}" for k in keys) + "  "
                     + ("detected (informational)" if sens["detected"] else "NOT detected"))
    if result["cases"]:
        c = next(iter(result["cases"].values()))
        ex = c["excursion"]
        lines.append(f"MuJoCo {c['integrator']}, h = {c['timestep']:g} s, control {c['control_rate']:g} Hz, surface lag "
                     f"{c['surface_tau']:g} s; {c['aero']}; uncertainty {c['uncertainty']}; manoeuvre: α "
                     f"{ex['alpha_range'][0]:.3f}–{ex['alpha_range'][1]:.3f} rad, |β| ≤ {ex['max_abs_beta']:.3f}, "
                     f"|μ| ≤ {ex['max_abs_mu']:.3f} rad, |ω| ≤ {ex['max_abs_rate']:.3f} rad/s, δ "
                     f"{ex['deflection_range_deg'][0]:.1f}…{ex['deflection_range_deg'][1]:.1f}°, ΔV {ex['V_change']:.1f} m/s, "
                     f"ΔH {ex['H_change']:.1f} m")
    lines.append("overall: " + ("pass" if result["passed"] else "FAIL"))
    return "\n".join(lines)
