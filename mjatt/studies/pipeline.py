"""The one pipeline every study runs on: plan → run each case → analyse → tables → figures → report.md →
JSON-safe result.

A study (one folder per paper under :mod:`mjatt.studies`) supplies a :class:`Study`: its list of
:class:`Case` (run id, scenario, overrides), what to measure from each finished run, and its analysis,
CSV tables, figures and report sections.  The pipeline owns what must not drift between papers:

* a case that fails — its scenario does not load, the law raises, its measurement raises — is recorded
  with ``status = "error"`` and the exception, and the study goes on with the others;
* one progress line per case on stderr (``progress=None``: only when stderr is a terminal);
* recordings in ``out_dir/recordings/<run>.rrd``; figures only when matplotlib can be imported (the
  report then says why there are none);
* the returned dict is JSON-serialisable (NaN → None, numpy → Python);
* report.md ends with an "Environment" section and the result has an ``environment`` key: what the runs
  ran on (:mod:`mjatt.provenance`).
"""

from __future__ import annotations

import importlib
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Callable

from mjatt import provenance
from mjatt.progress import status
from mjatt.studies.report import NO_MATPLOTLIB, FigureSaver, clean, environment_section

__all__ = ["Case", "Context", "Study", "report_study", "run_case", "run_study"]


@dataclass
class Case:
    """One run of a study: the scenario to load, the overrides it is loaded with, and the study's own
    fields (law, case, seed, description, the overrides shown in the report, …) copied into its record."""

    id: str
    scenario: str
    overrides: list[str] = field(default_factory=list)
    meta: dict = field(default_factory=dict)


@dataclass
class Context:
    """What the analysis, the tables, the figures and the report sections of a study see."""

    out: Path
    record: bool
    show: bool
    options: dict
    analysis: dict = field(default_factory=dict)
    files: dict = field(default_factory=dict)
    fig_paths: list[Path] = field(default_factory=list)
    fig_note: str = ""

    def __getattr__(self, name):  # the study's keyword options read as attributes (ctx.duration, ctx.seeds)
        try:
            return self.__dict__["options"][name]
        except KeyError:
            raise AttributeError(name) from None


@dataclass
class Study:
    """A study's plug-ins.  ``measure(case, scenario, sim_result) -> dict`` (metrics, kept signals, …) is a
    module-level function so that a process pool can run cases; ``progress(record) -> str`` is the
    short note after each case's status; ``result_keys`` are the per-run fields kept in the result.
    ``csvs``, ``figures`` and ``sections`` may be given as ``"module:function"``: a study's report modules
    import its constants, so the study names them instead of importing them (no import cycle)."""

    plan: Callable[[Context], list[Case]]
    measure: Callable
    analyse: Callable[[dict, Context], dict]
    csvs: Callable[[dict, Context], dict] | str
    figures: Callable | str | None
    sections: Callable[[dict, Context], list[str]] | str
    result: Callable[[dict, Context], dict]
    result_keys: tuple[str, ...]
    progress: Callable[[dict], str] = lambda rec: ""
    blank: dict = field(default_factory=dict)  # fields a failed case's record still needs (e.g. events: [])
    dpi: int = 100


def _ref(f):
    if isinstance(f, str):
        module, _, name = f.partition(":")
        return getattr(importlib.import_module(module), name)
    return f


def run_case(case: Case, rec_path: Path | None, measure, blank: dict | None = None) -> dict:
    """Simulate one case; never raises: a failure is the record's status and message."""
    from mjatt.runner import simulate
    from mjatt.scenario import load_scenario

    rec = {"id": case.id, "scenario": case.scenario, "overrides": list(case.overrides), **case.meta,
           "status": "error", "message": "", "wall_time": 0.0, "recording": None, "metrics": {}, "times": None,
           "signals": None, **(blank or {})}
    t0 = time.perf_counter()
    try:
        sc = load_scenario(case.scenario, overrides=case.overrides)
        r = simulate(sc, out=rec_path, progress=False)
        rec.update(scenario=sc.name, status=r.status, message=r.message, wall_time=r.wall_time,
                   recording=str(rec_path) if rec_path else None)
        rec.update(measure(case, sc, r))
    except Exception as e:  # noqa: BLE001 — one failing law must not abort the study: record it, go on
        rec.update(status="error", message=repr(e), wall_time=time.perf_counter() - t0,
                   recording=str(rec_path) if rec_path and Path(rec_path).exists() else None)
    return rec


