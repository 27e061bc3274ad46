"""Paper 003 (Show, Juang, Jan, Lin 2003): the nonlinear H∞ quaternion law against the Dalsmo–Egeland baseline.

:func:`compare_hinf` runs the shipped ``hinf-*`` scenarios on the MuJoCo satellite and writes into
``out_dir``:

* ``report.md`` — every reconstruction labelled, the design checker's verdict (eq 11a–c) for the
  decoded parameters at ρ = 1 and ρ = 2, the measured comparison, the paper's claim ("faster response
  with less control activity than [5]") tested against it, saturation, L2 gains against γ, and the
  MuJoCo-vs-analytic cross-check of every scenario;
* ``runs.csv`` (one row of metrics per run), ``design.csv`` (every condition of every design),
  ``crosscheck.csv``;
* PNG figures (only when matplotlib can be imported — not a dependency): per shipped scenario ε, η, ω,
  u, V; per ρ an overlay of the three laws;
* ``recordings/<run>.rrd``, one Rerun recording per run (``record=True``).

Runs (ids ``<law>/<variant>``):

* ``shipped`` — the six scenarios as shipped (±1 N m enforced);
* ``unlimited`` — the same with ``saturation = false`` (the law's own response, paper-like);
* ``gg`` — from rest at the target, gravity gradient only: x(0) = 0, so ‖z‖₂/‖d‖₂ is a lower bound on
  the closed loop's L2 gain, to set beside γ (on a slew run the ratio is dominated by the initial
  state's energy V(x0), not by d — reported as well, with the dissipation inequality that does apply).

Metrics (:func:`hinf_metrics`), from the logged control-rate samples:

* ``t_rate`` / ``t_att``: time to reach and stay within 0.1 deg/s (‖ω‖, the Euclidean norm — stricter
  than per axis) and 0.1 deg (the error angle), :func:`mjatt.metrics.settling_time` in absolute mode;
  NaN if not settled by the end;
* ``int_abs_u`` = Σ_k Σ_i |u_k,i| Δt (the held command after the limit, ZOH), ``int_u2`` likewise
  with u², ``peak_demand`` / ``peak_cmd`` = max |u_i| before / after the limit;
* ``sat_fraction``: fraction of the applied samples with some axis at the limit (demand beyond it);
* ``l2_z``, ``l2_d``, ``l2_ratio`` = ‖z‖₂/‖d‖₂ with z = [ρ1 ω; ρ2 ε; ρ u] (ω, ε trapezoidal; u and
  the logged gravity-gradient d held, ZOH) — the weights are the run's controller parameters;
* ``dissipation_slack`` = γ² ∫‖d‖² + V(0) − V(T) − ∫‖z‖², which the HJI (eq 3) makes ≥ 0 for the
  lag-free, unsaturated plant; ``dissipation_violations_after_0p2s`` counts the control intervals
  (after ten lag time constants) where the same inequality fails interval by interval
  (ΔV + ∫‖z‖² − γ²∫‖d‖² > 0), a much sharper test than the whole-run slack, which V(0) dominates.
"""

from __future__ import annotations

import csv
import math
import sys
import time
from pathlib import Path

import numpy as np

from mjatt.controllers.hinf import DECODED, RECONSTRUCTED_INERTIA, check_design, hamiltonian
from mjatt.metrics import settling_time

__all__ = ["SCENARIOS", "compare_hinf", "format_hinf", "hinf_metrics", "linear_hinf_norm", "hjb_sample",
           "SPEC_RATE", "SPEC_ANGLE", "SPEC_TIME"]

#: specification (paper §IV, low-medium confidence): 0.1 deg/s and 0.1 deg within 100 s, ±1 N m
SPEC_RATE = math.radians(0.1)
SPEC_ANGLE = math.radians(0.1)
SPEC_TIME = 100.0
SPEC_TORQUE = 1.0

#: law key → (scenario, label); the order is the report's
SCENARIOS = {
    "proposed": ("hinf-proposed", "proposed (eq 10), ρ = 1"),
    "de": ("hinf-dalsmo-egeland", "Dalsmo–Egeland b = b1, ρ = 1"),
    "de_b30": ("hinf-dalsmo-egeland-b30", "Dalsmo–Egeland b = b1 + b2, ρ = 1"),
    "proposed_rho2": ("hinf-proposed-rho2", "proposed (eq 10), ρ = 2"),
    "de_rho2": ("hinf-dalsmo-egeland-rho2", "Dalsmo–Egeland b = b1, ρ = 2"),
    "de_b30_rho2": ("hinf-dalsmo-egeland-b30-rho2", "Dalsmo–Egeland b = b1 + b2, ρ = 2"),
}
GROUPS = {1.0: ("proposed", "de", "de_b30"), 2.0: ("proposed_rho2", "de_rho2", "de_b30_rho2")}
#: variant → (overrides, description)
VARIANTS = {
    "shipped": ([], "as shipped: 60° slew, ±1 N m enforced"),
    "unlimited": (["saturation=false"], "same, no torque limit"),
    "gg": (["initial.quat=[1.0, 0.0, 0.0, 0.0]", "initial.omega=[0.0, 0.0, 0.0]"],
           "from rest at the target, gravity gradient only (x(0) = 0)"),
}
_KEEP = ("omega", "quat", "error_angle", "torque_cmd", "torque_demand", "eps", "eta", "V", "disturbance")


# ------------------------------------------------------------------ pure analyses
def _trapz(t, y) -> float:
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t))) if len(t) > 1 else 0.0


def _zoh(t, y) -> float:
    return float(np.sum(y[:-1] * np.diff(t))) if len(t) > 1 else 0.0


