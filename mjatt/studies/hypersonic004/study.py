"""Paper 004 (winged-cone hypersonic vehicle): IPPDSC-NDO against DSC-NDO, PPSMC and PPDSC-NDO under the
small and large uncertainty-and-disturbance cases, the eq 51 NDO test, and the paper's claims tested.

:func:`compare_hypersonic` runs every law on the shipped ``hypersonic-<law>-<case>[-platform]`` scenarios
in three **configurations** and writes ``report.md``, CSVs, PNG figures in the layout of the paper's
figures 4–7 and (optionally) one ``.rrd`` per run:

* ``platform-rad``: the authors' platform's α factor 5 (the only α convention in which the airframe
  can hold α ≈ 0.1 rad within ±20° with eq 1's transfer term), Tables 2–3 in radians as printed;
* ``platform-deg``: the same with Tables 2–3 read in degrees (ρ∞ = ψ2 = 0.8°, ψ1 = 1°: the loop and
  PPF quantities in degrees — the reading in which the PPF is tight enough for Algorithm 1 to matter);
* ``physical-rad``: α in true degrees (the physical default) with eq 1's transfer term: infeasible
  (trim needs ≈ −45° of elevon at α = 0.14 rad) — shown to document what the simulation does.

Metrics per run: :func:`mjatt.vehicles.winged_cone.hypersonic_metrics` (tracking error per channel,
overshoot and settling of the initial transient, PPF-bound violations and worst margin, scaling events,
control activity: total variation and sign reversals per second of the actual deflections).

The claims (paper section 4.2–4.4), tested per configuration exactly as stated in the report:

* small case: IPPDSC-NDO has less overshoot than DSC-NDO and PPSMC, and no chattering (reversal rate of
  the actual elevon increments < :data:`CHATTER_LIMIT` per second);
* large case: PPSMC diverges; DSC-NDO survives with a larger α error than IPPDSC-NDO; IPPDSC-NDO's PPF
  expands and its error never leaves the (expanded) bound; PPDSC-NDO (no scaling) diverges.

A configuration in which IPPDSC-NDO cannot even hold the command before the uncertainty acts (the
physical one) gets "n/a" for every claim, with the reason.

Everything the paper does not give is a labelled reconstruction: Table 4 (the uncertainty cases,
:mod:`mjatt.vehicles.winged_cone.aero`), the α command (:class:`controllers.hypersonic.AttitudeCommand`), the PPSMC
law and Algorithm 1's Step 3 (:mod:`controllers.hypersonic`).
"""

from __future__ import annotations

import json
import math
import sys

import numpy as np

from mjatt.studies.pipeline import Case, Study, run_study
from mjatt.studies.report import csv_short_floats, fmt, md_table as _md_table, write_csv

__all__ = ["compare_hypersonic", "format_compare_hypersonic", "LAWS", "CONFIGS", "CHATTER_LIMIT", "PAPER_EVENTS",
           "FEASIBLE_ERROR", "STUDY"]


def _f(v, nd: int = 3) -> str:
    """:func:`fmt` to 3 significant digits unless told; a function, not ``partial(fmt, nd=3)``, which read
    ``_f(k, 4)`` as a second ``nd`` and raised."""
    return fmt(v, nd)


#: law key → (scenario stem, label)
LAWS = {"ippdsc": ("ippdsc_ndo", "IPPDSC-NDO"), "dsc": ("dsc_ndo", "DSC-NDO"), "ppsmc": ("ppsmc", "PPSMC"),
        "ppdsc": ("ppdsc_ndo", "PPDSC-NDO")}
#: configuration → (scenario suffix, controller units, description)
CONFIGS = {
    "platform-rad": ("-platform", "rad", "α factor 5 (authors' platform), Tables 2–3 in rad as printed"),
    "platform-deg": ("-platform", "deg", "α factor 5 (authors' platform), Tables 2–3 read in degrees"),
    "physical-rad": ("", "rad", "α in true degrees (physical), Tables 2–3 in rad"),
}
CASES = ("small", "large")
#: sign reversals per second of the actual elevon increments above which a law "chatters"
CHATTER_LIMIT = 5.0
#: the paper's reported PPF events in the large case [s]
PAPER_EVENTS = {"expand": (25.86, 26.24), "restore": (28.24,)}
#: figure sample rate [Hz] (the runs are logged at 1 kHz)
FIG_RATE = 100.0


