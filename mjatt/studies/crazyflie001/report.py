"""Paper 001 (Crazyflie 2.0 trajectory tracking under external disturbances): the report — every
reconstruction and reading labelled, the metrics defined, the results per law and case, the paper's
claims tested, the published LQR gain against K from (Q, R), the yaw-step decoupling, the
MuJoCo-vs-analytic cross-check — and its CSV tables.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np

from mjatt.studies.crazyflie001.study import (_SAT_FLAGS, CASES, LAWS, LQR_Q, LQR_R, SETTLING_BAND, _label, _ratio,
                                              _stat)
from mjatt.studies.report import render, csv_plain, fmt as _f, md_table as _md_table, runs_section, write_csv

__all__ = ["csvs", "sections"]


def _metric_keys(runs) -> list[str]:
    keys: list[str] = []
    for r in runs.values():
        for k in r["metrics"]:
            if k not in keys:
                keys.append(k)
    return keys


def csvs(runs, ctx) -> dict:
    """runs.csv, summary.csv (over the seeds), claims.csv, lqr_gain.csv, crosscheck.csv."""
    out, a = ctx.out, ctx.analysis
    summary, claims, lqr, cc = a["summary"], a["claims"], a["lqr"], a["cc"]
    keys = _metric_keys(runs)
    rows = [[rid, r["law"], r["case"], "" if r["seed"] is None else r["seed"], r["scenario"], " ".join(r["overrides"]),
             r["status"]] + [r["metrics"].get(k) for k in keys] for rid, r in runs.items()]
    files = {"runs": write_csv(out / "runs.csv", ["run", "law", "case", "seed", "scenario", "overrides", "status"]
                               + keys, rows, value=csv_plain)}
    rows = [[law, case, k] + [s[w] for w in ("mean", "std", "min", "max", "n")]
            for law, cases in summary.items() for case, stats in cases.items() for k, s in stats.items()]
    files["summary"] = write_csv(out / "summary.csv", ["law", "case", "metric", "mean", "std", "min", "max", "n"],
                                 rows, value=csv_plain)
    rows = [[key, claims[key]["statement"], claims[key].get("definition", ""), claims[key]["holds"]]
            for key in ("nominal_acceptable", "smc_best_under_noise", "equal_settling", "pd_clip_diagnostic")]
    files["claims"] = write_csv(out / "claims.csv", ["claim", "statement", "definition", "holds"], rows,
                                value=lambda v: v)
    rows = []
    for i in range(4):
        for j, st in enumerate(lqr["states"]):
            p, r_, rf = lqr["published"][i][j], lqr["riccati"][i][j], lqr["riccati_full_inertia"][i][j]
            rows.append([i + 1, st, p, r_, r_ - p, rf])
    files["lqr_gain"] = write_csv(out / "lqr_gain.csv", ["rotor", "state", "published", "riccati", "diff",
                                                         "riccati_full_inertia"], rows, value=lambda v: v)
    qs = ("pos", "vel", "angle", "rate", "thrust")
    rows = []
    if cc is not None:
        rows = [[name, c["scenario"], c["duration"], c["samples"]] + [c[f"max_{q}_diff"] for q in qs]
                + [c["targets"][q] for q in qs] + [c["passed"], ""] for name, c in cc.get("cases", {}).items()]
        if "error" in cc:
            rows.append(["", "", "", ""] + [""] * 10 + [False, cc["error"]])
    files["crosscheck"] = write_csv(out / "crosscheck.csv", ["case", "scenario", "duration", "samples"]
                                    + [f"max_{q}_diff" for q in qs] + [f"target_{q}" for q in qs] + ["passed", "error"],
                                    rows, value=lambda v: v)
    return files


def _cell(summary, law, case, key, scale=1.0, nd=3) -> str:
    """mean (± std over the seeds when n > 1)."""
    try:
        s = summary[law][case][key]
    except KeyError:
        return "–"
    m = s["mean"] * scale if s["mean"] is not None and np.isfinite(s["mean"]) else math.nan
    if s["n"] > 1:
        sd = s["std"] * scale if np.isfinite(s["std"]) else math.nan
        return f"{_f(m, nd)} ± {_f(sd, 2)}"
    return _f(m, nd)


def _sat_cell(summary, law, case) -> str:
    parts = []
    for fl in _SAT_FLAGS:
        k = f"time_saturated_{fl}"
        parts.append(_cell(summary, law, case, k, nd=3) if law in summary and case in summary[law]
                     and k in summary[law][case] else "–")
    return " / ".join(parts)


def _facts(runs, summary, claims, lqr, cc, seeds, duration, fig_paths, fig_note, record):
    """What the report's sections share (computed once)."""
    import mujoco

    return SimpleNamespace(cc=cc, claims=claims, duration=duration, fig_note=fig_note, fig_paths=fig_paths, lqr=lqr,
                           mujoco=mujoco, record=record, runs=runs, seeds=seeds, summary=summary)


