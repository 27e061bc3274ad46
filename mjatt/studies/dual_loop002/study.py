"""Paper 002 (Fang & Wen, PLOS ONE 20(7) e0328622, 2025): dual-loop integral SMC vs PD (and the single-loop
SMC of its section 3.1) on Euler-angle tracking, measured in MuJoCo.

:func:`compare_dual_loop` runs the shipped scenarios ``dual-loop-{ismc,smc,pd}`` (the paper's comparison,
with a torque limit that never binds), ``dual-loop-*-limit50`` (the same at ±50 N m), a wheel-lag
sensitivity (τ_w = 0.02 s instead of 0.05 s) and the naive Euler-error PD (``form = "euler"``), and writes
into ``out_dir``:

* ``report.md`` — every reconstructed number labelled as ours, the metrics defined, the paper's claim
  "the dual-loop law tracks with smaller deviation and smoother torque than PD" tested with the measured
  numbers, and the MuJoCo-vs-analytic cross-check of the three main scenarios;
* ``metrics.csv`` (one row per run), ``crosscheck.csv``;
* PNG figures when matplotlib can be imported (it is not a dependency): Euler angles vs commands,
  tracking errors, torques, ω vs ω_c, s1/s2;
* ``recordings/<run>.rrd`` — one Rerun recording per run (``record=True``).

**Metrics** (:func:`run_metrics`), from the logged samples of a run (the control instants):
e = wrap(Θ(q) − Θ_d(t)) with Θ(q) the Euler angles (:mod:`mjatt.euler`) of the *logged quaternion* and
Θ_d the reference's command at the same instants; per axis (roll φ, yaw ψ, pitch θ) its maximum and RMS
over the window t ≥ ``transient`` (5 s, ours; half the run when the run is shorter than 10 s).  Torques are
the commands the plant received (``torque_cmd``, after the common limit; the last logged sample is never
applied and is left out), per body axis x, y, z: peak |u_i| and RMS over the whole run and over the window,
and the total variation TV_i = Σ_k |u_i,k+1 − u_i,k| (smoothness; larger = rougher), whole run and window.
The returned dict is JSON-serialisable (NaN → None).  :func:`format_dual_loop` renders it for a terminal.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

from mjatt.euler import quat_to_euler, wrap_angle
from mjatt.studies.pipeline import Case, Study, run_study
from mjatt.studies.report import fmt

__all__ = ["LAWS", "CASES", "TRANSIENT", "CROSSCHECK_TARGET", "STUDY", "compare_dual_loop", "format_dual_loop",
           "euler_tracking", "inner_loop_lag_poles", "run_metrics", "total_variation", "window_start"]

#: law key → (scenario name, label)
LAWS = {
    "ismc": ("dual-loop-ismc", "dual-loop integral SMC (eq 15–25)"),
    "smc": ("dual-loop-smc", "single-loop SMC (section 3.1)"),
    "pd": ("dual-loop-pd", "rate-space PD (comparison law)"),
}
#: case key → (scenario-name suffix, overrides, description)
CASES = {
    "nominal": ("", [], "the paper's comparison: torque limit ±2000 N m, never reached (ours)"),
    "limit50": ("-limit50", [], "torque limited to ±50 N m (ours)"),
    "tau0.02": ("", ["plant.wheel_tau=0.02"], "wheel lag τ_w = 0.02 s instead of 0.05 s (sensitivity)"),
}
#: diagnostic runs: id → (scenario, overrides, description)
DIAGNOSTICS = {
    "pd_euler/nominal": ("dual-loop-pd", ['controller.form="euler"'],
                         "naive PD u = −Kp e − Kd ė applied straight as body torque"),
}
#: start of the post-transient window [s] (ours)
TRANSIENT = 5.0
#: cross-check target, max |ω_MuJoCo − ω_analytic| [rad/s]
CROSSCHECK_TARGET = 1e-8
AXES_EULER = ("roll", "yaw", "pitch")
AXES_BODY = ("x", "y", "z")
_KEEP = ("quat", "omega", "torque_cmd", "torque_demand", "omega_c", "s1", "s2", "sliding")

# ------------------------------------------------------------------ metrics (pure functions)
def total_variation(u: np.ndarray) -> np.ndarray:
    """Σ_k |u_{k+1} − u_k| per column [N m] → (3,)."""
    u = np.asarray(u, float)
    return np.abs(np.diff(u, axis=0)).sum(axis=0) if len(u) > 1 else np.zeros(u.shape[1])


def euler_tracking(times, quat, reference) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(Θ, Θ_d, e): Euler angles of the logged quaternions, the command, e = wrap(Θ − Θ_d); each (N, 3).

    Θ(q) is taken without the singularity guard (finite everywhere) so that a run that tumbles through
    ψ = ±90° can still be measured."""
    theta = quat_to_euler(np.asarray(quat, float), margin=None)
    if hasattr(reference, "euler"):
        theta_d = np.asarray(reference.euler(np.asarray(times, float))[0], float)
    else:
        theta_d = quat_to_euler(reference.sample(np.asarray(times, float))[0], margin=None)
    return theta, theta_d, wrap_angle(theta - theta_d)


