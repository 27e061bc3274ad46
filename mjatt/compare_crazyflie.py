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

import csv
import math
import sys
import time
from pathlib import Path

import numpy as np

from mjatt.controllers.quadrotor import (HOVER_THRUST, INERTIA, INERTIA_PRODUCTS, LQR_Q, LQR_R, PUBLISHED_K, TORQUE_MAX,
                                   hover_linearisation, inertia_matrix, lqr_gain, mixer_matrix)
from mjatt.metrics import settling_time

__all__ = ["LAWS", "CASES", "EXTRA_LAWS", "ACCEPT_RMS", "ACCEPT_MAX", "SETTLING_SPREAD", "compare_crazyflie",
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
    """The adapter's :func:`mjatt.vehicles.crazyflie.quad_metrics` plus this report's extras (all defined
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
    A, B = hover_linearisation()
    Kp = np.asarray(PUBLISHED_K, float)
    Kr = lqr_gain(LQR_Q, LQR_R, A, B)
    Af, Bf = hover_linearisation(inertia=inertia_matrix(INERTIA, INERTIA_PRODUCTS))
    Kf = lqr_gain(LQR_Q, LQR_R, Af, Bf)
    Ki = lqr_gain(np.ones(12), 1.0, A, B)
    dK = Kr - Kp
    i, j = np.unravel_index(int(np.abs(dK).argmax()), dK.shape)
    M = mixer_matrix()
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


# ------------------------------------------------------------------ running
def _execute(rid, scenario, rec_path, keep: bool) -> dict:
    from mjatt.runner import simulate

    t0 = time.perf_counter()
    try:
        r = simulate(scenario, out=rec_path, progress=False)
    except Exception as e:  # noqa: BLE001 — record the failure, go on with the other runs
        return {"id": rid, "scenario": scenario.name, "status": "error", "message": repr(e), "metrics": {},
                "adapter_metrics": {}, "wall_time": time.perf_counter() - t0, "recording": None, "times": None,
                "signals": None}
    met = run_metrics(r.times, r.signals, scenario) if len(r.times) > 1 else {}
    return {"id": rid, "scenario": scenario.name, "status": r.status, "message": r.message, "metrics": met,
            "adapter_metrics": dict(r.metrics), "wall_time": r.wall_time,
            "recording": str(rec_path) if rec_path else None,
            "times": r.times if keep else None,
            "signals": {k: r.signals[k] for k in _KEEP if k in r.signals} if keep else None}


def _plan(seeds, duration) -> list[dict]:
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
                plan.append({"id": rid, "law": key, "base": base, "case": case, "seed": seed, "label": label,
                             "scenario_name": LAWS[base][0] + suffix, "overrides": ov,
                             "keep": seed is None or seed == seeds[0]})
    return plan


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
    from mjatt.scenario import load_scenario

    seeds = tuple(int(s) for s in seeds)
    if not seeds:
        raise ValueError("seeds must name at least one seed")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    rec_dir = out / "recordings"
    if record:
        rec_dir.mkdir(exist_ok=True)
    show = sys.stderr.isatty() if progress is None else bool(progress)
    wall0 = time.perf_counter()
    plan = _plan(seeds, duration)
    runs: dict[str, dict] = {}
    for n, p in enumerate(plan, 1):
        sc = load_scenario(p["scenario_name"], overrides=p["overrides"])
        rec = rec_dir / (p["id"].replace("/", "__") + ".rrd") if record else None
        if show:
            sys.stderr.write(f"[{n}/{len(plan)}] {p['id']:32s} ... ")
            sys.stderr.flush()
        res = _execute(p["id"], sc, rec, p["keep"])
        res.update({k: p[k] for k in ("law", "base", "case", "seed", "label", "overrides")})
        res["scenario_name"] = p["scenario_name"]
        res["duration"] = float(sc.duration)
        runs[p["id"]] = res
        if show:
            m = res["metrics"]
            sys.stderr.write(f"{res['status']} in {res['wall_time']:.1f} s"
                             + (f" (RMS ‖e‖ {m['rms_pos_error']:.4g} m)" if m else "") + "\n")
            sys.stderr.flush()

    cc = None
    if crosscheck:
        from mjatt.vehicles.crazyflie.crosscheck import crosscheck_crazyflie

        cc_dur = crosscheck_duration if crosscheck_duration is not None else duration
        try:
            cc = crosscheck_crazyflie(closed_loop_duration=cc_dur)
        except Exception as e:  # noqa: BLE001
            cc = {"vehicle": "crazyflie", "passed": False, "error": repr(e), "cases": {}}
        if show:
            sys.stderr.write(f"cross-check: {'pass' if cc.get('passed') else 'FAIL'}\n")

    summary = _summarise(runs)
    lqr = lqr_reproduction()
    claims = _claims(runs, summary, seeds)
    fig_paths, fig_note = ([], "figures not requested (figures=False)")
    if figures:
        fig_paths, fig_note = _figures(runs, summary, out)
    files = _write_csvs(runs, summary, claims, lqr, cc, out)
    report = out / "report.md"
    report.write_text(_report(runs, summary, claims, lqr, cc, seeds, duration, fig_paths, fig_note, record),
                      encoding="utf-8")
    result = {
        "out_dir": str(out), "duration": duration, "seeds": list(seeds), "report": str(report),
        "files": {**files, "report": str(report)}, "figures": [str(p) for p in fig_paths], "figures_note": fig_note,
        "recordings": [r["recording"] for r in runs.values() if r["recording"]],
        "wall_time": time.perf_counter() - wall0,
        "runs": {rid: {k: r.get(k) for k in ("law", "case", "seed", "label", "scenario", "status", "message",
                                             "duration", "wall_time", "recording", "overrides", "metrics")}
                 for rid, r in runs.items()},
        "summary": summary, "claims": claims, "lqr": lqr, "crosscheck": cc,
        "acceptance": {"rms": ACCEPT_RMS, "max": ACCEPT_MAX, "settling_spread": SETTLING_SPREAD},
    }
    return _clean(result)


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
        dev = {law: float(v / mu - 1) for law, v in ts.items()}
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


# ------------------------------------------------------------------ files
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


def _csv_value(v):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return ""
    return v


def _metric_keys(runs) -> list[str]:
    keys: list[str] = []
    for r in runs.values():
        for k in r["metrics"]:
            if k not in keys:
                keys.append(k)
    return keys


def _write_csvs(runs, summary, claims, lqr, cc, out: Path) -> dict:
    files = {}
    keys = _metric_keys(runs)
    with open(out / "runs.csv", "w", newline="", encoding="utf-8") as f:
        wr = csv.writer(f)
        wr.writerow(["run", "law", "case", "seed", "scenario", "overrides", "status"] + keys)
        for rid, r in runs.items():
            wr.writerow([rid, r["law"], r["case"], "" if r["seed"] is None else r["seed"], r["scenario"],
                         " ".join(r["overrides"]), r["status"]] + [_csv_value(r["metrics"].get(k)) for k in keys])
    files["runs"] = str(out / "runs.csv")
    with open(out / "summary.csv", "w", newline="", encoding="utf-8") as f:
        wr = csv.writer(f)
        wr.writerow(["law", "case", "metric", "mean", "std", "min", "max", "n"])
        for law, cases in summary.items():
            for case, stats in cases.items():
                for k, s in stats.items():
                    wr.writerow([law, case, k] + [_csv_value(s[w]) for w in ("mean", "std", "min", "max", "n")])
    files["summary"] = str(out / "summary.csv")
    with open(out / "claims.csv", "w", newline="", encoding="utf-8") as f:
        wr = csv.writer(f)
        wr.writerow(["claim", "statement", "definition", "holds"])
        for key in ("nominal_acceptable", "smc_best_under_noise", "equal_settling", "pd_clip_diagnostic"):
            cl = claims[key]
            wr.writerow([key, cl["statement"], cl.get("definition", ""), cl["holds"]])
    files["claims"] = str(out / "claims.csv")
    with open(out / "lqr_gain.csv", "w", newline="", encoding="utf-8") as f:
        wr = csv.writer(f)
        wr.writerow(["rotor", "state", "published", "riccati", "diff", "riccati_full_inertia"])
        for i in range(4):
            for j, st in enumerate(lqr["states"]):
                p, r_, rf = lqr["published"][i][j], lqr["riccati"][i][j], lqr["riccati_full_inertia"][i][j]
                wr.writerow([i + 1, st, p, r_, r_ - p, rf])
    files["lqr_gain"] = str(out / "lqr_gain.csv")
    with open(out / "crosscheck.csv", "w", newline="", encoding="utf-8") as f:
        wr = csv.writer(f)
        qs = ("pos", "vel", "angle", "rate", "thrust")
        wr.writerow(["case", "scenario", "duration", "samples"] + [f"max_{q}_diff" for q in qs]
                    + [f"target_{q}" for q in qs] + ["passed", "error"])
        if cc is not None:
            for name, c in cc.get("cases", {}).items():
                wr.writerow([name, c["scenario"], c["duration"], c["samples"]]
                            + [c[f"max_{q}_diff"] for q in qs] + [c["targets"][q] for q in qs] + [c["passed"], ""])
            if "error" in cc:
                wr.writerow(["", "", "", ""] + [""] * 10 + [False, cc["error"]])
    files["crosscheck"] = str(out / "crosscheck.csv")
    return files


# ------------------------------------------------------------------ figures
_LAW_COLOURS = {"pd": "tab:blue", "smc": "tab:green", "lqr": "tab:red", "lqr_riccati": "tab:purple",
                "pd_noclip": "tab:cyan"}


def _label(key) -> str:
    return LAWS[key][1] if key in LAWS else EXTRA_LAWS[key][2]


def _figures(runs, summary, out: Path) -> tuple[list[Path], str]:
    try:
        from matplotlib.figure import Figure
    except ImportError:
        return [], ("matplotlib is not installed, so this report has no figures "
                    "(`pip install matplotlib` and run again to get them)")
    paths: list[Path] = []

    def save(fig, name):
        p = out / name
        fig.savefig(p, dpi=100)
        paths.append(p)

    def kept(law, case):
        for rid in (f"{law}/{case}",) + tuple(k for k in runs if k.startswith(f"{law}/{case}/seed")):
            r = runs.get(rid)
            if r is not None and r.get("signals") is not None and r["times"] is not None and len(r["times"]) > 1:
                return r
        return None

    for law in LAWS:
        for case in ("square", "square_noise"):
            r = kept(law, case)
            if r is None:
                continue
            s, t = r["signals"], r["times"]
            tag = CASES[case][3] + (f", seed {r['seed']}" if r["seed"] is not None else "")
            title = f"{_label(law)} — {tag}"
            # trajectory (Fig. 5 / 8 / 13)
            fig = Figure(figsize=(13, 6), layout="constrained")
            gs = fig.add_gridspec(3, 2, width_ratios=[1, 1.3])
            a = fig.add_subplot(gs[:, 0])
            a.plot(s["ref_pos"][:, 0], s["ref_pos"][:, 1], "k--", lw=1.2, label="reference")
            a.plot(s["pos"][:, 0], s["pos"][:, 1], color=_LAW_COLOURS[law], lw=1.0, label="flown")
            a.plot(s["pos"][0, 0], s["pos"][0, 1], "ko", ms=4)
            a.set_aspect("equal", adjustable="datalim")
            a.set_xlabel("x [m]")
            a.set_ylabel("y [m]")
            a.set_title("horizontal plane")
            a.grid(alpha=0.3)
            a.legend(loc="best", fontsize=9)
            for i, ax_name in enumerate("xyz"):
                b = fig.add_subplot(gs[i, 1])
                b.plot(t, s["ref_pos"][:, i], "k--", lw=1.0, label=f"{ax_name}_d")
                b.plot(t, s["pos"][:, i], color=_LAW_COLOURS[law], lw=1.0, label=ax_name)
                b.set_ylabel(f"{ax_name} [m]")
                b.grid(alpha=0.3)
                b.legend(loc="upper right", fontsize=8, ncol=2)
                if i == 2:
                    b.set_xlabel("time [s]")
            fig.suptitle(f"trajectory tracking: {title}")
            save(fig, f"fig_{law}_{case}_trajectory.png")
            # errors (Fig. 6 / 9 / 14)
            fig = Figure(figsize=(11, 7), layout="constrained")
            ax = fig.subplots(2, 1, sharex=True)
            for i, ax_name in enumerate("xyz"):
                ax[0].plot(t, 100 * s["pos_error"][:, i], lw=0.9, label=f"e_{ax_name}")
            ax[0].set_ylabel("position error p − p_d [cm]")
            ax[0].legend(loc="upper right", fontsize=8, ncol=3)
            ax[1].plot(t, np.degrees(s["tilt"]), lw=0.9, label="tilt")
            ax[1].plot(t, np.degrees(s["yaw_error"]), lw=0.9, label="ψ − ψ_d")
            ax[1].set_ylabel("attitude [deg]")
            ax[1].legend(loc="upper right", fontsize=8, ncol=2)
            ax[1].set_xlabel("time [s]")
            for b in ax:
                b.grid(alpha=0.3)
            fig.suptitle(f"tracking errors: {title}")
            save(fig, f"fig_{law}_{case}_errors.png")
            # forces and torques (Fig. 7 / 12 / 17)
            fig = Figure(figsize=(11, 10), layout="constrained")
            ax = fig.subplots(3, 1, sharex=True)
            for i in range(4):
                ax[0].plot(t, s["thrust_cmd"][:, i], lw=0.8, label=f"f{i + 1}")
            ax[0].axhline(HOVER_THRUST, color="k", ls=":", lw=0.8, label="m g / 4")
            ax[0].set_ylabel("rotor thrust command [N]")
            ax[0].legend(loc="upper right", fontsize=8, ncol=5)
            ax[1].plot(t, s["wrench_cmd"][:, 0], lw=0.9, color="k", label="U1")
            ax[1].set_ylabel("U1 total thrust [N]")
            ax[1].legend(loc="upper right", fontsize=8)
            for i, nm in enumerate(("U2 (roll)", "U3 (pitch)", "U4 (yaw)")):
                ax[2].plot(t, 1e3 * s["wrench_cmd"][:, 1 + i], lw=0.8, label=nm)
            ax[2].set_ylabel("torques [mN m]")
            ax[2].legend(loc="upper right", fontsize=8, ncol=3)
            lim = 1e3 * TORQUE_MAX
            if np.abs(s["wrench_cmd"][:, 1:]).max() * 1e3 > 0.5 * lim:
                ax[2].axhline(lim, color="k", ls="--", lw=0.6)
                ax[2].axhline(-lim, color="k", ls="--", lw=0.6)
            ax[2].set_xlabel("time [s]")
            for b in ax:
                b.grid(alpha=0.3)
            fig.suptitle(f"rotor forces, total thrust and torques (U = M f of the held command)\n{title}")
            save(fig, f"fig_{law}_{case}_forces.png")
            # desired angles and responses (Fig. 10–11 / 15–16): cascades only
            if "euler_des" in s:
                fig = Figure(figsize=(11, 9), layout="constrained")
                ax = fig.subplots(3, 2, sharex=True)
                for i, nm in enumerate(("φ", "θ", "ψ")):
                    ax[i, 0].plot(t, np.degrees(s["euler_des"][:, i]), "k--", lw=0.9, label=f"{nm}_d")
                    ax[i, 0].plot(t, np.degrees(s["euler"][:, i]), lw=0.9, color=_LAW_COLOURS[law], label=nm)
                    ax[i, 0].set_ylabel(f"{nm} [deg]")
                    ax[i, 0].legend(loc="upper right", fontsize=8, ncol=2)
                    err = np.angle(np.exp(1j * (s["euler_des"][:, i] - s["euler"][:, i])))
                    ax[i, 1].plot(t, np.degrees(err), lw=0.8, color=_LAW_COLOURS[law])
                    ax[i, 1].set_ylabel(f"{nm}_d − {nm} [deg]")
                for b in ax.ravel():
                    b.grid(alpha=0.3)
                ax[2, 0].set_xlabel("time [s]")
                ax[2, 1].set_xlabel("time [s]")
                ax[0, 0].set_title("desired angles and responses")
                ax[0, 1].set_title("desired-angle tracking errors")
                fig.suptitle(f"attitude loop: {title}")
                save(fig, f"fig_{law}_{case}_angles.png")

    # overlays across the laws
    for case in ("square", "square_noise"):
        items = [(law, kept(law, case)) for law in (*LAWS, "lqr_riccati", "pd_noclip")]
        items = [(k, r) for k, r in items if r is not None]
        if not items:
            continue
        fig = Figure(figsize=(13, 6), layout="constrained")
        ax = fig.subplots(1, 2)
        ref = items[0][1]["signals"]["ref_pos"]
        ax[0].plot(ref[:, 0], ref[:, 1], "k--", lw=1.2, label="reference")
        for k, r in items:
            if k == "pd_noclip":
                continue
            ax[0].plot(r["signals"]["pos"][:, 0], r["signals"]["pos"][:, 1], lw=0.9, color=_LAW_COLOURS[k], label=_label(k))
        ax[0].set_aspect("equal", adjustable="datalim")
        ax[0].set_xlabel("x [m]")
        ax[0].set_ylabel("y [m]")
        ax[0].legend(fontsize=8, loc="best")
        ax[0].set_title("horizontal plane")
        for k, r in items:
            ax[1].semilogy(r["times"], np.maximum(np.linalg.norm(r["signals"]["pos_error"], axis=1), 1e-6), lw=0.8,
                           color=_LAW_COLOURS[k], label=_label(k))
        ax[1].set_xlabel("time [s]")
        ax[1].set_ylabel("‖p − p_d‖ [m]")
        ax[1].set_title("3-D position error")
        ax[1].legend(fontsize=8, loc="lower right")
        for b in ax:
            b.grid(alpha=0.3, which="both")
        seed = next((r["seed"] for _, r in items if r["seed"] is not None), None)
        fig.suptitle(f"all laws — {CASES[case][3]}" + (f", seed {seed}" if seed is not None else ""))
        save(fig, f"cmp_{case}.png")
    for case in ("hover", "step"):
        items = [(law, kept(law, case)) for law in LAWS]
        items = [(k, r) for k, r in items if r is not None]
        if not items:
            continue
        fig = Figure(figsize=(11, 9), layout="constrained")
        ax = fig.subplots(4, 1, sharex=True)
        for k, r in items:
            s, t = r["signals"], r["times"]
            for i in range(3):
                ax[i].plot(t, s["pos"][:, i], lw=1.0, color=_LAW_COLOURS[k], label=_label(k))
            ax[3].semilogy(t, np.maximum(np.linalg.norm(s["pos_error"], axis=1), 1e-7), lw=0.9, color=_LAW_COLOURS[k],
                           label=_label(k))
        s0, t0 = items[0][1]["signals"], items[0][1]["times"]
        for i, nm in enumerate("xyz"):
            ax[i].plot(t0, s0["ref_pos"][:, i], "k--", lw=0.9, label="reference")
            ax[i].set_ylabel(f"{nm} [m]")
        ax[0].legend(fontsize=8, loc="lower right")
        ax[3].set_ylabel("‖p − p_d‖ [m]")
        ax[3].set_xlabel("time [s]")
        for b in ax:
            b.grid(alpha=0.3, which="both")
        fig.suptitle(f"all laws — {CASES[case][3]}")
        save(fig, f"cmp_{case}.png")
    # yaw step: roll and pitch (decoupling)
    items = [(k, kept(k, "yaw_step")) for k in ("pd", "smc", "lqr", "lqr_riccati")]
    items = [(k, r) for k, r in items if r is not None]
    if items:
        fig = Figure(figsize=(11, 7), layout="constrained")
        ax = fig.subplots(2, 1, sharex=True)
        for k, r in items:
            s, t = r["signals"], r["times"]
            ax[0].plot(t, np.degrees(s["euler"][:, 2]), lw=1.0, color=_LAW_COLOURS[k], label=_label(k))
            rp = np.degrees(np.abs(s["euler"][:, :2]).max(axis=1))
            ax[1].semilogy(t, np.maximum(rp, 1e-14), lw=1.0, color=_LAW_COLOURS[k], label=_label(k))
        ax[0].set_ylabel("ψ [deg]")
        ax[1].set_ylabel("max(|φ|, |θ|) [deg] (floor 1e-14)")
        ax[1].set_xlabel("time [s]")
        ax[0].legend(fontsize=8, loc="lower right")
        for b in ax:
            b.grid(alpha=0.3, which="both")
        fig.suptitle("pure yaw step 0 → 0.5 rad: yaw response and the roll/pitch it leaks")
        save(fig, "cmp_yaw_step.png")
    # bar chart: nominal vs noise RMS error, mean ± std over the seeds
    laws = [k for k in (*LAWS, "lqr_riccati", "pd_noclip") if k in summary]
    if laws:
        fig = Figure(figsize=(11, 5), layout="constrained")
        a = fig.subplots(1, 1)
        x = np.arange(len(laws))
        for off, case, col in ((-0.2, "square", "tab:gray"), (0.2, "square_noise", "tab:orange")):
            m = [_stat(summary, k, case, "rms_pos_error") for k in laws]
            sd = [_stat(summary, k, case, "rms_pos_error", "std") for k in laws]
            sd = [0.0 if not np.isfinite(v) else v for v in sd]
            a.bar(x + off, [0.0 if not np.isfinite(v) else v for v in m], 0.38, yerr=sd, capsize=4, color=col,
                  label=CASES[case][3])
        a.axhline(ACCEPT_RMS, color="k", ls="--", lw=0.8, label=f"acceptance bound {ACCEPT_RMS:g} m")
        a.set_yscale("log")
        lows = [v for k in laws for c in ("square", "square_noise")
                if np.isfinite(v := _stat(summary, k, c, "rms_pos_error")) and v > 0]
        if lows:
            a.set_ylim(bottom=0.3 * min(lows))
        a.set_xticks(x, [_label(k) for k in laws], fontsize=8, rotation=10)
        a.set_ylabel("RMS ‖p − p_d‖ [m] (log)")
        a.legend(fontsize=8)
        a.grid(alpha=0.3, axis="y", which="both")
        fig.suptitle("RMS 3-D position error on the square: nominal vs moment noise (mean ± std over the seeds)")
        save(fig, "cmp_rms_bars.png")
    return paths, ""


# ------------------------------------------------------------------ report
def _f(v, nd=4) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "–"
    if isinstance(v, (bool, np.bool_)):
        return "yes" if v else "no"
    return f"{v:.{nd}g}"


def _ratio(a, b) -> float:
    try:
        a, b = float(a), float(b)
    except (TypeError, ValueError):
        return math.nan
    return a / b if b != 0 and math.isfinite(a) and math.isfinite(b) else math.nan


def _md_table(header, rows) -> str:
    lines = ["| " + " | ".join(str(h).replace("|", "\\|") for h in header) + " |",
             "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(str(c).replace("|", "\\|") for c in row) + " |" for row in rows]
    return "\n".join(lines)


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


def _report(runs, summary, claims, lqr, cc, seeds, duration, fig_paths, fig_note, record) -> str:
    import mujoco

    L: list[str] = []
    w = L.append
    dur_text = (f"every run shortened to {duration:g} s (duration override)" if duration is not None else
                "squares 30 s, hover and step 10 s, yaw step 5 s")
    w("# Paper 001: LQR, PD and SMC trajectory tracking of the Crazyflie 2.0, on MuJoCo\n")
    w("*Trajectory Tracking Control Performance Analysis of a Quadrotor in the Presence of External Disturbances* "
      "(`shared/papers/001_39eed4fe68dd88d8.txt`). Plant `models_xml/crazyflie.xml` (Table II; eq 4 mixer "
      "reproduced exactly), laws `controllers/quadrotor.py`, scenarios `mjatt/scenarios/crazyflie-*.toml`. "
      f"Generated by `mjatt.compare_crazyflie` with MuJoCo {mujoco.__version__}; {dur_text}; noise seeds "
      f"{', '.join(str(s) for s in seeds)}.\n")

    # ---- reconstructions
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

    # ---- metric definitions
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

    # ---- results tables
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

    # ---- claims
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

    # ---- LQR reproduction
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

    # ---- yaw step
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

    # ---- cross-check
    w("## Cross-check: MuJoCo vs the analytic model (eq 1–6, scipy DOP853)\n")
    if cc is None:
        w("Not run (crosscheck=False).\n")
    elif "error" in cc:
        w(f"The cross-check failed to run: {cc['error']}\n")
    else:
        from mjatt.vehicles.crazyflie.crosscheck import TARGETS

        w("`mjatt.vehicles.crazyflie.crosscheck`: same sample instants, initial state, a fresh controller per engine, the "
          "same disturbance table (`sample_all`), parameters read from the prepared MJCF. Targets (every case): "
          + ", ".join(f"{k} {v:g}" for k, v in TARGETS.items())
          + " (m, m/s, rad, rad/s, N) — both engines integrate the same equations, so only integration error is "
            "left (MuJoCo RK4 at 1 ms vs DOP853 at rtol 1e-12); the targets sit ≥ 40× above the worst measured "
            "deviation and ≥ 4 orders below the smallest modelling error tried (module docstring).\n")
        rows = []
        for name, c in cc["cases"].items():
            rows.append([name, c["scenario"], _f(c["duration"]), f"{c['max_pos_diff']:.2e}", f"{c['max_vel_diff']:.2e}",
                         f"{c['max_angle_diff']:.2e}", f"{c['max_rate_diff']:.2e}", f"{c['max_thrust_diff']:.2e}",
                         "pass" if c["passed"] else "FAIL (" + ", ".join(c["failures"]) + ")"])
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

    # ---- figures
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

    # ---- runs
    w("## Runs\n")
    rows = []
    for rid, r in runs.items():
        rec = Path(r["recording"]).relative_to(Path(r["recording"]).parent.parent).as_posix() if r["recording"] else "–"
        rows.append([rid, r["scenario_name"], " ".join(r["overrides"]) or "–",
                     r["status"] + (f": {r['message']}" if r["message"] else ""), f"{r['wall_time']:.2f}", rec])
    w(_md_table(["run", "scenario", "overrides", "status", "wall [s]", "recording"], rows) + "\n")
    if not record:
        w("Recordings were not written (record=False).\n")
    return "\n".join(L)


# ------------------------------------------------------------------ terminal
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
    lines.append(f"report: {result['report']}")
    lines.append(f"figures: {len(result['figures'])} PNG in {result['out_dir']}" if result["figures"]
                 else f"figures: none ({result['figures_note']})")
    if result["recordings"]:
        lines.append(f"recordings: {len(result['recordings'])} .rrd in {Path(result['out_dir']) / 'recordings'}")
    return "\n".join(lines)