def _run_id(config: str, case: str, law: str) -> str:
    return f"{config}/{case}/{law}"


# ------------------------------------------------------------------ the pipeline's steps
def _plan(ctx) -> list[Case]:
    duration = ctx.duration
    cases = []
    for config, (suffix, units, _d) in CONFIGS.items():
        for case in CASES:
            for law in LAWS:
                ov = [f'controller.units="{units}"'] + ([f"duration={float(duration)!r}"] if duration else [])
                cases.append(Case(_run_id(config, case, law), f"hypersonic-{law}-{case}{suffix}", ov))
    return cases


def _measure(case, sc, res) -> dict:
    """Metrics, PPF scaling events and the signals decimated to :data:`FIG_RATE` (module level: picklable)."""
    s, t = res.signals, res.times
    step = max(1, int(round(sc.control_rate / FIG_RATE)))
    keep = {k: np.asarray(v)[::step] for k, v in s.items()
            if k in ("attitude", "ref_attitude", "attitude_error", "deflection", "ppf_upper", "ppf_lower", "ppf_k",
                     "ndo_outer", "ndo_inner", "epsilon", "rates", "flight")}
    events = []
    ev = s.get("scaling_event")
    if ev is not None:
        for k, i in zip(*np.nonzero(np.nan_to_num(ev) != 0)):
            events.append({"t": float(t[k]), "channel": ["alpha", "beta", "mu"][i],
                           "event": "expand" if ev[k, i] > 0 else "restore",
                           "k": float(s["ppf_k"][k, i]) if "ppf_k" in s else float("nan")})
    return {"metrics": dict(res.metrics), "events": events, "t": t[::step].copy(), "signals": keep,
            "controller": dict(sc.controller), "initial": dict(sc.initial)}


def _analyse(runs, ctx) -> dict:
    from mjatt.controllers.hypersonic import ndo_test

    ndo = ndo_test()
    ndo_summary = {"max_abs_estimation_error_after_2s": float(np.abs(ndo.estimation_error[ndo.t > 2.0]).max()),
                   "max_abs_disturbance": float(np.abs(ndo.d).max()),
                   "max_abs_tracking_error_after_2s": float(np.abs(ndo.z - ndo.z_d)[ndo.t > 2.0].max()),
                   "u_range": [float(ndo.u.min()), float(ndo.u.max())]}
    cc = None
    if ctx.crosscheck_duration:
        from mjatt.vehicles.winged_cone.crosscheck import crosscheck_hypersonic

        try:
            cc = crosscheck_hypersonic(duration=float(ctx.crosscheck_duration), sensitivity=True)
        except Exception as e:  # noqa: BLE001 - reported, never hides the comparison
            cc = {"passed": False, "error": repr(e), "cases": {}}
    ctx.dur = ctx.duration if ctx.duration else 40.0
    return {"ndo": ndo, "ndo_summary": ndo_summary, "claims": {cfg: _claims(runs, cfg) for cfg in CONFIGS}, "cc": cc}


def _result(runs, ctx) -> dict:
    a = ctx.analysis
    return {"duration": ctx.dur, "claims": a["claims"], "ndo_test": a["ndo_summary"], "crosscheck": a["cc"]}


def _progress(rec) -> str:
    return f"max|e_α| {rec['metrics'].get('max_alpha', float('nan')):.3g} rad"


def _sections(runs, ctx) -> list[str]:
    a = ctx.analysis
    return _report(runs, a["claims"], a["ndo_summary"], a["cc"], ctx.dur, ctx.fig_paths, ctx.fig_note, ctx.record)


# ---- claims -------------------------------------------------------------------------------------------------
def _m(runs, cfg, case, law, key):
    r = runs.get(_run_id(cfg, case, law))
    return float("nan") if r is None else float(r["metrics"].get(key, float("nan")))