def _rms(x, axis=0):
    x = np.asarray(x, float)
    return np.sqrt(np.mean(x * x, axis=axis)) if x.size else np.full(x.shape[1:], np.nan)


def _amax(x, axis=0):
    x = np.asarray(x, float)
    return np.max(np.abs(x), axis=axis) if x.size else np.full(x.shape[1:], np.nan)


def inner_loop_lag_poles(c2: float, k2: float, eta: float, delta: float, tau: float) -> dict:
    """Roots of the dual-loop inner loop, linearised inside the boundary layer, with the wheel lag.

    With ω_c held, |s2| ≤ Δ and K = k2 + η/Δ, the law is u/J = −(C2 + K) ω̃ − C2 K ∫ω̃; with J ω̇ = T_c and
    τ Ṫ_c = u − T_c this gives τ s³ + s² + (C2 + K) s + C2 K = 0, stable (Routh) iff τ < (C2 + K)/(C2 K).
    """
    K = k2 + (eta / delta if delta > 0 else math.inf)
    roots = np.roots([tau, 1.0, c2 + K, c2 * K])
    roots = roots[np.argsort(-roots.real)]
    zeta = min(float(-r.real / abs(r)) for r in roots if abs(r) > 0)
    return {"K": K, "tau": tau, "tau_max": (c2 + K) / (c2 * K),
            "roots": [[float(r.real), float(r.imag)] for r in roots], "least_damping": zeta}


def window_start(duration: float, transient: float = TRANSIENT) -> float:
    """Start of the post-transient window: ``transient``, or half the run when the run is shorter than
    twice that."""
    return min(transient, 0.5 * duration)


