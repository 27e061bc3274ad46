"""Our satellite runs beside the thesis's published numbers (paper 000, Tables 3–5 and settling times).

:func:`compare_satellite` runs every shipped thesis case scenario (``satellite-<law>[-<case>]``, 32
files) plus a few sensitivity runs, and writes into ``out_dir``:

* ``report.md`` — every index defined exactly, every reconstruction marked, our numbers beside the
  thesis's, and the differences we can explain, each with the measurement that explains it;
* ``table3.csv`` (ITAE_ω, effort, ISE_ω, ITAE_q, T_reach), ``table4.csv`` (effort: normal / saturation
  function / input saturation), ``table5.csv`` (reaching time, same conditions), ``settling.csv``
  (T_s without / with the ±1 N m limit) — ours, thesis, ratio ours/thesis side by side;
* ``robustness.csv`` (cases 2 and 5 beside case 1: final error, settling, effort, worst error after
  the disturbance starts), ``sensitivity.csv`` (PD^β operator choices, PD^β-SMC Caputo vs GL),
  ``chattering.csv`` (torque total variation);
* PNG figures (only when matplotlib can be imported — it is not a dependency; the report says so when
  it is missing): per law the thesis's set for case 1 (angular velocity, quaternion, control torque,
  sliding variable for the SMC laws) and overlays across laws and variants;
* ``recordings/<run>.rrd``, one Rerun recording per run (``record=True``).

The returned dict is JSON-serialisable (NaN → ``None``): tables, analyses, file paths, run statuses.
:func:`format_compare` renders Table 3 for a terminal.  Nothing here tunes anything toward the thesis.
"""

from __future__ import annotations

import csv
import math
import sys
import time
from pathlib import Path

import numpy as np

from mjatt import metrics as M
from mjatt import thesis_tables as TT

__all__ = [
    "BOUNDARY_LAWS",
    "CASES",
    "compare_satellite",
    "format_compare",
    "ideal_reaching_time",
    "pd_linear_poles",
    "total_variation",
]

#: case key → (scenario-name suffix, thesis case number, description)
CASES = {
    "nominal": ("", 1, "nominal (Table 1 state, no disturbance)"),
    "disturbance": ("-disturbance", 2, "random torque noise 60–120 s"),
    "boundary": ("-boundary", 3, "sgn replaced by the saturation function sat(S/φ), eq 28"),
    "saturation": ("-saturation", 4, "wheel torque limited to ±1 N m"),
    "inertia140": ("-inertia140", 5, "plant J +40 %, law keeps the nominal J"),
    "inertia160": ("-inertia160", 5, "plant J +60 %, law keeps the nominal J"),
}
#: the laws that have a boundary-layer (case 3) scenario: Table 4's "with saturation function" column
#: has values for these two only
BOUNDARY_LAWS = ("pd_smc", "pd_beta_smc")
SMC_LAWS = ("pd_smc", "pd_smc_rl", "pd_beta_smc", "pd_beta_smc_rl")
SGN_LAWS = ("pd_smc", "pd_beta_smc")

#: extra runs: id → (law, base scenario, overrides, description)
EXTRA_RUNS = {
    "pd_beta/gl-memory10": ("pd_beta", "satellite-pd-beta", ["controller.memory=10.0"],
                            "GL, 10 s short memory"),
    "pd_beta/gl-memory50": ("pd_beta", "satellite-pd-beta", ["controller.memory=50.0"],
                            "GL, 50 s short memory"),
    "pd_beta/oustaloup": ("pd_beta", "satellite-pd-beta", ['controller.method="oustaloup"'],
                          "Oustaloup"),
    "pd_beta_smc/caputo": ("pd_beta_smc", "satellite-pd-beta-smc", ["controller.caputo=true"],
                           "Caputo D^β ω_e in S (caputo = true)"),
    # the thesis's input-saturation numbers for the sgn laws sit next to its saturation-function ones:
    # test whether case 4 was run with the boundary layer on
    "pd_smc/boundary+saturation": ("pd_smc", "satellite-pd-smc-boundary", ["saturation=true"],
                                   "sat(S/φ) and ±1 N m together"),
    "pd_beta_smc/boundary+saturation": ("pd_beta_smc", "satellite-pd-beta-smc-boundary", ["saturation=true"],
                                        "sat(S/φ) and ±1 N m together"),
}

#: the independent simulation of eq 11 with the PD gains quoted in shared/spec/satellite.md ("Known
#: discrepancy"); shown beside our PD run as a cross-check
SPEC_INDEPENDENT_PD = {"itae_omega": 23.1, "control_effort": 1045.0, "ise_omega": 0.354, "itae_q": 64.8,
                       "settling_time": 29.8}

INDEX_LABELS = {
    "itae_omega": "ITAE_ω", "control_effort": "effort", "ise_omega": "ISE_ω", "itae_q": "ITAE_q",
    "reaching_time": "T_reach",
}
# signals kept in memory per run for the figures
_KEEP = ("omega", "quat", "error_angle", "torque_cmd", "sliding")


def _scenario_name(law: str, case: str) -> str:
    return "satellite-" + law.replace("_", "-") + CASES[case][0]


def _wanted_runs(laws) -> list[tuple[str, str, str, list[str], str]]:
    """(run id, law, scenario name, overrides, description) for every run, in order."""
    runs = []
    for law in laws:
        for case in CASES:
            if case == "boundary" and law not in BOUNDARY_LAWS:
                continue
            runs.append((f"{law}/{case}", law, _scenario_name(law, case), [], CASES[case][2]))
    for rid, (law, base, overrides, desc) in EXTRA_RUNS.items():
        if law in laws:
            runs.append((rid, law, base, list(overrides), desc))
    return runs


# ------------------------------------------------------------------ analyses (pure functions)
def total_variation(u: np.ndarray) -> float:
    """Σ_k Σ_i |T_{k+1,i} − T_{k,i}| over the logged command samples [N m] (a chattering measure)."""
    u = np.asarray(u, float)
    return float(np.abs(np.diff(u, axis=0)).sum()) if len(u) > 1 else 0.0


def pd_linear_poles(kp, kd, inertia, tau, band: float = 0.02) -> list[dict]:
    """Closed-loop eigenvalues of the PD law (eq 18) with the wheel lag, linearised about the identity.

    Per axis i: J θ̈ = T_c, τ Ṫ_c = T − T_c, and q_e ≈ −θ/2, ω_e = −θ̇, so T = −K_P θ − K_D θ̇.  With
    x = (θ, θ̇, T_c):  A = [[0, 1, 0], [0, 0, 1/J], [−K_P/τ, −K_D/τ, −1/τ]].  Also the lag-free pair
    (roots of J s² + K_D s + K_P) and the 2 % settling time ln(1/band)/|Re λ_slow| that the slowest
    pole alone implies.
    """
    out = []
    for i in range(3):
        J, P, D, T = float(inertia[i]), float(kp[i]), float(kd[i]), float(tau[i])
        A = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0 / J], [-P / T, -D / T, -1.0 / T]])
        ev = np.linalg.eigvals(A)
        ev = ev[np.argsort(-ev.real)]
        no_lag = np.roots([J, D, P])
        no_lag = no_lag[np.argsort(-no_lag.real)]
        slow = float(-ev[0].real)
        out.append({
            "axis": i + 1, "J": J, "kp": P, "kd": D, "tau": T,
            "eigenvalues": [[float(e.real), float(e.imag)] for e in ev],
            "eigenvalues_no_lag": [[float(e.real), float(e.imag)] for e in no_lag],
            "slowest": -slow, "implied_settling": math.log(1.0 / band) / slow if slow > 0 else math.nan,
        })
    return out