def _status(runs, cfg, case, law):
    r = runs.get(_run_id(cfg, case, law))
    return None if r is None else r["status"]


def _verdict(ok) -> str:
    return "n/a" if ok is None else ("holds" if ok else "does not hold")


def _reached_window(runs, cfg, case) -> bool:
    """Did the runs of this case reach the end of the uncertainty window (or diverge before it)?"""
    rs = [runs.get(_run_id(cfg, case, law)) for law in LAWS]
    return all(r is not None and (r["status"] != "completed" or r["metrics"].get("end_time", 0.0) >= 30.0)
               for r in rs)


#: a configuration is *feasible* when IPPDSC-NDO holds the command before the window (small case)
FEASIBLE_ERROR = 0.01


def _claims(runs, cfg) -> dict:
    """The paper's claims for one configuration, each {"claim", "verdict", "evidence"}.  A claim is "n/a"
    when its runs are missing or too short (the large-case claims need the 20–30 s window), or when the
    configuration is infeasible: IPPDSC-NDO cannot hold the command even before the uncertainty acts
    (max |e_α| over 5–20 s of the small case ≥ :data:`FEASIBLE_ERROR`) — then nothing the laws do under
    uncertainty says anything about the claims."""
    out = _claims_raw(runs, cfg)
    pre = _m(runs, cfg, "small", "ippdsc", "max_alpha_pre_window")
    if not math.isnan(pre) and pre >= FEASIBLE_ERROR:
        sat = _m(runs, cfg, "small", "ippdsc", "time_saturated")
        why = (f"infeasible configuration: without uncertainty the airframe cannot hold the command (IPPDSC-NDO, "
               f"small case: max |e_α| = {pre:.3g} rad over 5–20 s, surfaces at ±20° for {sat:.3g} s); ")
        for c in out.values():
            c["verdict"] = "n/a"
            c["evidence"] = why + c["evidence"]
    return out