def run_metrics(times, signals, reference, t_window: float) -> dict:
    """The comparison's metrics of one run (see the module docstring); per-axis lists and totals."""
    t = np.asarray(times, float)
    _, _, e = euler_tracking(t, signals["quat"], reference)
    win = t >= t_window - 1e-12
    u = np.asarray(signals["torque_cmd"], float)[:-1]  # the last sample is never applied
    tu = t[:-1]
    uw = u[tu >= t_window - 1e-12]
    demand = np.asarray(signals["torque_demand"], float)[:-1]
    out = {
        "t_window": float(t_window), "end_time": float(t[-1]), "window_samples": int(win.sum()),
        "e_max": _amax(e[win]).tolist(), "e_rms": _rms(e[win]).tolist(), "e_max_all": _amax(e).tolist(),
        "e_final": e[-1].tolist(),
        "torque_peak": _amax(u).tolist(), "torque_rms": _rms(u).tolist(), "torque_tv": total_variation(u).tolist(),
        "torque_peak_window": _amax(uw).tolist(), "torque_rms_window": _rms(uw).tolist(),
        "torque_tv_window": total_variation(uw).tolist() if len(uw) else [math.nan] * 3,
        "torque_demand_peak": _amax(demand).tolist(),
        "saturated_fraction": float(np.mean(np.any(np.abs(demand - u) > 1e-12, axis=1))) if len(u) else 0.0,
    }
    # totals over the axes
    out["e_max_total"] = float(np.max(out["e_max"])) if win.any() else math.nan
    out["e_rms_total"] = float(_rms(e[win].ravel())) if win.any() else math.nan
    out["torque_peak_total"] = float(np.max(out["torque_peak"]))
    out["torque_rms_total"] = float(_rms(u.ravel()))
    out["torque_tv_total"] = float(np.sum(out["torque_tv"]))
    out["torque_peak_window_total"] = float(np.max(out["torque_peak_window"])) if len(uw) else math.nan
    out["torque_tv_window_total"] = float(np.sum(out["torque_tv_window"])) if len(uw) else math.nan
    if "omega_c" in signals:
        wt = np.asarray(signals["omega"], float) - np.asarray(signals["omega_c"], float)
        out["omega_tilde_max_window"] = float(np.max(np.abs(wt[win]))) if win.any() else math.nan
        out["omega_tilde_max"] = float(np.max(np.abs(wt)))
    for name in ("s1", "s2", "sliding"):
        if name in signals:
            s = np.asarray(signals[name], float)
            out[f"{name}_max_window"] = float(np.max(np.abs(s[win]))) if win.any() else math.nan
    return out


# ------------------------------------------------------------------ the pipeline's steps
def _plan(ctx) -> list[Case]:
    d = ctx.duration
    runs = [(f"{law}/{case}", law, case, name + suffix, list(overrides), desc)
            for case, (suffix, overrides, desc) in CASES.items() for law, (name, _label) in LAWS.items()]
    runs += [(rid, rid.split("/")[0], "diagnostic", name, list(overrides), desc)
             for rid, (name, overrides, desc) in DIAGNOSTICS.items()]
    return [Case(rid, name, overrides + ([f"duration={d!r}"] if d is not None else []),
                 {"law": law, "case": case, "description": desc, "overrides": overrides})
            for rid, law, case, name, overrides, desc in runs]


def _measure(case, sc, r) -> dict:
    reference = sc.make_reference()
    return {"duration": sc.duration, "times": r.times, "signals": {k: r.signals[k] for k in _KEEP if k in r.signals},
            "reference": reference,
            "metrics": run_metrics(r.times, r.signals, reference, window_start(sc.duration)) if len(r.times) >= 2
            else {},
            "torque_limit": sc.plant.get("torque_limit"), "wheel_tau": sc.plant.get("wheel_tau")}


def _crosscheck(duration, crosscheck_duration, show) -> dict:
    from mjatt.vehicles.satellite.crosscheck import compare_satellite
    from mjatt.scenario import load_scenario

    out = {}
    for law, (name, _label) in LAWS.items():
        full = load_scenario(name).duration if duration is None else duration
        cd = min(crosscheck_duration, full)
        sc = load_scenario(name, overrides=[f"duration={cd!r}"])
        if show:
            sys.stderr.write(f"cross-check {name} ({cd:g} s) ... ")
            sys.stderr.flush()
        try:
            row = compare_satellite(sc)
            row["passed"] = bool(row["max_omega_diff"] < CROSSCHECK_TARGET)
            row["status"] = "completed"
        except Exception as e:  # noqa: BLE001
            row = {"scenario": name, "duration": cd, "status": "error", "message": repr(e), "passed": False}
        row["target_omega"] = CROSSCHECK_TARGET
        out[law] = row
        if show:
            sys.stderr.write(f"{row.get('max_omega_diff', float('nan')):.3g} rad/s\n")
    return out