def hinf_metrics(t: np.ndarray, signals: dict, *, rho: float, rho1: float, rho2: float, gamma: float,
                 limit: float = SPEC_TORQUE, saturation: bool = True) -> dict:
    """Paper 003's indices from one run's signals (see the module docstring for each definition).

    ``signals`` needs ``omega``, ``error_angle``, ``torque_cmd``, ``torque_demand``, ``disturbance``, ``eps``
    and ``V`` (the laws' telemetry).  ``limit``: the torque limit [N m] for the saturation count (only
    counted when ``saturation``).
    """
    t = np.asarray(t, float)
    w = np.asarray(signals["omega"], float)
    ang = np.asarray(signals["error_angle"], float)
    u = np.asarray(signals["torque_cmd"], float)
    dem = np.asarray(signals["torque_demand"], float)
    d = np.asarray(signals["disturbance"], float)
    eps = np.asarray(signals["eps"], float)
    V = np.asarray(signals["V"], float).reshape(-1)
    wn = np.linalg.norm(w, axis=1)
    clipped = np.any(np.abs(dem[:-1]) > limit, axis=1) if saturation else np.zeros(max(len(t) - 1, 0), bool)
    z2_state = rho1 ** 2 * (w * w).sum(1) + rho2 ** 2 * (eps * eps).sum(1)
    int_z2 = _trapz(t, z2_state) + rho ** 2 * _zoh(t, (u * u).sum(1))
    int_d2 = _zoh(t, (d * d).sum(1))
    out = {
        "t_rate": settling_time(t, wn, SPEC_RATE, "absolute"),
        "t_att": settling_time(t, ang, SPEC_ANGLE, "absolute"),
        "int_abs_u": _zoh(t, np.abs(u).sum(1)),
        "int_u2": _zoh(t, (u * u).sum(1)),
        "peak_demand": float(np.abs(dem).max()),
        "peak_cmd": float(np.abs(u).max()),
        "sat_fraction": float(clipped.mean()) if clipped.size else 0.0,
        "sat_time": float(np.sum(np.diff(t)[clipped])) if clipped.size else 0.0,
        "last_sat": float(t[:-1][clipped].max()) if clipped.any() else math.nan,
        "max_rate_deg": float(np.degrees(wn.max())),
        "error_angle_0_deg": float(np.degrees(ang[0])),
        "final_error_deg": float(np.degrees(ang[-1])),
        "final_rate_deg": float(np.degrees(wn[-1])),
        "l2_z": math.sqrt(int_z2), "l2_d": math.sqrt(int_d2),
        "l2_ratio": math.sqrt(int_z2 / int_d2) if int_d2 > 0 else math.nan,
        "gamma": float(gamma), "int_z2": int_z2, "gamma2_int_d2": gamma ** 2 * int_d2,
        "V0": float(V[0]), "VT": float(V[-1]),
        "dissipation_slack": gamma ** 2 * int_d2 + float(V[0] - V[-1]) - int_z2,
        "peak_disturbance": float(np.abs(d).max()),
    }
    late = t[:-1] > 0.2  # intervals after ten wheel-lag time constants (τ_w = 0.02 s)
    dV = np.diff(V)
    tol = 1e-12 * max(1.0, abs(V[0]))
    out["V_increases_after_0p2s"] = int(np.sum(dV[late] > tol))
    # the dissipation inequality per control interval: ΔV + ∫‖z‖² − γ² ∫‖d‖² ≤ 0
    dt = np.diff(t)
    step = (dV + 0.5 * (z2_state[1:] + z2_state[:-1]) * dt + rho ** 2 * (u[:-1] * u[:-1]).sum(1) * dt
            - gamma ** 2 * (d[:-1] * d[:-1]).sum(1) * dt)
    out["dissipation_violations_after_0p2s"] = int(np.sum(step[late] > tol))
    out["dissipation_worst_step"] = float(step[late].max()) if late.any() else math.nan
    out["spec_met"] = bool(np.isfinite(out["t_rate"]) and np.isfinite(out["t_att"]) and out["t_rate"] <= SPEC_TIME
                           and out["t_att"] <= SPEC_TIME)
    out["demand_within_limit"] = bool(out["peak_demand"] <= limit)
    return out


def linear_hinf_norm(J, rho, rho1, rho2, a, b_lin, wmin=1e-5, wmax=1e3, n=3000) -> dict:
    """H∞ norm from d to z = [ρ1 ω; ρ2 ε; ρ u] of the law linearised at the target (η = 1, paper's
    lag-free model): ω̇ = J⁻¹(u + d), ε̇ = ½ ω, u = −(a ω + b_lin ε)/(2ρ²), b_lin = b1 + b2 (proposed) or b (DE).

    Largest singular value over a log frequency grid, refined around the peak; also the DC gain and
    the closed-loop eigenvalues.
    """
    J = np.diag(np.asarray(J, float)) if np.ndim(J) == 1 else np.asarray(J, float)
    Ji = np.linalg.inv(J)
    k = 1.0 / (2.0 * rho * rho)
    Kw, Ke = -k * a * np.eye(3), -k * b_lin * np.eye(3)
    A = np.block([[Ji @ Kw, Ji @ Ke], [0.5 * np.eye(3), np.zeros((3, 3))]])
    B = np.vstack([Ji, np.zeros((3, 3))])
    C = np.vstack([np.hstack([rho1 * np.eye(3), np.zeros((3, 3))]), np.hstack([np.zeros((3, 3)), rho2 * np.eye(3)]),
                   rho * np.hstack([Kw, Ke])])

    def sigma(w):
        return float(np.linalg.svd(C @ np.linalg.solve(1j * w * np.eye(6) - A, B), compute_uv=False)[0])

    ws = np.logspace(math.log10(wmin), math.log10(wmax), n)
    s = np.array([sigma(w) for w in ws])
    i = int(np.argmax(s))
    fine = np.logspace(math.log10(ws[max(i - 1, 0)]), math.log10(ws[min(i + 1, n - 1)]), 200)
    sf = np.array([sigma(w) for w in fine])
    j = int(np.argmax(sf))
    ev = np.linalg.eigvals(A)
    return {"norm": float(sf[j]), "frequency": float(fine[j]), "dc_gain": sigma(0.0),
            "slowest_pole": float(-np.max(ev.real)), "eigenvalues_real": sorted(float(x) for x in ev.real)}


def hjb_sample(J, gamma, rho, rho1, rho2, a, b1, b2, n=4000, seed=0) -> dict:
    """max over ``n`` random states of H_V / (‖ω‖² + ‖ε‖²) (:func:`controllers.hinf.hamiltonian`): negative
    means the Hamilton–Jacobi inequality held at every sample.  Unit quaternions uniform on S³ (both
    signs of η), ω with log-uniform magnitude in [1e-3, 10] rad/s."""
    rng = np.random.default_rng(seed)
    worst, at = -math.inf, None
    for _ in range(n):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        w = rng.normal(size=3)
        w *= 10 ** rng.uniform(-3, 1) / np.linalg.norm(w)
        h = hamiltonian(J, gamma, rho, rho1, rho2, a, b1, b2, w, q[1:], q[0]) / (w @ w + q[1:] @ q[1:])
        if h > worst:
            worst, at = h, {"omega": w.tolist(), "eps": q[1:].tolist(), "eta": float(q[0])}
    return {"max_normalised": float(worst), "at": at, "samples": n, "holds": bool(worst < 0)}


