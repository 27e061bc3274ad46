"""Paper 000 (Chakrabarti 2019 thesis): the report — our satellite runs beside the thesis's Tables 3–5 and
settling times, every index defined, every reconstruction marked — and its CSV tables.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

from mjatt.studies.report import render, figures_section, md_table as _md_table, ratio as _ratio, runs_section, write_csv
from mjatt.studies.report import fmt as _f, settling as _ts
from mjatt.studies.thesis000 import published as TT
from mjatt.studies.thesis000.analysis import _m
from mjatt.studies.thesis000.cases import BOUNDARY_LAWS, INDEX_LABELS, SGN_LAWS, SPEC_INDEPENDENT_PD, scenario_name

__all__ = ["cell", "csvs", "sections"]


def csvs(runs, ctx) -> dict:
    """table3/4/5.csv, settling.csv, robustness.csv, sensitivity.csv, chattering.csv: ours, thesis, ratio."""
    a, out, files = ctx.analysis, ctx.out, {}
    idx = list(TT.TABLE3_INDICES)
    header = ["law", "thesis_name"] + [f"{i}_{w}" for i in idx for w in ("ours", "thesis", "ratio")]
    rows = []
    for law, row in a["table3"].items():
        cells = [law, TT.LAW_LABELS[law]]
        for i in idx:
            c = row.get(i, {})
            cells += [c.get("ours"), c.get("thesis"), c.get("ratio")]
        rows.append(cells)
    files["table3"] = write_csv(out / "table3.csv", header, rows)

    for name, tab in (("table4", a["table4"]), ("table5", a["table5"])):
        header = ["law", "thesis_name"] + [f"{c}_{w}" for c in TT.CONDITIONS for w in ("ours", "thesis", "ratio")]
        rows = [[law, TT.LAW_LABELS[law]] + [row[c][w] for c in TT.CONDITIONS for w in ("ours", "thesis", "ratio")]
                for law, row in tab.items()]
        files[name] = write_csv(out / f"{name}.csv", header, rows)

    header = ["law", "thesis_name"] + [f"{c}_{w}" for c in ("nominal", "saturation")
                                       for w in ("ours", "thesis", "ratio", "ours_5pct", "ours_10pct")]
    rows = [[law, TT.LAW_LABELS[law]] + [row[c][w] for c in ("nominal", "saturation")
                                         for w in ("ours", "thesis", "ratio", "ours_5pct", "ours_10pct")]
            for law, row in a["settling"].items()]
    files["settling"] = write_csv(out / "settling.csv", header, rows)

    keys = ["law", "case", "thesis_case", "status", "final_error_deg", "settling_time", "control_effort",
            "itae_q", "max_error_after_60_deg"]
    files["robustness"] = write_csv(out / "robustness.csv", keys, [[r[k] if not isinstance(r[k], int) else str(r[k])
                                                                     for k in keys] for r in a["robustness"]])

    keys = ["run", "law", "variant", "status", "itae_omega", "control_effort", "ise_omega", "itae_q",
            "settling_time", "final_error_angle", "reaching_time", "error_deg_at_50", "error_deg_at_100",
            "loglog_slope_50_200", "wall_time"]
    files["sensitivity"] = write_csv(out / "sensitivity.csv", keys, [[r.get(k) for k in keys] for r in a["sensitivity"]])

    keys = ["run", "law", "torque_tv", "tv_per_s", "s_sign_changes_per_s", "peak_torque", "control_effort",
            "sgn_baseline", "reduction_vs_sgn"]
    files["chattering"] = write_csv(out / "chattering.csv", keys, [[r.get(k) if r.get(k) is not None else ""
                                                                     for k in keys] for r in a["chattering"]])
    return files


def cell(c) -> str:
    """'ours / thesis (ratio×)' for a comparison cell; n/a when neither has a value."""
    if c is None or (c["ours"] is None and c["thesis"] is None):
        return "n/a"
    r = f" ({_f(c['ratio'], 3)}×)" if c["ratio"] is not None else ""
    return f"{_f(c['ours'])} / {_f(c['thesis'])}{r}"


def _facts(runs, a, laws, dur, fig_paths, fig_note, record):
    """What the report's sections share (computed once)."""
    import mujoco

    import mjatt
    from mjatt.models import load_model
    from mjatt.scenario import load_scenario

    base = load_scenario(scenario_name(laws[0], "nominal"))
    model = load_model(base.model)
    integ = mujoco.mjtIntegrator(model.opt.integrator).name.removeprefix("mjINT_")
    dist = None
    if any(f"{law}/disturbance" in runs for law in laws):
        dsc = load_scenario(scenario_name(laws[0], "disturbance"))
        dist = dsc.disturbances[0]
    phi = None
    for law in BOUNDARY_LAWS:
        if f"{law}/boundary" in runs:
            phi = load_scenario(scenario_name(law, "boundary")).controller["phi"]
            break
    ang0 = math.degrees(runs[f"{laws[0]}/nominal"]["signals"]["error_angle"][0]) \
        if runs.get(f"{laws[0]}/nominal", {}).get("signals") is not None else float("nan")
    band = base.metrics["settling_band"]
    rate = base.control_rate
    ra = a["reaching_analysis"]
    # (no dsc, no law here: the first exists only with a disturbance run, the second is the loop's leftover)
    return SimpleNamespace(a=a, ang0=ang0, band=band, base=base, dist=dist, dur=dur, fig_note=fig_note,
                           fig_paths=fig_paths, integ=integ, laws=laws,
                           load_model=load_model, load_scenario=load_scenario, mjatt=mjatt,
                           model=model, mujoco=mujoco, phi=phi, ra=ra, rate=rate, record=record,
                           runs=runs)