def _claims_raw(runs, cfg) -> dict:
    out = {}
    os_i, os_d, os_p = (_m(runs, cfg, "small", law, "overshoot_alpha") for law in ("ippdsc", "dsc", "ppsmc"))
    ok = None if any(math.isnan(v) for v in (os_i, os_d, os_p)) else (os_i < os_d and os_i < os_p)
    ties = [lab for v, lab in ((os_d, "DSC-NDO"), (os_p, "PPSMC")) if not math.isnan(v) and abs(v - os_i) <= 1e-9]
    out["small_overshoot"] = {"claim": "small case: IPPDSC-NDO has less α overshoot than DSC-NDO and PPSMC",
                              "verdict": _verdict(ok),
                              "evidence": f"overshoot of the initial transient: IPPDSC {os_i:.3g}, DSC {os_d:.3g}, "
                                          f"PPSMC {os_p:.3g} rad" + (f" (tie with {', '.join(ties)})" if ties else "")}
    ch = {law: max(_m(runs, cfg, "small", law, "chatter_de"), _m(runs, cfg, "small", law, "chatter_da"))
          for law in LAWS}
    tv = {law: _m(runs, cfg, "small", law, "tv_de") for law in LAWS}
    ok = None if math.isnan(ch["ippdsc"]) else ch["ippdsc"] < CHATTER_LIMIT
    out["small_no_chattering"] = {
        "claim": "small case: IPPDSC-NDO does not chatter",
        "verdict": _verdict(ok),
        "evidence": "elevon increment sign reversals per second: " + ", ".join(
            f"{LAWS[k][1]} {v:.3g}" for k, v in ch.items()) + f" (limit {CHATTER_LIMIT:g}/s); TV of δe: " + ", ".join(
            f"{LAWS[k][1]} {v:.3g} rad" for k, v in tv.items())}
    st = {law: _status(runs, cfg, "large", law) for law in LAWS}
    if not _reached_window(runs, cfg, "large"):
        st = {law: None for law in LAWS}
    ok = None if st["ppsmc"] is None else st["ppsmc"] == "diverged"
    out["large_ppsmc_diverges"] = {"claim": "large case: PPSMC diverges", "verdict": _verdict(ok),
                                   "evidence": f"PPSMC: {st['ppsmc']} "
                                               f"({runs[_run_id(cfg, 'large', 'ppsmc')]['message'] or 'to the end'})"
                                   if st["ppsmc"] else "not run"}
    ei, ed = _m(runs, cfg, "large", "ippdsc", "max_alpha_window"), _m(runs, cfg, "large", "dsc", "max_alpha_window")
    ok = None if st["dsc"] is None or st["ippdsc"] is None else (
        st["dsc"] == "completed" and st["ippdsc"] == "completed" and ed > ei)
    out["large_dsc_survives_worse"] = {
        "claim": "large case: DSC-NDO survives, with worse transients than IPPDSC-NDO", "verdict": _verdict(ok),
        "evidence": f"DSC-NDO {st['dsc']}, IPPDSC-NDO {st['ippdsc']}; max |e_α| in the window: DSC {ed:.3g}, "
                    f"IPPDSC {ei:.3g} rad"}
    r = runs.get(_run_id(cfg, "large", "ippdsc")) if st["ippdsc"] else None
    exp = [e for e in (r["events"] if r else []) if e["event"] == "expand"]
    res = [e for e in (r["events"] if r else []) if e["event"] == "restore"]
    viol = _m(runs, cfg, "large", "ippdsc", "ppf_violations")
    ok = None if r is None else (len(exp) > 0 and viol == 0 and st["ippdsc"] == "completed")
    exp_txt = ", ".join(f"{e['t']:.2f} s ({e['channel']})" for e in exp[:6])
    res_txt = ", ".join(f"{e['t']:.2f} s" for e in res[:6])
    margin = _m(runs, cfg, "large", "ippdsc", "ppf_worst_margin")
    out["large_ppf_expands"] = {
        "claim": "large case: IPPDSC-NDO's PPF expands and the error never leaves the expanded bound",
        "verdict": _verdict(ok),
        "evidence": (f"{len(exp)} expansion(s)" + (f" at {exp_txt}" if exp else "") + f", {len(res)} restore(s)"
                     + (f" at {res_txt}" if res else "") + f"; samples outside the bound after the update: {viol:g}; "
                     f"worst margin {margin:.3g}; the paper: expansions at 25.86 s and 26.24 s, restored at 28.24 s")}
    ok = None if st["ppdsc"] is None else st["ppdsc"] == "diverged"
    out["large_ppdsc_diverges"] = {
        "claim": "large case: PPDSC-NDO (no scaling) diverges", "verdict": _verdict(ok),
        "evidence": f"PPDSC-NDO: {st['ppdsc']}" + (f" ({runs[_run_id(cfg, 'large', 'ppdsc')]['message']})"
                                                   if st["ppdsc"] == "diverged" else "")
                    + f"; samples outside its fixed PPF: {_m(runs, cfg, 'large', 'ppdsc', 'ppf_violations'):g}"}
    return out


