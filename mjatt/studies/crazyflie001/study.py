"""Paper 001 (Crazyflie 2.0: LQR, PD and SMC trajectory tracking under moment disturbances) on MuJoCo.

:func:`compare_crazyflie` runs the shipped ``crazyflie-<law>-<case>`` scenarios for the three laws —
the 1 m square without and with the paper's band-limited moment noise (the noise over several seeds,
``seed=`` overridden), the hover and the step — plus a few diagnostic runs, and writes into ``out_dir``:

* ``report.md`` — every reconstruction labelled, every metric defined, the per-law/per-case tables
  (noise cases as mean ± standard deviation over the seeds), the paper's claims tested against the
  numbers, the LQR reproduction (published K against K from (Q, R)), the yaw-step decoupling check and
  the MuJoCo-vs-analytic cross-check (:mod:`mjatt.vehicles.crazyflie.crosscheck`);
* ``runs.csv`` (one row of metrics per run), ``summary.csv`` (per law and case: mean, std, min, max
  and n over the seeds), ``claims.csv``, ``lqr_gain.csv`` (published K, K from (Q, R), ΔK, entry by
  entry), ``crosscheck.csv``;
* PNG figures (when matplotlib can be imported): the paper's set per law and square case (trajectory
  in the horizontal plane against the reference square and x, y, z against time — Fig. 5/8/13;
  position errors — Fig. 6/9/14; rotor forces, total thrust and torques — Fig. 7/12/17; for the
  cascades the desired angles and responses with their errors — Fig. 10–11/15–16) and overlays
  across the laws;
* ``recordings/<run>.rrd``, one Rerun recording per run (``record=True``; ~30 MB per 30 s run).

Run ids are ``<law>/<case>`` and ``<law>/<case>/seed<k>`` for the noise.  Diagnostic "laws" beside
the paper's three: ``lqr_riccati`` (K from Q, R — ours) on the squares and the yaw step, ``pd_noclip``
(the PD with its ±0.5 rad desired-angle clip raised to 1.5 rad) under the noise, to test whether the
clip is what degrades the PD.  The returned dict is JSON-serialisable (NaN → None).
"""

from __future__ import annotations

import math
import sys

import numpy as np

from mjatt.controllers.quadrotor import LQR_Q, LQR_R, hover_linearisation, inertia_matrix, lqr_gain, mixer_matrix
from mjatt.vehicles.crazyflie.paper import (ARM, GRAVITY, HOVER_THRUST, INERTIA, INERTIA_PRODUCTS, KAPPA, MASS,
                                            PUBLISHED_K)
from mjatt.metrics import settling_time
from mjatt.studies.pipeline import Case, Study, run_study
from mjatt.studies.report import where_the_files_are

__all__ = ["LAWS", "CASES", "EXTRA_LAWS", "ACCEPT_RMS", "ACCEPT_MAX", "SETTLING_SPREAD", "STUDY", "compare_crazyflie",
           "format_compare_crazyflie", "run_metrics", "lqr_reproduction"]

#: law key → (scenario prefix, label); the report's order
LAWS = {
    "pd": ("crazyflie-pd", "PD cascade (eq 10–14, Table III)"),
    "smc": ("crazyflie-smc", "SMC (eq 15–21, Table IV)"),
    "lqr": ("crazyflie-lqr", "LQR, published K (eq 22–24)"),
}
#: diagnostic law key → (base law, overrides, label, cases)
EXTRA_LAWS = {
    "lqr_riccati": ("lqr", ['controller.gain="riccati"'], "LQR, K from (Q, R) (ours)",
                    ("square", "square_noise", "yaw_step")),
    "pd_noclip": ("pd", ["controller.angle_max=1.5"], "PD, desired-angle clip at 1.5 rad (diagnostic)",
                  ("square_noise",)),
}
#: case key → (scenario suffix, extra overrides, seeded, description)
CASES = {
    "square": ("-square", [], False, "1 m square, no disturbance (30 s)"),
    "square_noise": ("-square-noise", [], True, "1 m square, moment noise P = 1e-9, T_s = 0.01 s (30 s)"),
    "hover": ("-hover", [], False, "hover at (0, 0, 1) m from a (0.1, −0.1, −0.1) m offset (10 s)"),
    "step": ("-step", [], False, "step (0, 0, 1) → (0.5, 0.5, 1.5) m at 1 s (10 s)"),
    "yaw_step": ("-step", ["duration=5.0", "reference.stop=[0.0, 0.0, 1.0]", "reference.t_step=0.5",
                           "reference.yaw_stop=0.5"], False, "pure yaw step 0 → 0.5 rad at 0.5 s, position held (5 s)"),
}
MAIN_CASES = ("square", "square_noise", "hover", "step")

