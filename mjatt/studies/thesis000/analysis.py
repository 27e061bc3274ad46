"""Paper 000 (Chakrabarti 2019 thesis): what we measure on each satellite run and how the runs are set
beside the thesis's Tables 3–5 and settling times — the per-run indices (ITAE_ω, ISE_ω, ITAE_q, effort,
T_s, T_reach; :mod:`mjatt.metrics`), the linearised PD loop (eq 11 + eq 18 + the wheel lag), the ideal
sliding dynamics of each SMC law (eq 27, 30, 34, 36), and the analysis dict the report is built from.
"""

from __future__ import annotations

import math

import numpy as np

from mjatt import metrics as M
from mjatt.studies.report import ratio as _ratio
from mjatt.studies.thesis000 import published as TT
from mjatt.studies.thesis000.cases import _KEEP, BOUNDARY_LAWS, CASES, SGN_LAWS, SMC_LAWS, scenario_name

__all__ = ["analyse", "ideal_reaching_time", "measure", "pd_linear_poles", "total_variation"]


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


def measure(case, scenario, r) -> dict:
    """Per run: the runner's metrics plus per-axis indices, the definition variants the report compares
    (5 % / 10 % bands, trapezoidal effort, applied torque), S sign changes, and the signals the figures draw."""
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
    met["control_effort_trapz"] = M.trapezoid(t, (s["torque_cmd"] ** 2).sum(axis=1))
    if "torque_applied" in s:
        met["control_effort_applied"] = M.control_effort(t, s["torque_applied"])
    met["error_angle_0"] = float(np.degrees(ang[0]))
    met["max_error_after_60"] = float(np.degrees(ang[t >= 60.0].max())) if t[-1] >= 60.0 else math.nan
    met["final_q_e"] = [float(x) for x in s["q_e"][-1]]
    if "sliding" in s and len(t) > 3:
        half = t >= t[-1] / 2  # sign changes of S per second per axis over the second half of the run
        flips = np.count_nonzero(np.diff(np.sign(s["sliding"][half]), axis=0))
        met["s_sign_changes_per_s"] = flips / (3.0 * max(float(t[-1] - t[half][0]), 1e-12))
    return {"metrics": met, "times": t, "signals": {k: s[k] for k in _KEEP if k in s},
            "duration": scenario.duration, "control_rate": scenario.control_rate}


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
                           # .get: the runner's metrics need two samples, a run can diverge before that
                           "peak_torque": r["metrics"].get("peak_torque"),
                           "control_effort": r["metrics"].get("control_effort"),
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
        sc = load_scenario(scenario_name(law, "nominal"))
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
        phi = load_scenario(scenario_name(law, "boundary")).controller["phi"]
        r = runs[f"{law}/boundary"]
        tol = load_scenario(scenario_name(law, "boundary")).metrics["reach_tol"]
        entry["phi"] = phi
        entry["reach_threshold"] = (tol * float(np.abs(r["signals"]["sliding"][0]).max())
                                    if r["signals"] is not None else None)
        layer[law] = entry

    return {"table3": table3, "table4": table4, "table5": table5, "settling": settling,
            "robustness": robustness, "sensitivity": sensitivity, "caputo": caputo,
            "chattering": chattering, "poles": poles, "reaching_analysis": reaching, "boundary_layer": layer}


def analyse(runs, ctx) -> dict:
    """The pipeline's analysis step: fixes the horizon (``ctx.dur``) the tables are read at."""
    from mjatt.scenario import load_scenario

    ctx.dur = ctx.duration if ctx.duration is not None else load_scenario(scenario_name(ctx.laws[0], "nominal")).duration
    return _analyse(runs, ctx.laws, ctx.dur)