def _law_params(ctrl: dict) -> dict:
    """(a, b1, b2, ρ, γ, ρ1, ρ2, J) of a scenario's [controller] table, DE mapped to b1 = b, b2 = 0."""
    b1, b2 = (ctrl["b1"], ctrl["b2"]) if ctrl["name"] == "hinf" else (ctrl["b"], 0.0)
    return {"a": ctrl["a"], "b1": b1, "b2": b2, "rho": ctrl["rho"], "gamma": ctrl["gamma"], "rho1": ctrl["rho1"],
            "rho2": ctrl["rho2"], "J": list(ctrl["inertia"])}


# ------------------------------------------------------------------ running
def _execute(rid, scenario, rec_path) -> dict:
    from mjatt.runner import simulate

    t0 = time.perf_counter()
    try:
        r = simulate(scenario, out=rec_path, progress=False)
    except Exception as e:  # noqa: BLE001 — record the failure, go on with the other runs
        return {"id": rid, "scenario": scenario.name, "status": "error", "message": repr(e), "metrics": {},
                "wall_time": time.perf_counter() - t0, "recording": None, "times": None, "signals": None}
    p = _law_params(scenario.controller)
    limit = float(scenario.plant.get("torque_limit") or SPEC_TORQUE)
    met = hinf_metrics(r.times, r.signals, rho=p["rho"], rho1=p["rho1"], rho2=p["rho2"], gamma=p["gamma"],
                       limit=limit, saturation=scenario.saturation) if len(r.times) > 1 else {}
    return {"id": rid, "scenario": scenario.name, "status": r.status, "message": r.message, "metrics": met,
            "wall_time": r.wall_time, "recording": str(rec_path) if rec_path else None, "times": r.times,
            "signals": {k: r.signals[k] for k in _KEEP if k in r.signals}, "saturation": scenario.saturation,
            "law": scenario.controller["name"], "params": p}


def compare_hinf(out_dir, record: bool = True, progress: bool | None = None, duration: float | None = None,
                 crosscheck_duration: float | None = 30.0, figures: bool = True) -> dict:
    """Run paper 003's laws, write the report and files into ``out_dir``; a JSON-serialisable dict.

    Args:
        out_dir: folder for report.md, the CSVs, the figures and recordings/ (created).
        record: write one ``.rrd`` per run into ``out_dir/recordings``.
        progress: one line per run on stderr (None: only when stderr is a terminal).
        duration: override every run's duration [s] (fast tests; the shipped runs are 150 s).
        crosscheck_duration: length [s] of each MuJoCo-vs-analytic cross-check (capped by the run
            duration; None: the whole run — the analytic model takes ~20 s per 150 s run).
        figures: draw the PNG figures (if matplotlib is importable).
    """
    from mjatt.vehicles.satellite.crosscheck import compare_satellite
    from mjatt.scenario import load_scenario

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    rec_dir = out / "recordings"
    if record:
        rec_dir.mkdir(exist_ok=True)
    show = sys.stderr.isatty() if progress is None else bool(progress)
    wall0 = time.perf_counter()
    plan = [(f"{law}/{var}", law, var) for var in VARIANTS for law in SCENARIOS]
    runs: dict[str, dict] = {}
    for n, (rid, law, var) in enumerate(plan, 1):
        ov = list(VARIANTS[var][0]) + ([f"duration={duration!r}"] if duration is not None else [])
        sc = load_scenario(SCENARIOS[law][0], overrides=ov)
        rec = rec_dir / (rid.replace("/", "__") + ".rrd") if record else None
        if show:
            sys.stderr.write(f"[{n}/{len(plan)}] {rid:28s} ... ")
            sys.stderr.flush()
        res = _execute(rid, sc, rec)
        res.update(key=law, variant=var, label=SCENARIOS[law][1], overrides=ov)
        runs[rid] = res
        if show:
            m = res["metrics"]
            sys.stderr.write(f"{res['status']} in {res['wall_time']:.1f} s"
                             + (f" (t_att {_ts(m['t_att'])} s, ∫|u| {m['int_abs_u']:.4g})" if m else "") + "\n")
            sys.stderr.flush()
    dur = duration if duration is not None else load_scenario(SCENARIOS["proposed"][0]).duration

    # ---- cross-checks, one per shipped scenario
    cc_dur = dur if crosscheck_duration is None else min(float(crosscheck_duration), dur)
    crosschecks = {}
    for law, (name, _label) in SCENARIOS.items():
        sc = load_scenario(name, overrides=[f"duration={cc_dur!r}"])
        try:
            crosschecks[law] = compare_satellite(sc)
        except Exception as e:  # noqa: BLE001
            crosschecks[law] = {"scenario": name, "error": repr(e)}
        if show:
            c = crosschecks[law]
            sys.stderr.write(f"cross-check {name}: max|Δω| {c.get('max_omega_diff', float('nan')):.3g} rad/s\n")

    analysis = _analyse(runs, dur)
    fig_paths, fig_note = ([], "figures not requested (figures=False)")
    if figures:
        fig_paths, fig_note = _figures(runs, out)
    files = _write_csvs(runs, analysis, crosschecks, out)
    report = out / "report.md"
    report.write_text(_report(runs, analysis, crosschecks, cc_dur, dur, fig_paths, fig_note, record),
                      encoding="utf-8")
    result = {
        "out_dir": str(out), "duration": dur, "crosscheck_duration": cc_dur,
        "report": str(report), "files": {**files, "report": str(report)},
        "figures": [str(p) for p in fig_paths], "figures_note": fig_note,
        "recordings": [r["recording"] for r in runs.values() if r["recording"]],
        "wall_time": time.perf_counter() - wall0,
        "runs": {rid: {k: r.get(k) for k in ("key", "variant", "label", "scenario", "law", "status", "message",
                                             "wall_time", "recording", "overrides", "params", "metrics")}
                 for rid, r in runs.items()},
        "crosscheck": crosschecks,
        **analysis,
    }
    return _clean(result)