# ---- files --------------------------------------------------------------------------------------------------
def _write_csvs(runs, ctx) -> dict:
    """metrics.csv, events.csv (PPF scaling), timeseries.csv (decimated; runs that produced signals), claims.csv."""
    claims, out = ctx.analysis["claims"], ctx.out
    keys = sorted({k for r in runs.values() for k in r["metrics"]})
    rows = [[rid, *rid.split("/")[:2], LAWS[rid.split("/")[2]][1], r["scenario"], r["status"], r["message"],
             f"{r['wall_time']:.2f}"] + [r["metrics"].get(k) for k in keys] for rid, r in runs.items()]
    files = {"metrics_csv": write_csv(out / "metrics.csv", ["run", "configuration", "case", "law", "scenario", "status",
                                                            "message", "wall_time_s"] + keys, rows, csv_short_floats)}
    rows = [[rid, f"{e['t']:.3f}", e["channel"], e["event"], e["k"]] for rid, r in runs.items() for e in r["events"]]
    files["events_csv"] = write_csv(out / "events.csv", ["run", "t_s", "channel", "event", "k"], rows, csv_short_floats)
    rows = []
    for rid, r in runs.items():
        s = r["signals"]
        if s is None:  # a case that failed before it produced signals
            continue
        n = len(r["t"])
        up = s.get("ppf_upper", np.full((n, 3), np.nan))
        lo = s.get("ppf_lower", np.full((n, 3), np.nan))
        kk = s.get("ppf_k", np.full((n, 3), np.nan))
        rows += [[rid, f"{r['t'][i]:.3f}", s["attitude"][i, 0], s["ref_attitude"][i, 0], s["attitude_error"][i, 0],
                  s["attitude"][i, 1], s["attitude"][i, 2], up[i, 0], lo[i, 0], kk[i, 0], *s["deflection"][i]]
                 for i in range(n)]
    files["timeseries_csv"] = write_csv(out / "timeseries.csv", ["run", "t_s", "alpha", "alpha_d", "e_alpha", "beta",
                                                                 "mu", "ppf_upper_alpha", "ppf_lower_alpha", "k_alpha",
                                                                 "delta_e", "delta_a", "delta_r"], rows, csv_short_floats)
    rows = [[cfg, c["claim"], c["verdict"], c["evidence"]] for cfg, cl in claims.items() for c in cl.values()]
    files["claims_csv"] = write_csv(out / "claims.csv", ["configuration", "claim", "verdict", "evidence"], rows,
                                    csv_short_floats)
    return files