def _sec_header(w, facts) -> None:
    duration, mujoco, seeds = facts.duration, facts.mujoco, facts.seeds
    dur_text = (f"every run shortened to {duration:g} s (duration override)" if duration is not None else
                "squares 30 s, hover and step 10 s, yaw step 5 s")
    w("# Paper 001: LQR, PD and SMC trajectory tracking of the Crazyflie 2.0, on MuJoCo\n")
    w("*Trajectory Tracking Control Performance Analysis of a Quadrotor in the Presence of External Disturbances* "
      "(paper 001). Plant `models_xml/crazyflie.xml` (Table II; eq 4 mixer "
      "reproduced exactly), laws `controllers/quadrotor.py`, scenarios `mjatt/scenarios/crazyflie-*.toml`. "
      f"Generated by `mjatt.studies.crazyflie001.study` with MuJoCo {mujoco.__version__}; {dur_text}; noise seeds "
      f"{', '.join(str(s) for s in seeds)}.\n")


def _sec_reconstructions(w, facts) -> None:
    w("## Reconstructions and readings (ours)\n")
    w("The paper prints the model, the gains and the figures, not the simulation set-up. Each item below is "
      "**RECONSTRUCTION (ours)** unless it says \"paper\":\n")
    w("- **Square (PD and SMC runs)**: the paper flies a 1 m² square for LQR and gives no side or timing for PD "
      "and SMC. Ours, identical for all three laws: side 1 m at 1 m altitude, corners (0,0) → (1,0) → (1,1) → "
      "(0,1) → (0,0) counter-clockwise, 2 s hover, each side a 5 s minimum-jerk move (peak 0.375 m/s, "
      "0.23 m/s²), 2 s stop at every corner, 30 s in all; ψ_d = 0 (paper).\n"
      "- **Noise sample time T_s = 0.01 s**: the paper's disturbance is band-limited white noise of power "
      "1e-9 on d_φ, d_θ, d_ψ (paper); with Simulink's semantics (variance P/T_s) and our T_s the moment noise "
      "has σ = 3.162e-4 N m per axis, held 10 ms, independent per axis, seeded (`mjatt/disturbances/band_limited.py`). "
      "A smaller T_s would give a larger σ of shorter blocks (same PSD).\n"
      "- **Control rate 1000 Hz** (zero-order hold) on 1 ms RK4 physics: the paper gives no sample rate.\n"
      "- **Rotor lag on thrust, not on rotor speed**: eq 6 lags Ω; the MJCF lags f = K_F Ω² with the same "
      "T_rot = 0.05 s (`dyntype=\"filter\"`), identical when linearised about hover. The cross-check measures "
      "the difference on the open loop (Ω lag vs thrust lag, below).\n"
      "- **PD desired-angle derivative**: ė_φ, ė_θ use the rate of the (clipped) desired angles, taken as a "
      "backward difference over the sample period (what a Simulink PD on the error signal does). With "
      "φ̇_d = θ̇_d = 0 the Table III cascade is unstable (x-loop s⁴ + 6s³ + 11s² + 55s + 55 fails Routh). The "
      "SMC uses the first and second backward differences for φ̇_d, φ̈_d, θ̇_d, θ̈_d.\n"
      "- **PD gains at acceleration level** (U2..4 = I (K_P e + K_D ė)): at torque level K_P = 11 N m/rad would "
      "be 10⁴ × the 1e-3 N m torque limit. R in eq 12 is read as the heading rotation R_z(ψ).\n"
      "- **Eq 21's I_z correction**: eq 21 prints I_x as the leading factor of U4; eq 2 (I_z ṙ = U4 + "
      "(I_x − I_y) p q) needs I_z, which we use. SMC position x, y uses the Table III PD (the paper: \"for "
      "position control, eqn 12, 13 and 14 are used\"); u_D = k s/(|s| + ε) (the printed \"k_s\" read as k·s).\n"
      f"- **LQR K source**: the paper's K verbatim (eq 22–24; the block labelled K(:, 8:12) is columns 9–12) "
      f"for the `lqr` runs. The `lqr_riccati` runs use K = lqr(A, B, Q, R) with our Q = diag({', '.join(f'{q:g}' for q in LQR_Q)}), "
      f"R = {LQR_R:g} I₄ on the hover linearisation (ẍ = gθ, ÿ = −gφ, eq 4 mixer), which reproduces the "
      "published K to a few % (section below); identity weights do not.\n"
      "- **Hover and step cases** (ours: the paper mentions a \"step reference signal\" on which the settling "
      "times were matched, no amplitude): hover at (0, 0, 1) m from a (0.1, −0.1, −0.1) m offset, 10 s; "
      "step (0, 0, 1) → (0.5, 0.5, 1.5) m at t = 1 s, 10 s; yaw step ψ_d 0 → 0.5 rad at 0.5 s, 5 s.\n"
      "- No feed-forward of the reference acceleration (eq 10 has none): the nominal errors below are mostly "
      "this lag. All Table II clips are on (φ_d, θ_d ±0.5 rad, U1 0.07–0.71 N, |U2..4| ≤ 1e-3 N m, Ω ≤ 3050 "
      "rad/s), and MuJoCo clips each rotor to [0, K_F Ω_max²]. Diagonal inertia (paper).\n")