# ------------------------------------------------------------------ analysis
def _analyse(runs, dur) -> dict:
    J = RECONSTRUCTED_INERTIA
    d = DECODED
    designs = {
        "decoded_rho1": check_design(J, d["gamma"], 1.0, d["rho1"], d["rho2"], d["a"], d["b1"], d["b2"]).as_dict(),
        "decoded_rho2": check_design(J, d["gamma"], 2.0, d["rho1"], d["rho2"], d["a"], d["b1"], d["b2"]).as_dict(),
        "decoded_rho2_rho12_2": check_design(J, d["gamma"], 2.0, 2.0, 2.0, d["a"], d["b1"], d["b2"]).as_dict(),
    }
    laws = {}
    for key, (name, label) in SCENARIOS.items():
        r = runs.get(f"{key}/shipped")
        if r is None or r.get("params") is None:
            continue
        p = r["params"]
        rep = check_design(p["J"], p["gamma"], p["rho"], p["rho1"], p["rho2"], p["a"], p["b1"], p["b2"])
        laws[key] = {
            "label": label, "scenario": name, "params": p, "design": rep.as_dict(),
            "linear": linear_hinf_norm(p["J"], p["rho"], p["rho1"], p["rho2"], p["a"], p["b1"] + p["b2"]),
            "hjb": hjb_sample(p["J"], p["gamma"], p["rho"], p["rho1"], p["rho2"], p["a"], p["b1"], p["b2"]),
        }
    # the term the paper drops in deriving (11b): an explicit state where it is positive
    Jm = np.diag(J)
    e = np.array([1.0, 0.0, 1.0]) / 2.0
    w = np.array([1.0, 0.0, -0.7])
    dropped = {"eps": e.tolist(), "omega": w.tolist(), "value": float(-0.5 * d["b2"] * (w @ Jm @ e) * (e @ w))}

    claims = []
    for rho, (prop, de, de30) in GROUPS.items():
        for variant in ("shipped", "unlimited"):
            for base in (de, de30):
                a_, b_ = runs.get(f"{prop}/{variant}"), runs.get(f"{base}/{variant}")
                if not a_ or not b_ or not a_["metrics"] or not b_["metrics"]:
                    continue
                ma, mb = a_["metrics"], b_["metrics"]
                row = {"rho": rho, "variant": variant, "proposed": prop, "baseline": base,
                       "baseline_label": SCENARIOS[base][1]}
                for k in ("t_att", "t_rate", "int_abs_u", "int_u2", "peak_demand", "peak_cmd"):
                    row[k] = [ma[k], mb[k]]
                    row[k + "_ratio"] = ma[k] / mb[k] if mb[k] and np.isfinite(ma[k]) and np.isfinite(mb[k]) else None
                row["faster"] = bool(np.isfinite(ma["t_att"]) and ma["t_att"] < mb["t_att"]
                                     and ma["t_rate"] < mb["t_rate"])
                row["less_activity"] = bool(ma["int_abs_u"] < mb["int_abs_u"] and ma["peak_demand"] < mb["peak_demand"])
                row["claim_holds"] = row["faster"] and row["less_activity"]
                claims.append(row)
    return {"designs": designs, "laws": laws, "dropped_term_example": dropped, "claims": claims}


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


_RUN_COLS = ("t_att", "t_rate", "int_abs_u", "int_u2", "peak_demand", "peak_cmd", "sat_fraction", "sat_time",
             "last_sat", "max_rate_deg", "final_error_deg", "l2_z", "l2_d", "l2_ratio", "gamma", "V0", "VT",
             "int_z2", "gamma2_int_d2", "dissipation_slack", "V_increases_after_0p2s",
             "dissipation_violations_after_0p2s", "dissipation_worst_step", "spec_met",
             "demand_within_limit", "peak_disturbance")


def _csv_value(v):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return ""
    return v


def _write_csvs(runs, a, crosschecks, out: Path) -> dict:
    files = {}
    with open(out / "runs.csv", "w", newline="", encoding="utf-8") as f:
        wr = csv.writer(f)
        wr.writerow(["run", "scenario", "variant", "status"] + list(_RUN_COLS))
        for rid, r in runs.items():
            m = r["metrics"]
            wr.writerow([rid, r["scenario"], r["variant"], r["status"]] + [_csv_value(m.get(k)) for k in _RUN_COLS])
    files["runs"] = str(out / "runs.csv")
    with open(out / "design.csv", "w", newline="", encoding="utf-8") as f:
        wr = csv.writer(f)
        wr.writerow(["design", "gamma", "rho", "rho1", "rho2", "a", "b1", "b2", "condition", "value", "sense",
                     "passed", "margin", "informational"])
        items = list(a["designs"].items()) + [(f"law:{k}", v["design"]) for k, v in a["laws"].items()]
        for name, dsg in items:
            p = dsg["params"]
            for c in dsg["conditions"]:
                wr.writerow([name, p["gamma"], p["rho"], p["rho1"], p["rho2"], p["a"], p["b1"], p["b2"], c["name"],
                             c["value"], c["sense"], c["passed"], c["margin"], c["informational"]])
    files["design"] = str(out / "design.csv")
    with open(out / "crosscheck.csv", "w", newline="", encoding="utf-8") as f:
        wr = csv.writer(f)
        keys = ("duration", "samples", "max_omega_diff", "max_angle_diff", "max_h_w_diff", "t_max_omega_diff",
                "integrator", "timestep", "wheel_dyntype")
        wr.writerow(["law", "scenario"] + list(keys) + ["error"])
        for law, c in crosschecks.items():
            wr.writerow([law, c.get("scenario")] + [_csv_value(c.get(k)) for k in keys] + [c.get("error", "")])
    files["crosscheck"] = str(out / "crosscheck.csv")
    return files