def _report(runs, claims, ndo, cc, dur, fig_paths, fig_note, record) -> list[str]:
    from mjatt.vehicles.winged_cone.adapter import aero

    L = ["# Paper 004 — winged-cone hypersonic vehicle: IPPDSC-NDO and its comparison laws", ""]
    L += ["Simulated in MuJoCo 4.0.1 (free rigid body, RK4 at 1 ms, aerodynamics from the Keshmiri polynomials "
          "applied in the passive callback at every RK4 stage, the force at the site x_cg = 4.467 m ahead of the "
          "CoM so that r × F is eq 1's pitch transfer term; g(H) at the CoM; surfaces as lagged actuator states, "
          "τ_a = 0.02 s, ±20°, 10 rad/s). Control at 1 kHz. "
          f"Every run lasts {dur:g} s; the uncertainty window is 20–30 s. All angles in rad unless marked.", ""]
    L += ["## Reconstructions (not in the paper)", "",
          "* **Table 4** (lost): `small` = 10 % biases (lift −, drag +, density +, inertia +, airframe moment "
          "coefficients +, control effectiveness −), 5 %·w(t) on the lift and airframe moments, and an external "
          "moment (0.02, 0.2, 0.04) MN m·w(t); `large` = 3 × small in every part; w(t) = sin 0.5t + sin t + "
          "sin 1.5t + sin 2t; C² ramps of 0.1 s at the window edges. Holding α = 0.12 rad (platform factor) "
          "needs 3.6°–9.3° (small) and up to 19.2° (large) of nose-down elevon quasi-statically.",
          "* **α command**: α_d = 0.10 rad from t = 0 (α(0) = 0.14 rad: e0 = 0.04 rad), quintic 0.10 → 0.12 rad "
          "over 10–15 s, held; β_d = μ_d = 0.",
          "* **Algorithm 1, Step 3**: k ← k·(1 + tanh(|e|/l))^h (|ė| ≤ tan ϑ) or k ← k·(1 + |ė| tanh(|e|/l))^h, "
          "repeated until the error is strictly inside, then locked for T (restarted by a further expansion); "
          "after the lock, restored to k = 1 once the *normal* PPF covers the error (Remark 2's 'no violation'). "
          "tan(π/2) is infinite: the error-rate rule never fires with Table 3.",
          "* **Eq 39**: one cross term −(T_d g_s)ᵀ S1 (printed twice in two forms); the σ-term guarded by "
          "‖S2‖² + 1e-4. Without scaling, an error outside the PPF is clamped 1e-6 inside (the 'singularity').",
          "* **PPSMC** (no equations in the paper): the fixed PPF outer law without NDO, inner sliding mode "
          "U = g_f⁻¹(−f_f + ω̇_d − C2 s − (T_d g_s)ᵀ S1 − η sign(s)), η = 0.5.",
          "* **Units of Tables 2–3**: printed without units; `rad` (as the paper's states) and `deg` both run.", ""]
    L += ["## Configurations", ""] + [f"* `{k}`: {v[2]}" for k, v in CONFIGS.items()] + [""]
    L += ["## Claims", ""]
    for cfg, cl in claims.items():
        L += [f"### {cfg}", "", _md_table(["claim", "verdict", "evidence"],
                                           [[c["claim"], f"**{c['verdict']}**", c["evidence"]] for c in cl.values()]), ""]
    L += ["## Metrics", ""]
    cols = [("status", None), ("max_alpha", "max|e_α|"), ("rms_alpha", "rms e_α"), ("max_alpha_window", "max|e_α| 20–30"),
            ("max_beta", "max|e_β|"), ("max_mu", "max|e_μ|"), ("overshoot_alpha", "overshoot"),
            ("settling_alpha", "settling [s]"), ("max_alpha_ramp", "max|e_α| ramp"), ("tv_de", "TV δe"),
            ("chatter_de", "rev/s δe"), ("time_saturated", "t sat [s]"), ("ppf_violations", "PPF viol."),
            ("ppf_worst_margin", "worst margin"), ("scaling_expansions", "expansions")]
    for cfg in CONFIGS:
        for case in CASES:
            rows = []
            for law in LAWS:
                r = runs.get(_run_id(cfg, case, law))
                if not r:
                    continue
                row = [LAWS[law][1]]
                for key, _lab in cols:
                    row.append(r["status"] + (f" at {r['metrics'].get('end_time', 0):.2f} s" if r["status"] != "completed"
                                              else "") if key == "status" else _f(r["metrics"].get(key)))
                rows.append(row)
            L += [f"### {cfg}, {case} case", "", _md_table(["law"] + [lab or k for k, lab in cols], rows), ""]
            for law in LAWS:
                r = runs.get(_run_id(cfg, case, law))
                if r and r["status"] != "completed":
                    L.append(f"* {LAWS[law][1]}: {r['message']}")
            L.append("")
    L += ["Metric definitions: `mjatt.vehicles.winged_cone.metrics.HYPERSONIC_METRIC_DOCS` (overshoot/settling of the initial "
          "transient e0 = 0.04 rad, band 2 %; TV = Σ|Δδ|; rev/s = sign reversals of the actual deflection increments "
          "per second; PPF margin (bound − |e|)/bound).", ""]
    L += ["## PPF scaling events", ""]
    ev_rows = [[rid, f"{e['t']:.3f}", e["channel"], e["event"], _f(e["k"], 4)]
               for rid, r in runs.items() for e in r["events"]]
    L += [_md_table(["run", "t [s]", "channel", "event", "k"], ev_rows[:60]) if ev_rows else "No expansion in any run.", ""]
    if len(ev_rows) > 60:
        L += [f"({len(ev_rows) - 60} more in events.csv)", ""]
    L += ["## NDO test (eq 51, Fig. 4)", "",
          f"max |d̂ − d| after 2 s: {ndo['max_abs_estimation_error_after_2s']:.3g} (|d| ≤ {ndo['max_abs_disturbance']:.3g}); "
          f"max |z − z_d| after 2 s: {ndo['max_abs_tracking_error_after_2s']:.3g}; u in "
          f"[{ndo['u_range'][0]:.3g}, {ndo['u_range'][1]:.3g}].", ""]
    if cc is not None:
        L += ["## MuJoCo vs analytic flight-path 6-DOF (cross-check)", ""]
        if cc.get("error"):
            L += [f"cross-check failed to run: {cc['error']}", ""]
        else:
            from mjatt.vehicles.winged_cone.crosscheck import format_crosscheck_hypersonic

            L += ["```", format_crosscheck_hypersonic(cc), "```", ""]
    L += ["## Figures", "", fig_note, ""] + [f"![{p.name}]({p.name})" for p in fig_paths] + [""]
    L += ["## Files", "", "metrics.csv, claims.csv, events.csv, timeseries.csv (decimated to "
          f"{FIG_RATE:g} Hz)" + ("; recordings/*.rrd (one per run)" if record else "") + ".", ""]
    L += [f"Physical constants: Table 1 (m0 = {aero.MASS:g} kg, S = {aero.AREA:g} m², J = {aero.INERTIA_FRD} kg m², "
          f"x_cg = {aero.X_CG:g} m).", ""]
    return L