#: claim 1, "PD and LQR track acceptably without disturbance": on the 1 m square, RMS of ‖e‖ at most
#: 5 % of the side and max ‖e‖ at most 10 % of it (our bound: the paper gives no number)
ACCEPT_RMS = 0.05
ACCEPT_MAX = 0.10
#: the paper's tuning statement, "settling times almost the same for a step": every law's step settling
#: time within ±25 % of the three laws' mean (our bound)
SETTLING_SPREAD = 0.25
#: settling band: 2 % of the step size (3-D and per axis) or of the hover's initial offset
SETTLING_BAND = 0.02

_KEEP = ("pos", "ref_pos", "pos_error", "euler", "euler_des", "tilt", "yaw_error", "thrust_cmd", "thrust_applied",
         "wrench_cmd", "disturbance", "omega")
_SAT_FLAGS = ("angle", "u1", "torque", "rotor")


# ------------------------------------------------------------------ metrics
def _zoh(t, y) -> float:
    return float(np.sum(np.asarray(y)[:-1] * np.diff(t))) if len(t) > 1 else 0.0


def run_metrics(t: np.ndarray, signals: dict, scenario) -> dict:
    """The adapter's :func:`mjatt.vehicles.crazyflie.metrics.quad_metrics` plus this report's extras (all defined
    in the report): max tilt / yaw error / roll / pitch, thrust effort about hover, peak thrust and
    torque, time with any saturation flag, final error, and for the hover and step cases the settling
    times and overshoot."""
    from mjatt.vehicles.crazyflie.metrics import quad_metrics

    t = np.asarray(t, float)
    out = quad_metrics(t, signals, scenario.metrics)
    e = np.asarray(signals["pos_error"], float)
    en = np.linalg.norm(e, axis=1)
    f = np.asarray(signals["thrust_cmd"], float)
    U = np.asarray(signals["wrench_cmd"], float)
    eul = np.asarray(signals["euler"], float)
    out["max_tilt_deg"] = float(np.degrees(np.max(signals["tilt"])))
    out["max_yaw_error_deg"] = float(np.degrees(np.max(np.abs(signals["yaw_error"]))))
    out["max_roll_deg"] = float(np.degrees(np.abs(eul[:, 0]).max()))
    out["max_pitch_deg"] = float(np.degrees(np.abs(eul[:, 1]).max()))
    out["thrust_dev_effort"] = _zoh(t, ((f - HOVER_THRUST) ** 2).sum(axis=1))
    out["peak_thrust"] = float(f.max())
    out["min_thrust"] = float(f.min())
    out["peak_torque"] = float(np.abs(U[:, 1:]).max())
    active = np.zeros(len(t), bool)
    for name, arr in signals.items():
        if name.startswith("sat_"):
            active |= np.any(np.nan_to_num(np.atleast_2d(np.asarray(arr).T).T) != 0, axis=1)
    out["time_saturated_any"] = float(np.sum(np.diff(t)[active[:-1]])) if len(t) > 1 else 0.0
    out["final_pos_error"] = float(en[-1])
    ref = scenario.reference
    if ref["type"] == "step":
        d = np.asarray(ref["stop"], float) - np.asarray(ref["start"], float)
        k = t >= ref["t_step"]
        if np.linalg.norm(d) > 0 and k.sum() > 1:
            tk = t[k] - ref["t_step"]
            out["settling_3d"] = settling_time(tk, en[k], SETTLING_BAND * float(np.linalg.norm(d)), "absolute")
            for i, ax in enumerate("xyz"):
                if d[i] != 0:
                    out[f"settling_{ax}"] = settling_time(tk, np.abs(e[k, i]), SETTLING_BAND * abs(d[i]), "absolute")
                    out[f"overshoot_{ax}_pct"] = float(100 * max(0.0, np.max(e[k, i] * np.sign(d[i])) / abs(d[i])))
    elif ref["type"] == "hover" and en[0] > 0:
        out["settling_3d"] = settling_time(t, en, SETTLING_BAND, "relative")
    return out


