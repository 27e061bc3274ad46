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

import math
import sys

import numpy as np

from mjatt.controllers.hinf import DECODED, RECONSTRUCTED_INERTIA, check_design, hamiltonian
from mjatt.metrics import settling_time
from mjatt.studies.pipeline import Case, Study, run_study
from mjatt.studies.report import where_the_files_are
from mjatt.studies.report import fmt as _f, settling
from mjatt.studies.report import settling as _ts

__all__ = ["SCENARIOS", "STUDY", "compare_hinf", "format_hinf", "hinf_metrics", "linear_hinf_norm", "hjb_sample",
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


# ------------------------------------------------------------------ the pipeline's steps
def _plan(ctx) -> list[Case]:
    d = ctx.duration
    cases = []
    for var in VARIANTS:
        for law in SCENARIOS:
            ov = list(VARIANTS[var][0]) + ([f"duration={d!r}"] if d is not None else [])
            cases.append(Case(f"{law}/{var}", SCENARIOS[law][0], ov,
                              {"key": law, "variant": var, "label": SCENARIOS[law][1]}))
    return cases


def _measure(case, scenario, r) -> dict:
    p = _law_params(scenario.controller)
    limit = float(scenario.plant.get("torque_limit") or SPEC_TORQUE)
    met = hinf_metrics(r.times, r.signals, rho=p["rho"], rho1=p["rho1"], rho2=p["rho2"], gamma=p["gamma"],
                       limit=limit, saturation=scenario.saturation) if len(r.times) > 1 else {}
    return {"metrics": met, "times": r.times, "signals": {k: r.signals[k] for k in _KEEP if k in r.signals},
            "saturation": scenario.saturation, "law": scenario.controller["name"], "params": p}


def _crosschecks(cc_dur, show) -> dict:
    """MuJoCo against the analytic model, one per shipped scenario, over ``cc_dur`` seconds."""
    from mjatt.vehicles.satellite.crosscheck import compare_satellite
    from mjatt.scenario import load_scenario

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
    return crosschecks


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


def _analysis(runs, ctx) -> dict:
    from mjatt.scenario import load_scenario

    ctx.dur = ctx.duration if ctx.duration is not None else load_scenario(SCENARIOS["proposed"][0]).duration
    cd = ctx.crosscheck_duration
    ctx.cc_dur = ctx.dur if cd is None else min(float(cd), ctx.dur)
    ctx.crosschecks = _crosschecks(ctx.cc_dur, ctx.show)
    return _analyse(runs, ctx.dur)


def _result(runs, ctx) -> dict:
    return {"duration": ctx.dur, "crosscheck_duration": ctx.cc_dur, "crosscheck": ctx.crosschecks, **ctx.analysis}


def _progress(rec) -> str:
    m = rec["metrics"]
    return f"t_att {settling(m['t_att'])} s, ∫|u| {m['int_abs_u']:.4g}"


STUDY = Study(plan=_plan, measure=_measure, analyse=_analysis,
              csvs="mjatt.studies.hinf003.report:csvs", figures="mjatt.studies.hinf003.figures:figures",
              sections="mjatt.studies.hinf003.report:sections",
              result=_result, progress=_progress,
              result_keys=("key", "variant", "label", "scenario", "law", "status", "message", "wall_time", "recording",
                           "overrides", "params", "metrics"))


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
    return run_study(STUDY, out_dir, record=record, progress=progress, figures=figures, duration=duration,
                     crosscheck_duration=crosscheck_duration)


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
        sat = m["sat_fraction"]  # None once the result is JSON-safe, if it was NaN
        lines.append(f"{r['label']:36s}{_ts(m['t_att']):>10s}{_ts(m['t_rate']):>10s}{_f(m['int_abs_u']):>10s}"
                     f"{_f(m['peak_demand']):>10s}{_f(None if sat is None else 100 * sat, 3):>8s}"
                     f"{_f(g.get('l2_ratio'), 3):>8s}{_f(m['gamma'], 2):>5s}")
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
    lines += where_the_files_are(result)
    return "\n".join(lines)