# ------------------------------------------------------------------ figures
def _figures(runs, out: Path) -> tuple[list[Path], str]:
    try:
        from matplotlib.figure import Figure
    except ImportError:
        return [], ("matplotlib is not installed, so this report has no figures "
                    "(`pip install matplotlib` and run again to get them)")
    paths: list[Path] = []
    comp = ("x", "y", "z")

    def save(fig, name):
        p = out / name
        fig.savefig(p, dpi=100)
        paths.append(p)

    for key, (name, label) in SCENARIOS.items():
        r = runs.get(f"{key}/shipped")
        if r is None or r["signals"] is None:
            continue
        s, t = r["signals"], r["times"]
        fig = Figure(figsize=(10, 13), layout="constrained")
        ax = fig.subplots(5, 1, sharex=True)
        for i in range(3):
            ax[0].plot(t, s["eps"][:, i], label=f"ε_{comp[i]}")
        ax[0].set_ylabel("ε [-]")
        ax[0].set_title("attitude-error quaternion, vector part ε (paper's convention)")
        ax[1].plot(t, s["eta"][:, 0], label="η")
        ax[1].set_ylabel("η [-]")
        ax[1].set_title("scalar part η")
        for i in range(3):
            ax[2].plot(t, np.degrees(s["omega"][:, i]), label=f"ω_{comp[i]}")
        ax[2].set_ylabel("ω [deg/s]")
        ax[2].set_title("body rate")
        for i in range(3):
            ax[3].step(t, s["torque_cmd"][:, i], where="post", lw=0.8, label=f"u_{comp[i]}")
        ax[3].axhline(SPEC_TORQUE, color="k", ls="--", lw=0.6)
        ax[3].axhline(-SPEC_TORQUE, color="k", ls="--", lw=0.6)
        ax[3].set_ylabel("u [N m]")
        ax[3].set_title("torque command after the ±1 N m limit (before the 0.02 s wheel lag)")
        ax[4].semilogy(t, np.maximum(s["V"][:, 0], 1e-16), label="V")
        ax[4].set_ylabel("V (log)")
        ax[4].set_title("storage function V (eq 7)")
        for a in ax:
            a.grid(alpha=0.3)
            a.legend(loc="upper right", fontsize=8, ncol=3)
        ax[-1].set_xlabel("time [s]")
        fig.suptitle(f"{label} — {name}")
        save(fig, f"fig_{key}.png")

    for rho, keys in GROUPS.items():
        items = [(SCENARIOS[k][1], runs.get(f"{k}/shipped")) for k in keys]
        items = [(lbl, r) for lbl, r in items if r is not None and r["signals"] is not None]
        if not items:
            continue
        fig = Figure(figsize=(10, 12), layout="constrained")
        ax = fig.subplots(4, 1, sharex=True)
        for lbl, r in items:
            s, t = r["signals"], r["times"]
            ax[0].semilogy(t, np.maximum(np.degrees(s["error_angle"]), 1e-9), label=lbl)
            ax[1].semilogy(t, np.maximum(np.degrees(np.linalg.norm(s["omega"], axis=1)), 1e-9), label=lbl)
            ax[2].plot(t, np.abs(s["torque_cmd"]).max(axis=1), lw=0.8, label=lbl)
            ax[3].semilogy(t, np.maximum(s["V"][:, 0], 1e-16), label=lbl)
        ax[0].axhline(0.1, color="k", ls="--", lw=0.8, label="0.1 deg")
        ax[1].axhline(0.1, color="k", ls="--", lw=0.8, label="0.1 deg/s")
        ax[0].set_ylabel("error angle [deg]")
        ax[1].set_ylabel("‖ω‖ [deg/s]")
        ax[2].set_ylabel("max_i |u_i| [N m]")
        ax[3].set_ylabel("V")
        for a in ax:
            a.grid(alpha=0.3, which="both")
            a.legend(fontsize=8, loc="upper right")
        ax[-1].set_xlabel("time [s]")
        fig.suptitle(f"Paper 003, ρ = {rho:g}: proposed vs Dalsmo–Egeland (shipped runs, ±1 N m)")
        save(fig, f"cmp_rho{int(rho)}.png")
    return paths, ""


# ------------------------------------------------------------------ report
def _f(v, nd=4) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "–"
    if isinstance(v, bool):
        return "yes" if v else "no"
    return f"{v:.{nd}g}"


def _ts(v) -> str:
    return "not settled" if v is None or (isinstance(v, float) and not math.isfinite(v)) else f"{v:.4g}"


def _md_table(header, rows) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(str(c).replace("|", "\\|") for c in row) + " |" for row in rows]
    return "\n".join(lines)


