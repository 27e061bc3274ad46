"""Every section of every study's report, rendered from inputs that fill each of its tables.

A short study (the other tests') completes every case and leaves empty the tables that only a full-length
or a failing study fills: paper 004's PPF scaling events appear after 25 s and its large-case claims need
the 20–30 s window; failed, diverged and missing runs and a cross-check that raises appear only when
something goes wrong.  A formatting error in such a table waited for the full study (7 min for paper 004)
and then cost its report.  Here each study of the registry runs once, through its public function, with
tiny durations; its report is written from its real records reworked into a long study's, and written
again from those records degraded: a failing study's (failed, diverged, missing runs, every cross-check
raising), one in which no run completes, one in which no run moves — each time by the pipeline's own report
stage (:func:`mjatt.studies.pipeline.report_study`), which also writes the CSVs and the JSON-safe result.
"""

from __future__ import annotations

import copy
import csv
import importlib
import json
import math
import pkgutil
from dataclasses import dataclass, replace
from pathlib import Path

import pytest

import mjatt.vehicles
from mjatt.studies import STUDIES, StudyInfo, pipeline
from mjatt.studies.pipeline import Context, Study, run_case

#: each study's quickest options (CLI name → keyword options of its run function); two crazyflie seeds so
#: that its noise cases have a standard deviation
SHORT = {
    "satellite": {"duration": 0.5},
    "dual-loop": {"duration": 0.2, "crosscheck_duration": 0.1},
    "hinf": {"duration": 0.2, "crosscheck_duration": 0.1},
    "crazyflie": {"duration": 0.1, "seeds": (0, 1), "crosscheck_duration": 0.1},
    "hypersonic": {"duration": 0.05, "crosscheck_duration": 0.1},
}

CROSSCHECK_ERROR = "cross-check engine unavailable (test_study_reports)"


# ------------------------------------------------------------------ reworking real records
def _copy(runs: dict) -> dict:
    # the reworks replace top-level fields and metrics; the signals are shared and never written
    return {rid: {**r, "metrics": copy.deepcopy(r["metrics"])} for rid, r in runs.items()}


def _rerun(study: Study, ctx: Context, rid: str, extra: list[str]) -> dict:
    """The record of the study's own case ``rid`` run again with ``extra`` overrides."""
    case = next(c for c in study.plan(ctx) if c.id == rid)
    return run_case(replace(case, overrides=[*case.overrides, *extra]), None, study.measure, study.blank)


def _failed(study: Study, ctx: Context, rid: str) -> dict:
    # the record run_case writes for any failing case: here its scenario rejects an override
    return _rerun(study, ctx, rid, ["no_such_key=1"])


def _floats_to(v, to: float):
    """A metrics value with every float in it replaced by ``to``."""
    if isinstance(v, dict):
        return {k: _floats_to(x, to) for k, x in v.items()}
    if isinstance(v, list):
        return [_floats_to(x, to) for x in v]
    return to if isinstance(v, float) else v


def _diverged(r: dict) -> dict:
    """A run that diverged: its metrics NaN, as its last, exploding samples make them."""
    return {**r, "status": "diverged", "message": f"{r['id']}: state not finite at t = 0.0125 s (test)",
            "metrics": _floats_to(r["metrics"], math.nan)}


def _still(r: dict) -> dict:
    """A completed run that never moved: every float of its metrics 0."""
    return {**r, "metrics": _floats_to(r["metrics"], 0.0)}


def _crosscheck_engines():
    """(module, name) of every function that runs a vehicle's cross-check (``crosscheck_*``, ``compare_*``)."""
    for m in pkgutil.iter_modules(mjatt.vehicles.__path__):
        try:
            mod = importlib.import_module(f"mjatt.vehicles.{m.name}.crosscheck")
        except ModuleNotFoundError:
            continue
        for name, f in vars(mod).items():
            if callable(f) and getattr(f, "__module__", "") == mod.__name__ and name.startswith(
                    ("crosscheck_", "compare_")):
                yield mod, name


# ------------------------------------------------------------------ what only a long study has, per study
def _hypersonic_long(study: Study, ctx: Context, runs: dict) -> None:
    """The 40 s study: IPPDSC-NDO's PPF expands in the large case (real event rows: the study's own case with
    the PPF made to shrink at once, spread over the uncertainty window, one restore; more than the report's
    60 rows in all); every run reaches the window's end; PPSMC and PPDSC-NDO diverge in the large case;
    IPPDSC-NDO holds the command before the window except in the physical configuration."""
    tight = _rerun(study, ctx, "platform-deg/large/ippdsc", ["controller.lam=50.0", "duration=0.1"])
    assert tight["events"], "the tightened PPF no longer expands: find another way to real event rows"
    events = [{**e, "t": 20.5 + 0.8 * n + e["t"]} for n in range(10) for e in tight["events"]]
    events.append({**events[-1], "t": 28.24, "event": "restore", "k": 1.0})
    for rid, r in runs.items():
        config, case, law = rid.split("/")
        r["metrics"]["end_time"] = 40.0
        if (case, law) == ("small", "ippdsc"):
            r["metrics"].update(max_alpha_pre_window=0.05 if config == "physical-rad" else 0.001,
                                time_saturated=12.5)
        if (case, law) == ("large", "ippdsc"):
            r["events"] = events
        if case == "large" and law in ("ppsmc", "ppdsc"):
            runs[rid] = {**r, "status": "diverged", "message": f"{rid}: |alpha| > 45 deg at t = 24.1 s (test)"}