def format_compare_hypersonic(result: dict) -> str:
    """A plain-text summary: the claims per configuration, the key metrics and where the files are."""
    lines = ["paper 004 (winged cone): IPPDSC-NDO vs DSC-NDO, PPSMC, PPDSC-NDO", ""]
    for cfg, cl in result["claims"].items():
        lines.append(f"[{cfg}] {CONFIGS[cfg][2]}")
        for c in cl.values():
            lines.append(f"  {c['verdict']:>14s}  {c['claim']}")
            lines.append(f"                  {c['evidence']}")
        for case in CASES:
            row = []
            for law in LAWS:
                r = result["runs"].get(_run_id(cfg, case, law))
                if r:
                    m = r["metrics"] or {}
                    row.append(f"{LAWS[law][1]} {r['status'][:4]} max|e_α| {_f(m.get('max_alpha'))}")
            lines.append(f"  {case:5s}: " + "; ".join(row))
        lines.append("")
    nd = result.get("ndo_test") or {}
    if nd:
        lines.append(f"NDO test (eq 51): max|d̂ − d| after 2 s = {_f(nd.get('max_abs_estimation_error_after_2s'))}")
    cc = result.get("crosscheck")
    if cc:
        lines.append("cross-check MuJoCo vs analytic: " + ("pass" if cc.get("passed") else "FAIL"))
    lines.append(f"report: {result['report']}  ({result['wall_time']:.0f} s)")
    return "\n".join(lines)


# ------------------------------------------------------------------ the study
STUDY = Study(plan=_plan, measure=_measure, analyse=_analyse, csvs=_write_csvs,
              figures="mjatt.studies.hypersonic004.figures:figures", sections=_sections, result=_result, progress=_progress, blank={"events": [], "t": None},
              dpi=110, result_keys=("scenario", "overrides", "status", "message", "wall_time", "metrics", "events",
                                    "recording"))


def compare_hypersonic(out_dir, record: bool = True, progress: bool | None = None, duration: float | None = None,
                       workers: int = 1, crosscheck_duration: float | None = 2.0, figures: bool = True) -> dict:
    """Run the paper-004 comparison and write report.md, CSVs, figures and recordings into ``out_dir``.

    Args:
        out_dir: output folder (created).
        record: one ``.rrd`` per run in ``out_dir/recordings``.
        progress: one line per run on stderr (None: only when stderr is a terminal).
        duration: override every run's duration [s] (tests; the shipped runs are 40 s).
        workers: runs in parallel processes (1: in this process, in order).
        crosscheck_duration: also run :func:`mjatt.vehicles.winged_cone.crosscheck.crosscheck_hypersonic` over this
            manoeuvre length [s] and summarise it (None: skip).
        figures: draw the PNG figures (if matplotlib is importable).
    Returns a JSON-serialisable dict (metrics per run, claims, events, files, the cross-check).
    """
    return run_study(STUDY, out_dir, record=record, progress=progress, figures=figures, workers=workers,
                     duration=duration, crosscheck_duration=crosscheck_duration)


if __name__ == "__main__":  # pragma: no cover
    res = compare_hypersonic(sys.argv[1] if len(sys.argv) > 1 else "compare-hypersonic", progress=True,
                             workers=int(sys.argv[2]) if len(sys.argv) > 2 else 1)
    print(format_compare_hypersonic(res))
    print(json.dumps(res["claims"], indent=1)[:2000])