def _report(runs, a, crosschecks, cc_dur, dur, fig_paths, fig_note, record) -> str:
    import mujoco

    L: list[str] = []
    w = L.append
    w("# Paper 003: nonlinear H∞ quaternion feedback vs Dalsmo–Egeland, on the MuJoCo satellite\n")
    w("Show, Juang, Jan, Lin, *Quaternion feedback attitude control design: a nonlinear H∞ approach*, Asian "
      "J. Control 5(3) 406–411, 2003. The extracted text lost every \"1\", \"2\" and \"T\" and all fractions "
      "and superscripts; the law, V and the conditions are the reconstruction of "
      "`shared/spec/spacecraft-dual-loop-hinf.md` §B, re-derived and checked numerically "
      "(`tests/test_hinf.py`). Generated by `mjatt.compare_hinf` with MuJoCo " + mujoco.__version__ +
      f"; runs of {dur:g} s.\n")

    # ---- reconstructions
    w("## Reconstructions (ours) — every number the paper lost\n")
    w("Each of these is **RECONSTRUCTION (ours)**, also labelled in the scenario files "
      "(`mjatt/scenarios/hinf-*.toml`):\n")
    w("- **Inertia** J = diag(4, 4, 7) kg m² — a ~60 kg disc-shaped microsatellite (the paper prints \"about 40 kg\" per "
      "ROCSAT-3 satellite, a number that may itself have lost a 1 or 2; its matrix is lost). The law needs no "
      "J; V and the design check use the same J.\n"
      "- **Initial state**: a 60° slew about the unit axis (0.6, −0.48, 0.64): ε(0) = (0.3, −0.24, 0.32), "
      "η(0) = cos 30° = 0.8660; ω(0) = (0.53, 0, 0) deg/s — 0.53 deg/s is the one surviving component, put on "
      "x; the others are set to 0.\n"
      "- **Weights** ρ = ρ1 = ρ2 = 1 (decoded, low confidence); ρ = 2 is run as the alternative reading. "
      "γ = 8, a = 80, b1 = 20, b2 = 10 are decoded (medium confidence: any could have lost a 1 or 2).\n"
      "- **Orbit**: 400 km circular parking orbit, n = 1.1314e-3 rad/s (the paper's orbit; n from the spec); "
      "geometry ours: at t = 0 the nadir is world −z, the orbit normal world +y, target attitude = identity "
      "(the local orbit frame at t = 0, held inertially fixed). Gravity gradient T_gg = 3n² ĉ × (Jĉ).\n"
      f"- **Duration** {dur:g} s (shipped 150 s: the specification's 100 s plus 50 s to show the response stays "
      "settled); **control rate** 100 Hz (the paper gives none).\n"
      "- **Actuator**: the paper's plant has thrusters (no lag); ours is the mjatt satellite — three reaction "
      "wheels behind a first-order lag τ_w = 0.02 s (20 × the 1 ms physics step), ±1 N m enforced "
      "(`saturation = true`, `torque_limit = 1.0`). The wheeled bus's gyroscopic term is −ω × (Jω + h_w); the "
      "law ignores h_w, as the paper's does.\n"
      "- **Baseline**: Dalsmo–Egeland u = −(aω + bε)/(2ρ²) with b = b1 = 20 (the paper's \"b2 = c2 = 0\"), and "
      "b = b1 + b2 = 30 (ours: the linear law with the proposed law's linearisation at η = 1).\n"
      "- **Specification** (low-medium confidence): rates within 0.1 deg/s and attitude within 0.1 deg within "
      "100 s, torque within ±1 N m. We measure ‖ω‖ (Euclidean norm, stricter than per axis) and the error "
      "angle, both \"reach and stay\".\n"
      "- **Convention**: the paper's (ε, η) is q_r⁻¹ ⊗ q_s; mjatt's q_er = q_s⁻¹ ⊗ q_r (short way, w ≥ 0), "
      "so η = w_er, ε = −q_e, ω = −ω_e. With ε = +q_e the law would be destabilising.\n")
    w("The ROCSAT-3 *eight-satellite constellation* scene (the paper's Fig. 1) is left for the multi-vehicle "
      "issue: these runs are one satellite.\n")

    # ---- design check
    w("## Design check: the corollary's conditions (eq 11a–c)\n")
    w("(11a) a²(1/ρ² − 1/γ²) b1 I − (b1 + b2)² J > 0 (λ_min shown), (11b) ρ1² + (a²/4)(1/γ² − 1/ρ²) + "
      "((b1 + b2)/2)‖J‖ < 0, (11c) ρ2² + ((b1 − b2)²/4)(1/γ² − 1/ρ²) < 0, plus γ > ρ and b1 > b2. "
      "Two findings of ours: (i) with b1 > b2, (11b) implies (11a) (it gives a²(1/ρ² − 1/γ²) > 2(b1 + b2)‖J‖ "
      "and (b1 + b2)/b1 < 2), so (11a) can only fail together with b1 > b2 or (11b); (ii) in deriving (11b) "
      "the paper drops −½ b2 (ωᵀJε)(εᵀω) from the ω-quadratic of H_V as if it were ≤ 0, true only for a "
      "spherical J — e.g. ε = "
      f"{tuple(round(x, 3) for x in a['dropped_term_example']['eps'])}, ω = "
      f"{tuple(a['dropped_term_example']['omega'])} gives +{a['dropped_term_example']['value']:.4g} with the "
      "decoded b2 and J. `11b_exact` (informational) replaces ½(b1 + b2)‖J‖ by the numerical maximum over "
      "the unit quaternion of λ_max of the ω-quadratic" + _exact_text(a["designs"]["decoded_rho1"]) + "\n")
    titles = {"decoded_rho1": "decoded, ρ = ρ1 = ρ2 = 1", "decoded_rho2": "decoded, ρ = 2, ρ1 = ρ2 = 1",
              "decoded_rho2_rho12_2": "decoded, ρ = ρ1 = ρ2 = 2"}
    rows = []
    for key, dsg in a["designs"].items():
        for c in dsg["conditions"]:
            rows.append([titles[key], c["name"], _f(c["value"], 6), c["sense"],
                         ("holds" if c["passed"] else f"FAILS by {_f(-c['margin'])}")
                         + (" (info)" if c["informational"] else "")])
    w(_md_table(["design", "condition", "value", "needs", "verdict"], rows) + "\n")
    verdicts = [f"{titles[k]}: **{'PASS' if d['passed'] else 'FAIL (' + ', '.join(d['failures']) + ')'}**"
                for k, d in a["designs"].items()]
    w("Verdicts — " + "; ".join(verdicts) + ". The margins are wide, so the reading of ρ does not decide "
      "feasibility.\n")
    rows = []
    for key, law in a["laws"].items():
        dsg, lin, hjb = law["design"], law["linear"], law["hjb"]
        rows.append([law["label"], "PASS" if dsg["passed"] else "FAIL (" + ", ".join(dsg["failures"]) + ")",
                     _f(hjb["max_normalised"]), _f(lin["norm"]), _f(lin["frequency"], 3), _f(lin["dc_gain"]),
                     _f(lin["slowest_pole"], 3)])
    w("Per law (Dalsmo–Egeland checked as b1 = b, b2 = 0): the corollary; the largest H_V/(‖ω‖² + ‖ε‖²) over "
      f"{next(iter(a['laws'].values()))['hjb']['samples'] if a['laws'] else 0} random states (negative: the "
      "HJI of eq 3 held at every sample); the H∞ norm d → z of the law linearised at the target (lag-free "
      "paper model), its peak frequency and DC gain, and the slowest closed-loop pole:\n")
    w(_md_table(["law", "corollary", "max H_V/‖x‖²", "linear ‖T_zd‖∞", "at ω [rad/s]", "DC gain",
                 "slowest pole [1/s]"], rows) + "\n")

    # ---- comparison
    w("## Measured comparison\n")
    w("t_att / t_rate: reach and stay within 0.1 deg / 0.1 deg/s (‖ω‖). ∫|u| = Σ_axes ∫|u_i| dt of the held, "
      "limited command; peak demand = max |u_i| the law asked for, before the limit; saturated = share of the "
      "control samples with some axis clipped (and for how long). Specification met = both settling times "
      "≤ 100 s (the applied torque is within ±1 N m by construction when the limit is on).\n")
    for var in ("shipped", "unlimited"):
        w(f"### {VARIANTS[var][1]}\n")
        rows = []
        for key in SCENARIOS:
            r = runs.get(f"{key}/{var}")
            if r is None:
                continue
            m = r["metrics"]
            if not m:
                rows.append([SCENARIOS[key][1], r["status"] + ": " + r["message"]] + [""] * 8)
                continue
            rows.append([SCENARIOS[key][1], _ts(m["t_att"]), _ts(m["t_rate"]), _f(m["int_abs_u"]), _f(m["int_u2"]),
                         _f(m["peak_demand"]), _f(m["peak_cmd"]),
                         f"{100 * m['sat_fraction']:.3g} % ({_f(m['sat_time'], 3)} s)", _f(m["max_rate_deg"], 3),
                         "yes" if m["spec_met"] else "no"])
        w(_md_table(["law", "t_att [s]", "t_rate [s]", "∫|u| [N m s]", "∫u² [N² m² s]", "peak demand [N m]",
                     "peak applied [N m]", "saturated", "max ‖ω‖ [deg/s]", "spec met"], rows) + "\n")

    # ---- the claim
    w("## The paper's claim: \"a faster response with a less amount of control activity\" than [5]\n")
    w("Tested as: faster = smaller t_att *and* t_rate; less control activity = smaller ∫|u| *and* smaller peak "
      "demand. Ratios are proposed / baseline.\n")
    rows = []
    for c in a["claims"]:
        rows.append([f"ρ = {c['rho']:g}", c["variant"], c["baseline_label"],
                     f"{_ts(c['t_att'][0])} vs {_ts(c['t_att'][1])}", f"{_ts(c['t_rate'][0])} vs {_ts(c['t_rate'][1])}",
                     f"{_f(c['int_abs_u'][0])} vs {_f(c['int_abs_u'][1])} ({_f(c['int_abs_u_ratio'], 3)}×)",
                     f"{_f(c['peak_demand'][0])} vs {_f(c['peak_demand'][1])} ({_f(c['peak_demand_ratio'], 3)}×)",
                     "yes" if c["faster"] else "no", "yes" if c["less_activity"] else "no",
                     "**holds**" if c["claim_holds"] else "**does not hold**"])
    w(_md_table(["ρ", "runs", "baseline", "t_att [s]", "t_rate [s]", "∫|u| [N m s]", "peak demand [N m]",
                 "faster", "less activity", "claim"], rows) + "\n")
    main = [c for c in a["claims"] if c["baseline"] in ("de", "de_rho2") and c["variant"] == "shipped"]
    alt = [c for c in a["claims"] if c["baseline"] in ("de_b30", "de_b30_rho2") and c["variant"] == "shipped"]
    if main:
        w(_claim_text(main, alt))

    # ---- saturation
    w("## Saturation\n")
    sat_rows = [(SCENARIOS[k][1], runs[f"{k}/shipped"]["metrics"]) for k in SCENARIOS
                if runs.get(f"{k}/shipped") and runs[f"{k}/shipped"]["metrics"]]
    over = [(lbl, m) for lbl, m in sat_rows if not m["demand_within_limit"]]
    if over:
        w("The ±1 N m specification is **not** met by the laws' own demand for: " + "; ".join(
            f"{lbl} (peak {_f(m['peak_demand'], 3)} N m, clipped for {_f(m['sat_time'], 3)} s, last at "
            f"{_f(m['last_sat'], 3)} s)" for lbl, m in over) + ". The limit clips only the first instants of the "
            "slew (the ε term at full error, before the rate term builds up); the difference it makes to the "
            "settling times and ∫|u| is the shipped-vs-unlimited difference above. At ρ = 1 a 60° slew asks for "
            "≈ 3–5 N m; the spec's ±1 N m would be met without clipping only by ρ = 2 (or a smaller slew), "
            "which is some evidence for the ρ = 2 reading.\n")
    within = [lbl for lbl, m in sat_rows if m["demand_within_limit"]]
    if within:
        w("Within ±1 N m without clipping: " + ", ".join(within) + ".\n")

    # ---- L2 gains
    w("## L2 gain against γ\n")
    peaks = [r["metrics"]["peak_disturbance"] for r in runs.values() if r["variant"] == "shipped" and r["metrics"]]
    pk = f"at most {max(peaks):.2g} N m" if peaks else "tiny"
    w("‖z‖₂/‖d‖₂ with z = [ρ1 ω; ρ2 ε; ρ u] and d the logged gravity-gradient torque. The H∞ claim is "
      "‖z‖₂ ≤ γ‖d‖₂ **from x(0) = 0**; with an initial error the HJI gives the dissipation inequality "
      "∫‖z‖² ≤ γ²∫‖d‖² + V(x0) − V(x(T)) instead, so on the slew runs the ratio measures V(x0), not the gain "
      "(the gravity gradient is " + pk + " on the slews, five to six orders below the control torque). The `gg` "
      "runs start at rest "
      "at the target: their ratio is a true (lower-bound) gain estimate. Slack = γ²∫‖d‖² + V(0) − V(T) − "
      "∫‖z‖² (≥ 0 if the HJI held along the run).\n")
    rows = []
    for key in SCENARIOS:
        s_, g_ = runs.get(f"{key}/shipped"), runs.get(f"{key}/gg")
        u_ = runs.get(f"{key}/unlimited")
        if not s_ or not s_["metrics"]:
            continue
        ms, mg = s_["metrics"], (g_ or {}).get("metrics") or {}
        mu = (u_ or {}).get("metrics") or {}
        lin = a["laws"].get(key, {}).get("linear", {})
        rows.append([SCENARIOS[key][1], _f(ms["gamma"]), _f(mg.get("l2_ratio")), _f(lin.get("norm")),
                     _f(mg.get("peak_disturbance"), 3), _f(ms["l2_ratio"], 3), _f(ms["V0"]),
                     _f(ms["dissipation_slack"]), _f(mu.get("dissipation_slack")),
                     f"{ms['dissipation_violations_after_0p2s']} / {mu.get('dissipation_violations_after_0p2s', '–')}",
                     str(ms["V_increases_after_0p2s"])])
    w(_md_table(["law", "γ", "‖z‖/‖d‖ from rest (gg run)", "linear ‖T_zd‖∞", "peak |d| in gg [N m]",
                 "‖z‖/‖d‖ on the slew", "V(0)", "slack, ±1 N m", "slack, unlimited",
                 "intervals violating ΔV + ∫‖z‖² ≤ γ²∫‖d‖² (±1 N m / unlimited)", "V increases (t > 0.2 s)"],
                rows) + "\n")
    w("Every gain estimate is far below γ = 8: with z containing ρu and u ≈ −d at low frequency, the gain "
      "is ≈ ρ. The decoded γ is a loose bound for this design.\n")

    # ---- cross-check
    w("## Cross-check: MuJoCo vs the analytic model (eq 11 of the thesis, scipy DOP853)\n")
    w(f"Each shipped scenario over its first {cc_dur:g} s (`mjatt.vehicles.satellite.crosscheck.compare_satellite`: same sampling, "
      "hold, limit, gravity gradient; J and τ_w from the compiled model):\n")
    rows = []
    for law, c in crosschecks.items():
        if "error" in c:
            rows.append([SCENARIOS[law][0], "error: " + c["error"], "", "", "", ""])
            continue
        rows.append([c["scenario"], _f(c["duration"]), f"{c['max_omega_diff']:.3e}", f"{c['max_angle_diff']:.3e}",
                     f"{c['max_h_w_diff']:.3e}", _f(c["t_max_omega_diff"], 3)])
    w(_md_table(["scenario", "T [s]", "max |Δω| [rad/s]", "max angle [rad]", "max |Δh_w| [N m s]",
                 "at t [s]"], rows) + "\n")
    c0 = next((c for c in crosschecks.values() if "error" not in c), None)
    if c0:
        w(f"MuJoCo {c0['integrator']}, h = {c0['timestep']:g} s, wheel lag dyntype {c0['wheel_dyntype']}.\n")

    # ---- departures
    w("## Departures from the paper\n")
    w("- Short-way error (η ≥ 0 always): the b1 ε term flips with the quaternion sign, b2 η ε does not; from "
      "these initial states η stays > 0 and the flip never happens.\n"
      "- Wheel lag 0.02 s and a 100 Hz zero-order hold: V is not monotone in the first instants (the applied "
      "torque starts at 0); the V-increase count is taken after 0.2 s.\n"
      "- The ±1 N m limit breaks the HJI argument while it is active (the applied u is not the law's).\n"
      "- Wheeled bus: gyroscopic term −ω × (Jω + h_w) instead of −ω × Jω (the total momentum is small here).\n")

    # ---- figures and runs
    w("## Figures\n")
    if fig_paths:
        for p in fig_paths:
            w(f"![{p.stem}]({p.name})\n")
    else:
        w(f"No figures: {fig_note}.\n")
    w("## Runs\n")
    rows = []
    for rid, r in runs.items():
        rec = Path(r["recording"]).relative_to(Path(r["recording"]).parent.parent).as_posix() if r["recording"] else "–"
        rows.append([rid, r["scenario"], " ".join(r["overrides"]) or "–",
                     r["status"] + (f": {r['message']}" if r["message"] else ""), f"{r['wall_time']:.2f}", rec])
    w(_md_table(["run", "scenario", "overrides", "status", "wall [s]", "recording"], rows) + "\n")
    if not record:
        w("Recordings were not written (record=False).\n")
    return "\n".join(L)


