"""The study pipeline (mjatt.studies): the shared report helpers, a failing case recorded without aborting
its study, and the registry that `mjatt compare` is generated from."""

from __future__ import annotations

import json

import pytest

from mjatt.cli import main
from mjatt.studies import FOLDERS, REGISTRY, STUDIES, StudyInfo
from mjatt.studies.pipeline import Case, Study, run_study
from mjatt.studies.report import clean, fmt, md_table, runs_section


def test_md_table_escapes_pipes_in_header_and_cells():
    text = md_table(["law", "max|e_α|"], [["PD", "|S_i(0)| = 2"]])
    lines = text.split("\n")
    assert lines[0] == "| law | max\\|e_α\\| |"
    assert lines[1] == "|---|---|"
    assert lines[2] == "| PD | \\|S_i(0)\\| = 2 |"
    # every row still has exactly two columns once escaped pipes are discounted
    assert all(line.replace("\\|", "").count("|") == 3 for line in lines)


def test_fmt_and_clean():
    assert fmt(None) == "–" and fmt(float("nan"), dash="—") == "—" and fmt(True) == "yes"
    assert fmt(1234.5678) == "1235" and fmt(0.0123456, 3) == "0.0123" and fmt("text") == "text"
    import numpy as np

    out = clean({"a": np.float64("nan"), "b": np.arange(2), "c": np.bool_(True)})
    assert out == {"a": None, "b": [0, 1], "c": True}
    json.dumps(out)


def _measure(case, scenario, r):
    return {"metrics": {"final": float(r.times[-1])}}


def _tiny_study(sections_seen):
    def plan(ctx):
        return [Case("ok/first", "satellite-pd", ["duration=0.05"], {"law": "pd"}),
                Case("broken/scenario", "no-such-scenario", [], {"law": "none"}),
                Case("broken/override", "satellite-pd", ["plant.no_such_key=1"], {"law": "pd"}),
                Case("ok/second", "satellite-pd", ["duration=0.02"], {"law": "pd"})]

    def sections(runs, ctx):
        sections_seen.append(dict(runs))
        return ["# tiny\n"] + runs_section(runs, ctx.record)

    return Study(plan=plan, measure=_measure, analyse=lambda runs, ctx: {"n": len(runs)},
                 csvs=lambda runs, ctx: {}, figures=None, sections=sections,
                 result=lambda runs, ctx: {"n": ctx.analysis["n"]},
                 result_keys=("law", "scenario", "status", "message", "metrics"))


def test_a_failing_case_is_recorded_and_the_study_completes(tmp_path):
    seen = []
    res = run_study(_tiny_study(seen), tmp_path, record=False, progress=False)
    runs = res["runs"]
    assert list(runs) == ["ok/first", "broken/scenario", "broken/override", "ok/second"]
    assert runs["ok/first"]["status"] == "completed" and runs["ok/second"]["status"] == "completed"
    assert runs["ok/second"]["metrics"]["final"] == pytest.approx(0.02)
    for rid in ("broken/scenario", "broken/override"):
        assert runs[rid]["status"] == "error" and runs[rid]["message"] and runs[rid]["metrics"] == {}
    assert res["n"] == 4
    report = (tmp_path / "report.md").read_text(encoding="utf-8")
    assert "broken/scenario" in report and "error:" in report and "Recordings were not written" in report
    assert res["figures"] == [] and res["figures_note"]
    json.dumps(res)


def test_report_and_result_say_what_the_runs_ran_on(tmp_path):
    from mjatt import provenance

    res = run_study(_tiny_study([]), tmp_path, record=False, progress=False)
    env = provenance.environment()
    assert res["environment"] == env
    report = (tmp_path / "report.md").read_text(encoding="utf-8")
    section = report.split("\n## Environment\n", 1)[1]  # after the study's own sections
    assert report.index("## Runs") < report.index("## Environment")
    assert f"| numpy SIMD | {env['numpy_simd']} |" in section and f"| MuJoCo | {env['mujoco']} |" in section


def test_a_measurement_that_raises_is_recorded(tmp_path):
    def bad_measure(case, scenario, r):
        raise RuntimeError("analysis of this run failed")

    st = _tiny_study([])
    st.measure = bad_measure
    res = run_study(st, tmp_path, record=False, progress=False)
    assert {r["status"] for r in res["runs"].values()} == {"error"}
    assert "analysis of this run failed" in res["runs"]["ok/first"]["message"]


def test_registry_has_a_descriptor_per_folder():
    assert len(STUDIES) == len(FOLDERS) == 5
    assert list(REGISTRY) == ["satellite", "dual-loop", "hinf", "crazyflie", "hypersonic"]
    papers = {s.paper for s in STUDIES}
    assert papers == {"000", "001", "002", "003", "004"}
    for s in STUDIES:
        assert isinstance(s, StudyInfo) and s.title and s.module.startswith("mjatt.studies.")
        assert callable(s._get(s.run_function)) and callable(s._get(s.format_function))


def test_compare_help_and_bad_name_list_every_study(capsys):
    with pytest.raises(SystemExit):
        main(["compare", "--help"])
    help_text = capsys.readouterr().out
    for s in STUDIES:
        assert f"{s.name} (paper {s.paper})" in help_text
    assert main(["compare", "no-such-study"]) == 2
    err = capsys.readouterr().err
    assert "allowed: " + ", ".join(REGISTRY) in err