# ------------------------------------------------------------------ LQR reproduction
def lqr_reproduction() -> dict:
    """Published K (eq 22–24) against K = lqr(A, B, Q, R) with the project's Q, R (diagonal and full
    inertia), identity weights for scale, the closed-loop poles, and the yaw column's leak into roll and
    pitch torque (M K[:, ψ], per rad of yaw error)."""
    A, B = hover_linearisation(MASS, INERTIA, ARM, KAPPA, GRAVITY)
    Kp = np.asarray(PUBLISHED_K, float)
    Kr = lqr_gain(LQR_Q, LQR_R, A, B)
    Af, Bf = hover_linearisation(MASS, inertia_matrix(INERTIA, INERTIA_PRODUCTS), ARM, KAPPA, GRAVITY)
    Kf = lqr_gain(LQR_Q, LQR_R, Af, Bf)
    Ki = lqr_gain(np.ones(12), 1.0, A, B)
    dK = Kr - Kp
    i, j = np.unravel_index(int(np.abs(dK).argmax()), dK.shape)
    M = mixer_matrix(ARM, KAPPA)
    poles_p = np.sort_complex(np.linalg.eigvals(A - B @ Kp))
    ev, vec = np.linalg.eig(A - B @ Kp)
    vec = np.abs(vec) / np.linalg.norm(vec, axis=0)

    def mode(states_idx):  # the upper-half-plane pole whose eigenvector has the most content on these states
        k = max((i for i in range(12) if ev[i].imag >= 0), key=lambda i: vec[states_idx, i].sum())
        return [float(ev[k].real), float(abs(ev[k].imag))]

    poles_r = np.sort_complex(np.linalg.eigvals(A - B @ Kr))
    states = ["x", "y", "z", "ẋ", "ẏ", "ż", "φ", "θ", "ψ", "φ̇", "θ̇", "ψ̇"]
    return {
        "published": Kp.tolist(), "riccati": Kr.tolist(), "riccati_full_inertia": Kf.tolist(),
        "Q_diag": list(LQR_Q), "R": LQR_R, "states": states,
        "rel_fro": float(np.linalg.norm(dK) / np.linalg.norm(Kp)),
        "max_abs_diff": float(np.abs(dK).max()), "max_abs_diff_at": [int(i), states[int(j)]],
        "max_abs_diff_rel_to_max_k": float(np.abs(dK).max() / np.abs(Kp).max()),
        "full_rel_fro": float(np.linalg.norm(Kf - Kp) / np.linalg.norm(Kp)),
        "full_max_abs_diff": float(np.abs(Kf - Kp).max()),
        "identity_max_k_ratio": float(np.abs(Ki).max() / np.abs(Kp).max()),
        "sign_pattern_equal": bool(np.array_equal(np.sign(Kr[np.abs(Kp) > 1e-3]), np.sign(Kp[np.abs(Kp) > 1e-3]))),
        "poles_published": [[float(p.real), float(p.imag)] for p in poles_p],
        "poles_riccati": [[float(p.real), float(p.imag)] for p in poles_r],
        "published_stable": bool(poles_p.real.max() < 0),
        "published_xy_mode": mode([0, 1]), "published_z_mode": mode([2]), "published_yaw_mode": mode([8]),
        # U = M (−K e): roll/pitch torque per rad of yaw error from the ψ column
        "yaw_column_leak_published": (-(M @ Kp[:, 8])).tolist(),
        "yaw_column_leak_riccati": (-(M @ Kr[:, 8])).tolist(),
    }


