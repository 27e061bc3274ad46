"""A sweep's summary: success rate, status counts, metric percentiles, the worst cases with their re-run
commands, notes on where the cases ran; written as ``summary.json`` / ``summary.md`` and printed by
:func:`format_summary`."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from mjatt import provenance
from mjatt.sweeps.criterion import STATUSES
from mjatt.sweeps.plots import write_plots
from mjatt.sweeps.results import (as_float, input_names, metric_names, results_digest, results_table,
                                  write_results)
from mjatt.sweeps.spec import SweepSpec, rerun_command
from mjatt.sweeps.store import unwritable, write_atomic

PERCENTILES = (5, 25, 50, 75, 95)


def _worst_choice(spec: SweepSpec, metrics: list[str]) -> tuple[str | None, str]:
    metric, order = spec.worst["metric"], spec.worst["order"]
    if metric is None:
        for name, op, _v in spec.success.comparisons():
            if name != "status" and name in metrics:
                metric = name
                order = order or ("min" if op in (">", ">=") else "max")
                break
    if metric is None:
        metric = "final_error_angle" if "final_error_angle" in metrics else (metrics[0] if metrics else None)
    return metric, order or "max"


def _json_safe(x):
    if isinstance(x, dict):
        return {k: _json_safe(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_json_safe(v) for v in x]
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, Path):
        return str(x)
    return x


def write_summary(spec: SweepSpec, out: Path, rows_by: dict[int, dict], run_info: dict, record: bool,
                  named: tuple[int, ...] = (), record_alone=None) -> dict:
    """Write the results table, the plots, summary.json and summary.md from the finished rows; the summary.

    ``record_alone``: ``(spec, out, case, row) -> {"recording", "same"}``, a case re-run alone with a
    recording (:func:`mjatt.sweeps.run.record_alone`), for the worst cases (``worst.record``) and for the
    ``named`` ones (record_cases)."""
    rows = [rows_by[i] for i in sorted(rows_by) if i < spec.cases]
    notes: list[str] = []
    cols, table = results_table(spec, rows)
    results_path = write_results(spec, out, cols, table, notes)
    metrics = metric_names(rows)
    n = len(rows)
    status_counts = {s: sum(1 for r in rows if r["status"] == s) for s in STATUSES}
    n_success = sum(1 for t in table if t["success"])
    pct = {}
    done_rows = [r for r in rows if r["status"] == "completed"]
    for m in metrics:
        vals = np.array([as_float(r["metrics"].get(m)) for r in done_rows], float)
        fin = vals[np.isfinite(vals)]
        entry = {"n": int(fin.size), "nan": int(vals.size - fin.size)}
        if fin.size:
            entry.update({"min": float(fin.min()), **{f"p{p}": float(np.percentile(fin, p)) for p in PERCENTILES},
                          "max": float(fin.max()), "mean": float(fin.mean())})
        pct[m] = entry
    w_metric, w_order = _worst_choice(spec, metrics)

    def badness(t):
        rank = {"error": 0, "diverged": 1}.get(t["status"], 3 if t["success"] else 2)
        v = t.get(w_metric, math.nan) if w_metric else math.nan
        v = -math.inf if (v is None or math.isnan(v)) else (-v if w_order == "max" else v)
        return (rank, v, t["case"])

    worst, recorded = [], {}  # recorded: case -> what record_alone returned for it
    for t in sorted(table, key=badness)[: spec.worst["count"]]:
        i = t["case"]
        worst.append({"case": i, "status": t["status"], "success": t["success"], "message": t["message"],
                      "metric": w_metric, "value": t.get(w_metric) if w_metric else None,
                      "seed": {"master": spec.seed, "case": i, "scenario_seed": rows_by[i]["inputs"].get("seed")},
                      "inputs": rows_by[i]["inputs"], "command": rerun_command(spec, i)})
        if spec.worst["record"]:  # the case alone, with a recording
            alone = recorded[i] = record_alone(spec, out, i, rows_by[i])
            worst[-1]["recording"] = alone["recording"]
    named_out = []
    for i in named:  # record_cases: each named case alone, with a recording (once, if it is a worst one too)
        if i not in rows_by:
            notes.append(f"case {i} of record_cases is not computed yet, so it has no recording: run the sweep again "
                         "to finish it")
            continue
        if i not in recorded:
            recorded[i] = record_alone(spec, out, i, rows_by[i])
        alone = recorded[i]
        named_out.append({"case": i, "status": rows_by[i]["status"], "message": rows_by[i]["message"],
                          "command": rerun_command(spec, i), "recording": alone["recording"], "same": alone["same"]})
    for i, alone in recorded.items():
        if not alone["same"]:
            notes.append(f"case {i} re-run alone for its recording does not reproduce the sweep's status and "
                         "metrics exactly; the recording shows the run alone")
    try:
        plots, note = write_plots(spec, out, table, metrics, input_names(rows))
    except OSError as e:
        raise unwritable(out / "plots", e) from None
    if note:
        notes.append(note)
    if record and not (out / "recordings").exists():
        notes.append("record was asked for but no case was computed in this run, so no recording was written")
    env = provenance.environment()
    notes += _environment_notes(rows, provenance.fingerprint(env))
    alone = [r for r in rows if str(r.get("engine", "")).startswith("single (")]
    if alone:
        notes.append(f"{len(alone)} of {len(rows)} cases ran alone, not in a batch: {alone[0]['engine'][8:-1]}")
    summary = {
        "spec": spec.source, "name": spec.name, "description": spec.description, "base": spec.base,
        "base_overrides": spec.overrides, "cases": spec.cases, "seed": spec.seed, "spec_hash": spec.hash,
        "dispersions": [d.canonical() for d in spec.dispersions],
        "out_dir": str(out), "complete": n == spec.cases, "done": n,
        "run": run_info,
        "environment": env,
        "status_counts": status_counts,
        "success": {"criterion": spec.success.text,
                    "rule": "status is 'completed' and the criterion holds",
                    "count": n_success, "rate": n_success / n if n else None, "of": n},
        "metrics": pct,
        "worst": {"metric": w_metric, "order": w_order, "cases": worst},
        "recorded": named_out,
        "results_digest": results_digest(rows),
        "files": {"cases": str(out / "cases.jsonl"), "results": str(results_path),
                  "summary_json": str(out / "summary.json"), "summary_md": str(out / "summary.md"),
                  "plots": [str(p) for p in plots],
                  "recordings": str(out / "recordings") if (out / "recordings").exists() else None},
        "notes": notes,
    }
    summary = _json_safe(summary)
    write_atomic(out / "summary.json", json.dumps(summary, indent=2) + "\n")
    write_atomic(out / "summary.md", _markdown(summary))
    return summary


def _environment_notes(rows: list[dict], here: str) -> list[str]:
    """Notes on cases that ran elsewhere than this run: another fingerprint (a resumed sweep's earlier run
    on another machine or version, a Ray node that differs), or none (written by an older mjatt).  A case
    whose worker died has none either and is not counted: it never ran."""
    other = sum(1 for r in rows if r.get("environment") not in (None, here))
    unknown = sum(1 for r in rows if "environment" not in r)
    notes = []
    if other:
        notes.append(f"{other} of {len(rows)} cases ran in another environment than this run's (resumed from a run "
                     "elsewhere, or on another Ray node; cases.jsonl's 'environment' fingerprints them): their "
                     "results may differ in the last digits from those computed here")
    if unknown:
        notes.append(f"{unknown} of {len(rows)} cases were computed by an older mjatt, which did not record what they "
                     "ran on")
    return notes


def _fmt(v) -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "—"
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


def _markdown(s: dict) -> str:
    L = [f"# Sweep {s['name'] or Path(s['spec']).stem}", ""]
    if s["description"]:
        L += [s["description"], ""]
    L += [f"- spec: `{s['spec']}` (hash `{s['spec_hash'][:12]}`), base `{s['base']}`"
          + (f" with `{' '.join(s['base_overrides'])}`" if s["base_overrides"] else ""),
          f"- cases: {s['done']} of {s['cases']}" + ("" if s["complete"] else " (**partial**: re-run to finish)")
          + f", master seed {s['seed']}",
          f"- this run: backend {s['run']['backend']}, workers {s['run']['workers'] or 'default'}, "
          + (f"engine batch ({s['run']['batches']} batches), " if s["run"].get("batches") else "engine single, ")
          + 
          f"{s['run']['computed']} computed, {s['run']['reused']} reused from earlier runs, "
          f"{s['run']['wall_time']:.1f} s wall"
          + (f", {s['run']['cases_per_min']:.1f} cases/min" if s["run"]["cases_per_min"] else ""),
          f"- results digest `{s['results_digest'][:16]}` (sha256 over every row except wall_time)",
          f"- environment: {provenance.summary(s.get('environment', {}))}", "",
          "## Success", "",
          f"Criterion: `{s['success']['criterion']}` (a case succeeds when it completed and the criterion holds).", "",
          f"**{s['success']['count']} of {s['success']['of']} cases succeed"
          + (f" ({100 * s['success']['rate']:.1f} %)" if s["success"]["rate"] is not None else "") + "**; status: "
          + ", ".join(f"{k} {v}" for k, v in s["status_counts"].items()), ""]
    if s["dispersions"]:
        L += ["## Dispersions", ""]
        for d in s["dispersions"]:
            L.append(f"- `{d['name']}` → `{d['target']}`: {d['kind']} {json.dumps(d['params'])}")
        L.append("")
    L += ["## Metrics (completed cases)", "",
          "| metric | n | not finite | min | " + " | ".join(f"p{p}" for p in PERCENTILES) + " | max | mean |",
          "|---|---|---|---|" + "---|" * len(PERCENTILES) + "---|---|"]
    for m, e in s["metrics"].items():
        L.append(f"| {m} | {e['n']} | {e['nan']} | {_fmt(e.get('min'))} | "
                 + " | ".join(_fmt(e.get(f"p{p}")) for p in PERCENTILES) + f" | {_fmt(e.get('max'))} | {_fmt(e.get('mean'))} |")
    w = s["worst"]
    L += ["", f"## Worst cases (failures first, then by {w['metric']}, {'largest' if w['order'] == 'max' else 'smallest'} first)", ""]
    for c in w["cases"]:
        L += [f"- case {c['case']} (seed: master {c['seed']['master']}, case {c['case']}"
              + (f", scenario seed {c['seed']['scenario_seed']}" if c["seed"]["scenario_seed"] is not None else "")
              + f"): {c['status']}, {'success' if c['success'] else 'FAIL'}, {c['metric']} = {_fmt(c['value'])}"
              + (f" — {c['message']}" if c["message"] else ""),
              f"  `{c['command']}`"] + ([f"  recording: `{c['recording']}`"] if c.get("recording") else [])
    if s.get("recorded"):
        L += ["", "## Cases recorded by name (record_cases)", ""]
        for c in s["recorded"]:
            L += [f"- case {c['case']}: {c['status']}" + (f" — {c['message']}" if c["message"] else ""),
                  f"  `{c['command']}`", f"  recording: `{c['recording']}`"]
    L += ["", "## Files", ""]
    for k, v in s["files"].items():
        if k == "plots":
            for p in v:
                L.append(f"![{Path(p).stem}]({Path(p).relative_to(s['out_dir']) if Path(p).is_relative_to(s['out_dir']) else p})")
        elif v:
            L.append(f"- {k}: `{v}`")
    if s["notes"]:
        L += ["", "Notes:", ""] + [f"- {n}" for n in s["notes"]]
    return "\n".join(L) + "\n"


def format_summary(summary: dict) -> str:
    """The summary as terminal text (what ``mjatt sweep`` prints)."""
    s = summary
    L = [f"sweep {s['name'] or Path(s['spec']).stem}: {s['done']} of {s['cases']} cases"
         + ("" if s["complete"] else " (partial: run again to finish)")
         + f", base {s['base']}, master seed {s['seed']}",
         f"this run: {s['run']['computed']} computed, {s['run']['reused']} reused, backend {s['run']['backend']}"
         + (f" ({s['run']['workers']} worker{'s' if s['run']['workers'] != 1 else ''})" if s["run"]["workers"] else "")
         + f", {s['run']['wall_time']:.1f} s wall"
         + (f", {s['run']['cases_per_min']:.1f} cases/min" if s["run"]["cases_per_min"] else ""),
         f"success: {s['success']['count']}/{s['success']['of']}"
         + (f" = {100 * s['success']['rate']:.1f} %" if s["success"]["rate"] is not None else "")
         + f"  (completed and {s['success']['criterion']})",
         "status: " + ", ".join(f"{k} {v}" for k, v in s["status_counts"].items()),
         f"environment: {provenance.summary(s.get('environment', {}))}", "",
         "metrics over completed cases:"]
    names = list(s["metrics"])
    if names:
        w = max(len(n) for n in names)
        hdr = ["n", "nan", "min"] + [f"p{p}" for p in PERCENTILES] + ["max"]
        L.append(f"  {'metric':<{w}}  " + "  ".join(f"{h:>10}" for h in hdr))
        for m in names:
            e = s["metrics"][m]
            vals = [str(e["n"]), str(e["nan"])] + [_fmt(e.get(k)) for k in ["min"] + [f"p{p}" for p in PERCENTILES] + ["max"]]
            L.append(f"  {m:<{w}}  " + "  ".join(f"{v:>10}" for v in vals))
    wst = s["worst"]
    order = "largest" if wst["order"] == "max" else "smallest"
    L += ["", f"worst cases (failures first, then {wst['metric']} {order} first); re-run one alone with the command shown:"]
    for c in wst["cases"]:
        L.append(f"  case {c['case']}: {c['status']}{'' if c['success'] else ', FAIL'}, {c['metric']} = {_fmt(c['value'])}"
                 + (f" — {c['message']}" if c["message"] else ""))
        L.append(f"    {c['command']}")
        if c.get("recording"):
            L.append(f"    recording: {c['recording']}")
    if s.get("recorded"):
        L += ["", "cases recorded by name (record_cases):"]
        for c in s["recorded"]:
            L += [f"  case {c['case']}: {c['status']}" + (f" — {c['message']}" if c["message"] else ""),
                  f"    {c['command']}", f"    recording: {c['recording']}"]
    L += ["", f"results: {s['files']['results']}", f"summary: {s['files']['summary_md']}"]
    if s["files"]["plots"]:
        L.append("plots: " + ", ".join(s["files"]["plots"]))
    if s["files"].get("recordings"):
        L.append(f"recordings: {s['files']['recordings']}")
    L += [f"note: {n}" for n in s["notes"]]
    return "\n".join(L)
