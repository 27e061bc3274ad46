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

**Independent aerodynamics.**  The analytic side evaluates its own transcription of the paper's
polynomials (:mod:`mjatt.vehicles.winged_cone.aero_data`, tables of monomials) with its own atmosphere,
Table 1 constants (mass, inertia, S, c, b, x_cg) and force composition; it never imports ``aero``.
A changed coefficient, reference area or MJCF inertia on the MuJoCo side therefore makes the cross-check
fail.  ``perturb`` (CLI ``--perturb KEY=VALUE``) applies scenario overrides to the MuJoCo side only:
``--perturb plant.aero_offsets=[0,0,0,0,1.92e-3,0]`` is Cma's constant −2.192e-2 → −2.0e-2.

**Targets** (:data:`TARGETS`, per case): :data:`mjatt.analytic.TARGET_RULE` applied to :data:`MEASURED`,
the deviations of the shipped model (integration error only: MuJoCo's fixed-step RK4 at h = 1 ms against
DOP853 at rtol 1e-11; the surface lag τ_a = 20 h).  Every run also flies the analytic model with x_cg
1 % longer (``sensitivity``, the free case): that modelling difference **must** exceed the targets, or the
cross-check fails (a check that could not see it would be too loose).
"""

from __future__ import annotations

import time

import mujoco
import numpy as np

from mjatt.vehicles.winged_cone.analytic import INERTIA, simulate_hypersonic
from mjatt.vehicles.winged_cone import aero_data
from mjatt.analytic import TARGET_RULE, judge, mujoco_reference, perturbed, target_from
from mjatt.runner import prepare_plant
from mjatt.scenario import scenario_from_dict

__all__ = ["crosscheck_hypersonic", "format_crosscheck_hypersonic", "compare_hypersonic_engines", "TARGETS",
           "MEASURED", "UNITS", "manoeuvre_scenario", "QUANTITIES"]

QUANTITIES = ("alpha", "beta", "mu", "q", "r", "p", "V", "gamma", "H", "deflection")
#: max |Δ| of the shipped model per case and quantity (4 s manoeuvre; `mjatt crosscheck winged_cone --json`,
#: MuJoCo 3.x RK4, this project's CI machine kind)
MEASURED = {
    "free": {"alpha": 1.87e-10, "beta": 8.54e-11, "mu": 2.57e-11, "q": 6.1e-10, "r": 2.62e-10, "p": 3.36e-10,
             "V": 1.99e-08, "gamma": 7.42e-12, "H": 1.06e-07, "deflection": 4.57e-09},
    "frozen": {"alpha": 1.88e-10, "beta": 8.58e-11, "mu": 2.61e-11, "q": 6.48e-10, "r": 2.69e-10, "p": 3.49e-10,
               "V": 2.73e-12, "gamma": 3.15e-20, "H": 0.0, "deflection": 5.75e-09},
    "free_eq1": {"alpha": 9.41e-11, "beta": 1.16e-11, "mu": 4.32e-11, "q": 3.85e-10, "r": 3.13e-11, "p": 1.65e-10,
                 "V": 3.74e-09, "gamma": 2.34e-12, "H": 2.67e-08, "deflection": 3.67e-09},
}
#: case → quantity → target (:data:`mjatt.analytic.TARGET_RULE`)
TARGETS = {case: {k: target_from(v) for k, v in m.items()} for case, m in MEASURED.items()}
UNITS = {"alpha": "rad", "beta": "rad", "mu": "rad", "q": "rad/s", "r": "rad/s", "p": "rad/s", "V": "m/s",
         "gamma": "rad", "H": "m", "deflection": "rad"}
PLATFORM_ALPHA_SCALE = 5.0  # the authors' platform's α factor (spec: trimmable within ±20° with it)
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
        "plant": {"flight_mode": flight_mode, "alpha_scale": PLATFORM_ALPHA_SCALE, "transfer": transfer,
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


def _analytic_inertia(scenario) -> tuple:
    """Table 1's principal inertia, changed as the scenario's [plant] asks (the manoeuvre asks nothing)."""
    plant = scenario.raw.get("plant", {})
    J = np.asarray(INERTIA, float)
    if plant.get("inertia") is not None:
        J = np.diag(np.asarray(plant["inertia"], float)) if np.ndim(plant["inertia"]) == 2 else np.asarray(plant["inertia"])
    return tuple(J * np.asarray(plant.get("inertia_scale", [1.0, 1.0, 1.0]), float))


def compare_hypersonic_engines(scenario, *, x_cg_scale: float = 1.0, perturb=()) -> dict:
    """Run ``scenario`` in MuJoCo and in the analytic model; the maximum deviations and the setup.

    ``x_cg_scale`` ≠ 1 changes the analytic model's lever only (a sensitivity check); ``perturb``: scenario
    overrides for the MuJoCo side only (:func:`mjatt.analytic.perturbed`)."""
    if scenario.vehicle != "winged_cone":
        raise ValueError(f"scenario {scenario.name!r} flies the {scenario.vehicle}, not the winged_cone")
    model, adapter = prepare_plant(scenario)   # the nominal plant: the analytic side's configuration
    mj, mj_wall, times, dist = mujoco_reference(perturbed(scenario, perturb))
    t1 = time.perf_counter()
    ini = scenario.initial
    cfg = adapter.config
    an = simulate_hypersonic(scenario.make_controller(), times, attitude=ini["attitude"], rates=ini["rates"],
                             speed=ini["speed"], altitude=ini["altitude"], gamma=ini["gamma"], chi=ini["chi"],
                             deflection=ini["deflection"], alpha_scale=cfg.alpha_scale, transfer=cfg.transfer,
                             x_cg=aero_data.X_CG * x_cg_scale, airframe=adapter.airframe,
                             uncertainty=adapter.uncertainty, flight_mode=adapter.flight_mode, mass=aero_data.MASS,
                             inertia=_analytic_inertia(scenario), tau_a=adapter.surface_tau,
                             rate_limit=adapter.rate_limit, delta_max=float(adapter.surface_range[0, 1]),
                             saturation=scenario.saturation, moment_disturbance=dist)
    t2 = time.perf_counter()
    s = mj.signals
    if len(mj.times) != len(times) or np.any(mj.times != times):
        raise RuntimeError("MuJoCo and analytic sample instants differ")
    dev = _deviations(s, an)
    return {
        "scenario": scenario.name, "controller": scenario.controller["name"], "duration": float(scenario.duration),
        "samples": int(len(times)), "flight_mode": adapter.flight_mode, "aero": cfg.label,
        "perturb": list(perturb),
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


def crosscheck_hypersonic(duration: float = 4.0, sensitivity: bool = True, cases=None, perturb=()) -> dict:
    """Every case of :data:`CASES` (or those named in ``cases``); ``perturb``: MuJoCo-side overrides (a
    deliberate modelling error).  ``{"vehicle", "passed", "targets", "units", "target_rule", "cases"}``
    (JSON-serialisable).  Targets hold for the 4 s manoeuvre (shorter runs deviate less)."""
    out = {}
    for name, (mode, transfer, desc) in CASES.items():
        if cases is not None and name not in cases:
            continue
        sc = manoeuvre_scenario(mode, transfer, duration)
        row = compare_hypersonic_engines(sc, perturb=perturb)
        row["description"] = desc
        judge(row, TARGETS[name])
        if name == "free" and sensitivity:
            sens = compare_hypersonic_engines(sc, x_cg_scale=1.01, perturb=perturb)
            detected = bool(any(sens[f"max_{k}_diff"] > TARGETS[name][k] for k in QUANTITIES))
            row["sensitivity_x_cg_plus_1pct"] = {
                **{f"max_{k}_diff": sens[f"max_{k}_diff"] for k in QUANTITIES}, "detected": detected,
                "note": "analytic model with x_cg 1 % longer: a modelling difference the targets must detect "
                        "(the case fails if they do not)"}
            if not detected:
                row["failures"].append("x_cg+1% not detected")
                row["passed"] = False
        out[name] = row
    return {"vehicle": "winged_cone", "passed": all(c["passed"] for c in out.values()),
            "targets": {k: TARGETS[k] for k in out}, "measured_reference": {k: MEASURED[k] for k in out},
            "units": dict(UNITS), "target_rule": TARGET_RULE, "perturb": list(perturb), "cases": out}


def format_crosscheck_hypersonic(result: dict) -> str:
    """A plain-text table of :func:`crosscheck_hypersonic`'s result: per case each figure beside its target."""
    keys = list(QUANTITIES)
    head = f"{'case':<10}{'':<8}" + "".join(f"{k + ' [' + UNITS[k] + ']':>17}" for k in keys) + "  result"
    lines = ["cross-check winged cone: MuJoCo (Cartesian, RK4, aero callback) vs analytic flight-path 6-DOF "
             "(own polynomial tables, scipy DOP853)",
             "max |difference| over the samples; " + result.get("target_rule", TARGET_RULE)]
    if result.get("perturb"):
        lines.append("MuJoCo side perturbed: " + "; ".join(result["perturb"]))
    lines += [head, "-" * len(head)]
    for name, c in result["cases"].items():
        lines.append(f"{name:<10}{'figure':<8}" + "".join(f"{c[f'max_{k}_diff']:>17.2e}" for k in keys) + "  "
                     + ("pass" if c["passed"] else "FAIL (" + ", ".join(c["failures"]) + ")"))
        lines.append(f"{'':<10}{'target':<8}" + "".join(f"{c['targets'][k]:>17.2g}" for k in keys))
        sens = c.get("sensitivity_x_cg_plus_1pct")
        if sens:
            lines.append(f"{'':<10}{'x_cg+1%':<8}" + "".join(f"{sens[f'max_{k}_diff']:>17.2e}" for k in keys) + "  "
                         + ("detected (required)" if sens["detected"] else "NOT detected: FAIL"))
    if result["cases"]:
        c = next(iter(result["cases"].values()))
        ex = c["excursion"]
        lines.append(f"MuJoCo {c['integrator']}, h = {c['timestep']:g} s, control {c['control_rate']:g} Hz, surface lag "
                     f"{c['surface_tau']:g} s; {c['aero']}; uncertainty {c['uncertainty']}; manoeuvre: α "
                     f"{ex['alpha_range'][0]:.3f}–{ex['alpha_range'][1]:.3f} rad, |β| ≤ {ex['max_abs_beta']:.3f}, "
                     f"|μ| ≤ {ex['max_abs_mu']:.3f} rad, |ω| ≤ {ex['max_abs_rate']:.3f} rad/s, δ "
                     f"{ex['deflection_range_deg'][0]:.1f}…{ex['deflection_range_deg'][1]:.1f}°, ΔV {ex['V_change']:.1f} m/s, "
                     f"ΔH {ex['H_change']:.1f} m")
    lines.append("x_cg+1%: the analytic model with a 1 % longer lever, a modelling error the targets must detect")
    lines.append("overall: " + ("pass" if result["passed"] else "FAIL"))
    return "\n".join(lines)