def ideal_reaching_time(law: str, ctrl, s0: np.ndarray, tol: float = 0.02) -> dict:
    """Reaching time of the ideal sliding dynamics each law is built to impose (wheel lag neglected,
    nominal J, D^(±β) with β = 0.001 taken as the identity), from the logged S(0), to the same
    tolerance as :func:`mjatt.metrics.reaching_time` (max_i |S_i| ≤ tol · max_i |S_i(0)|).

    * sgn laws (eq 27, 34): Ṡ_i = −(K_D,i / J_i) K sgn S_i — |S_i| falls linearly;
    * power-rate laws (eq 30, 36): Ṡ_i = −K_m,i |S_i|^α sgn S_i — |S_i|^(1−α) falls linearly at
      (1 − α) K_m,i.
    """
    s0 = np.abs(np.asarray(s0, float))
    target = tol * s0.max()
    J = np.asarray(ctrl.inertia, float)
    if law in SGN_LAWS:
        gain = ctrl.k if law == "pd_smc" else ctrl.kf
        rate = np.asarray(ctrl.kd, float) * gain / J
        per_axis = np.maximum(s0 - target, 0.0) / rate
        rule = "Ṡ_i = −(K_D,i/J_i)·K·sgn S_i"
    else:
        km = np.asarray(ctrl.km if law == "pd_smc_rl" else ctrl.kmf, float) * np.ones(3)
        a = float(ctrl.alpha)
        per_axis = np.maximum(s0 ** (1 - a) - target ** (1 - a), 0.0) / ((1 - a) * km)
        rule = "Ṡ_i = −K_m·|S_i|^α·sgn S_i"
    return {"per_axis": [float(x) for x in per_axis], "t_reach": float(per_axis.max()), "rule": rule,
            "s0": [float(x) for x in np.asarray(s0)]}


def _decay_rate(t, y, lo=1e-6, hi=1e-2) -> float:
    """Exponential decay rate [1/s] of ``y`` from a least-squares fit of ln y on the samples where
    lo·y(0) ≤ y ≤ hi·y(0) after y first drops below hi·y(0); NaN if fewer than 20 samples qualify."""
    y = np.asarray(y, float)
    if len(y) < 2 or y[0] <= 0:
        return math.nan
    below = np.nonzero(y <= hi * y[0])[0]
    if below.size == 0:
        return math.nan
    sel = np.arange(below[0], len(y))
    sel = sel[(y[sel] >= lo * y[0]) & (y[sel] <= hi * y[0])]
    if sel.size < 20:
        return math.nan
    slope = np.polyfit(t[sel], np.log(y[sel]), 1)[0]
    return float(-slope)


def _loglog_slope(t, y, t0, t1) -> float:
    """d ln y / d ln t between t0 and t1 (least squares); NaN if the record is shorter."""
    sel = (t >= t0) & (t <= t1) & (y > 0)
    if t[-1] < t1 or sel.sum() < 20:
        return math.nan
    return float(np.polyfit(np.log(t[sel]), np.log(y[sel]), 1)[0])


def _value_at(t, y, when) -> float:
    if len(t) == 0 or when > t[-1] + 1e-9:
        return math.nan
    return float(np.interp(when, t, y))


# ------------------------------------------------------------------ running
def _execute(rid, law, scenario, rec_path) -> dict:
    from mjatt.runner import simulate

    t0 = time.perf_counter()
    try:
        r = simulate(scenario, out=rec_path, progress=False)
    except Exception as e:  # noqa: BLE001 — a law that raises: record it, go on with the others
        return {"id": rid, "law": law, "scenario": scenario.name, "status": "error", "message": repr(e),
                "wall_time": time.perf_counter() - t0, "recording": None, "metrics": {}, "signals": None,
                "times": None}
    s = r.signals
    t = r.times
    met = dict(r.metrics)
    met["torque_tv"] = total_variation(s["torque_cmd"])
    for i in range(3):
        met[f"itae_omega_{i + 1}"] = M.itae(t, s["omega_error"][:, [i]])
        met[f"itae_q_{i + 1}"] = M.itae(t, s["q_e"][:, [i]])
        met[f"ise_omega_{i + 1}"] = M.ise(t, s["omega_error"][:, [i]])
        met[f"control_effort_{i + 1}"] = M.control_effort(t, s["torque_cmd"][:, [i]])
    ang = s["error_angle"]
    for band in (0.05, 0.10):
        met[f"settling_time_{int(band * 100)}pct"] = M.settling_time(t, ang, band, "relative")
    met["settling_time_qe_max"] = M.settling_time(t, np.abs(s["q_e"]).max(axis=1), 0.02, "relative")
    met["control_effort_trapz"] = M._trapz(t, (s["torque_cmd"] ** 2).sum(axis=1))
    if "torque_applied" in s:
        met["control_effort_applied"] = M.control_effort(t, s["torque_applied"])
    met["error_angle_0"] = float(np.degrees(ang[0]))
    met["max_error_after_60"] = float(np.degrees(ang[t >= 60.0].max())) if t[-1] >= 60.0 else math.nan
    met["final_q_e"] = [float(x) for x in s["q_e"][-1]]
    if "sliding" in s and len(t) > 3:
        half = t >= t[-1] / 2  # sign changes of S per second per axis over the second half of the run
        flips = np.count_nonzero(np.diff(np.sign(s["sliding"][half]), axis=0))
        met["s_sign_changes_per_s"] = flips / (3.0 * max(float(t[-1] - t[half][0]), 1e-12))
    return {"id": rid, "law": law, "scenario": scenario.name, "status": r.status, "message": r.message,
            "wall_time": r.wall_time, "recording": str(rec_path) if rec_path else None, "metrics": met,
            "times": t, "signals": {k: s[k] for k in _KEEP if k in s}, "duration": scenario.duration,
            "control_rate": scenario.control_rate}


def compare_satellite(out_dir, record: bool = True, progress: bool | None = None,
                      duration: float | None = None, laws=None, figures: bool = True) -> dict:
    """Run the thesis's satellite cases, compare with its tables, write the report and files.

    Args:
        out_dir: folder for report.md, the CSVs, the figures and recordings/ (created).
        record: write one ``.rrd`` per run into ``out_dir/recordings``.
        progress: one line per run on stderr (None: only when stderr is a terminal).
        duration: override every scenario's duration [s] — for fast tests only; the thesis's numbers
            are 200 s runs.
        laws: restrict to these law keys (default: all six of :data:`mjatt.thesis_tables.LAWS`).
        figures: draw the PNG figures (if matplotlib is importable).

    Returns a JSON-serialisable dict (see the module docstring).
    """
    from mjatt.scenario import load_scenario

    laws = tuple(TT.LAWS if laws is None else laws)
    unknown = [law for law in laws if law not in TT.LAWS]
    if unknown:
        raise ValueError(f"unknown law(s) {unknown}; allowed: {', '.join(TT.LAWS)}")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    rec_dir = out / "recordings"
    if record:
        rec_dir.mkdir(exist_ok=True)
    show = sys.stderr.isatty() if progress is None else bool(progress)
    plan = _wanted_runs(laws)
    runs: dict[str, dict] = {}
    wall0 = time.perf_counter()
    for n, (rid, law, name, overrides, desc) in enumerate(plan, 1):
        ov = list(overrides) + ([f"duration={duration:g}"] if duration is not None else [])
        sc = load_scenario(name, overrides=ov)
        rec = rec_dir / (rid.replace("/", "__") + ".rrd") if record else None
        if show:
            sys.stderr.write(f"[{n}/{len(plan)}] {rid:28s} {name} {' '.join(overrides)} ... ")
            sys.stderr.flush()
        res = _execute(rid, law, sc, rec)
        res["description"], res["overrides"] = desc, overrides
        runs[rid] = res
        if show:
            m = res["metrics"]
            extra = (f"ITAE_ω {m['itae_omega']:.4g}, effort {m['control_effort']:.4g}, "
                     f"T_s {_ts(m['settling_time'])}" if m else res["message"])
            sys.stderr.write(f"{res['status']} in {res['wall_time']:.1f} s ({extra})\n")
            sys.stderr.flush()
    dur = duration if duration is not None else load_scenario(_scenario_name(laws[0], "nominal")).duration
    analysis = _analyse(runs, laws, dur)
    fig_paths, fig_note = ([], "figures not requested (figures=False)")
    if figures:
        fig_paths, fig_note = _figures(runs, laws, out)
    files = _write_csvs(analysis, out)
    report = out / "report.md"
    report.write_text(_report(runs, analysis, laws, dur, fig_paths, fig_note, record), encoding="utf-8")
    result = {
        "out_dir": str(out), "duration": dur, "laws": list(laws),
        "report": str(report), "files": {**files, "report": str(report)},
        "figures": [str(p) for p in fig_paths], "figures_note": fig_note,
        "recordings": [r["recording"] for r in runs.values() if r["recording"]],
        "wall_time": time.perf_counter() - wall0,
        "runs": {rid: {k: r[k] for k in ("law", "scenario", "status", "message", "wall_time", "recording",
                                          "description", "overrides", "metrics")}
                 for rid, r in runs.items()},
        **analysis,
    }
    return _clean(result)


# ------------------------------------------------------------------ tables and analyses
def _ratio(a, b):
    if a is None or b is None or not np.isfinite(a) or b == 0:
        return None
    return a / b