def _sec_metric_definitions(w, facts) -> None:
    w("## Metrics\n")
    w("From the logged control-rate samples (1 ms), e = p − p_d (world frame), over the whole run:\n")
    w("- **RMS ‖e‖, max ‖e‖**: RMS and maximum over the samples of the 3-D position error norm [m]; **RMS e_x, "
      "max |e_x|** (and y, z) the same per world axis.\n"
      "- **tilt**: the angle between body z and world z [deg], RMS and max; **yaw error**: ψ − ψ_d wrapped to "
      "(−π, π] [deg], RMS and max |·|. (Tilt is an attitude *magnitude*: the square needs ≈ 1.3° at its peak "
      "acceleration, so a large tilt RMS means the attitude is being knocked about.)\n"
      "- **thrust effort** ∫ Σ_i f_i² dt [N² s] of the held rotor-thrust command (zero-order hold; dominated by "
      "hover, 4 (m g/4)² × T = 0.566 N² s over 30 s); **thrust effort about hover** ∫ Σ_i (f_i − m g/4)² dt; "
      "**torque effort** ∫ (U2² + U3² + U4²) dt [N² m² s] with U = M f the wrench the held command asks for "
      "(eq 4).\n"
      "- **time saturated** [s]: time with any component of a law's saturation flag active, per flag: "
      "desired angle (±0.5 rad) / U1 (0.07–0.71 N) / torque (±1e-3 N m) / rotor (Ω range); LQR has only the "
      "rotor clip (\"–\" otherwise).\n"
      f"- **settling** (step, hover): time after the step (from 0 for the hover) after which ‖e‖ stays within "
      f"{100 * SETTLING_BAND:g} % of the step size (0.866 m → 1.73 cm) or of the initial offset (0.173 m → 3.5 mm); "
      f"per axis |e_i| within {100 * SETTLING_BAND:g} % of that axis's step (1 cm). Overshoot: max beyond the "
      "target along the step direction, % of the axis step.\n"
      "- Noise cases: **mean ± standard deviation (n − 1) over the seeds**; min, max and n are in "
      "`summary.csv`, every run in `runs.csv`.\n")


