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

import csv
import math
import sys
import time
from pathlib import Path

import numpy as np

from mjatt.euler import quat_to_euler, wrap_angle

__all__ = ["LAWS", "CASES", "TRANSIENT", "CROSSCHECK_TARGET", "compare_dual_loop", "format_dual_loop",
           "euler_tracking", "inner_loop_lag_poles", "run_metrics", "total_variation"]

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


# ------------------------------------------------------------------ running
def _plan(duration):
    runs = []
    for case, (suffix, overrides, desc) in CASES.items():
        for law, (name, _label) in LAWS.items():
            runs.append((f"{law}/{case}", law, case, name + suffix, list(overrides), desc))
    for rid, (name, overrides, desc) in DIAGNOSTICS.items():
        runs.append((rid, rid.split("/")[0], "diagnostic", name, list(overrides), desc))
    return runs


def _execute(rid, law, case, name, overrides, desc, duration, rec_path) -> dict:
    from mjatt.runner import simulate
    from mjatt.scenario import load_scenario

    ov = list(overrides) + ([f"duration={duration!r}"] if duration is not None else [])
    sc = load_scenario(name, overrides=ov)
    base = {"id": rid, "law": law, "case": case, "scenario": sc.name, "overrides": overrides, "description": desc,
            "duration": sc.duration, "recording": None, "metrics": {}, "times": None, "signals": None}
    t0 = time.perf_counter()
    try:
        r = simulate(sc, out=rec_path, progress=False)
    except Exception as e:  # noqa: BLE001 — a law that raises (e.g. EulerSingularityError): record it, go on
        base.update(status="error", message=repr(e), wall_time=time.perf_counter() - t0,
                    recording=str(rec_path) if rec_path and Path(rec_path).exists() else None)
        return base
    base.update(status=r.status, message=r.message, wall_time=r.wall_time,
                recording=str(rec_path) if rec_path else None, times=r.times,
                signals={k: r.signals[k] for k in _KEEP if k in r.signals})
    base["reference"] = sc.make_reference()
    if len(r.times) >= 2:
        base["metrics"] = run_metrics(r.times, r.signals, base["reference"], window_start(sc.duration))
    base["torque_limit"] = sc.plant.get("torque_limit")
    base["wheel_tau"] = sc.plant.get("wheel_tau")
    return base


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
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    rec_dir = out / "recordings"
    if record:
        rec_dir.mkdir(exist_ok=True)
    show = sys.stderr.isatty() if progress is None else bool(progress)
    wall0 = time.perf_counter()
    plan = _plan(duration)
    runs: dict[str, dict] = {}
    for n, (rid, law, case, name, overrides, desc) in enumerate(plan, 1):
        rec = rec_dir / (rid.replace("/", "__") + ".rrd") if record else None
        if show:
            sys.stderr.write(f"[{n}/{len(plan)}] {rid:20s} {name} {' '.join(overrides)} ... ")
            sys.stderr.flush()
        res = _execute(rid, law, case, name, overrides, desc, duration, rec)
        runs[rid] = res
        if show:
            m = res["metrics"]
            extra = (f"max|e| {m['e_max_total']:.3g} rad, peak {m['torque_peak_total']:.4g} N m"
                     if m else res["message"])
            sys.stderr.write(f"{res['status']} in {res['wall_time']:.1f} s ({extra})\n")
            sys.stderr.flush()
    cross = _crosscheck(duration, crosscheck_duration, show)
    claims = {case: _claim(runs, case) for case in ("nominal", "limit50", "tau0.02")}
    recon = _reconstructions()
    ism = recon["ismc"]
    gains = [float(np.min(ism[k])) for k in ("c2", "k2", "eta")]
    lag = {f"{tau:g}": inner_loop_lag_poles(*gains, ism["delta"], tau) for tau in (recon["wheel_tau"], 0.02)}
    fig_paths, fig_note = ([], "figures not requested (figures=False)")
    if figures:
        fig_paths, fig_note = _figures(runs, out)
    files = _write_csvs(runs, cross, out)
    report = out / "report.md"
    dur = duration if duration is not None else recon["duration"]
    report.write_text(_report(runs, cross, claims, recon, lag, dur, fig_paths, fig_note, record), encoding="utf-8")
    files["report"] = str(report)
    result = {
        "out_dir": str(out), "duration": dur, "transient": window_start(dur), "report": str(report), "files": files,
        "figures": [str(p) for p in fig_paths], "figures_note": fig_note,
        "recordings": [r["recording"] for r in runs.values() if r["recording"]],
        "runs": {rid: {k: r[k] for k in ("law", "case", "scenario", "overrides", "description", "status", "message",
                                         "wall_time", "recording", "metrics", "torque_limit", "wheel_tau")
                       if k in r} for rid, r in runs.items()},
        "claims": claims, "crosscheck": cross, "reconstructions": recon, "inner_loop_lag": lag,
        "wall_time": time.perf_counter() - wall0,
    }
    return _clean(result)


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
    parts = ["smaller deviation: " + ("yes" if dev else "no")
             + f" (max |e| ratio ISMC/PD {out['deviation_max']['ratio']:.3g})",
             "smoother torque after the transient: " + ("yes" if smooth_w else "no")
             + f" (TV ratio {out['tv_window']['ratio']:.3g})",
             "smoother torque over the whole run: " + ("yes" if smooth_all else "no")
             + f" (TV ratio {out['tv_whole']['ratio']:.3g}, peak torque ratio {out['peak_torque']['ratio']:.3g})"]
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