def _m(runs, rid, key):
    r = runs.get(rid)
    if r is None or not r["metrics"]:
        return None
    v = r["metrics"].get(key)
    return None if v is None else float(v)


def _analyse(runs, laws, dur) -> dict:
    from mjatt.models import load_model
    from mjatt.scenario import load_scenario
    from mjatt import vehicles

    table3 = {}
    for law in laws:
        row = {}
        for idx in TT.TABLE3_INDICES:
            ours = _m(runs, f"{law}/nominal", idx)
            th = TT.TABLE3[law][idx]
            if ours is None and th is None:
                continue
            row[idx] = {"ours": ours, "thesis": th, "ratio": _ratio(ours, th)}
        # per-axis and axis-mean values of the summed indices
        row["per_axis"] = {idx: [_m(runs, f"{law}/nominal", f"{idx}_{i}") for i in (1, 2, 3)]
                           for idx in ("itae_omega", "control_effort", "ise_omega", "itae_q")}
        table3[law] = row

    cond_run = {"normal": "nominal", "saturation_function": "boundary", "input_saturation": "saturation"}

    def cond_table(thesis, key, which):
        tab = {}
        for law in which:
            row = {}
            for cond, case in cond_run.items():
                ours = _m(runs, f"{law}/{case}", key)
                th = thesis[law][cond]
                row[cond] = {"ours": ours, "thesis": th, "ratio": _ratio(ours, th)}
            tab[law] = row
        return tab

    table4 = cond_table(TT.TABLE4, "control_effort", laws)
    table5 = cond_table(TT.TABLE5, "reaching_time", [law for law in laws if law in SMC_LAWS])
    settling = {}
    for law in laws:
        row = {}
        for cond, case in (("nominal", "nominal"), ("saturation", "saturation")):
            ours = _m(runs, f"{law}/{case}", "settling_time")
            th = TT.SETTLING[law][cond]
            row[cond] = {"ours": ours, "thesis": th, "ratio": _ratio(ours, th),
                         "ours_5pct": _m(runs, f"{law}/{case}", "settling_time_5pct"),
                         "ours_10pct": _m(runs, f"{law}/{case}", "settling_time_10pct")}
        settling[law] = row

    robustness = []
    for law in laws:
        for case in ("nominal", "disturbance", "inertia140", "inertia160"):
            r = runs.get(f"{law}/{case}")
            if r is None:
                continue
            robustness.append({
                "law": law, "case": case, "thesis_case": CASES[case][1], "status": r["status"],
                "final_error_deg": _m(runs, r["id"], "final_error_angle"),
                "settling_time": _m(runs, r["id"], "settling_time"),
                "control_effort": _m(runs, r["id"], "control_effort"),
                "itae_q": _m(runs, r["id"], "itae_q"),
                "max_error_after_60_deg": _m(runs, r["id"], "max_error_after_60"),
            })

    # (b) PD^β operator sensitivity, (c) Caputo vs GL
    sensitivity = []
    for rid, label in (("pd_beta/nominal", "GL, full memory (shipped)"), ("pd_beta/gl-memory10", None),
                       ("pd_beta/gl-memory50", None), ("pd_beta/oustaloup", None),
                       ("pd_beta_smc/nominal", "GL (shipped, caputo = false)"), ("pd_beta_smc/caputo", None)):
        r = runs.get(rid)
        if r is None:
            continue
        t, ang = r["times"], r["signals"]["error_angle"] if r["signals"] else None
        entry = {"run": rid, "law": r["law"], "variant": label or r["description"], "status": r["status"],
                 "overrides": r["overrides"]}
        for k in ("itae_omega", "control_effort", "ise_omega", "itae_q", "settling_time", "final_error_angle",
                  "reaching_time"):
            entry[k] = _m(runs, rid, k)
        entry["wall_time"] = r["wall_time"]
        if ang is not None:
            entry["error_deg_at_50"] = math.degrees(_value_at(t, ang, 50.0))
            entry["error_deg_at_100"] = math.degrees(_value_at(t, ang, 100.0))
            entry["loglog_slope_50_200"] = _loglog_slope(t, ang, 50.0, 200.0)
        sensitivity.append(entry)

    caputo = None
    if "pd_beta_smc/caputo" in runs and runs["pd_beta_smc/caputo"]["metrics"]:
        sc = load_scenario("satellite-pd-beta-smc")
        c = sc.make_controller()
        w_e0 = np.asarray(sc.reference["omega"], float) - np.asarray(sc.initial["omega"], float)
        q_pred = np.asarray(c.kd, float) * w_e0 / (2.0 * np.asarray(c.kp, float))
        n = float(np.linalg.norm(q_pred))
        ang_pred = math.degrees(2.0 * math.asin(min(n, 1.0)))
        q_meas = runs["pd_beta_smc/caputo"]["metrics"]["final_q_e"]
        caputo = {"predicted_q_e": [float(x) for x in q_pred], "predicted_angle_deg": ang_pred,
                  "final_q_e": q_meas, "final_angle_deg": _m(runs, "pd_beta_smc/caputo", "final_error_angle"),
                  "gl_final_angle_deg": _m(runs, "pd_beta_smc/nominal", "final_error_angle"),
                  "gl_control_effort": _m(runs, "pd_beta_smc/nominal", "control_effort"),
                  "gl_reaching_time": _m(runs, "pd_beta_smc/nominal", "reaching_time"),
                  "caputo_control_effort": _m(runs, "pd_beta_smc/caputo", "control_effort"),
                  "caputo_reaching_time": _m(runs, "pd_beta_smc/caputo", "reaching_time")}

    # (d) chattering
    chattering = []
    base_of = {"pd_smc/boundary": "pd_smc/nominal", "pd_smc_rl/nominal": "pd_smc/nominal",
               "pd_beta_smc/boundary": "pd_beta_smc/nominal", "pd_beta_smc_rl/nominal": "pd_beta_smc/nominal"}
    for rid in ([f"{law}/nominal" for law in laws] + [f"{law}/boundary" for law in BOUNDARY_LAWS if law in laws]
                + [f"{law}/saturation" for law in laws]):
        r = runs.get(rid)
        if r is None or not r["metrics"]:
            continue
        tv = r["metrics"]["torque_tv"]
        base = base_of.get(rid)
        base_tv = _m(runs, base, "torque_tv") if base else None
        chattering.append({"run": rid, "law": r["law"], "torque_tv": tv,
                           "s_sign_changes_per_s": r["metrics"].get("s_sign_changes_per_s"),
                           "tv_per_s": tv / max(float(r["times"][-1]), 1e-12),
                           "peak_torque": r["metrics"]["peak_torque"],
                           "control_effort": r["metrics"]["control_effort"],
                           "sgn_baseline": base, "reduction_vs_sgn": (base_tv / tv) if base_tv and tv > 0 else None})

    # (a) linearised PD closed loop, the measured tail
    poles = None
    if "pd" in laws:
        sc = load_scenario("satellite-pd")
        c = sc.make_controller()
        adapter = vehicles.adapter("satellite")(load_model(sc.model))
        J = np.diag(adapter.inertia())
        poles = {"axes": pd_linear_poles(c.kp, c.kd, J, adapter.wheel_tau, sc.metrics["settling_band"])}
        slowest = max(poles["axes"], key=lambda a: a["slowest"])
        poles["slowest_axis"] = slowest["axis"]
        poles["slowest"] = slowest["slowest"]
        poles["implied_settling"] = slowest["implied_settling"]
        r = runs.get("pd/nominal")
        if r and r["signals"] is not None:
            poles["measured_tail_rate"] = _decay_rate(r["times"], r["signals"]["error_angle"])
            poles["measured_settling"] = _m(runs, "pd/nominal", "settling_time")
        poles["thesis_settling"] = TT.SETTLING["pd"]["nominal"]
        poles["rate_needed_for_thesis_settling"] = math.log(1.0 / sc.metrics["settling_band"]) / \
            TT.SETTLING["pd"]["nominal"]

    # ideal reaching times and the sgn effort floor
    reaching = {}
    for law in [law for law in laws if law in SMC_LAWS]:
        r = runs.get(f"{law}/nominal")
        if r is None or r["signals"] is None or "sliding" not in r["signals"]:
            continue
        sc = load_scenario(_scenario_name(law, "nominal"))
        c = sc.make_controller()
        ideal = ideal_reaching_time(law, c, r["signals"]["sliding"][0], sc.metrics["reach_tol"])
        ideal["ours"] = _m(runs, f"{law}/nominal", "reaching_time")
        ideal["thesis"] = TT.TABLE5[law]["normal"]
        if law in SGN_LAWS:
            gain = c.k if law == "pd_smc" else c.kf
            ideal["sgn_effort_floor"] = 3.0 * gain ** 2 * float(dur)
            ideal["sgn_effort_floor_200s"] = 3.0 * gain ** 2 * 200.0
            ideal["switching_gain"] = gain
        reaching[law] = ideal

    # Tables 4/5 for the sgn laws: sat(S/φ) vs ±1 N m vs both, and φ against the reaching tolerance
    layer = {}
    for law in BOUNDARY_LAWS:
        if law not in laws or f"{law}/boundary" not in runs:
            continue
        entry = {}
        for key, rid in (("sgn", f"{law}/nominal"), ("boundary", f"{law}/boundary"),
                         ("input_saturation", f"{law}/saturation"), ("both", f"{law}/boundary+saturation")):
            entry[key] = {"run": rid, "control_effort": _m(runs, rid, "control_effort"),
                          "reaching_time": _m(runs, rid, "reaching_time")}
        entry["thesis"] = {c: {"control_effort": TT.TABLE4[law][c], "reaching_time": TT.TABLE5[law][c]}
                           for c in TT.CONDITIONS}
        phi = load_scenario(_scenario_name(law, "boundary")).controller["phi"]
        r = runs[f"{law}/boundary"]
        tol = load_scenario(_scenario_name(law, "boundary")).metrics["reach_tol"]
        entry["phi"] = phi
        entry["reach_threshold"] = (tol * float(np.abs(r["signals"]["sliding"][0]).max())
                                    if r["signals"] is not None else None)
        layer[law] = entry

    return {"table3": table3, "table4": table4, "table5": table5, "settling": settling,
            "robustness": robustness, "sensitivity": sensitivity, "caputo": caputo,
            "chattering": chattering, "poles": poles, "reaching_analysis": reaching, "boundary_layer": layer}