def _sec_results_tables(w, facts) -> None:
    claims, summary = facts.claims, facts.summary
    w("## Results\n")
    order = [*LAWS, "lqr_riccati", "pd_noclip"]
    case_order = ("square", "square_noise", "hover", "step")
    rows = []
    for law in order:
        for case in case_order:
            if law not in summary or case not in summary[law]:
                continue
            rows.append([_label(law), CASES[case][3], _cell(summary, law, case, "rms_pos_error", 100),
                         _cell(summary, law, case, "max_pos_error", 100),
                         *[_cell(summary, law, case, f"rms_{a}", 100) for a in "xyz"],
                         *[_cell(summary, law, case, f"max_{a}", 100) for a in "xyz"]])
    w("### Position error [cm]\n")
    w(_md_table(["law", "case", "RMS ‖e‖", "max ‖e‖", "RMS e_x", "RMS e_y", "RMS e_z", "max |e_x|", "max |e_y|",
                 "max |e_z|"], rows) + "\n")
    rows = []
    for law in order:
        for case in case_order:
            if law not in summary or case not in summary[law]:
                continue
            rows.append([_label(law), CASES[case][3], _cell(summary, law, case, "rms_tilt_deg"),
                         _cell(summary, law, case, "max_tilt_deg"), _cell(summary, law, case, "rms_yaw_error_deg"),
                         _cell(summary, law, case, "max_yaw_error_deg"), _cell(summary, law, case, "thrust_effort"),
                         _cell(summary, law, case, "thrust_dev_effort"), _cell(summary, law, case, "torque_effort"),
                         _sat_cell(summary, law, case)])
    w("### Attitude, effort, saturation\n")
    w(_md_table(["law", "case", "RMS tilt [deg]", "max tilt [deg]", "RMS yaw err [deg]", "max |yaw err| [deg]",
                 "thrust effort [N² s]", "about hover [N² s]", "torque effort [N² m² s]",
                 "time saturated [s] angle / U1 / torque / rotor"], rows) + "\n")
    c2 = claims["smc_best_under_noise"]
    if c2["per_seed"]:
        w("### Noisy square, per seed: RMS ‖e‖ / max ‖e‖ [cm]\n")
        rows = [[r["seed"], *[f"{_f(100 * r[f'rms_{k}'], 3)} / {_f(100 * r[f'max_{k}'], 3)}" for k in LAWS],
                 _f(r["smc_beats_pd"]), _f(r["smc_beats_lqr"])] for r in c2["per_seed"]]
        w(_md_table(["seed", *[_label(k) for k in LAWS], "SMC < PD", "SMC < LQR"], rows) + "\n")
    rows = []
    for law in LAWS:
        if "step" not in summary.get(law, {}):
            continue
        rows.append([_label(law), _cell(summary, law, "step", "settling_3d"),
                     *[_cell(summary, law, "step", f"settling_{a}") for a in "xyz"],
                     *[_cell(summary, law, "step", f"overshoot_{a}_pct", nd=2) for a in "xyz"],
                     _cell(summary, law, "hover", "settling_3d"), _cell(summary, law, "hover", "final_pos_error")])
    if rows:
        w("### Step and hover\n")
        w(_md_table(["law", "step settling ‖e‖ [s]", "settling x [s]", "settling y [s]", "settling z [s]",
                     "overshoot x [%]", "overshoot y [%]", "overshoot z [%]", "hover settling [s]",
                     "hover final ‖e‖ [m]"], rows) + "\n")