# ------------------------------------------------------------------ the pipeline's steps
def _plan(ctx) -> list[Case]:
    seeds, duration = ctx.seeds, ctx.duration
    plan = []
    laws = [(k, k, [], LAWS[k][1], MAIN_CASES + ("yaw_step",)) for k in LAWS]
    laws += [(k, base, ov, label, cases) for k, (base, ov, label, cases) in EXTRA_LAWS.items()]
    for key, base, law_ov, label, cases in laws:
        for case in cases:
            suffix, case_ov, seeded, _desc = CASES[case]
            for seed in (seeds if seeded else (None,)):
                ov = list(case_ov) + list(law_ov) + ([f"seed={int(seed)}"] if seed is not None else [])
                if duration is not None:
                    ov.append(f"duration={float(duration)!r}")
                rid = f"{key}/{case}" + (f"/seed{int(seed)}" if seed is not None else "")
                # signals are kept for the figures from the first seed only
                plan.append(Case(rid, LAWS[base][0] + suffix, ov,
                                 {"law": key, "base": base, "case": case, "seed": seed, "label": label,
                                  "scenario_name": LAWS[base][0] + suffix, "keep": seed is None or seed == seeds[0]}))
    return plan


def _measure(case, scenario, r) -> dict:
    keep = case.meta["keep"]
    return {"metrics": run_metrics(r.times, r.signals, scenario) if len(r.times) > 1 else {},
            "adapter_metrics": dict(r.metrics), "duration": float(scenario.duration),
            "times": r.times if keep else None,
            "signals": {k: r.signals[k] for k in _KEEP if k in r.signals} if keep else None}


def _crosscheck(ctx):
    from mjatt.vehicles.crazyflie.crosscheck import crosscheck_crazyflie

    cc_dur = ctx.crosscheck_duration if ctx.crosscheck_duration is not None else ctx.duration
    try:
        cc = crosscheck_crazyflie(closed_loop_duration=cc_dur)
    except Exception as e:  # noqa: BLE001
        cc = {"vehicle": "crazyflie", "passed": False, "error": repr(e), "cases": {}}
    if ctx.show:
        sys.stderr.write(f"cross-check: {'pass' if cc.get('passed') else 'FAIL'}\n")
    return cc


def _analyse(runs, ctx) -> dict:
    cc = _crosscheck(ctx) if ctx.crosscheck else None
    summary = _summarise(runs)
    return {"summary": summary, "lqr": lqr_reproduction(), "claims": _claims(runs, summary, ctx.seeds), "cc": cc}


def _result(runs, ctx) -> dict:
    a = ctx.analysis
    return {"duration": ctx.duration, "seeds": list(ctx.seeds), "summary": a["summary"], "claims": a["claims"],
            "lqr": a["lqr"], "crosscheck": a["cc"],
            "acceptance": {"rms": ACCEPT_RMS, "max": ACCEPT_MAX, "settling_spread": SETTLING_SPREAD}}


def _progress(rec) -> str:
    return f"RMS ‖e‖ {rec['metrics']['rms_pos_error']:.4g} m"


STUDY = Study(plan=_plan, measure=_measure, analyse=_analyse,
              csvs="mjatt.studies.crazyflie001.report:csvs", figures="mjatt.studies.crazyflie001.figures:figures",
              sections="mjatt.studies.crazyflie001.report:sections",
              result=_result, progress=_progress, blank={"adapter_metrics": {}},
              result_keys=("law", "case", "seed", "label", "scenario", "status", "message", "duration", "wall_time",
                           "recording", "overrides", "metrics"))


def compare_crazyflie(out_dir, record: bool = True, progress: bool | None = None, duration: float | None = None,
                      seeds=(0, 1, 2), figures: bool = True, crosscheck: bool = True,
                      crosscheck_duration: float | None = None) -> dict:
    """Run paper 001's laws over its cases, write the report and files into ``out_dir``; a JSON-serialisable dict.

    Args:
        out_dir: folder for report.md, the CSVs, the figures and recordings/ (created).
        record: write one ``.rrd`` per run into ``out_dir/recordings``.
        progress: one line per run on stderr (None: only when stderr is a terminal).
        duration: override every run's duration [s] (fast tests; the squares are 30 s, hover/step 10 s).
        seeds: the noise seeds (the square-noise case runs once per seed).
        figures: draw the PNG figures (if matplotlib is importable).
        crosscheck: run :func:`mjatt.vehicles.crazyflie.crosscheck.crosscheck_crazyflie` for the report.
        crosscheck_duration: closed-loop cross-check length [s] (None: ``duration``, or the shipped 30 s).
    """
    seeds = tuple(int(s) for s in seeds)
    if not seeds:
        raise ValueError("seeds must name at least one seed")
    return run_study(STUDY, out_dir, record=record, progress=progress, figures=figures, duration=duration,
                     seeds=seeds, crosscheck=crosscheck, crosscheck_duration=crosscheck_duration)