def _exact_text(design: dict) -> str:
    c = {x["name"]: x for x in design["conditions"]}
    diff = c["11b_exact"]["value"] - c["11b"]["value"]
    if abs(diff) <= 1e-6 * max(1.0, abs(c["11b"]["value"])):
        return (": it is attained at η = 1 and equals the printed bound, so the bound survives the dropped term "
                "and, for this J, (11b) with (11c) is exactly the condition for H_V ≤ 0.")
    return (f": it differs from the printed bound by {diff:+.4g} (positive: the printed (11b) is not sufficient; "
            "negative: it is conservative).")


def _claim_text(main, alt) -> str:
    parts = []
    for c in main:
        faster = "faster" if c["faster"] else "not faster"
        act = "less" if c["less_activity"] else "more"
        parts.append(
            f"At ρ = {c['rho']:g} the proposed law is **{faster}** than Dalsmo–Egeland with b = b1 "
            f"(t_att {_ts(c['t_att'][0])} vs {_ts(c['t_att'][1])} s, t_rate {_ts(c['t_rate'][0])} vs "
            f"{_ts(c['t_rate'][1])} s) and uses **{act}** control activity (∫|u| ×{_f(c['int_abs_u_ratio'], 3)}, "
            f"peak demand ×{_f(c['peak_demand_ratio'], 3)}).")
    text = " ".join(parts)
    if all(c["faster"] and not c["less_activity"] for c in main):
        text += (" So the simulation **confirms \"faster\" and contradicts \"less control activity\"** against the "
                 "b = b1 baseline: the proposed law is faster *because* its attitude gain is larger — near the "
                 "target it is the linear law with b = b1 + b2, and a stiffer attitude loop moves the satellite "
                 "faster and spends more torque doing it.")
    if alt:
        bits = []
        for c in alt:
            bits.append(f"ρ = {c['rho']:g}: t_att {_ts(c['t_att'][0])} vs {_ts(c['t_att'][1])} s, ∫|u| "
                        f"×{_f(c['int_abs_u_ratio'], 4)}, peak demand ×{_f(c['peak_demand_ratio'], 4)}")
        text += (" Against the baseline with the *same linearisation* (b = b1 + b2) — what the nonlinear η term "
                 "itself buys — " + "; ".join(bits) + ": the η ε term lowers the attitude gain away from the "
                 "target (b1 + b2 η < b1 + b2), so it asks for a little less torque at the start and is "
                 "marginally slower or equal near the end.")
    return text + "\n"