def _sec_claims(w, facts) -> None:
    claims, lqr, summary = facts.claims, facts.lqr, facts.summary
    c2 = claims["smc_best_under_noise"]
    w("## The paper's claims, tested\n")
    c1 = claims["nominal_acceptable"]
    noms = np.array([v["rms"] for v in c1["laws"].values()], float)
    nom_spread = float(noms.max() / noms.min()) if np.all(np.isfinite(noms)) and noms.min() > 0 else math.nan
    w("### 1. \"PD and LQR controllers perform satisfactory results … without any disturbance\"\n")
    w(f"\"Acceptably\" is ours: **{c1['definition']}** (5 % and 10 % of the side; the paper gives no number). "
      + "; ".join(f"{_label(k)}: RMS {_f(100 * v['rms'], 3)} cm, max {_f(100 * v['max'], 3)} cm → "
                  f"{'acceptable' if v['acceptable'] else 'not acceptable'}" for k, v in c1["laws"].items())
      + f". **The claim {'holds' if c1['holds'] else 'does not hold'}** for PD and LQR (SMC included for "
      "reference: the paper's conclusion says SMC is also effective nominally)."
      + (f" The three laws' nominal RMS errors are within a factor {_f(nom_spread, 3)} of each other; the error is "
         "the lag of a feedback-only loop (no acceleration feed-forward) behind the moving reference: it grows "
         "along each side and decays during the corner stops (`fig_*_square_errors.png`)." if np.isfinite(nom_spread)
         else "") + "\n")
    lqr_xy = lqr["published_xy_mode"]
    stiff = lqr_xy[0] ** 2 + lqr_xy[1] ** 2
    w("### 2. \"SMC provides more robust performance even in the presence of external disturbances\"\n")
    w(f"Tested as: SMC has the {c2['definition']} than PD and than LQR (ours). "
      f"Mean over {c2['n_seeds']} seeds: " + ", ".join(f"{_label(k)} {_f(100 * c2['mean_rms'][k], 3)} cm"
                                                     for k in LAWS)
      + f". SMC beats PD: **{_f(c2['smc_beats']['pd'])}** (in {c2['seeds_smc_beats_pd']}/{c2['n_seeds']} seeds); "
      f"SMC beats LQR: **{_f(c2['smc_beats']['lqr'])}** (in {c2['seeds_smc_beats_lqr']}/{c2['n_seeds']} seeds); "
      f"on the max error: vs PD {_f(c2['smc_beats_on_max']['pd'])}, vs LQR {_f(c2['smc_beats_on_max']['lqr'])}. "
      f"**The claim {'holds' if c2['holds'] else 'does not hold as stated'}**"
      + ("" if c2["holds"] else (": SMC is far better than PD but " + ("not better than LQR" if not c2["smc_beats"]["lqr"]
                                                                       else "its lead is not consistent")))
      + ". Degradation (noisy / nominal RMS): " + ", ".join(f"{_label(k)} ×{_f(c2['degradation'][k], 3)}"
                                                             for k in LAWS)
      + ". RMS tilt under the noise: " + ", ".join(f"{_label(k)} {_f(_stat(summary, k, 'square_noise', 'rms_tilt_deg'), 3)}°"
                                                    for k in LAWS)
      + ". A linear reading (hover linearisation, ours) of SMC vs LQR: the SMC holds attitude tightly (near s = 0 "
      "its attitude loop is ë + (λ + k/ε) ė + λ k/ε e = d/I, stiffness 880 s⁻²), but its x, y loop is the Table III "
      "PD, position stiffness K_P = 5 s⁻² (s² + 5s + 5); the published-K LQR's slowest x–y poles are "
      f"{lqr_xy[0]:.2f} ± {lqr_xy[1]:.2f}j, stiffness |p|² ≈ {stiff:.1f} s⁻². Statically, the same residual attitude "
      f"perturbation moves the SMC ≈ {stiff / 5:.1f}× as far as the LQR; measured, the SMC's noisy RMS error is "
      f"×{_f(_ratio(c2['mean_rms']['smc'], c2['mean_rms']['lqr']), 3)} the LQR's (both include the same ≈ 2 cm "
      "nominal lag).\n")
    cp = claims["pd_clip_diagnostic"]
    w("### Why the PD degrades: the desired-angle clip tested\n")
    w(f"With the ±0.5 rad clip the PD's mean RMS ‖e‖ under noise is {_f(100 * cp['rms_with_clip'], 3)} cm (clip "
      f"active {_f(cp['time_angle_clip_active'], 3)} s on average); with the clip raised to 1.5 rad (`pd_noclip`) it is "
      f"{_f(100 * cp['rms_clip_1p5'], 3)} cm (clip active {_f(cp['time_angle_clip_active_1p5'], 3)} s). Removing the clip "
      f"recovers {_f(100 * cp['share_explained'], 2)} % of the RMS error"
      + (": **the clip is not the main cause.** " if not cp["holds"] else ": the clip explains the degradation. ")
      + f"The cause is the PD's soft attitude loop: with K_P = 11 s⁻², K_D = 6 s⁻¹ (poles −3 ± 1.4j) the noise "
      f"(angular-acceleration PSD P/I_x² ≈ 3.6 (rad/s²)²/Hz) leaves an RMS tilt of {_f(cp['rms_tilt_deg'], 3)}° "
      f"(SMC: {_f(cp['rms_tilt_deg_smc'], 3)}°); every degree of tilt is g·sin(1°) = 0.17 m/s² of unwanted "
      "horizontal acceleration, and the position loop cannot keep up."
      + (f" The clip makes the worst excursions worse (mean max ‖e‖ {_f(100 * cp['max_with_clip'], 3)} cm with it, "
         f"{_f(100 * cp['max_clip_1p5'], 3)} cm without)." if cp["max_with_clip"] > cp["max_clip_1p5"] else "") + "\n")
    ce = claims["equal_settling"]
    w("### 3. \"All parameters of controllers are tuned as settling times will be almost the same for step reference\"\n")
    w(f"Tested as: {ce['definition']} (ours). Step settling: " + ", ".join(
        f"{_label(k)} {_f(v, 3)} s ({_f(100 * ce['deviation'][k], 2)} %)" for k, v in ce["settling"].items())
      + f"; max/min = {_f(ce['ratio_max_min'], 3)}. **{'Holds' if ce['holds'] else 'Does not hold'}** with these "
      "gains on our step (per-axis settling times in the step table above).\n")
    cz = claims["lqr_z_under_noise"]
    w("### Side remark: \"LQR presents acceptable results except z direction\" (under the disturbance)\n")
    w("RMS e_z on the noisy square: " + ", ".join(f"{_label(k)} {_f(100 * v, 3)} cm" for k, v in cz["rms_z"].items())
      + " (nominal: " + ", ".join(f"{_f(100 * v, 3)}" for v in cz["rms_z_nominal"].values()) + " cm). "
      + f"The LQR's z error under the noise is ×{_f(_ratio(cz['rms_z']['lqr'], cz['rms_z_nominal']['lqr']), 3)} its nominal "
      f"one and ×{_f(_ratio(cz['rms_z']['lqr'], cz['rms_z']['smc']), 3)} the SMC's (eq 18: sliding mode with the 1/(cφ cθ) "
      "tilt compensation)"
      + ("; the PD, which has no tilt compensation (U1 = F_z) and tilts most, is worse still"
         if cz["rms_z"]["pd"] > cz["rms_z"]["lqr"] else "")
      + (". So the remark is borne out against the SMC, at the millimetre level" if cz["rms_z"]["lqr"] > cz["rms_z"]["smc"]
         else ". So the remark is not borne out") + f". On the design model the published K's "
      f"slowest closed-loop mode is the altitude one, {lqr['published_z_mode'][0]:.2f} ± {lqr['published_z_mode'][1]:.2f}j.\n")