# ------------------------------------------------------------------ output files
def _num(v) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return ""
    return f"{v:.6g}"


def _write_csv(path: Path, header: list[str], rows: list[list]) -> None:
    with path.open("w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(header)
        for row in rows:
            w.writerow([_num(v) if not isinstance(v, str) else v for v in row])


def _write_csvs(a: dict, out: Path) -> dict:
    files = {}
    idx = list(TT.TABLE3_INDICES)
    header = ["law", "thesis_name"] + [f"{i}_{w}" for i in idx for w in ("ours", "thesis", "ratio")]
    rows = []
    for law, row in a["table3"].items():
        cells = [law, TT.LAW_LABELS[law]]
        for i in idx:
            c = row.get(i, {})
            cells += [c.get("ours"), c.get("thesis"), c.get("ratio")]
        rows.append(cells)
    _write_csv(out / "table3.csv", header, rows)
    files["table3"] = str(out / "table3.csv")

    for name, tab in (("table4", a["table4"]), ("table5", a["table5"])):
        header = ["law", "thesis_name"] + [f"{c}_{w}" for c in TT.CONDITIONS for w in ("ours", "thesis", "ratio")]
        rows = [[law, TT.LAW_LABELS[law]] + [row[c][w] for c in TT.CONDITIONS for w in ("ours", "thesis", "ratio")]
                for law, row in tab.items()]
        _write_csv(out / f"{name}.csv", header, rows)
        files[name] = str(out / f"{name}.csv")

    header = ["law", "thesis_name"] + [f"{c}_{w}" for c in ("nominal", "saturation")
                                       for w in ("ours", "thesis", "ratio", "ours_5pct", "ours_10pct")]
    rows = [[law, TT.LAW_LABELS[law]] + [row[c][w] for c in ("nominal", "saturation")
                                         for w in ("ours", "thesis", "ratio", "ours_5pct", "ours_10pct")]
            for law, row in a["settling"].items()]
    _write_csv(out / "settling.csv", header, rows)
    files["settling"] = str(out / "settling.csv")

    keys = ["law", "case", "thesis_case", "status", "final_error_deg", "settling_time", "control_effort",
            "itae_q", "max_error_after_60_deg"]
    _write_csv(out / "robustness.csv", keys, [[r[k] if not isinstance(r[k], int) else str(r[k]) for k in keys]
                                              for r in a["robustness"]])
    files["robustness"] = str(out / "robustness.csv")

    keys = ["run", "law", "variant", "status", "itae_omega", "control_effort", "ise_omega", "itae_q",
            "settling_time", "final_error_angle", "reaching_time", "error_deg_at_50", "error_deg_at_100",
            "loglog_slope_50_200", "wall_time"]
    _write_csv(out / "sensitivity.csv", keys, [[r.get(k) for k in keys] for r in a["sensitivity"]])
    files["sensitivity"] = str(out / "sensitivity.csv")

    keys = ["run", "law", "torque_tv", "tv_per_s", "s_sign_changes_per_s", "peak_torque", "control_effort",
            "sgn_baseline", "reduction_vs_sgn"]
    _write_csv(out / "chattering.csv", keys, [[r.get(k) if r.get(k) is not None else "" for k in keys]
                                             for r in a["chattering"]])
    files["chattering"] = str(out / "chattering.csv")
    return files


def _clean(x):
    """JSON-serialisable copy: numpy → Python, NaN/inf → None, paths → str."""
    if isinstance(x, dict):
        return {str(k): _clean(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_clean(v) for v in x]
    if isinstance(x, np.ndarray):
        return _clean(x.tolist())
    if isinstance(x, (np.floating, float)):
        v = float(x)
        return v if math.isfinite(v) else None
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, Path):
        return str(x)
    return x


# ------------------------------------------------------------------ figures
def _figures(runs, laws, out: Path) -> tuple[list[Path], str]:
    try:
        from matplotlib.figure import Figure
    except ImportError:
        return [], ("matplotlib is not installed, so this report has no figures "
                    "(`pip install matplotlib` and run again to get them)")
    paths: list[Path] = []
    axes_lbl = ("x (1)", "y (2)", "z (3)")

    def save(fig, name):
        p = out / name
        fig.savefig(p, dpi=100)
        paths.append(p)

    for law in laws:
        r = runs.get(f"{law}/nominal")
        if r is None or r["signals"] is None:
            continue
        s, t = r["signals"], r["times"]
        panels = 4 if "sliding" in s else 3
        fig = Figure(figsize=(10, 2.6 * panels), layout="constrained")
        ax = fig.subplots(panels, 1, sharex=True)
        for i in range(3):
            ax[0].plot(t, s["omega"][:, i], label=f"ω_{axes_lbl[i]}")
        ax[0].set_ylabel("ω [rad/s]")
        ax[0].set_title("angular velocity (body frame)")
        for i, c in enumerate("wxyz"):
            ax[1].plot(t, s["quat"][:, i], label=f"q_{c}" + (" (scalar)" if c == "w" else ""))
        ax[1].set_ylabel("q [-]")
        ax[1].set_title("attitude quaternion (w, x, y, z; thesis q4, q1, q2, q3)")
        for i in range(3):
            ax[2].plot(t, s["torque_cmd"][:, i], lw=0.7, label=f"T_{axes_lbl[i]}")
        ax[2].set_ylabel("T [N m]")
        ax[2].set_title("control torque command (body frame, before the 0.1 s wheel lag)")
        if panels == 4:
            for i in range(3):
                ax[3].plot(t, s["sliding"][:, i], lw=0.8, label=f"S_{axes_lbl[i]}")
            ax[3].set_ylabel("S [-]")
            ax[3].set_title("sliding variable")
        for a in ax:
            a.grid(alpha=0.3)
            a.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
        ax[-1].set_xlabel("time [s]")
        fig.suptitle(f"{TT.LAW_LABELS[law]} — case 1 nominal ({r['scenario']})")
        save(fig, f"fig_{law}_nominal.png")

    def overlay(items, name, title, loglog=False):
        items = [(lbl, runs[rid]) for lbl, rid in items if rid in runs and runs[rid]["signals"] is not None]
        if not items:
            return
        fig = Figure(figsize=(10, 5), layout="constrained")
        a = fig.subplots()
        for lbl, r in items:
            t, ang = r["times"], np.degrees(r["signals"]["error_angle"])
            keep = t > 0 if loglog else slice(None)
            a.plot(t[keep], np.maximum(ang[keep], 1e-12), label=lbl, lw=1.0)
        a.set_yscale("log")
        if loglog:
            a.set_xscale("log")
        a.set_xlabel("time [s]" + (" (log)" if loglog else ""))
        a.set_ylabel("attitude-error angle [deg] (log)")
        r0 = items[0][1]
        band = 0.02 * math.degrees(r0["signals"]["error_angle"][0])
        a.axhline(band, color="k", ls="--", lw=0.8, label=f"2 % band ({band:.3g}°)")
        a.set_title(title)
        a.grid(alpha=0.3, which="both")
        a.legend(fontsize=8)
        save(fig, name)

    for case, title in (("nominal", "case 1 nominal"), ("disturbance", "case 2, torque noise 60–120 s"),
                        ("saturation", "case 4, torque limited to ±1 N m"),
                        ("inertia160", "case 5, plant J +60 %")):
        overlay([(TT.LAW_LABELS[law], f"{law}/{case}") for law in laws], f"cmp_error_angle_{case}.png",
                f"Attitude-error angle, all laws — {title}")
    sens = [("GL full memory (shipped)", "pd_beta/nominal"), ("GL 10 s memory", "pd_beta/gl-memory10"),
            ("GL 50 s memory", "pd_beta/gl-memory50"), ("Oustaloup", "pd_beta/oustaloup"),
            ("PD (integer order)", "pd/nominal")]
    overlay(sens, "pd_beta_sensitivity.png", "PD^β: fractional operator choice (log–log: a power-law tail is a "
            "straight line)", loglog=True)
    overlay([("PD^β-SMC, GL D^β (shipped)", "pd_beta_smc/nominal"),
             ("PD^β-SMC, Caputo D^β", "pd_beta_smc/caputo")], "pd_beta_smc_caputo.png",
            "PD^β-SMC: Grünwald–Letnikov vs Caputo D^β ω_e in S")
    # chattering: torque on axis 1 over the last 2 s
    items = [(f"{TT.LAW_LABELS[law]}{' + sat(S/φ)' if case == 'boundary' else ''}", f"{law}/{case}")
             for law, case in (("pd_smc", "nominal"), ("pd_smc", "boundary"), ("pd_smc_rl", "nominal"),
                               ("pd_beta_smc", "nominal"), ("pd_beta_smc", "boundary"),
                               ("pd_beta_smc_rl", "nominal"))]
    items = [(lbl, runs[rid]) for lbl, rid in items if rid in runs and runs[rid]["signals"] is not None]
    if items:
        fig = Figure(figsize=(10, 5), layout="constrained")
        ax = fig.subplots(2, 1, sharex=True)
        for lbl, r in items:
            t = r["times"]
            sel = t >= t[-1] - 2.0
            a = ax[0] if "β" not in lbl else ax[1]
            a.step(t[sel], r["signals"]["torque_cmd"][sel, 0], where="post", lw=0.8, label=lbl)
        for a in ax:
            a.set_ylabel("T_x [N m]")
            a.grid(alpha=0.3)
            a.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
        ax[0].set_title("Chattering: torque command about x over the last 2 s (sgn vs sat(S/φ) vs power rate)")
        ax[-1].set_xlabel("time [s]")
        save(fig, "chattering.png")
    return paths, ""


# ------------------------------------------------------------------ report
def _f(v, nd=4) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "–"
    return f"{v:.{nd}g}"


def _cell(c) -> str:
    """'ours / thesis (ratio×)' for a comparison cell; n/a when neither has a value."""
    if c is None or (c["ours"] is None and c["thesis"] is None):
        return "n/a"
    r = f" ({_f(c['ratio'], 3)}×)" if c["ratio"] is not None else ""
    return f"{_f(c['ours'])} / {_f(c['thesis'])}{r}"


def _ts(v) -> str:
    return "not settled" if v is None or (isinstance(v, float) and not math.isfinite(v)) else f"{v:.4g}"


def _md_table(header, rows) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(str(c).replace("|", "\\|") for c in row) + " |" for row in rows]
    return "\n".join(lines)