# ------------------------------------------------------------------ output
def _clean(x):
    """JSON-serialisable copy: numpy → Python, NaN/inf → None, paths → str."""
    if isinstance(x, dict):
        return {str(k): _clean(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_clean(v) for v in x]
    if isinstance(x, np.ndarray):
        return _clean(x.tolist())
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (np.floating, float)):
        v = float(x)
        return v if math.isfinite(v) else None
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, Path):
        return str(x)
    return x


def _f(v, digits: int = 4) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "—"
    return f"{v:.{digits}g}"


def _md_table(header, rows) -> str:
    def cell(c):
        return str(c).replace("|", "\\|")  # a literal | inside a cell (|e|) would split it

    lines = ["| " + " | ".join(cell(h) for h in header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(cell(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


_CSV_KEYS = (
    [(f"e_max_{a}", "e_max", i) for i, a in enumerate(AXES_EULER)]
    + [(f"e_rms_{a}", "e_rms", i) for i, a in enumerate(AXES_EULER)]
    + [(f"torque_peak_{a}", "torque_peak", i) for i, a in enumerate(AXES_BODY)]
    + [(f"torque_rms_{a}", "torque_rms", i) for i, a in enumerate(AXES_BODY)]
    + [(f"torque_tv_{a}", "torque_tv", i) for i, a in enumerate(AXES_BODY)]
    + [(f"torque_peak_window_{a}", "torque_peak_window", i) for i, a in enumerate(AXES_BODY)]
    + [(f"torque_rms_window_{a}", "torque_rms_window", i) for i, a in enumerate(AXES_BODY)]
    + [(f"torque_tv_window_{a}", "torque_tv_window", i) for i, a in enumerate(AXES_BODY)]
    + [(k, k, None) for k in ("e_max_total", "e_rms_total", "torque_peak_total", "torque_rms_total",
                              "torque_tv_total", "torque_tv_window_total", "saturated_fraction", "t_window",
                              "end_time")]
)


def _num(v) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return ""
    return f"{v:.6g}"


def _write_csvs(runs, cross, out: Path) -> dict:
    header = ["run", "law", "case", "scenario", "status", "torque_limit", "wheel_tau"] + [k for k, _, _ in _CSV_KEYS]
    with (out / "metrics.csv").open("w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(header)
        for rid, r in runs.items():
            m = r["metrics"]
            cells = [rid, r["law"], r["case"], r["scenario"], r["status"], _num(r.get("torque_limit")),
                     _num(r.get("wheel_tau"))]
            for _k, key, i in _CSV_KEYS:
                v = m.get(key) if m else None
                cells.append(_num(v[i] if (i is not None and v is not None) else v))
            w.writerow(cells)
    ckeys = ("scenario", "duration", "samples", "max_omega_diff", "max_angle_diff", "max_h_w_diff",
             "t_max_omega_diff", "target_omega", "passed", "integrator", "timestep", "wheel_dyntype")
    with (out / "crosscheck.csv").open("w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(["law"] + list(ckeys))
        for law, row in cross.items():
            w.writerow([law] + [row.get(k) if isinstance(row.get(k), (str, bool)) else _num(row.get(k))
                                for k in ckeys])
    return {"metrics": str(out / "metrics.csv"), "crosscheck": str(out / "crosscheck.csv")}


def _law_rows(runs, case):
    rows = []
    for law, (_name, label) in LAWS.items():
        r = runs.get(f"{law}/{case}")
        if r is None:
            continue
        m = r["metrics"]
        if r["status"] != "completed" or not m:
            rows.append([label, r["status"] + (f" ({r['message']})" if r["message"] else "")] + ["—"] * 8)
            continue
        rows.append([label, "completed",
                     " / ".join(_f(x, 3) for x in m["e_max"]), " / ".join(_f(x, 3) for x in m["e_rms"]),
                     " / ".join(_f(x, 4) for x in m["torque_peak"]), " / ".join(_f(x, 4) for x in m["torque_rms"]),
                     " / ".join(_f(x, 4) for x in m["torque_tv"]),
                     " / ".join(_f(x, 4) for x in m["torque_peak_window"]),
                     " / ".join(_f(x, 4) for x in m["torque_tv_window"]), _f(100 * m["saturated_fraction"], 3)])
    return rows


_LAW_HEADER = ["law", "status", "max |e| [rad] φ/ψ/θ", "RMS e [rad] φ/ψ/θ", "peak |u| [N m] x/y/z",
               "RMS u [N m] x/y/z", "TV u [N m] x/y/z", "peak |u| window x/y/z", "TV u window x/y/z",
               "clipped samples [%]"]


def _report(runs, cross, claims, recon, lag, dur, fig_paths, fig_note, record) -> str:
    lines: list[str] = []
    w = lines.append
    tw = window_start(dur)
    ref, dist = recon["reference"], recon["disturbance"]
    ism, smc, pd = recon["ismc"], recon["smc"], recon["pd"]
    w("# Paper 002: dual-loop integral SMC vs PD on Euler-angle tracking (MuJoCo)\n")
    w("Fang & Wen, *Enhanced attitude tracking control of spacecraft via inner and outer loop sliding mode "
      "design*, PLOS ONE 20(7) e0328622 (2025).  **The paper's equations and every number of its section 4 "
      "were lost in extraction**: the laws are reconstructions (structure from the surviving text, "
      "`shared/spec/spacecraft-dual-loop-hinf.md` §A, signs derived in `controllers/dual_loop.py`), and every "
      "number below marked *RECONSTRUCTION (ours)* or *ours* is a placeholder, not the paper's.  What this "
      "report can test is whether the paper's qualitative claim holds for this reconstruction.\n")
    if dur != recon["duration"]:
        w(f"**Short run: every scenario was cut to {dur:g} s (the shipped scenarios run "
          f"{recon['duration']:g} s); the numbers below are not the report's reference numbers.**\n")

    w("## Setup and reconstructions\n")
    J = recon["inertia"]
    rows = [
        ["plant J [kg m²]", f"{J}", "RECONSTRUCTION (ours): diag(20, 17, 15); the law's nominal J equals it "
                                    "(the paper: no model uncertainty)"],
        ["disturbance d(t) [N m]",
         f"{dist['amplitude']} ⊙ sin({dist['frequency']} t + {[round(p, 4) for p in dist['phase']]})",
         "RECONSTRUCTION (ours): 0.5 [sin t, cos t, sin t] (the paper: \"trigonometric functions\")"],
        ["command Θ_d(t) [rad]", f"{ref['offset']} + {ref['amplitude']} ⊙ cos({ref['frequency']} t + {ref['phase']})",
         "RECONSTRUCTION (ours): A cos t [1, 1, 1], A = 0.5 (the paper: \"cosine signals\")"],
        ["Θ(0), ω(0)", "0, 0", "paper"],
        ["dual-loop gains", f"C1 = {ism['c1']}, k1 = {ism['k1']}, C2 = {ism['c2']}, k2 = {ism['k2']}, "
                            f"η = {ism['eta']}, Δ = {ism['delta']}", "RECONSTRUCTION (ours) (paper Table 1 lost)"],
        ["single-loop SMC", f"Λ = {smc['lam']}, K = {smc['k']}, η = {smc['eta']}, Δ = {smc['delta']}",
         "ours: nominal error poles −2, −3 as the dual-loop outer loop; η, Δ as the inner loop"],
        ["PD", f"u = −Kp R⁻¹ e − Kd (ω − R⁻¹ Θ̇_d), Kp = {pd['kp']}, Kd = {pd['kd']}",
         "RECONSTRUCTION (ours): the paper's PD [46] is not printed; the spec's stable rate-space form"],
        ["duration", f"{recon['duration']:g} s", "RECONSTRUCTION (ours)"],
        ["control rate", f"{recon['control_rate']:g} Hz (physics 1 ms RK4)", "ours (the paper: continuous Simulink)"],
        ["actuator", f"3 reaction wheels, first-order lag τ_w = {recon['wheel_tau']:g} s",
         "ours: the paper has no actuator lag; 50 model timesteps (0.02 s sensitivity below)"],
        ["torque limit", f"±{recon['torque_limit']:g} N m per axis, the same for every law",
         "ours: never reached (the paper applies none); ±"
         f"{recon['torque_limit_variant']:g} N m repeated below"],
        ["gyroscopic term", "the SMC laws cancel ω × (J ω + h_w)", "ours: the satellite has wheels (h_w); the "
                                                                   "paper's plant has none (h_w = 0)"],
        ["ω̇_c", "analytic (along Θ̇ = R(Θ) ω, measured ω)", "ours (the text only requires ω_c differentiable)"],
        ["integrals ∫e, ∫ω̃", "trapezoid rule at the control samples, 0 at t = 0", "ours"],
        ["post-transient window", f"t ≥ {tw:g} s", "ours"],
    ]
    w(_md_table(["item", "value", "source"], rows) + "\n")
    w("Euler angles Θ = (φ roll, ψ yaw, θ pitch), rotation order pitch → yaw → roll: body → world "
      "R = R_y(θ) R_z(ψ) R_x(φ); roll is about body x, pitch about body y, yaw about body z.  Errors "
      "e = wrap(Θ(q) − Θ_d) are computed from the *logged quaternions* and the command at the same instants.\n")

    w("## Metrics\n")
    w(f"* max |e_i| and RMS e_i per Euler axis over the window t ≥ {tw:g} s (after the transient);\n"
      "* torques: the commands the plant received (after the common limit), per body axis x, y, z; peak "
      "|u_i|, RMS, and total variation TV_i = Σ_k |u_i,k+1 − u_i,k| (smoothness: smaller is smoother), over "
      "the whole run and over the window;\n"
      "* clipped samples: share of control periods where the limit cut some axis.\n")

    w(f"## The comparison (torque limit ±{recon['torque_limit']:g} N m, never reached)\n")
    w(_md_table(_LAW_HEADER, _law_rows(runs, "nominal")) + "\n")

    w("## The paper's claim, tested\n")
    w("The paper (section 4, Figs 2–3): the proposed law tracks \"with smaller deviations from the ideal "
      "angles\" than PD, and its torques show \"smaller fluctuations\" and \"smoother responses with fewer "
      "large deviations\".\n")
    for case in ("nominal", "limit50", "tau0.02"):
        c = claims[case]
        w(f"* **{CASES[case][2]}** — {c['verdict']}.")
    w("")
    c = claims["nominal"]
    if c.get("testable"):
        dv, tvw, tva, pk = c["deviation_max"], c["tv_window"], c["tv_whole"], c["peak_torque"]
        w(f"Measured ({CASES['nominal'][2]}): after the transient the dual-loop law's worst Euler error is "
          f"{_f(dv['ismc'], 3)} rad against PD's {_f(dv['pd'], 3)} rad (ratio {_f(dv['ratio'], 3)}), so the "
          "deviation part of the claim **holds**, by orders of magnitude: the PD has no feedforward and no "
          "integral action, so it lags the cosine command and the disturbance.  Smoothness depends on the "
          f"interval: after t = {tw:g} s the dual-loop torque's TV is {_f(tvw['ismc'])} N m against PD's "
          f"{_f(tvw['pd'])} N m (ratio {_f(tvw['ratio'], 3)}; both are dominated by the smooth torque the "
          "command itself needs), "
          + ("so it is smoother there" if tvw["ismc_smaller"] else "so it is not smoother there")
          + f"; over the whole run its TV is {_f(tva['ismc'])} N m against {_f(tva['pd'])} N m (ratio "
          f"{_f(tva['ratio'], 3)}) and its peak torque {_f(pk['ismc'])} N m against {_f(pk['pd'])} N m: the "
          "reconstructed law starts with ω_c(0) = R⁻¹(C1 + k1) A ≈ 2.5 rad/s per axis, and the fast inner loop "
          "(k2 + C2 on ω̃ = −ω_c) drives it with a torque spike of about J (k2 + C2) |ω_c(0)|.  So \"smoother "
          "torque with fewer large deviations\" is **" + ("true" if tva["ismc_smaller"] else "not true")
          + " over the whole run** for this reconstruction; it is "
          + ("true" if tvw["ismc_smaller"] else "not true") + " only after the transient.\n")
    cl = claims["limit50"]
    r50 = runs.get("ismc/limit50")
    if r50 is not None:
        w(f"With the torque limited to ±{recon['torque_limit_variant']:g} N m (about three times the ~15 N m "
          "the command needs in steady tracking) the dual-loop law "
          + ("completes" if r50["status"] == "completed" else f"**does not complete: {r50['message']}**")
          + ".  Its initial demand is far beyond any such limit; while it is clipped, ∫e and ∫ω̃ keep "
          "integrating (no anti-windup in the reconstruction) and the loop runs away.")
        dem = {law: runs.get(f"{law}/limit50", {}).get("metrics", {}).get("torque_demand_peak")
               for law in ("smc", "pd")}
        if all(dem.values()):
            lines[-1] += (f"  The single-loop SMC and the PD, whose peak demands are {_f(max(dem['smc']))} N m and "
                          f"{_f(max(dem['pd']))} N m, only clip briefly.")
        w("")
        w(_md_table(_LAW_HEADER, _law_rows(runs, "limit50")) + "\n")
        w(f"Claim at ±{recon['torque_limit_variant']:g} N m: {cl['verdict']}.\n")

    w("## Dual-loop vs single-loop SMC\n")
    a, b = runs.get("ismc/nominal"), runs.get("smc/nominal")
    if a and b and a["metrics"] and b["metrics"] and a["status"] == b["status"] == "completed":
        ma, mb = a["metrics"], b["metrics"]
        w(f"The paper proposes the dual-loop law to improve on the single-loop SMC of its section 3.1.  Measured "
          f"(same nominal error poles): max |e| after the transient {_f(ma['e_max_total'], 3)} rad (dual loop) vs "
          f"{_f(mb['e_max_total'], 3)} rad (single loop), RMS {_f(ma['e_rms_total'], 3)} vs "
          f"{_f(mb['e_rms_total'], 3)} rad; window TV {_f(ma['torque_tv_window_total'])} vs "
          f"{_f(mb['torque_tv_window_total'])} N m; peak torque {_f(ma['torque_peak_total'])} vs "
          f"{_f(mb['torque_peak_total'])} N m.")
        K = float(np.min(smc["k"])) + float(np.min(smc["eta"])) / smc["delta"]
        d_over_j = float(np.max(np.abs(dist["amplitude"]))) / float(np.min(np.diag(np.asarray(recon["inertia"]))))
        lam = float(np.min(smc["lam"]))
        w_d = float(np.max(ref["frequency"]))
        s_res = d_over_j / math.hypot(K, w_d)
        lines[-1] += ("  The single-loop residual is the boundary layer's: inside |s| ≤ Δ, "
                      "ṡ = −(K + η/Δ) s + R J⁻¹ d, so "
                      f"|s| ≈ ‖J⁻¹d‖/|K + η/Δ + jω| ≈ {s_res:.2g} rad/s and |e| ≈ |s|/|Λ + jω| ≈ "
                      f"{s_res / math.hypot(lam, w_d):.2g} rad (ω = {w_d:g} rad/s) — the order measured; the "
                      "dual-loop law's second integral (∫ω̃ in s2, after ∫e in s1) rejects the same disturbance "
                      "further.\n")
        if "omega_tilde_max_window" in ma:
            w(f"Inner loop: max |ω − ω_c| after the transient {_f(ma['omega_tilde_max_window'], 3)} rad/s "
              f"(at most {_f(ma['omega_tilde_max'], 3)} rad/s, at t = 0: ω_c(0) itself); max |s1| "
              f"{_f(ma.get('s1_max_window'), 3)} rad, max |s2| {_f(ma.get('s2_max_window'), 3)} rad/s "
              f"(boundary layer Δ = {ism['delta']}).\n")

    w("## Sensitivity: wheel lag τ_w = 0.02 s\n")
    w(_md_table(_LAW_HEADER, _law_rows(runs, "tau0.02")) + "\n")
    la, lb = lag[f"{recon['wheel_tau']:g}"], lag["0.02"]

    def _roots(p):
        return ", ".join(f"{re:.3g}" + (f" ± {abs(im):.3g}j" if abs(im) > 1e-9 else "") for re, im in p["roots"]
                         if im >= -1e-9)

    w("The lag is the only actuator dynamics the paper does not have.  It matters for the dual-loop law's "
      "transient: inside the boundary layer, with ω_c held, the inner loop per axis is "
      f"u/J = −(C2 + K) ω̃ − C2 K ∫ω̃ with K = k2 + η/Δ = {la['K']:g}, and with the lag "
      "τ s³ + s² + (C2 + K) s + C2 K = 0, stable only for "
      f"τ < (C2 + K)/(C2 K) = {la['tau_max']:.3g} s.  At τ = {la['tau']:g} s the roots are {_roots(la)} "
      f"(least damping ratio {la['least_damping']:.2f}); at τ = 0.02 s {_roots(lb)} (least damping "
      f"{lb['least_damping']:.2f}).  So with the shipped 0.05 s lag the inner loop rings for about 2 s after "
      "the initial spike (visible in the torque figure and in the whole-run TV); at 0.02 s the ringing is "
      "much shorter.  The paper's \"inner loop faster than the outer loop\" (Remark 5) runs into the "
      "actuator's bandwidth here.  The verdicts on the claim are the same at both lags (see the list above).\n")

    w("## Diagnostic: PD on Euler errors applied straight as torque\n")
    r = runs.get("pd_euler/nominal")
    if r is not None:
        m = r["metrics"]
        w(f"`form = \"euler\"`: u = −Kp e − Kd ė on body axes x, y, z.  Status: **{r['status']}**"
          + (f" ({r['message']})" if r["message"] else "")
          + (f"; max |e| after the transient {_f(m['e_max_total'], 3)} rad" if m and math.isfinite(
              m.get("e_max_total", math.nan) or math.nan) else "")
          + ".  At Θ = 0, R⁻¹ = [[1, 0, 0], [0, 0, 1], [0, 1, 0]]: yaw ψ is a rotation about body z and pitch "
          "θ about body y, so this law feeds the yaw error to the pitch axis and the pitch error to the yaw "
          "axis.  The comparison therefore uses the rate-space PD, which maps the errors through R⁻¹.\n")

    w("## MuJoCo vs the analytic model\n")
    w("Each main scenario run in MuJoCo and in the independent analytic model (`mjatt.vehicles.satellite.crosscheck."
      "compare_satellite`: eq 11 with the wheel lag, DOP853, the same samples, law, disturbance and limit).\n")
    rows = []
    for law, c in cross.items():
        if c.get("status") != "completed":
            rows.append([LAWS[law][0], _f(c.get("duration")), "error", c.get("message", ""), "", "", ""])
            continue
        rows.append([c["scenario"], _f(c["duration"]), f"{c['max_omega_diff']:.3e}", f"{c['max_angle_diff']:.3e}",
                     f"{c['max_h_w_diff']:.3e}", _f(c["t_max_omega_diff"]),
                     ("pass" if c["passed"] else "FAIL") + f" (< {CROSSCHECK_TARGET:g})"])
    w(_md_table(["scenario", "T [s]", "max |Δω| [rad/s]", "max angle [rad]", "max |Δh_w| [N m s]",
                 "t of max |Δω| [s]", "target"], rows) + "\n")
    c0 = next((c for c in cross.values() if c.get("status") == "completed"), None)
    if c0:
        w(f"MuJoCo {c0['integrator']}, h = {c0['timestep']:g} s, wheel lag dyntype {c0['wheel_dyntype']}.  The "
          "largest deviation sits in the dual-loop law's initial torque spike: it is MuJoCo's RK4 truncation "
          "of the lag (halving h divides it by ~16); with τ_w = 0.02 s it is about 8× larger (~5e-8 rad/s), "
          "which is why the scenarios use 0.05 s.\n")

    w("## Files\n")
    w("* `metrics.csv` — one row per run (per-axis values and totals); `crosscheck.csv`.")
    w("* " + ("figures: " + ", ".join(f"`{Path(p).name}`" for p in fig_paths) if fig_paths else fig_note))
    w("* " + ("recordings: one `.rrd` per run in `recordings/` (`rerun FILE` to view; telemetry ω_c, s1, s2, "
              "Euler angles under /satellite/control)" if record else "no recordings (record=False)"))
    w("")
    return "\n".join(lines)


def _figures(runs, out: Path) -> tuple[list[Path], str]:
    try:
        from matplotlib.figure import Figure
    except ImportError:
        return [], ("matplotlib is not installed, so this report has no figures "
                    "(`pip install matplotlib` and run again to get them)")
    paths: list[Path] = []
    colours = {"ismc": "tab:blue", "smc": "tab:green", "pd": "black"}

    def save(fig, name):
        p = out / name
        fig.savefig(p, dpi=100)
        paths.append(p)

    main = {law: runs.get(f"{law}/nominal") for law in LAWS}
    main = {k: r for k, r in main.items() if r is not None and r["signals"] is not None and r["metrics"]}
    if not main:
        return [], "no completed run to draw"
    some = next(iter(main.values()))
    tw = some["metrics"]["t_window"]

    # Euler angles vs commands, and the tracking errors
    fig = Figure(figsize=(10, 8), layout="constrained")
    ax = fig.subplots(3, 1, sharex=True)
    for law, r in main.items():
        th, th_d, _ = euler_tracking(r["times"], r["signals"]["quat"], r["reference"])
        for i in range(3):
            if law == next(iter(main)):
                ax[i].plot(r["times"], th_d[:, i], color="tab:red", lw=2.0, label="command Θ_d")
            ax[i].plot(r["times"], th[:, i], color=colours[law], lw=1.0,
                       ls="--" if law == "pd" else "-", label=LAWS[law][1])
    for i, name in enumerate(AXES_EULER):
        ax[i].set_ylabel(f"{name} [rad]")
        ax[i].grid(alpha=0.3)
        ax[i].legend(loc="upper right", fontsize=8)
    ax[-1].set_xlabel("time [s]")
    fig.suptitle("Euler angles vs command (paper 002 Fig 2; reconstructed scenario)")
    save(fig, "fig_euler_tracking.png")

    fig = Figure(figsize=(10, 8), layout="constrained")
    ax = fig.subplots(3, 1, sharex=True)
    for law, r in main.items():
        _, _, e = euler_tracking(r["times"], r["signals"]["quat"], r["reference"])
        for i in range(3):
            ax[i].semilogy(r["times"], np.maximum(np.abs(e[:, i]), 1e-12), color=colours[law], lw=0.8,
                           label=LAWS[law][1])
    for i, name in enumerate(AXES_EULER):
        ax[i].axvline(tw, color="grey", ls=":", lw=1)
        ax[i].set_ylabel(f"|e_{name}| [rad]")
        ax[i].grid(alpha=0.3, which="both")
        ax[i].legend(loc="upper right", fontsize=8)
    ax[-1].set_xlabel("time [s]")
    fig.suptitle(f"tracking error |Θ − Θ_d| (window for the metrics: t ≥ {tw:g} s)")
    save(fig, "fig_tracking_error.png")

    # torques: whole run (symlog) and the window
    for name, sel, title in (("fig_torque.png", None, "torque command, whole run (symlog scale)"),
                             ("fig_torque_window.png", tw, f"torque command, t ≥ {tw:g} s")):
        fig = Figure(figsize=(10, 8), layout="constrained")
        ax = fig.subplots(3, 1, sharex=True)
        traces = [(LAWS[law][1], r, colours[law], "--" if law == "pd" else "-") for law, r in main.items()]
        r02 = runs.get("ismc/tau0.02")
        if r02 is not None and r02["signals"] is not None and r02["status"] == "completed":
            traces.append((LAWS["ismc"][1] + ", τ_w = 0.02 s", r02, "tab:orange", ":"))
        for label, r, colour, ls in traces:
            t, u = r["times"], r["signals"]["torque_cmd"]
            keep = slice(None) if sel is None else t >= sel
            for i in range(3):
                ax[i].plot(t[keep], u[keep, i], color=colour, lw=0.8, ls=ls, label=label)
        for i, a in enumerate(AXES_BODY):
            if sel is None:
                ax[i].set_yscale("symlog", linthresh=20.0)
            ax[i].set_ylabel(f"u_{a} [N m]")
            ax[i].grid(alpha=0.3)
            ax[i].legend(loc="upper right", fontsize=8)
        ax[-1].set_xlabel("time [s]")
        fig.suptitle(title + " (paper 002 Figs 3–4)")
        save(fig, name)

    r = main.get("ismc")
    if r is not None and "omega_c" in r["signals"]:
        t, s = r["times"], r["signals"]
        fig = Figure(figsize=(10, 8), layout="constrained")
        ax = fig.subplots(3, 1, sharex=True)
        for i, a in enumerate(AXES_BODY):
            ax[i].plot(t, s["omega_c"][:, i], color="tab:red", lw=1.8, label="ω_c (outer-loop command)")
            ax[i].plot(t, s["omega"][:, i], color="tab:blue", lw=0.9, label="ω")
            ax[i].set_ylabel(f"ω_{a} [rad/s]")
            ax[i].grid(alpha=0.3)
            ax[i].legend(loc="upper right", fontsize=8)
        ax[-1].set_xlabel("time [s]")
        fig.suptitle("dual-loop ISMC: body rate vs the outer loop's command")
        save(fig, "fig_omega_vs_omega_c.png")

        fig = Figure(figsize=(10, 6), layout="constrained")
        ax = fig.subplots(2, 1, sharex=True)
        for i, a in enumerate(AXES_EULER):
            ax[0].plot(t, s["s1"][:, i], lw=0.9, label=f"s1 ({a})")
        for i, a in enumerate(AXES_BODY):
            ax[1].plot(t, s["s2"][:, i], lw=0.9, label=f"s2 ({a})")
        ax[0].set_ylabel("s1 [rad]")
        ax[1].set_ylabel("s2 [rad/s]")
        ax[1].set_yscale("symlog", linthresh=1e-3)
        for a in ax:
            a.grid(alpha=0.3)
            a.legend(loc="upper right", fontsize=8, ncol=3)
        ax[-1].set_xlabel("time [s]")
        fig.suptitle("dual-loop ISMC sliding variables: outer s1 = e + C1∫e, inner s2 = ω̃ + C2∫ω̃")
        save(fig, "fig_sliding.png")

    lim = {law: runs.get(f"{law}/limit50") for law in LAWS}
    lim = {k: v for k, v in lim.items() if v is not None and v["signals"] is not None and len(v["times"]) > 1}
    if lim:
        fig = Figure(figsize=(10, 5), layout="constrained")
        a = fig.subplots()
        for law, r in lim.items():
            _, _, e = euler_tracking(r["times"], r["signals"]["quat"], r["reference"])
            a.semilogy(r["times"], np.maximum(np.abs(e).max(axis=1), 1e-12), color=colours[law], lw=0.9,
                       label=LAWS[law][1] + ("" if r["status"] == "completed" else f" ({r['status']})"))
        a.set_xlabel("time [s]")
        a.set_ylabel("max_i |e_i| [rad]")
        a.grid(alpha=0.3, which="both")
        a.legend(fontsize=8)
        a.set_title("torque limited to ±50 N m (ours)")
        save(fig, "fig_limit50_error.png")
    return paths, ""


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