def _sec_header(w, facts) -> None:
    ang0, band, base, dist, dur, integ, mjatt, model, mujoco, phi, rate = (
        facts.ang0, facts.band, facts.base, facts.dist, facts.dur, facts.integ, facts.mjatt, facts.model,
        facts.mujoco, facts.phi, facts.rate)
    w("# Satellite: our runs beside the thesis (paper 000, Chakrabarti 2019)\n")
    w(f"Generated by `mjatt.studies.thesis000.study.compare_satellite` (mjatt {mjatt.__version__}, MuJoCo {mujoco.__version__}). "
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


def _sec_table_3(w, facts) -> None:
    a = facts.a
    w("## Table 3 — case 1, nominal\n")
    rows = []
    for law, row in a["table3"].items():
        cells = [TT.LAW_LABELS[law]]
        for idx in TT.TABLE3_INDICES:
            c = row.get(idx)
            cells.append(cell(c))
        rows.append(cells)
    w("Each cell: ours / thesis (ratio).\n")
    w(_md_table(["law"] + [INDEX_LABELS[i] for i in TT.TABLE3_INDICES], rows) + "\n")


def _sec_per_axis(w, facts) -> None:
    a = facts.a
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


def _sec_definition_sensitivity(w, facts) -> None:
    laws, runs = facts.laws, facts.runs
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
    if pdm:  # .get below: a run that diverged in its first control period has none of the runner's metrics
        sp = SPEC_INDEPENDENT_PD
        w("Cross-check: the independent simulation of eq 11 quoted in the thesis-reproduction spec gave, for PD, "
          f"ITAE_ω ≈ {sp['itae_omega']:g}, effort ≈ {sp['control_effort']:g}, ISE_ω ≈ {sp['ise_omega']:g}, "
          f"ITAE_q ≈ {sp['itae_q']:g}, T_s ≈ {sp['settling_time']:g} s; ours: {_f(pdm.get('itae_omega'))}, "
          f"{_f(pdm.get('control_effort'))} (trapezoidal {_f(pdm.get('control_effort_trapz'))}), "
          f"{_f(pdm.get('ise_omega'))}, {_f(pdm.get('itae_q'))}, and T_s {_ts(pdm.get('settling_time'))} s on the "
          f"error angle but {_ts(pdm.get('settling_time_qe_max'))} s on max_i |q_e,i| — two simulations agree once the "
          "definitions are matched; the thesis's table is the outlier.\n")


def _sec_pd_poles(w, facts) -> None:
    a, band = facts.a, facts.band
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


def _sec_tables_4_5_settling(w, facts) -> None:
    a, phi, ra = facts.a, facts.phi, facts.ra
    w("## Table 4 — control effort: normal / with saturation function / with input saturation\n")
    w("Each cell: ours / thesis (ratio). \"with saturation function\" = case 3 (sat(S/φ), "
      f"φ = {_f(phi)}, reconstruction); \"with input saturation\" = case 4 (±1 N m).\n")
    rows = [[TT.LAW_LABELS[law]] + [cell(row[k]) for k in TT.CONDITIONS] for law, row in a["table4"].items()]
    w(_md_table(["law", "normal", "saturation function", "input saturation"], rows) + "\n")
    w("## Table 5 — reaching time [s], same conditions\n")
    rows = [[TT.LAW_LABELS[law]] + [cell(row[k]) for k in TT.CONDITIONS] for law, row in a["table5"].items()]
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


def _sec_operator_sensitivity(w, facts) -> None:
    a = facts.a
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


def _sec_chattering(w, facts) -> None:
    a = facts.a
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


def _sec_robustness(w, facts) -> None:
    a, dist, ra = facts.a, facts.dist, facts.ra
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


def _sec_unknowns(w, facts) -> None:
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


def _sec_figures_and_runs(w, facts) -> None:
    fig_note, fig_paths, record, runs = facts.fig_note, facts.fig_paths, facts.record, facts.runs
    w("## Figures\n")
    w += figures_section(fig_paths, fig_note)
    w += runs_section(runs, record)


SECTIONS = (_sec_header, _sec_table_3, _sec_per_axis, _sec_definition_sensitivity, _sec_pd_poles,
            _sec_tables_4_5_settling, _sec_operator_sensitivity, _sec_chattering, _sec_robustness,
            _sec_unknowns, _sec_figures_and_runs)


def sections(runs, ctx) -> list[str]:
    """The report's sections in order (the pipeline joins them into report.md)."""
    facts = _facts(runs, ctx.analysis, ctx.laws, ctx.dur, ctx.fig_paths, ctx.fig_note, ctx.record)
    return render(SECTIONS, facts)