def _report(runs, a, laws, dur, fig_paths, fig_note, record) -> str:
    import mujoco

    import mjatt
    from mjatt.models import load_model
    from mjatt.scenario import load_scenario

    base = load_scenario(_scenario_name(laws[0], "nominal"))
    model = load_model(base.model)
    integ = mujoco.mjtIntegrator(model.opt.integrator).name.removeprefix("mjINT_")
    dist = None
    if any(f"{law}/disturbance" in runs for law in laws):
        dsc = load_scenario(_scenario_name(laws[0], "disturbance"))
        dist = dsc.disturbances[0]
    phi = None
    for law in BOUNDARY_LAWS:
        if f"{law}/boundary" in runs:
            phi = load_scenario(_scenario_name(law, "boundary")).controller["phi"]
            break
    ang0 = math.degrees(runs[f"{laws[0]}/nominal"]["signals"]["error_angle"][0]) \
        if runs.get(f"{laws[0]}/nominal", {}).get("signals") is not None else float("nan")
    band = base.metrics["settling_band"]
    rate = base.control_rate
    L = []
    w = L.append
    w("# Satellite: our runs beside the thesis (paper 000, Chakrabarti 2019)\n")
    w(f"Generated by `mjatt.compare.compare_satellite` (mjatt {mjatt.__version__}, MuJoCo {mujoco.__version__}). "
      f"Every scenario ran for **{dur:g} s**" + ("" if abs(dur - 200.0) < 1e-9 else
                                                 " — **shortened for a test: not comparable with the thesis's "
                                                 "200 s numbers**") +
      f"; physics {integ} at {model.opt.timestep * 1e3:g} ms, control at {rate:g} Hz (zero-order hold). "
      f"Thesis numbers: {TT.SOURCE}. Ratios are ours / thesis.\n")

    w("## Reconstructions and choices (not printed in the thesis)\n")
    rec = []
    rec.append(f"- **RECONSTRUCTION — control rate {rate:g} Hz.** The thesis gives no sample rate; every law "
               f"runs at {rate:g} Hz with the command held over the period; the plant is integrated by MuJoCo "
               f"({integ}, {model.opt.timestep * 1e3:g} ms) with the 0.1 s first-order wheel lag of eq 11.")
    if dist is not None:
        rec.append(f"- **RECONSTRUCTION — case 2 noise: σ = {dist['sigma'][0]:g} N m per axis, hold "
                   f"{dist['hold']:g} s**, seeded Gaussian (seed {base.seed}), on {dist['start']:g}–"
                   f"{dist['stop']:g} s. The thesis says \"random noise\" between 60 and 120 s and prints no "
                   "amplitude; these are the defaults of Simulink's Random Number block (variance 1, sample "
                   "time 0.1 s).")
    if phi is not None:
        rec.append(f"- **RECONSTRUCTION — case 3 boundary layer φ = {phi:g}** in sat(S/φ) (eq 28); the thesis "
                   "prints no thickness. Run for PD-SMC and PD^β-SMC only (the laws Table 4's \"with saturation "
                   "function\" column has values for).")
    rec.append("- **RECONSTRUCTION — PD^β operator: Grünwald–Letnikov, full memory** (the whole run, "
               f"{round(dur * rate) + 1} samples per axis) for D^(β−1) ω_e of eq 20. The thesis names no "
               "discretisation or memory; the indices depend on it strongly (sensitivity table below).")
    rec.append("- **Choice — PD^β-SMC D^β ω_e in S is Grünwald–Letnikov, not Caputo** (the thesis says "
               "Caputo). With β = 0.001 Caputo stalls the attitude far from the target (run below); GL "
               "converges and reproduces the thesis's effort and reaching time.")
    rec.append("- **Choice — SMC laws re-derived** from their sliding variables and eq 11 with consistent "
               "signs (the printed eq 23, 26, 27, 30, 34, 36 are not consistent with eq 11/16), Table 2 gains "
               "kept; see `controllers/smc.py`.")
    rec.append("- Case 5: the plant's J is scaled (+40 %, +60 %), every law keeps the nominal "
               "J = diag(50, 75, 100) kg m².")
    w("\n".join(rec) + "\n")

    w("## Index definitions (ours, exactly)\n")
    w(f"All indices are computed by `mjatt.metrics` from the logged control-rate samples t_k = k/{rate:g} s, "
      f"k = 0 … {round(dur * rate)} (both ends), over the whole horizon **[0, {dur:g}] s**. "
      "ω_e = ω_r − ω_s (rad/s, body frame), q_e the vector part of the short-way error quaternion "
      "q_er = q_s⁻¹ ⊗ q_r (eq 16). **Axes are summed** (as in the tuning cost, eq 37).\n")
    w(_md_table(["index", "definition", "integration", "unit"], [
        ["ITAE_ω", "∫ t Σ_i |ω_e,i(t)| dt", "trapezoidal over the samples", "rad"],
        ["ISE_ω", "∫ Σ_i ω_e,i(t)² dt", "trapezoidal", "rad²/s"],
        ["ITAE_q", "∫ t Σ_i |q_e,i(t)| dt", "trapezoidal", "s²"],
        ["control effort", ("∫ Σ_i T_i(t)² dt, T = the held torque **command** (body frame) after the ±1 N m "
         "limit when the scenario enforces it, before the wheel lag"), ("exact for the zero-order hold: "
         "Σ_k Σ_i T_k,i² (t_k+1 − t_k)"), "N² m² s"],
        ["settling time T_s", (f"last exit of the attitude-error angle 2·acos|q_er,w| from the band "
         f"{band * 100:g} % of its initial value ({ang0:.4g}° → {band * ang0:.4g}°); 'not settled' if "
         "still outside at the end"), "linear interpolation between the samples around the last exit",
         "s"],
        ["reaching time T_reach", (f"first t_k with max_i |S_i| ≤ {base.metrics['reach_tol'] * 100:g} % of "
         "max_i |S_i(0)| (S the law's sliding variable as computed by the law)"), ("first sample, no "
         "interpolation"), "s"],
        ["torque total variation", "Σ_k Σ_i |T_k+1,i − T_k,i| of the command (chattering)", "sum", "N m"],
    ]) + "\n")
    w("The thesis defines none of these beyond their names (no horizon, band, axis rule or integration "
      "rule), so every comparison below is against an unknown exact definition.\n")

    # ---- Table 3
    w("## Table 3 — case 1, nominal\n")
    rows = []
    for law, row in a["table3"].items():
        cells = [TT.LAW_LABELS[law]]
        for idx in TT.TABLE3_INDICES:
            c = row.get(idx)
            cells.append(_cell(c))
        rows.append(cells)
    w("Each cell: ours / thesis (ratio).\n")
    w(_md_table(["law"] + [INDEX_LABELS[i] for i in TT.TABLE3_INDICES], rows) + "\n")

    # ---- per axis
    w("### Summed over axes, or per axis?\n")
    w("Our indices sum the three axes. The same runs per axis (1 / 2 / 3) and their mean (sum / 3):\n")
    rows = []
    for law, row in a["table3"].items():
        cells = [TT.LAW_LABELS[law]]
        for idx in ("itae_omega", "control_effort", "ise_omega", "itae_q"):
            pa = row["per_axis"][idx]
            th = TT.TABLE3[law][idx]
            if any(v is None for v in pa):
                cells.append("–")
                continue
            mean = sum(pa) / 3
            cells.append(f"{' / '.join(_f(v, 3) for v in pa)}; mean {_f(mean)} ({_f(_ratio(mean, th), 3)}× thesis)")
        rows.append(cells)
    w(_md_table(["law", "ITAE_ω", "effort", "ISE_ω", "ITAE_q"], rows) + "\n")
    ra = a["reaching_analysis"]
    floor_lines = []
    for law in SGN_LAWS:
        if law in ra and "sgn_effort_floor_200s" in ra[law]:
            e = ra[law]
            floor_lines.append(f"{TT.LAW_LABELS[law]}: 3·K²·200 s = 3 × {e['switching_gain']:g}² × 200 = "
                               f"{e['sgn_effort_floor_200s']:.4g} (thesis {TT.TABLE3[law]['control_effort']:g}, "
                               f"ours {_f(a['table3'][law]['control_effort']['ours'])})")
    if floor_lines:
        w("**Measured: a sgn law's effort is ≈ 3·K²·T (axes summed, whole horizon).** Once on the surface it "
          "switches ±K on every axis, so ∫ΣT² grows by ≈ 3K² per second: " + "; ".join(floor_lines) + ". The "
          "thesis's two sgn-law efforts sit within 2 % of 3·K²·200 s, so for those its effort is an axis "
          "**sum** over a 200 s horizon, as ours is.\n")
    spans = []
    for idx in ("itae_omega", "control_effort", "ise_omega", "itae_q"):
        rs = []
        for law, row in a["table3"].items():
            pa = row["per_axis"][idx]
            if all(v is not None for v in pa) and TT.TABLE3[law][idx]:
                rs.append(sum(pa) / 3 / TT.TABLE3[law][idx])
        if rs:
            spans.append(f"{INDEX_LABELS[idx]} {min(rs):.2f}–{max(rs):.2f}")
    pd_row = a["table3"].get("pd")
    if spans and pd_row and all(v is not None for v in pd_row["per_axis"]["itae_omega"]):
        means = [sum(pd_row["per_axis"][i]) / 3 / TT.TABLE3["pd"][i]
                 for i in ("itae_omega", "control_effort", "ise_omega", "itae_q")]
        w("**Measured: the axis mean (sum / 3) fits some columns and contradicts others.** Axis mean / thesis "
          "over the six laws: " + ", ".join(spans) + ". For PD the mean is "
          + ", ".join(f"{x:.2f}×" for x in means) + " the thesis's (ITAE_ω, effort, ISE_ω, ITAE_q) — so the "
          "≈3× gap of our summed PD indices would largely vanish if the thesis averaged over axes — but the "
          "same reading puts the sgn-law efforts at a third of the thesis's, against the 3·K²·200 s evidence "
          "above. No single axis rule fits every column; we keep the sum (eq 37) and treat the thesis's "
          "axis rule as **unknown**. The settling time does not depend on it (next section).\n")

    # ---- definition sensitivity
    w("### How much the unprinted definitions move the numbers (case 1)\n")
    rows = []
    for law in laws:
        rid = f"{law}/nominal"
        if rid not in runs or not runs[rid]["metrics"]:
            continue
        rows.append([TT.LAW_LABELS[law], _f(_m(runs, rid, "control_effort")), _f(_m(runs, rid, "control_effort_trapz")),
                     _f(_m(runs, rid, "control_effort_applied")), _f(TT.TABLE3[law]["control_effort"]),
                     _ts(_m(runs, rid, "settling_time")), _ts(_m(runs, rid, "settling_time_qe_max")),
                     _f(TT.SETTLING[law]["nominal"])])
    w(_md_table(["law", "effort: command, held (ours)", "command, trapezoidal", "applied T_c (after lag)",
                 "thesis", "T_s: error angle 2 % (ours)", "max_i |q_e,i| 2 %", "thesis T_s"], rows) + "\n")
    pdm = runs.get("pd/nominal", {}).get("metrics") if "pd" in laws else None
    if pdm:
        sp = SPEC_INDEPENDENT_PD
        w("Cross-check: the independent simulation of eq 11 quoted in shared/spec/satellite.md gave, for PD, "
          f"ITAE_ω ≈ {sp['itae_omega']:g}, effort ≈ {sp['control_effort']:g}, ISE_ω ≈ {sp['ise_omega']:g}, "
          f"ITAE_q ≈ {sp['itae_q']:g}, T_s ≈ {sp['settling_time']:g} s; ours: {_f(pdm['itae_omega'])}, "
          f"{_f(pdm['control_effort'])} (trapezoidal {_f(pdm['control_effort_trapz'])}), {_f(pdm['ise_omega'])}, "
          f"{_f(pdm['itae_q'])}, and T_s {_ts(pdm['settling_time'])} s on the error angle but "
          f"{_ts(pdm['settling_time_qe_max'])} s on max_i |q_e,i| — two simulations agree once the "
          "definitions are matched; the thesis's table is the outlier.\n")

    # ---- (a) poles
    p = a["poles"]
    if p:
        w("## PD settling time: the linearised closed loop\n")
        w("Eq 11 + eq 18 + the wheel lag, linearised about the identity, per axis: J θ̈ = T_c, "
          "τ Ṫ_c = T − T_c, q_e ≈ −θ/2, ω_e = −θ̇, so T = −K_P θ − K_D θ̇; state (θ, θ̇, T_c), "
          "eigenvalues by numpy (J from the compiled MJCF, τ from the actuator):\n")
        rows = []
        for ax in p["axes"]:
            ev = ", ".join(f"{e[0]:.4g}{'' if abs(e[1]) < 1e-12 else f'{e[1]:+.4g}j'}" for e in ax["eigenvalues"])
            nl = ", ".join(f"{e[0]:.4g}{'' if abs(e[1]) < 1e-12 else f'{e[1]:+.4g}j'}"
                           for e in ax["eigenvalues_no_lag"])
            rows.append([ax["axis"], f"{ax['J']:g}", f"{ax['kp']:g}", f"{ax['kd']:g}", ev, nl,
                         f"{ax['implied_settling']:.4g}"])
        w(_md_table(["axis", "J [kg m²]", "K_P", "K_D", "eigenvalues with lag [1/s]", "without lag [1/s]",
                     f"ln(1/{band:g})/|λ_slow| [s]"], rows) + "\n")
        w(f"The slowest pole is {p['slowest']:.4g} s⁻¹ (axis {p['slowest_axis']}); the PD is heavily "
          "overdamped (slow pole ≈ −K_P/K_D). A mode that slow alone needs "
          f"{p['implied_settling']:.4g} s to fall to {band * 100:g} %. "
          + (f"Measured on our nonlinear run: the attitude-error angle's tail decays at "
             f"{_f(p.get('measured_tail_rate'))} s⁻¹ (least-squares fit of ln θ over 1e-2 … 1e-6 of θ(0)) and "
             f"T_s = {_ts(p.get('measured_settling'))} s. " if p.get("measured_settling") is not None else "")
          + f"The thesis's T_s = {p['thesis_settling']:g} s would need every mode faster than "
          f"{p['rate_needed_for_thesis_settling']:.3g} s⁻¹ — more than twice as fast as this loop's slowest "
          "pole. With the printed gains, Table 1's J and the 0.1 s lag, a 9.7 s PD settling time is not "
          "reachable whatever the axis rule; which difference in the thesis's own simulation produced it "
          "(gains, plant scaling, settling definition) is **unknown**.\n")

    # ---- Table 4/5, settling
    w("## Table 4 — control effort: normal / with saturation function / with input saturation\n")
    w("Each cell: ours / thesis (ratio). \"with saturation function\" = case 3 (sat(S/φ), "
      f"φ = {_f(phi)}, reconstruction); \"with input saturation\" = case 4 (±1 N m).\n")
    rows = [[TT.LAW_LABELS[law]] + [_cell(row[k]) for k in TT.CONDITIONS] for law, row in a["table4"].items()]
    w(_md_table(["law", "normal", "saturation function", "input saturation"], rows) + "\n")
    w("## Table 5 — reaching time [s], same conditions\n")
    rows = [[TT.LAW_LABELS[law]] + [_cell(row[k]) for k in TT.CONDITIONS] for law, row in a["table5"].items()]
    w(_md_table(["law", "normal", "saturation function", "input saturation"], rows) + "\n")
    if ra:
        w("**Measured: our reaching times follow from each law's own sliding dynamics.** Every SMC law is "
          "built to impose an exact Ṡ (wheel lag neglected, nominal J, D^(±β) with β = 0.001 ≈ identity); "
          "integrating that from our logged S(0) to the same 2 % tolerance gives:\n")
        rows = []
        for law, e in ra.items():
            rows.append([TT.LAW_LABELS[law], e["rule"], " / ".join(f"{x:.3g}" for x in e["s0"]),
                         " / ".join(f"{x:.3g}" for x in e["per_axis"]), _f(e["t_reach"]), _f(e["ours"]),
                         _f(e["thesis"])])
        w(_md_table(["law", "ideal sliding dynamics", "|S_i(0)|", "ideal t_reach per axis [s]",
                     "ideal T_reach [s]", "ours (simulated)", "thesis"], rows) + "\n")
        w("Where the ideal and simulated values agree, our simulated number is what the printed law, Table 2 "
          "gains and Table 1 state imply. A thesis value far from the ideal one cannot come from that "
          "combination; which of them differed in the thesis's simulation is unknown.\n")
    bl = a["boundary_layer"]
    if bl:
        w("### The sgn laws under sat(S/φ), ±1 N m, and both\n")
        rows = []
        for law, e in bl.items():
            th = e["thesis"]
            rows.append([TT.LAW_LABELS[law]]
                        + [f"{_f(e[k]['control_effort'])} / {_f(e[k]['reaching_time'])}"
                           for k in ("sgn", "boundary", "input_saturation", "both")]
                        + [f"{_f(th[c]['control_effort'])} / {_f(th[c]['reaching_time'])}" for c in TT.CONDITIONS])
        w("Each cell: effort / reaching time [s].\n")
        w(_md_table(["law", "ours sgn", "ours sat(S/φ)", "ours sgn, ±1 N m", "ours sat(S/φ) + ±1 N m",
                     "thesis normal", "thesis saturation function", "thesis input saturation"], rows) + "\n")
        notes = []
        for law, e in bl.items():
            gain = ra.get(law, {}).get("switching_gain")
            if gain is not None:
                notes.append(f"{TT.LAW_LABELS[law]}: K = {gain:g} N m < 1 N m")
        def dev(x, y):
            return abs(x / y - 1.0) * 100 if x is not None and y else math.nan

        th_eff = [dev(e["thesis"]["input_saturation"]["control_effort"],
                      e["thesis"]["saturation_function"]["control_effort"]) for e in bl.values()]
        th_rt = [dev(e["thesis"]["input_saturation"]["reaching_time"],
                     e["thesis"]["saturation_function"]["reaching_time"]) for e in bl.values()]
        both = [dev(e["both"]["control_effort"], e["thesis"]["input_saturation"]["control_effort"])
                for e in bl.values()]
        txt = ("Measured: the switching gains are below the ±1 N m limit (" + "; ".join(notes) + "), so the "
               "limit only clips the first seconds and cannot remove the chattering: our sgn-law effort with "
               "input saturation stays near 3·K²·T. The thesis's input-saturation numbers for these two laws "
               f"are instead within {max(th_eff):.0f} % (effort) and {max(th_rt):.0f} % (reaching time) of its "
               "own saturation-function numbers, and our 'sat(S/φ) + ±1 N m' efforts are within "
               f"{max(both):.0f} % of the thesis's input-saturation efforts — consistent with the thesis's "
               "case 4 having been run with the boundary layer on (an inference from these numbers; the thesis "
               "does not say).")
        thr = [f"{TT.LAW_LABELS[law]} φ = {e['phi']:g} vs {_f(e['reach_threshold'], 3)}" for law, e in bl.items()
               if e["reach_threshold"] is not None]
        if thr:
            txt += (" Our boundary-layer reaching time equals the sgn one because the reconstructed φ is below "
                    "the 2 % reaching threshold (" + "; ".join(thr) + "): S crosses the threshold before the "
                    "layer's linear (exponential-decay) region matters. The thesis's longer saturation-function "
                    "reaching times would need a thicker layer; its φ is not printed.")
        w(txt + "\n")
    w("## Settling times T_s [s] (2 % of the initial attitude-error angle)\n")
    rows = []
    for law, row in a["settling"].items():
        n, s = row["nominal"], row["saturation"]
        rows.append([TT.LAW_LABELS[law], _ts(n["ours"]), _f(n["thesis"]), _f(n["ratio"], 3),
                     f"{_ts(n['ours_5pct'])} / {_ts(n['ours_10pct'])}", _ts(s["ours"]), _f(s["thesis"]),
                     _f(s["ratio"], 3)])
    w(_md_table(["law", "nominal: ours", "thesis", "ratio", "ours at 5 % / 10 % band", "±1 N m: ours",
                 "thesis", "ratio"], rows) + "\n")
    txt = "The 5 % / 10 % columns show how much T_s depends on the band, which the thesis does not print."
    pd_s = a["settling"].get("pd", {}).get("nominal")
    if pd_s and pd_s["ours_10pct"] is not None and math.isfinite(pd_s["ours_10pct"]):
        txt += (f" Even with a 10 % band our PD needs {pd_s['ours_10pct']:.4g} s ("
                + ("still above" if pd_s["ours_10pct"] > pd_s["thesis"] else "below")
                + f" the thesis's {pd_s['thesis']:g} s).")
    w(txt + "\n")

    # ---- (b) sensitivity
    sens = a["sensitivity"]
    if sens:
        w("## PD^β: the fractional operator decides the indices (and PD^β-SMC: Caputo vs GL)\n")
        rows = []
        for e in sens:
            rows.append([e["run"], e["variant"], e["status"], _f(e["itae_omega"]), _f(e["control_effort"]),
                         _f(e["ise_omega"]), _f(e["itae_q"]), _ts(e["settling_time"]), _f(e["final_error_angle"]),
                         _f(e.get("error_deg_at_100")), _f(e.get("loglog_slope_50_200"), 3), _f(e["wall_time"], 3)])
        th = TT.TABLE3["pd_beta"]
        rows.append(["thesis PD^β", "(Table 3)", "", _f(th["itae_omega"]), _f(th["control_effort"]),
                     _f(th["ise_omega"]), _f(th["itae_q"]), _f(TT.SETTLING["pd_beta"]["nominal"]), "", "", "", ""])
        w(_md_table(["run", "operator", "status", "ITAE_ω", "effort", "ISE_ω", "ITAE_q", "T_s [s]",
                     "final error [deg]", "error at 100 s [deg]", "d ln θ / d ln t, 50–200 s", "wall [s]"],
                    rows) + "\n")
        w("GL with full memory is the exact fractional integral: its error has a power-law tail (the log–log "
          "slope column: a constant slope is a power law, an exponential tail steepens without bound), so "
          "PD^β does not settle within the run and ITAE_q grows with the horizon. Short memory and the "
          "Oustaloup band truncate the tail — different numbers from the same law. The thesis's PD^β "
          "ITAE_q (102.8) is itself 4.5× its PD's (22.66) despite a shorter printed T_s (9.272 s vs "
          "9.748 s), consistent with a slow tail below its settling band.\n")
    c = a["caputo"]
    if c:
        w(f"**Caputo stall (PD^β-SMC, caputo = true).** With β = 0.001, Caputo D^β ω_e ≈ ω_e − ω_e(0), so at "
          f"rest on the surface 2 K_P q_e = K_D ω_e(0): predicted q_e = "
          f"({', '.join(f'{x:.4f}' for x in c['predicted_q_e'])}), an error angle of "
          f"{c['predicted_angle_deg']:.4g}°. Measured at the end of the Caputo run: q_e = "
          f"({', '.join(f'{x:.4f}' for x in c['final_q_e'])}), {_f(c['final_angle_deg'])}°. With GL (shipped): "
          f"final error {_f(c['gl_final_angle_deg'])}°, effort {_f(c['gl_control_effort'])} (thesis "
          f"{TT.TABLE3['pd_beta_smc']['control_effort']:g}), reaching time {_f(c['gl_reaching_time'])} s "
          f"(thesis {TT.TABLE3['pd_beta_smc']['reaching_time']:g} s).\n")

    # ---- (d) chattering
    ch = a["chattering"]
    if ch:
        w("## Chattering: torque total variation\n")
        rows = [[r["run"], _f(r["torque_tv"]), _f(r["tv_per_s"]), _f(r.get("s_sign_changes_per_s"), 3),
                 _f(r["peak_torque"]), _f(r["control_effort"]),
                 (f"{_f(r['reduction_vs_sgn'], 3)}× less than {r['sgn_baseline']}" if r["reduction_vs_sgn"]
                  else "")] for r in ch]
        w(_md_table(["run", "Σ|ΔT| [N m]", "per second [N m/s]", "S sign changes [1/s/axis]", "peak |T| [N m]",
                     "effort", "vs the sgn law"],
                    rows) + "\n")
        red = [r for r in ch if r["reduction_vs_sgn"]]
        if red:
            ok = all(r["reduction_vs_sgn"] >= 10 for r in red)
            txt = (("Every" if ok else "Not every") + " boundary-layer / power-rate variant cuts the sgn law's "
                   "total variation by ≥ 10× (" + ", ".join(f"{r['run']} {_f(r['reduction_vs_sgn'], 3)}×"
                                                           for r in red) + ").")
        else:
            txt = ""
        sw = [f"{_f(r['s_sign_changes_per_s'], 3)} ({r['law']})" for r in ch
              if r["law"] in SGN_LAWS and r["run"].endswith("/nominal") and r.get("s_sign_changes_per_s")]
        if sw:
            txt += (" On the surface the sgn laws keep switching ±K on every axis: S changes sign " + " and ".join(sw)
                    + " times per second per axis over the second half of the run (a limit cycle, see "
                    "chattering.png) — which is why their command effort is ≈ 3K²T. The 0.1 s wheel lag filters "
                    "that switching: the effort of the torque actually applied to the bus is far lower for these "
                    "laws (column 'applied T_c' in the definitions table above).")
        w(txt + "\n")

    # ---- robustness
    w("## Robustness: cases 2 (disturbance) and 5 (inertia), beside case 1\n")
    w("The thesis gives no numbers for these cases, only \"disturbance effect is rejected\" and \"invariant "
      "to J perturbation\" in its observations. Ours (max error after 60 s = worst attitude error once the "
      "noise window opens):\n")
    rows = [[TT.LAW_LABELS[r["law"]], r["case"], r["status"], _f(r["final_error_deg"]), _ts(r["settling_time"]),
             _f(r["control_effort"]), _f(r["itae_q"]), _f(r["max_error_after_60_deg"])] for r in a["robustness"]]
    w(_md_table(["law", "case", "status", "final error [deg]", "T_s [s]", "effort", "ITAE_q",
                 "max error after 60 s [deg]"], rows) + "\n")
    if dist is not None:
        gains = {law: e["switching_gain"] for law, e in ra.items() if "switching_gain" in e}
        if gains:
            w(f"The reconstructed noise (σ = {dist['sigma'][0]:g} N m per axis) exceeds the switching gains of "
              "the sgn laws (" + ", ".join(f"{TT.LAW_LABELS[k]} {v:g} N m" for k, v in gains.items()) +
              "), so the sliding condition cannot hold while the noise is on; how much the attitude is "
              "knocked off is in the last column.\n")

    # ---- unknowns
    w("## What we cannot explain\n")
    w("- The settling-time gap (PD ≈ 2.5×, see the table): the linearised loop above shows ours follows "
      "from the printed gains, J and lag; what the thesis simulated differently is not recoverable from "
      "the slides.\n"
      "- The ≈ 3× gap in the summed integral indices of the linear laws: an axis mean would largely close "
      "it for PD, but the sgn-law efforts say the thesis summed; which rule each column used is unknown.\n"
      "- The thesis's index definitions (horizon, axis rule, integration rule, settling band, reaching "
      "tolerance): never printed. The SMC effort floor suggests an axis sum over 200 s.\n"
      "- Where a thesis reaching time differs from the ideal one of its own law (table above), the thesis's "
      "S(0) or gains must have differed; we cannot tell which.\n"
      "- Case 2/3 numbers depend on our reconstructions (σ, hold, φ); the thesis prints none.\n")

    # ---- figures and runs
    w("## Figures\n")
    if fig_paths:
        for pth in fig_paths:
            w(f"![{pth.stem}]({pth.name})\n")
    else:
        w(f"No figures: {fig_note}.\n")
    w("## Runs\n")
    rows = [[rid, r["scenario"], " ".join(r["overrides"]) or "–", r["status"] + (f": {r['message']}" if r["message"]
                                                                                 else ""),
             f"{r['wall_time']:.2f}", (Path(r["recording"]).relative_to(Path(r["recording"]).parent.parent).as_posix()
                                      if r["recording"] else "–")]
            for rid, r in runs.items()]
    w(_md_table(["run", "scenario", "overrides", "status", "wall [s]", "recording"], rows) + "\n")
    if not record:
        w("Recordings were not written (record=False).\n")
    return "\n".join(L)