def _sec_lqr_reproduction(w, facts) -> None:
    lqr, summary = facts.lqr, facts.summary
    w("## LQR: the published K against K from (Q, R)\n")
    w(f"K = lqr(A, B, Q, R) on the hover linearisation with Q = diag({', '.join(f'{q:g}' for q in lqr['Q_diag'])}), "
      f"R = {lqr['R']:g} I₄ (`controllers.quadrotor.lqr_gain`): ‖ΔK‖_F/‖K_pub‖_F = {100 * lqr['rel_fro']:.2f} %, max "
      f"|ΔK| = {lqr['max_abs_diff']:.5f} ({100 * lqr['max_abs_diff_rel_to_max_k']:.2f} % of max |K_pub|) at rotor "
      f"{lqr['max_abs_diff_at'][0] + 1}, state {lqr['max_abs_diff_at'][1]}; sign pattern of every entry above 1e-3 "
      f"equal: {_f(lqr['sign_pattern_equal'])}. With the identified full inertia tensor the same (Q, R) gives "
      f"{100 * lqr['full_rel_fro']:.2f} % / max |ΔK| = {lqr['full_max_abs_diff']:.5f}. Identity weights give a K "
      f"{lqr['identity_max_k_ratio']:.0f}× too large. Entry by entry: `lqr_gain.csv`.\n")
    pp = sorted(lqr["poles_published"], key=lambda p: (p[0], p[1]))
    pr = sorted(lqr["poles_riccati"], key=lambda p: (p[0], p[1]))
    fmt = lambda ps: ", ".join(f"{a:.2f}{'+' if b >= 0 else '−'}{abs(b):.2f}j" for a, b in ps if b >= 0)  # noqa: E731
    w(f"Closed-loop poles on the design model (upper half plane): published K {fmt(pp)}; K from (Q, R) {fmt(pr)}.\n")
    lp, lr = lqr["yaw_column_leak_published"], lqr["yaw_column_leak_riccati"]
    w(f"The published ψ column is not a pure yaw pattern: per rad of yaw error it asks for U2 = {lp[1]:.3g}, U3 = "
      f"{lp[2]:.3g} N m of roll/pitch torque beside U4 = {lp[3]:.3g} N m (from (Q, R): {lr[1]:.1e}, {lr[2]:.1e}, "
      f"{lr[3]:.3g}). The yaw step below shows the consequence.\n")
    rows = []
    for law in ("lqr", "lqr_riccati"):
        for case in ("square", "square_noise"):
            if case in summary.get(law, {}):
                rows.append([_label(law), CASES[case][3], _cell(summary, law, case, "rms_pos_error", 100),
                             _cell(summary, law, case, "max_pos_error", 100), _cell(summary, law, case, "rms_z", 100),
                             _cell(summary, law, case, "rms_yaw_error_deg")])
    if rows:
        w(_md_table(["K", "case", "RMS ‖e‖ [cm]", "max ‖e‖ [cm]", "RMS e_z [cm]", "RMS yaw err [deg]"], rows) + "\n")