# ------------------------------------------------------------------ analysis
def _summarise(runs) -> dict:
    """law → case → metric → {mean, std, min, max, n} over the seeds (n = 1, std = NaN, when not seeded)."""
    groups: dict[tuple[str, str], list[dict]] = {}
    for r in runs.values():
        if r["metrics"]:
            groups.setdefault((r["law"], r["case"]), []).append(r["metrics"])
    out: dict[str, dict] = {}
    for (law, case), ms in groups.items():
        keys = [k for k in ms[0] if all(k in m for m in ms)]
        stats = {}
        for k in keys:
            v = np.array([m[k] for m in ms], float)
            fin = v[np.isfinite(v)]
            stats[k] = {"mean": float(fin.mean()) if fin.size == v.size else math.nan,
                        "std": float(v.std(ddof=1)) if v.size > 1 and fin.size == v.size else math.nan,
                        "min": float(v.min()), "max": float(v.max()), "n": int(v.size)}
        out.setdefault(law, {})[case] = stats
    return out


def _stat(summary, law, case, key, what="mean"):
    try:
        return summary[law][case][key][what]
    except KeyError:
        return math.nan


def _claims(runs, summary, seeds) -> dict:
    c: dict = {}
    # ---- claim 1: PD and LQR track acceptably without disturbance
    rows = {}
    for law in ("pd", "lqr", "smc"):
        rms, mx = _stat(summary, law, "square", "rms_pos_error"), _stat(summary, law, "square", "max_pos_error")
        ok = bool(np.isfinite(rms) and rms <= ACCEPT_RMS and mx <= ACCEPT_MAX
                  and runs.get(f"{law}/square", {}).get("status") == "completed")
        rows[law] = {"rms": rms, "max": mx, "acceptable": ok}
    c["nominal_acceptable"] = {
        "statement": "PD and LQR track acceptably without disturbance",
        "definition": f"on the 1 m square, RMS ‖e‖ ≤ {ACCEPT_RMS:g} m and max ‖e‖ ≤ {ACCEPT_MAX:g} m",
        "laws": rows, "holds": bool(rows["pd"]["acceptable"] and rows["lqr"]["acceptable"]),
    }
    # ---- claim 2: SMC tracks better than both under the disturbance
    per_seed = []
    for s in seeds:
        m = {law: (runs.get(f"{law}/square_noise/seed{s}") or {}).get("metrics") or {} for law in LAWS}
        if all(m.values()):
            per_seed.append({"seed": s, **{f"rms_{law}": m[law]["rms_pos_error"] for law in LAWS},
                             **{f"max_{law}": m[law]["max_pos_error"] for law in LAWS},
                             "smc_beats_pd": bool(m["smc"]["rms_pos_error"] < m["pd"]["rms_pos_error"]),
                             "smc_beats_lqr": bool(m["smc"]["rms_pos_error"] < m["lqr"]["rms_pos_error"])})
    mean = {law: _stat(summary, law, "square_noise", "rms_pos_error") for law in LAWS}
    mean_max = {law: _stat(summary, law, "square_noise", "max_pos_error") for law in LAWS}
    nominal = {law: _stat(summary, law, "square", "rms_pos_error") for law in LAWS}
    beats = {o: bool(mean["smc"] < mean[o]) for o in ("pd", "lqr")}
    beats_max = {o: bool(mean_max["smc"] < mean_max[o]) for o in ("pd", "lqr")}
    c["smc_best_under_noise"] = {
        "statement": "under the moment disturbance SMC tracks better than both PD and LQR",
        "definition": "smaller RMS ‖e‖ on the noisy square (mean over the seeds; also checked per seed and on "
                      "the max error)",
        "mean_rms": mean, "mean_max": mean_max, "nominal_rms": nominal,
        "degradation": {law: _ratio(mean[law], nominal[law]) for law in LAWS},
        "smc_beats": beats, "smc_beats_on_max": beats_max,
        "seeds_smc_beats_pd": sum(r["smc_beats_pd"] for r in per_seed),
        "seeds_smc_beats_lqr": sum(r["smc_beats_lqr"] for r in per_seed), "n_seeds": len(per_seed),
        "per_seed": per_seed, "holds": bool(beats["pd"] and beats["lqr"]),
    }
    # ---- the helper's explanation of the PD's degradation: the ±0.5 rad desired-angle clip
    clip = _stat(summary, "pd", "square_noise", "rms_pos_error")
    noclip = _stat(summary, "pd_noclip", "square_noise", "rms_pos_error")
    c["pd_clip_diagnostic"] = {
        "statement": "the PD degrades under the noise because of the ±0.5 rad desired-angle clip",
        "definition": "holds if raising the clip to 1.5 rad (never reached) brings the PD's noisy RMS ‖e‖ within 2× "
                      "the SMC's",
        "rms_with_clip": clip, "rms_clip_1p5": noclip,
        "max_with_clip": _stat(summary, "pd", "square_noise", "max_pos_error"),
        "max_clip_1p5": _stat(summary, "pd_noclip", "square_noise", "max_pos_error"),
        "time_angle_clip_active": _stat(summary, "pd", "square_noise", "time_saturated_angle"),
        "time_angle_clip_active_1p5": _stat(summary, "pd_noclip", "square_noise", "time_saturated_angle"),
        "rms_tilt_deg": _stat(summary, "pd", "square_noise", "rms_tilt_deg"),
        "rms_tilt_deg_smc": _stat(summary, "smc", "square_noise", "rms_tilt_deg"),
        "share_explained": 1 - _ratio(noclip, clip),
        "holds": bool(np.isfinite(noclip) and noclip < 2 * mean["smc"]),
    }
    # ---- paper: "tuned as settling times will be almost the same for step reference signal"
    ts = {law: _stat(summary, law, "step", "settling_3d") for law in LAWS}
    vals = np.array(list(ts.values()), float)
    if np.all(np.isfinite(vals)) and vals.size:
        mu = float(vals.mean())
        # settling times are ≥ 0: a mean of 0 means every law is at 0, no deviation
        dev = {law: float(v / mu - 1) if mu > 0 else 0.0 for law, v in ts.items()}
        holds = bool(max(abs(d) for d in dev.values()) <= SETTLING_SPREAD)
    else:
        mu, dev, holds = math.nan, {law: math.nan for law in LAWS}, False
    c["equal_settling"] = {
        "statement": "the laws are tuned to almost the same settling time on a step",
        "definition": f"3-D settling time (‖e‖ within {100 * SETTLING_BAND:g} % of the step size) of every law "
                      f"within ±{100 * SETTLING_SPREAD:g} % of the three laws' mean",
        "settling": ts, "mean": mu, "deviation": dev,
        "ratio_max_min": float(vals.max() / vals.min()) if np.all(np.isfinite(vals)) and vals.min() > 0 else math.nan,
        "per_axis": {law: {ax: _stat(summary, law, "step", f"settling_{ax}") for ax in "xyz"} for law in LAWS},
        "holds": holds,
    }
    # ---- paper: under the disturbance "LQR presents acceptable results except z direction"
    c["lqr_z_under_noise"] = {
        "statement": "under the disturbance LQR is acceptable except in z",
        "rms_z": {law: _stat(summary, law, "square_noise", "rms_z") for law in LAWS},
        "rms_z_nominal": {law: _stat(summary, law, "square", "rms_z") for law in LAWS},
    }
    # ---- yaw step decoupling
    ys = {}
    for law in ("pd", "smc", "lqr", "lqr_riccati"):
        m = (runs.get(f"{law}/yaw_step") or {}).get("metrics") or {}
        ys[law] = {"max_roll_deg": m.get("max_roll_deg", math.nan), "max_pitch_deg": m.get("max_pitch_deg", math.nan),
                   "max_pos_error": m.get("max_pos_error", math.nan),
                   "final_yaw_error_deg": (math.degrees(abs(runs[f"{law}/yaw_step"]["signals"]["yaw_error"][-1]))
                                           if (runs.get(f"{law}/yaw_step") or {}).get("signals") else math.nan)}
    c["yaw_step"] = ys
    return c


