"""Our satellite runs beside the thesis's published numbers (paper 000, Chakrabarti 2019: Tables 3–5 and
settling times).

:func:`compare_satellite` runs every shipped thesis case scenario (``satellite-<law>[-<case>]``, 32
files) plus a few sensitivity runs, and writes into ``out_dir``:

* ``report.md`` — every index defined exactly, every reconstruction marked, our numbers beside the
  thesis's, and the differences we can explain, each with the measurement that explains it;
* ``table3.csv`` (ITAE_ω, effort, ISE_ω, ITAE_q, T_reach), ``table4.csv`` (effort: normal / saturation
  function / input saturation), ``table5.csv`` (reaching time, same conditions), ``settling.csv``
  (T_s without / with the ±1 N m limit) — ours, thesis, ratio ours/thesis side by side;
* ``robustness.csv`` (cases 2 and 5 beside case 1: final error, settling, effort, worst error after
  the disturbance starts), ``sensitivity.csv`` (PD^β operator choices, PD^β-SMC Caputo vs GL),
  ``chattering.csv`` (torque total variation);
* PNG figures (only when matplotlib can be imported — it is not a dependency; the report says so when
  it is missing): per law the thesis's set for case 1 (angular velocity, quaternion, control torque,
  sliding variable for the SMC laws) and overlays across laws and variants;
* ``recordings/<run>.rrd``, one Rerun recording per run (``record=True``).

The returned dict is JSON-serialisable (NaN → ``None``): tables, analyses, file paths, run statuses.
:func:`format_compare` renders Table 3 for a terminal.  Nothing here tunes anything toward the thesis.
"""

from __future__ import annotations

from mjatt.studies.pipeline import Study, run_study
from mjatt.studies.report import fmt, settling, where_the_files_are
from mjatt.studies.thesis000 import published as TT
from mjatt.studies.thesis000.analysis import analyse, ideal_reaching_time, measure, pd_linear_poles, total_variation
from mjatt.studies.thesis000.cases import BOUNDARY_LAWS, CASES, INDEX_LABELS, plan
from mjatt.studies.thesis000.figures import figures
from mjatt.studies.thesis000.report import cell, csvs, sections

__all__ = ["BOUNDARY_LAWS", "CASES", "STUDY", "compare_satellite", "format_compare", "ideal_reaching_time",
           "pd_linear_poles", "total_variation"]


def _result(runs, ctx) -> dict:
    return {"duration": ctx.dur, "laws": list(ctx.laws), **ctx.analysis}


def _progress(rec) -> str:
    # .get: a run that diverges in its first control period has our measures but none of the runner's
    m = rec["metrics"]
    return (f"ITAE_ω {fmt(m.get('itae_omega'))}, effort {fmt(m.get('control_effort'))}, "
            f"T_s {settling(m.get('settling_time'))}")


STUDY = Study(plan=plan, measure=measure, analyse=analyse, csvs=csvs, figures=figures, sections=sections,
              result=_result, progress=_progress,
              result_keys=("law", "scenario", "status", "message", "wall_time", "recording", "description",
                           "overrides", "metrics"))


def compare_satellite(out_dir, record: bool = True, progress: bool | None = None,
                      duration: float | None = None, laws=None, figures: bool = True) -> dict:
    """Run the thesis's satellite cases, compare with its tables, write the report and files.

    Args:
        out_dir: folder for report.md, the CSVs, the figures and recordings/ (created).
        record: write one ``.rrd`` per run into ``out_dir/recordings``.
        progress: one line per run on stderr (None: only when stderr is a terminal).
        duration: override every scenario's duration [s] — for fast tests only; the thesis's numbers
            are 200 s runs.
        laws: restrict to these law keys (default: all six of :data:`mjatt.studies.thesis000.published.LAWS`).
        figures: draw the PNG figures (if matplotlib is importable).

    Returns a JSON-serialisable dict (see the module docstring).
    """
    laws = tuple(TT.LAWS if laws is None else laws)
    unknown = [law for law in laws if law not in TT.LAWS]
    if unknown:
        raise ValueError(f"unknown law(s) {unknown}; allowed: {', '.join(TT.LAWS)}")
    return run_study(STUDY, out_dir, record=record, progress=progress, figures=figures, duration=duration, laws=laws)


def format_compare(result: dict) -> str:
    """Table 3, ours vs thesis, for a terminal; then where the files are."""
    idx = list(TT.TABLE3_INDICES)
    head = f"{'law':18s}" + "".join(f"{INDEX_LABELS[i]:>26s}" for i in idx)
    lines = [f"Satellite, case 1 nominal, {result['duration']:g} s — ours / thesis (ratio)", head,
             "-" * len(head)]
    for law, row in result["table3"].items():
        cells = []
        for i in idx:
            c = row.get(i)
            cells.append(cell(c))
        lines.append(f"{TT.LAW_LABELS[law]:18s}" + "".join(f"{c:>26s}" for c in cells))
    bad = [f"{rid}: {r['status']}" for rid, r in result["runs"].items() if r["status"] != "completed"]
    lines.append("")
    if bad:
        lines.append("runs not completed: " + ", ".join(bad))
    lines += where_the_files_are(result)
    return "\n".join(lines)