# ------------------------------------------------------------------ the claim
def _claim(runs, case) -> dict:
    """The paper's claim (section 4, Figs 2–3) for one case: the dual-loop law tracks with smaller deviation
    and smoother torque than PD — tested on the measured numbers."""
    a, b = runs.get(f"ismc/{case}"), runs.get(f"pd/{case}")
    out = {"case": case, "statement": "the dual-loop law tracks with smaller deviation and smoother torque than PD"}
    if a is None or b is None:
        return {**out, "testable": False, "verdict": "not run"}
    bad = [r for r in (a, b) if r["status"] != "completed"]
    if bad:
        why = "; ".join(f"{r['law']} {r['status']}: {r['message']}" for r in bad)
        out.update(testable=False, ismc_status=a["status"], pd_status=b["status"],
                   verdict=f"not comparable as stated: {why}")
        return out
    ma, mb = a["metrics"], b["metrics"]

    def pair(key):
        x, y = ma[key], mb[key]
        return {"ismc": x, "pd": y, "ratio": (x / y) if y else None, "ismc_smaller": bool(x < y)}

    out.update(testable=True,
               deviation_max=pair("e_max_total"), deviation_rms=pair("e_rms_total"),
               tv_window=pair("torque_tv_window_total"), tv_whole=pair("torque_tv_total"),
               peak_torque=pair("torque_peak_total"), peak_torque_window=pair("torque_peak_window_total"),
               rms_torque=pair("torque_rms_total"))
    dev = out["deviation_max"]["ismc_smaller"] and out["deviation_rms"]["ismc_smaller"]
    smooth_w = out["tv_window"]["ismc_smaller"]
    smooth_all = out["tv_whole"]["ismc_smaller"]
    out["deviation_holds"] = bool(dev)
    out["smoother_after_transient"] = bool(smooth_w)
    out["smoother_whole_run"] = bool(smooth_all)
    # fmt: a ratio is None when the PD's value is 0 (e.g. the TV of a one-sample window)
    parts = ["smaller deviation: " + ("yes" if dev else "no")
             + f" (max |e| ratio ISMC/PD {fmt(out['deviation_max']['ratio'], 3)})",
             "smoother torque after the transient: " + ("yes" if smooth_w else "no")
             + f" (TV ratio {fmt(out['tv_window']['ratio'], 3)})",
             "smoother torque over the whole run: " + ("yes" if smooth_all else "no")
             + f" (TV ratio {fmt(out['tv_whole']['ratio'], 3)}, peak torque ratio "
               f"{fmt(out['peak_torque']['ratio'], 3)})"]
    out["verdict"] = "; ".join(parts)
    return out


# ------------------------------------------------------------------ reconstructions
def _reconstructions() -> dict:
    """The numbers the runs use that the paper does not give, read from the shipped scenarios."""
    from mjatt.scenario import load_scenario

    sc = {law: load_scenario(name) for law, (name, _l) in LAWS.items()}
    base = sc["ismc"]
    d = base.disturbances[0]
    return {
        "duration": base.duration, "control_rate": base.control_rate,
        "inertia": base.plant["inertia"], "wheel_tau": base.plant["wheel_tau"],
        "torque_limit": base.plant["torque_limit"],
        "torque_limit_variant": load_scenario("dual-loop-ismc-limit50").plant["torque_limit"],
        "reference": {k: v for k, v in base.reference.items()},
        "disturbance": d,
        "ismc": {k: v for k, v in sc["ismc"].controller.items()},
        "smc": {k: v for k, v in sc["smc"].controller.items()},
        "pd": {k: v for k, v in sc["pd"].controller.items()},
        "initial": base.initial,
    }


def _analyse(runs, ctx) -> dict:
    recon = _reconstructions()
    ism = recon["ismc"]
    gains = [float(np.min(ism[k])) for k in ("c2", "k2", "eta")]
    ctx.dur = ctx.duration if ctx.duration is not None else recon["duration"]
    return {"cross": _crosscheck(ctx.duration, ctx.crosscheck_duration, ctx.show),
            "claims": {case: _claim(runs, case) for case in ("nominal", "limit50", "tau0.02")},
            "recon": recon,
            "lag": {f"{tau:g}": inner_loop_lag_poles(*gains, ism["delta"], tau) for tau in (recon["wheel_tau"], 0.02)}}