def _satellite_long(study: Study, ctx: Context, runs: dict) -> None:
    """The 200 s study: the PD settles within the 10 % band, the sgn laws chatter on their surface."""
    runs["pd/nominal"]["metrics"]["settling_time_10pct"] = 24.6
    for law in ("pd_smc", "pd_beta_smc"):
        runs[f"{law}/nominal"]["metrics"]["s_sign_changes_per_s"] = 48.0


def _crazyflie_long(study: Study, ctx: Context, runs: dict) -> None:
    """The 10 s step case: the step happens (the study's own step runs with the step moved to 20 ms: the
    settling and overshoot keys it adds) and every law settles, at about the same time."""
    for law, ts in (("pd", 2.4), ("smc", 2.6), ("lqr", 2.5)):
        runs[f"{law}/step"] = r = _rerun(study, ctx, f"{law}/step", ["reference.t_step=0.02"])
        assert "settling_3d" in r["metrics"], "the step no longer happens in the short run"
        r["metrics"]["settling_3d"] = ts


LONG = {"hypersonic": _hypersonic_long, "satellite": _satellite_long, "crazyflie": _crazyflie_long}


# ------------------------------------------------------------------ the long study, and the checks
@dataclass
class Long:
    """A study run through its public function with its report written from its records reworked into a long
    study's: the records, the options and what the report stage wrote."""

    info: StudyInfo
    study: Study
    options: dict
    runs: dict
    result: dict
    report: str

    def context(self, out: Path) -> Context:
        return Context(out=out, record=False, show=False, options=dict(self.options))


@pytest.fixture(scope="module", params=STUDIES, ids=lambda s: s.name)
def long(request, tmp_path_factory) -> Long:
    info = request.param
    assert info.name in SHORT, f"give {info.name} its short options in SHORT"
    seen = {}
    real = pipeline.report_study

    def as_long(study, runs, ctx, **kw):
        runs = _copy(runs)
        LONG.get(info.name, lambda *a: None)(study, ctx, runs)
        seen.update(study=study, options=dict(ctx.options), runs=runs)
        return real(study, runs, ctx, **kw)

    out = tmp_path_factory.mktemp(info.name)
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(pipeline, "report_study", as_long)
        # progress: the one-line note after each case is formatted too
        result = info.run(out, record=False, progress=True, figures=False, **SHORT[info.name])
    return Long(info, seen["study"], seen["options"], seen["runs"], result,
                (out / "report.md").read_text(encoding="utf-8"))


def _check(info: StudyInfo, study: Study, result: dict, runs: dict, report: str) -> None:
    """The JSON-safe result, rectangular CSVs, the reason of every run that did not complete, the progress
    notes (the pipeline writes one for each run with metrics) and the terminal summary."""
    text = json.dumps(result, allow_nan=False)
    assert {k: r["status"] for k, r in json.loads(text)["runs"].items()} == {k: r["status"] for k, r in runs.items()}
    for name, path in result["files"].items():
        if path.endswith(".csv"):
            with open(path, newline="", encoding="utf-8") as f:
                rows = list(csv.reader(f))
            assert rows and {len(row) for row in rows} == {len(rows[0])}, f"{name}: rows of different widths"
    plain = report.replace("\\|", "|")  # Markdown cells escape |
    for rid, r in runs.items():
        if r["status"] != "completed":
            assert r["message"] in plain, f"{rid} did not complete and the report does not say why"
    assert all(isinstance(study.progress(r), str) for r in runs.values() if r["metrics"])
    assert info.format(result)


def test_every_study_has_short_options():
    assert set(SHORT) == {s.name for s in STUDIES}


def test_report_of_a_long_study(long):
    _check(long.info, long.study, long.result, long.runs, long.report)


@pytest.fixture
def no_crosscheck(monkeypatch) -> list:
    """Every cross-check engine raises; the calls are listed."""
    called = []

    def unavailable(*a, **k):
        called.append(a)
        raise RuntimeError(CROSSCHECK_ERROR)

    for mod, name in _crosscheck_engines():
        monkeypatch.setattr(mod, name, unavailable)
    return called


def _report_of(long: Long, runs: dict, out: Path, called: list) -> None:
    result = pipeline.report_study(long.study, runs, long.context(out), figures=False)
    report = (out / "report.md").read_text(encoding="utf-8")
    _check(long.info, long.study, result, runs, report)
    assert not called or CROSSCHECK_ERROR in report


def test_report_of_a_failing_study(long, tmp_path, no_crosscheck):
    """Of the long study's records, in turn: kept, failed, diverged, missing."""
    ctx = long.context(tmp_path)
    runs = {}
    for i, (rid, r) in enumerate(_copy(long.runs).items()):
        if i % 4 == 0:
            runs[rid] = r
        elif i % 4 == 1:
            runs[rid] = _failed(long.study, ctx, rid)
        elif i % 4 == 2:
            runs[rid] = _diverged(r)
    _report_of(long, runs, tmp_path, no_crosscheck)


def test_report_when_no_run_moves(long, tmp_path, no_crosscheck):
    """Every run completes with all its metrics 0: every ratio of one run's figure to another's is 0/0."""
    _report_of(long, {rid: _still(r) for rid, r in _copy(long.runs).items()}, tmp_path, no_crosscheck)


def test_report_when_no_run_completes(long, tmp_path, no_crosscheck):
    """Every run in turn fails or diverges in its first control period (a real record: its rate limit made
    tiny; our measures then have no runner metrics beside them — where a vehicle has no such limit the run
    completes instead)."""
    ctx = long.context(tmp_path)
    runs = {rid: _rerun(long.study, ctx, rid, ["limits.max_rate=1e-9"]) if i % 2 == 0
            else _failed(long.study, ctx, rid) for i, rid in enumerate(long.runs)}
    _report_of(long, runs, tmp_path, no_crosscheck)