def _sec_yaw_step(w, facts) -> None:
    claims = facts.claims
    w("## Decoupling: a pure yaw step\n")
    ys = claims["yaw_step"]
    w("ψ_d steps 0 → 0.5 rad at 0.5 s with the position held; ideally roll and pitch stay exactly 0 (the eq 4 "
      "mixer's yaw pattern (−κ, κ, −κ, κ) makes no roll or pitch torque, `tests/test_crazyflie.py`).\n")
    rows = [[_label(k), _f(v["max_roll_deg"], 3), _f(v["max_pitch_deg"], 3), _f(100 * v["max_pos_error"], 3)
             if v["max_pos_error"] is not None and np.isfinite(v["max_pos_error"]) else "–", _f(v["final_yaw_error_deg"], 3)]
            for k, v in ys.items()]
    w(_md_table(["law", "max |φ| [deg]", "max |θ| [deg]", "max ‖e‖ [cm]", "final |ψ − ψ_d| [deg]"], rows) + "\n")
    clean = [_label(k) for k, v in ys.items() if np.isfinite(v["max_roll_deg"]) and max(v["max_roll_deg"], v["max_pitch_deg"]) < 1e-9]
    leaky = [_label(k) for k, v in ys.items() if np.isfinite(v["max_roll_deg"]) and max(v["max_roll_deg"], v["max_pitch_deg"]) >= 1e-9]
    if clean:
        w(", ".join(clean) + ": roll and pitch stay at round-off (< 1e-9 deg)." + (
          " " + ", ".join(leaky) + ": the vehicle rolls/pitches and leaves its point — from the asymmetry of the "
          "printed ψ column, not from the plant (the (Q, R) K on the same plant does not)." if leaky else "") + "\n")


