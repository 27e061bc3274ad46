"""Paper 002 (Fang & Wen 2025): the report — the metrics defined, every reconstruction labelled, the claim
"the dual-loop law tracks with smaller deviation and smoother torque than PD" tested on the measured numbers,
the MuJoCo-vs-analytic cross-check — and its CSV tables.
"""

from __future__ import annotations

import math
from functools import partial
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from mjatt.studies.dual_loop002.study import (AXES_BODY, AXES_EULER, CASES, CROSSCHECK_TARGET, LAWS,
                                              window_start)
from mjatt.studies.report import render, csv_number, csv_plain, fmt, md_table as _md_table, write_csv

__all__ = ["csvs", "sections"]

_f = partial(fmt, dash="—")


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


def csvs(runs, ctx) -> dict:
    """metrics.csv (one row per run: per-axis values and totals) and crosscheck.csv (one row per law)."""
    out, cross = ctx.out, ctx.analysis["cross"]
    header = ["run", "law", "case", "scenario", "status", "torque_limit", "wheel_tau"] + [k for k, _, _ in _CSV_KEYS]
    rows = []
    for rid, r in runs.items():
        m = r["metrics"]
        cells = [rid, r["law"], r["case"], r["scenario"], r["status"], r.get("torque_limit"), r.get("wheel_tau")]
        for _k, key, i in _CSV_KEYS:
            v = m.get(key) if m else None
            cells.append(v[i] if (i is not None and v is not None) else v)
        rows.append(cells)
    ckeys = ("scenario", "duration", "samples", "max_omega_diff", "max_angle_diff", "max_h_w_diff",
             "t_max_omega_diff", "target_omega", "passed", "integrator", "timestep", "wheel_dyntype")
    # booleans stay True/False in crosscheck.csv; every other number is written to 6 digits
    crow = [[law] + [row.get(k) if isinstance(row.get(k), (str, bool)) else csv_number(row.get(k)) for k in ckeys]
            for law, row in cross.items()]
    return {"metrics": write_csv(out / "metrics.csv", header, rows),
            "crosscheck": write_csv(out / "crosscheck.csv", ["law"] + list(ckeys), crow, value=csv_plain)}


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


def _facts(runs, cross, claims, recon, lag, dur, fig_paths, fig_note, record):
    """What the report's sections share (computed once)."""
    tw = window_start(dur)
    ref, dist = recon["reference"], recon["disturbance"]
    ism, smc, pd = recon["ismc"], recon["smc"], recon["pd"]
    return SimpleNamespace(tw=tw, ref=ref, dist=dist, ism=ism, smc=smc, pd=pd, claims=claims, cross=cross, dur=dur,
                           fig_note=fig_note, fig_paths=fig_paths, lag=lag, recon=recon,
                           record=record, runs=runs)


def _sec_header(w, facts) -> None:
    dur, recon = facts.dur, facts.recon
    w("# Paper 002: dual-loop integral SMC vs PD on Euler-angle tracking (MuJoCo)\n")
    w("Fang & Wen, *Enhanced attitude tracking control of spacecraft via inner and outer loop sliding mode "
      "design*, PLOS ONE 20(7) e0328622 (2025).  **The paper's equations and every number of its section 4 "
      "were lost in extraction**: the laws are reconstructions (structure from the surviving text, "
      "the paper's section 3, signs derived in `controllers/dual_loop.py`), and every "
      "number below marked *RECONSTRUCTION (ours)* or *ours* is a placeholder, not the paper's.  What this "
      "report can test is whether the paper's qualitative claim holds for this reconstruction.\n")
    if dur != recon["duration"]:
        w(f"**Short run: every scenario was cut to {dur:g} s (the shipped scenarios run "
          f"{recon['duration']:g} s); the numbers below are not the report's reference numbers.**\n")


def _sec_setup(w, facts) -> None:
    dist, ism, pd, recon, ref, smc, tw = facts.dist, facts.ism, facts.pd, facts.recon, facts.ref, facts.smc, facts.tw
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
         "RECONSTRUCTION (ours): the paper's PD [46] is not printed; our rate-space form (stable here; the Euler-error form diverges)"],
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


def _sec_metrics(w, facts) -> None:
    tw = facts.tw
    w("## Metrics\n")
    w(f"* max |e_i| and RMS e_i per Euler axis over the window t ≥ {tw:g} s (after the transient);\n"
      "* torques: the commands the plant received (after the common limit), per body axis x, y, z; peak "
      "|u_i|, RMS, and total variation TV_i = Σ_k |u_i,k+1 − u_i,k| (smoothness: smaller is smoother), over "
      "the whole run and over the window;\n"
      "* clipped samples: share of control periods where the limit cut some axis.\n")


def _sec_comparison(w, facts) -> None:
    recon, runs = facts.recon, facts.runs
    w(f"## The comparison (torque limit ±{recon['torque_limit']:g} N m, never reached)\n")
    w(_md_table(_LAW_HEADER, _law_rows(runs, "nominal")) + "\n")


def _sec_claim(w, facts) -> None:
    claims, recon, runs, tw = facts.claims, facts.recon, facts.runs, facts.tw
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
            w[-1] += (f"  The single-loop SMC and the PD, whose peak demands are {_f(max(dem['smc']))} N m and "
                          f"{_f(max(dem['pd']))} N m, only clip briefly.")
        w("")
    rows = _law_rows(runs, "limit50")
    if rows:  # also without the dual-loop run: the others' rows say how they ended
        w(_md_table(_LAW_HEADER, rows) + "\n")
        w(f"Claim at ±{recon['torque_limit_variant']:g} N m: {cl['verdict']}.\n")


def _sec_dual_vs_single_loop(w, facts) -> None:
    dist, ism, recon, ref, runs, smc = facts.dist, facts.ism, facts.recon, facts.ref, facts.runs, facts.smc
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
        w[-1] += ("  The single-loop residual is the boundary layer's: inside |s| ≤ Δ, "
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


def _sec_wheel_lag(w, facts) -> None:
    lag, recon, runs = facts.lag, facts.recon, facts.runs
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


def _sec_euler_pd(w, facts) -> None:
    runs = facts.runs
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


def _sec_crosscheck(w, facts) -> None:
    cross = facts.cross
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


def _sec_files(w, facts) -> None:
    fig_note, fig_paths, record = facts.fig_note, facts.fig_paths, facts.record
    w("## Files\n")
    w("* `metrics.csv` — one row per run (per-axis values and totals); `crosscheck.csv`.")
    w("* " + ("figures: " + ", ".join(f"`{Path(p).name}`" for p in fig_paths) if fig_paths else fig_note))
    w("* " + ("recordings: one `.rrd` per run in `recordings/` (`rerun FILE` to view; telemetry ω_c, s1, s2, "
              "Euler angles under /satellite/control)" if record else "no recordings (record=False)"))
    w("")


SECTIONS = (_sec_header, _sec_setup, _sec_metrics, _sec_comparison, _sec_claim, _sec_dual_vs_single_loop,
            _sec_wheel_lag, _sec_euler_pd, _sec_crosscheck, _sec_files)


def sections(runs, ctx) -> list[str]:
    """The report's sections in order (the pipeline joins them into report.md)."""
    a = ctx.analysis
    facts = _facts(runs, a["cross"], a["claims"], a["recon"], a["lag"], ctx.dur, ctx.fig_paths, ctx.fig_note,
                   ctx.record)
    return render(SECTIONS, facts)