# ------------------------------------------------------------------ terminal
def format_compare(result: dict) -> str:
    """Table 3, ours vs thesis, for a terminal; then where the files are."""
    idx = list(TT.TABLE3_INDICES)
    head = f"{'law':18s}" + "".join(f"{INDEX_LABELS[i]:>26s}" for i in idx)
    lines = [f"Satellite, case 1 nominal, {result['duration']:g} s — ours / thesis (ratio)", head,
             "-" * len(head)]
    for law, row in result["table3"].items():
        cells = []
        for i in idx:
            c = row.get(i)
            cells.append(_cell(c))
        lines.append(f"{TT.LAW_LABELS[law]:18s}" + "".join(f"{c:>26s}" for c in cells))
    bad = [f"{rid}: {r['status']}" for rid, r in result["runs"].items() if r["status"] != "completed"]
    lines.append("")
    if bad:
        lines.append("runs not completed: " + ", ".join(bad))
    lines.append(f"report: {result['report']}")
    if not result["figures"]:
        lines.append(f"figures: none ({result['figures_note']})")
    else:
        lines.append(f"figures: {len(result['figures'])} PNG in {result['out_dir']}")
    if result["recordings"]:
        lines.append(f"recordings: {len(result['recordings'])} .rrd in {Path(result['out_dir']) / 'recordings'}")
    return "\n".join(lines)