def _ratio(a, b) -> float:
    try:
        a, b = float(a), float(b)
    except (TypeError, ValueError):
        return math.nan
    return a / b if b != 0 and math.isfinite(a) and math.isfinite(b) else math.nan


def _label(key) -> str:
    return LAWS[key][1] if key in LAWS else EXTRA_LAWS[key][2]


def format_compare_crazyflie(result: dict) -> str:
    """The per-law, per-case RMS / max position error table, the claims' verdicts and where the files are."""
    seeds = result.get("seeds", [])
    head = f"{'law':34s}{'case':14s}{'RMS |e| cm':>16s}{'max |e| cm':>16s}{'tilt RMS deg':>16s}{'sat s':>14s}"
    lines = [f"Paper 001 (Crazyflie 2.0) on MuJoCo; noise seeds {seeds}", head, "-" * len(head)]
    summ = result.get("summary", {})

    def cell(law, case, key, scale=1.0):
        s = (summ.get(law) or {}).get(case, {}).get(key)
        if not s or s["mean"] is None:
            return "–"
        if s["n"] > 1 and s["std"] is not None:
            return f"{s['mean'] * scale:.3g} ± {s['std'] * scale:.2g}"
        return f"{s['mean'] * scale:.3g}"

    for law in [*LAWS, "lqr_riccati", "pd_noclip"]:
        for case in MAIN_CASES:
            if case not in (summ.get(law) or {}):
                continue
            lines.append(f"{_label(law)[:33]:34s}{case:14s}{cell(law, case, 'rms_pos_error', 100):>16s}"
                         f"{cell(law, case, 'max_pos_error', 100):>16s}{cell(law, case, 'rms_tilt_deg'):>16s}"
                         f"{cell(law, case, 'time_saturated_any'):>14s}")
    lines.append("")
    cl = result.get("claims", {})
    names = {"nominal_acceptable": "PD and LQR acceptable without disturbance",
             "smc_best_under_noise": "SMC better than PD and LQR under the noise",
             "equal_settling": "equal step settling times (±25 %)",
             "pd_clip_diagnostic": "PD degradation caused by the angle clip"}
    for k, label in names.items():
        if k in cl:
            extra = ""
            if k == "smc_best_under_noise":
                b = cl[k]["smc_beats"]
                extra = f" (beats PD: {'yes' if b['pd'] else 'no'}, beats LQR: {'yes' if b['lqr'] else 'no'})"
            lines.append(f"claim: {label}: {'holds' if cl[k]['holds'] else 'does not hold'}{extra}")
    lq = result.get("lqr")
    if lq:
        lines.append(f"LQR K from (Q, R) vs published: ||dK||_F/||K|| = {100 * lq['rel_fro']:.2f} %, max |dK| = "
                     f"{lq['max_abs_diff']:.5f}")
    cc = result.get("crosscheck")
    if cc:
        if "error" in cc:
            lines.append(f"cross-check: error {cc['error']}")
        else:
            worst = {q: max(c[f"max_{q}_diff"] for c in cc["cases"].values()) for q in ("pos", "angle", "rate")}
            lines.append(f"cross-check: {'pass' if cc['passed'] else 'FAIL'} (worst |dp| {worst['pos']:.2g} m, angle "
                         f"{worst['angle']:.2g} rad, |dw| {worst['rate']:.2g} rad/s)")
    bad = [f"{rid}: {r['status']}" for rid, r in result.get("runs", {}).items() if r["status"] != "completed"]
    if bad:
        lines.append("runs not completed: " + ", ".join(bad))
    lines += where_the_files_are(result)
    return "\n".join(lines)