def _result(runs, ctx) -> dict:
    a = ctx.analysis
    return {"duration": ctx.dur, "transient": window_start(ctx.dur), "claims": a["claims"], "crosscheck": a["cross"],
            "reconstructions": a["recon"], "inner_loop_lag": a["lag"]}


def _progress(rec) -> str:
    m = rec["metrics"]
    return f"max|e| {m['e_max_total']:.3g} rad, peak {m['torque_peak_total']:.4g} N m"


STUDY = Study(plan=_plan, measure=_measure, analyse=_analyse,
              csvs="mjatt.studies.dual_loop002.report:csvs", figures="mjatt.studies.dual_loop002.figures:figures",
              sections="mjatt.studies.dual_loop002.report:sections",
              result=_result, progress=_progress,
              result_keys=("law", "case", "scenario", "overrides", "description", "status", "message", "wall_time",
                           "recording", "metrics", "torque_limit", "wheel_tau"))


def compare_dual_loop(out_dir, record: bool = True, progress: bool | None = None, duration: float | None = None,
                      crosscheck_duration: float = 5.0, figures: bool = True) -> dict:
    """Run paper 002's comparison and write the report, CSVs, figures and recordings into ``out_dir``.

    Args:
        out_dir: folder (created).
        record: one ``.rrd`` per run in ``out_dir/recordings``.
        progress: one line per run on stderr (None: only when stderr is a terminal).
        duration: override every scenario's duration [s] (fast tests only; the report's numbers are 20 s
            runs).  The post-transient window starts at min(5 s, duration / 2).
        crosscheck_duration: seconds of each MuJoCo-vs-analytic cross-check (capped at the duration).
        figures: draw PNG figures if matplotlib is importable.
    """
    return run_study(STUDY, out_dir, record=record, progress=progress, figures=figures, duration=duration,
                     crosscheck_duration=crosscheck_duration)


def format_dual_loop(result: dict) -> str:
    """Plain-text summary of :func:`compare_dual_loop`'s result."""
    lines = [f"paper 002 dual-loop comparison ({result['duration']:g} s runs; window t >= {result['transient']:g} s; "
             "reconstructed values, see report.md)"]
    head = (f"{'run':<18}{'status':<11}{'max|e| rad':>11}{'RMS e rad':>11}{'peak u Nm':>11}{'RMS u Nm':>10}"
            f"{'TV u Nm':>10}{'TV win Nm':>10}")
    lines += [head, "-" * len(head)]
    def g(m, k, d=3):
        v = m.get(k)
        return "—" if v is None else f"{v:.{d}g}"

    for rid, r in result["runs"].items():
        m = r["metrics"] or {}

        lines.append(f"{rid:<18}{r['status']:<11}{g(m, 'e_max_total'):>11}{g(m, 'e_rms_total'):>11}"
                     f"{g(m, 'torque_peak_total', 4):>11}{g(m, 'torque_rms_total'):>10}"
                     f"{g(m, 'torque_tv_total', 4):>10}{g(m, 'torque_tv_window_total', 4):>10}")
    lines.append("claim (dual loop vs PD): " + result["claims"]["nominal"]["verdict"])
    lines.append("claim at the ±50 N m limit: " + result["claims"]["limit50"]["verdict"])
    for law, c in result["crosscheck"].items():
        if c.get("status") == "completed":
            lines.append(f"cross-check {c['scenario']} ({c['duration']:g} s): max|dω| {c['max_omega_diff']:.3e} rad/s, "
                         f"angle {c['max_angle_diff']:.3e} rad — " + ("pass" if c["passed"] else "FAIL"))
        else:
            lines.append(f"cross-check {law}: error {c.get('message')}")
    lines.append(f"report: {result['report']}")
    if result["recordings"]:
        lines.append(f"recordings: {len(result['recordings'])} .rrd in {Path(result['out_dir']) / 'recordings'}")
    return "\n".join(lines)