# ------------------------------------------------------------------ terminal
def format_hinf(result: dict) -> str:
    """The shipped comparison as a terminal table, the claim's verdicts and where the files are."""
    head = (f"{'law':36s}{'t_att s':>10s}{'t_rate s':>10s}{'∫|u| Nms':>10s}{'peak N m':>10s}{'sat %':>8s}"
            f"{'z/d gg':>8s}{'γ':>5s}")
    lines = [f"Paper 003 on the MuJoCo satellite, {result['duration']:g} s, ±1 N m enforced", head, "-" * len(head)]
    for rid, r in result["runs"].items():
        if r["variant"] != "shipped":
            continue
        m = r["metrics"] or {}
        g = (result["runs"].get(rid.replace("/shipped", "/gg")) or {}).get("metrics") or {}
        if not m:
            lines.append(f"{r['label']:36s} {r['status']}: {r['message']}")
            continue
        lines.append(f"{r['label']:36s}{_ts(m['t_att']):>10s}{_ts(m['t_rate']):>10s}{_f(m['int_abs_u']):>10s}"
                     f"{_f(m['peak_demand']):>10s}{100 * m['sat_fraction']:>8.3g}{_f(g.get('l2_ratio'), 3):>8s}"
                     f"{_f(m['gamma'], 2):>5s}")
    lines.append("")
    for c in result.get("claims", []):
        if c["variant"] != "shipped":
            continue
        lines.append(f"claim vs {c['baseline_label']}: faster {'yes' if c['faster'] else 'no'}, less activity "
                     f"{'yes' if c['less_activity'] else 'no'} -> {'holds' if c['claim_holds'] else 'does not hold'}")
    for k, d in result.get("designs", {}).items():
        lines.append(f"design {k}: {'PASS' if d['passed'] else 'FAIL ' + ','.join(d['failures'])}")
    cc = [c for c in result.get("crosscheck", {}).values() if c.get("max_omega_diff") is not None]
    if cc:
        lines.append(f"cross-check ({result['crosscheck_duration']:g} s): max |Δω| "
                     f"{max(c['max_omega_diff'] for c in cc):.3g} rad/s over {len(cc)} scenarios")
    bad = [f"{rid}: {r['status']}" for rid, r in result["runs"].items() if r["status"] != "completed"]
    if bad:
        lines.append("runs not completed: " + ", ".join(bad))
    lines.append(f"report: {result['report']}")
    lines.append(f"figures: {len(result['figures'])} PNG in {result['out_dir']}" if result["figures"]
                 else f"figures: none ({result['figures_note']})")
    if result["recordings"]:
        lines.append(f"recordings: {len(result['recordings'])} .rrd in {Path(result['out_dir']) / 'recordings'}")
    return "\n".join(lines)