def _run_job(job):  # picklable entry point for the process pool
    return run_case(*job)


def _run_all(study: Study, ctx: Context, workers: int) -> dict[str, dict]:
    plan = study.plan(ctx)
    rec_dir = ctx.out / "recordings"
    jobs = [(c, rec_dir / (c.id.replace("/", "__") + ".rrd") if ctx.record else None, study.measure, study.blank)
            for c in plan]
    runs: dict[str, dict] = {}

    def note(n, rec):
        runs[rec["id"]] = rec
        status(f"{n}/{len(plan)} runs done, the last {rec['id']} ({rec['status']})")  # the heartbeat's line
        if ctx.show:
            extra = study.progress(rec) if rec["metrics"] else rec["message"]
            sys.stderr.write(f"[{n}/{len(plan)}] {rec['id']:28s} {rec['scenario']} "
                             f"{rec['status']} in {rec['wall_time']:.1f} s" + (f" ({extra})" if extra else "") + "\n")
            sys.stderr.flush()

    if workers > 1:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            for n, rec in enumerate(pool.map(_run_job, jobs), 1):
                note(n, rec)
    else:
        for n, job in enumerate(jobs, 1):
            note(n, run_case(*job))
    return runs


def _figures(study: Study, runs: dict, ctx: Context, figures: bool) -> tuple[list[Path], str]:
    if not figures or study.figures is None:
        return [], "figures not requested (figures=False)"
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.figure  # noqa: F401 — the studies draw on matplotlib.figure.Figure
    except ImportError:
        return [], NO_MATPLOTLIB
    saver = FigureSaver(ctx.out, study.dpi)
    try:
        note = study.figures(runs, ctx, saver)  # "" or why some figures are missing
    except Exception as e:  # noqa: BLE001 — a figure that cannot be drawn must not cost the report
        note = f"drawing the figures failed after {len(saver.paths)} of them: {e!r}"
    return saver.paths, note


def run_study(study: Study, out_dir, *, record: bool = True, progress: bool | None = None, figures: bool = True,
              workers: int = 1, **options) -> dict:
    """Run ``study`` into ``out_dir`` (created) and return its JSON-serialisable result."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    if record:
        (out / "recordings").mkdir(exist_ok=True)
    ctx = Context(out=out, record=record, show=sys.stderr.isatty() if progress is None else bool(progress),
                  options=options)
    wall0 = time.perf_counter()
    runs = _run_all(study, ctx, workers)
    return report_study(study, runs, ctx, figures=figures, wall0=wall0)


def report_study(study: Study, runs: dict[str, dict], ctx: Context, *, figures: bool = True,
                 wall0: float | None = None) -> dict:
    """The report stage of :func:`run_study` on finished run records: analysis → figures → CSVs → report.md →
    JSON-serialisable result.  Its own function so that the report of any set of records (failed, diverged,
    missing runs, rows only a full-length study produces) can be written without running the study."""
    study = replace(study, csvs=_ref(study.csvs), figures=_ref(study.figures), sections=_ref(study.sections))
    out = ctx.out
    wall0 = time.perf_counter() if wall0 is None else wall0
    ctx.analysis = study.analyse(runs, ctx)
    ctx.fig_paths, ctx.fig_note = _figures(study, runs, ctx, figures)
    ctx.files = study.csvs(runs, ctx)
    report = out / "report.md"
    env = provenance.environment()  # a process pool's workers are this machine and these packages too
    report.write_text("\n".join([*study.sections(runs, ctx), *environment_section(env)]), encoding="utf-8")
    result = {
        "out_dir": str(out), "report": str(report), "files": {**ctx.files, "report": str(report)},
        "figures": [str(p) for p in ctx.fig_paths], "figures_note": ctx.fig_note,
        "recordings": [r["recording"] for r in runs.values() if r["recording"]],
        "wall_time": time.perf_counter() - wall0,
        "runs": {rid: {k: r.get(k) for k in study.result_keys} for rid, r in runs.items()},
        **study.result(runs, ctx),
        "environment": env,
    }
    return clean(result)