def _sec_cross_check(w, facts) -> None:
    cc = facts.cc
    w("## Cross-check: MuJoCo vs the analytic model (eq 1–6, scipy DOP853)\n")
    if cc is None:
        w("Not run (crosscheck=False).\n")
    elif "error" in cc:
        w(f"The cross-check failed to run: {cc['error']}\n")
    else:
        from mjatt.analytic import TARGET_RULE

        w("`mjatt.vehicles.crazyflie.crosscheck`: same sample instants, initial state, a fresh controller per engine, the "
          "same disturbance table (`sample_all`), parameters read from the prepared MJCF. Each figure is shown as "
          f"figure / target; {TARGET_RULE} — both engines integrate the same equations, so only integration error "
          "is left (MuJoCo RK4 at 1 ms vs DOP853 at rtol 1e-12).\n")
        rows = []
        for name, c in cc["cases"].items():
            t = c["targets"]
            rows.append([name, c["scenario"], _f(c["duration"])]
                        + [f"{c[f'max_{k}_diff']:.2e} / {t[k]:.2g}" for k in ("pos", "vel", "angle", "rate", "thrust")]
                        + ["pass" if c["passed"] else "FAIL (" + ", ".join(c["failures"]) + ")"])
        w(_md_table(["case", "scenario", "T [s]", "max ‖Δp‖ [m]", "max ‖Δv‖ [m/s]", "max angle [rad]",
                     "max ‖Δω‖ [rad/s]", "max |Δf| [N]", "result"], rows) + "\n")
        ol = cc["cases"].get("open_loop", {})
        sens = ol.get("sensitivity_omega_lag")
        if sens:
            w(f"Open loop: excursion {ol['excursion']:.2f} m, max tilt {ol['max_tilt_deg']:.0f}°. With the paper's Ω "
              f"lag (eq 6) in the analytic model instead of the MJCF's thrust lag the same case deviates by "
              f"{sens['max_pos_diff']:.1e} m, {sens['max_angle_diff']:.1e} rad, {sens['max_rate_diff']:.1e} rad/s — "
              f"{'detected' if sens['detected'] else 'NOT detected'} by the targets: the thrust-lag reconstruction "
              "is a real (small) modelling difference from the paper, the MuJoCo model is not.\n")
        w(f"Overall: **{'pass' if cc['passed'] else 'FAIL'}**.\n")


def _sec_figures(w, facts) -> None:
    fig_note, fig_paths = facts.fig_note, facts.fig_paths
    w("## Figures\n")
    if fig_paths:
        w("Per law, for the square without and with noise: `*_trajectory` (horizontal plane vs the reference "
          "square, x/y/z vs time — paper Fig. 5/8/13), `*_errors` (Fig. 6/9/14), `*_forces` (rotor thrusts, U1, "
          "U2..U4 — Fig. 7/12/17), `*_angles` for the cascades (Fig. 10–11/15–16); `cmp_*` overlay the laws. "
          "Seen in `fig_smc_square_angles.png`: the SMC's desired-angle error rings briefly (≈ 5e-3 deg) at the start "
          "and end of every side, where the minimum-jerk reference's jerk steps and the second backward difference "
          "θ̈_d with it; we read it as the stiff sliding-mode attitude loop against the 50 ms rotor lag, not "
          "analysed further.\n")
        for p in fig_paths:
            w(f"![{p.stem}]({p.name})\n")
    else:
        w(f"No figures: {fig_note}.\n")


def _sec_runs(w, facts) -> None:
    w += runs_section(facts.runs, facts.record, "scenario_name")


SECTIONS = (_sec_header, _sec_reconstructions, _sec_metric_definitions, _sec_results_tables, _sec_claims,
            _sec_lqr_reproduction, _sec_yaw_step, _sec_cross_check, _sec_figures, _sec_runs)


def sections(runs, ctx) -> list[str]:
    """The report's sections in order (the pipeline joins them into report.md)."""
    a = ctx.analysis
    facts = _facts(runs, a["summary"], a["claims"], a["lqr"], a["cc"], ctx.seeds, ctx.duration, ctx.fig_paths,
                   ctx.fig_note, ctx.record)
    return render(SECTIONS, facts)
