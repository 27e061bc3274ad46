"""Monte Carlo sweeps (mjatt.sweep): spec validation, deterministic per-case inputs, identical results
from every backend, resume after a kill, failing cases, the summary."""

from __future__ import annotations

import contextlib
import io
import json
import math
import shlex
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from mjatt import sweep as sw
from mjatt.progress import CountProgress
from mjatt.rotations import error_angle, qconj, qmul
from mjatt.scenario import ScenarioError, load_scenario

BASE = {"base": "satellite-pd", "seed": 3, "overrides": ["duration=5"],
        "success": "final_error_angle < 80 and peak_torque < 40",
        "dispersions": {"inertia_scale": {"low": [0.8, 0.8, 0.8], "high": [1.2, 1.2, 1.2]},
                        "attitude": {"kind": "cone", "half_angle_deg": 30.0},
                        "disturbance_seed": True,
                        "controller.kp": {"low": 0.5, "high": 2.0, "scale": "log", "relative": True}}}


def spec_of(cases=4, **over):
    data = json.loads(json.dumps(BASE))
    data["cases"] = cases
    data.update(over)
    return sw.sweep_from_dict(data, source="t.toml")


def table(out: Path) -> list[dict]:
    pq = pytest.importorskip("pyarrow.parquet")
    rows = pq.read_table(out / "results.parquet").to_pylist()
    for r in rows:
        r.pop("wall_time")
    return rows


def same(a: list[dict], b: list[dict]) -> bool:
    """Bit-for-bit equal tables (NaN equal to NaN)."""
    def key(v):
        return ("nan",) if isinstance(v, float) and math.isnan(v) else v
    return [{k: key(v) for k, v in r.items()} for r in a] == [{k: key(v) for k, v in r.items()} for r in b]


# ------------------------------------------------------------------ the spec
@pytest.mark.parametrize("change, match", [
    ({"cases": 0}, r"t\.toml: cases = 0 is not allowed: expected an integer >= 1"),
    ({"seed": -1}, r"seed = -1 is not allowed"),
    ({"backnd": "ray"}, r"unknown key 'backnd' \(did you mean 'backend'\?\)"),
    ({"backend": "dask"}, r"backend = 'dask' is not allowed: expected one of 'serial', 'local', 'ray'"),
    ({"address": "auto"}, r"address = 'auto' is not allowed with backend = 'local'"),
    ({"base": "satellite-pdd"}, r"base = 'satellite-pdd'.*unknown scenario"),
    ({"overrides": ["duration=-1"]}, r"duration = -1"),
    ({"success": "final_error < 1"}, r"unknown metric 'final_error' \(did you mean 'final_error_angle'\?\)"),
    ({"success": "__import__('os').system('true')"}, r"success = .* is not allowed: cannot read"),
    ({"success": "status == 'done'"}, r"status 'done' does not exist"),
    ({"success": "settling_time < 'x'"}, r"settling_time compares with a number"),
    ({"success": [{"metric": "settling_time", "op": "=<", "value": 1}]}, r"success\[0\] = .* op one of"),
    ({"worst": {"metric": "nope"}}, r"worst\.metric = 'nope' is not a metric"),
    ({"results": "xlsx"}, r"results = 'xlsx' is not allowed"),
    ({"dispersions": {"controller.kpp": {"low": 1.0, "high": 2.0}}},
     r'dispersions\."controller\.kpp": the low 1\.0 gives an invalid scenario: unknown key controller\.kpp'),
    ({"dispersions": {"controller.kp": {"low": -1.0, "high": 2.0}}}, r"the low -1\.0 gives an invalid scenario"),
    ({"dispersions": {"controller.kp": {"low": 0.0, "high": 2.0, "scale": "log"}}}, r"expected low > 0 with scale = 'log'"),
    ({"dispersions": {"controller.kp": {"low": 2.0, "high": 1.0}}}, r"expected high >= low"),
    ({"dispersions": {"controller.kp": {"low": 1.0, "high": 2.0, "scal": "log"}}}, r"unknown key .*scal.*did you mean 'scale'"),
    ({"dispersions": {"attitude": {"kind": "cone", "half_angle_deg": 200}}}, r"half_angle_deg = 200 is not allowed"),
    ({"dispersions": {"attitude": {"kind": "gaussian"}}}, r"dispersions\.attitude = .* is not allowed"),
    ({"dispersions": {"disturbances[0].sigma": {"low": 0.0, "high": 1.0}}}, r"the base scenario has no disturbances"),
    ({"dispersions": {"inertia_scale": {"low": 0.8, "high": 1.2}}}, r"plant\.inertia_scale = 0\.8 is not allowed"),
    ({"dispersions": {"inertia_scale": {"low": [0.8] * 3, "high": [1.2] * 3},
                      "plant.inertia_scale": {"values": [[1.0, 1.0, 1.0]]}}}, r"both set plant\.inertia_scale"),
    ({"dispersions": {"saturation": {"values": [True, 1.0]}}}, r"values of one type"),
])
def test_spec_errors_name_file_key_value_and_what_is_allowed(change, match):
    data = {"base": "satellite-pd", "cases": 2, **change}
    with pytest.raises(ScenarioError, match=match):
        sw.sweep_from_dict(data, source="t.toml")


def test_spec_file_relative_base_and_unquoted_dotted_keys(tmp_path):
    (tmp_path / "mine.toml").write_text('extends = "satellite-pd"\nduration = 5.0\n')
    (tmp_path / "s.toml").write_text('base = "mine.toml"\ncases = 2\n[dispersions]\n'
                                     'controller.kp = { low = 10.0, high = 20.0 }\n')
    spec = sw.load_sweep(tmp_path / "s.toml")
    assert Path(spec.base_ref) == (tmp_path / "mine.toml").resolve()
    assert [d.target for d in spec.dispersions] == ["controller.kp"]  # TOML's nested table, read as one key
    (tmp_path / "bad.toml").write_text("base = [")
    with pytest.raises(ScenarioError, match=r"bad\.toml: not valid TOML"):
        sw.load_sweep(tmp_path / "bad.toml")


def test_a_cases_scenario_is_what_load_scenario_builds_from_the_base_and_its_overrides(tmp_path):
    """The spec reads the base file's table once and builds each case from a copy of it: every case equals
    load_scenario of the base with the case's overrides (a file with an extends chain and a law override,
    cases in any order), and no case's overrides leak into the table the next case starts from."""
    (tmp_path / "mine.toml").write_text('extends = "satellite-pd"\nduration = 5.0\n[controller]\nkd = [3.0, 3.0, 3.0]\n')
    data = json.loads(json.dumps(BASE))
    data.update(base=str(tmp_path / "mine.toml"), cases=6, overrides=["duration=4", "controller.kp=[9, 9, 9]"])
    spec = sw.sweep_from_dict(data, source="t.toml")
    for i in (3, 0, 5, 0):
        alone = load_scenario(spec.base_ref, overrides=spec.all_overrides(spec.case(i)))
        assert spec.scenario(i).raw == alone.raw, f"case {i}"
    assert spec.scenario(1).raw != spec.scenario(2).raw  # the cases differ (their dispersions), each as alone
    assert spec.scenario(0).raw["controller"]["kd"] == [3.0, 3.0, 3.0]


def test_shipped_example_sweep_validates_and_ray_missing_is_bad_input(monkeypatch, tmp_path):
    spec = sw.load_sweep(Path(__file__).resolve().parent.parent / "examples" / "sweep-satellite-pd.toml")
    assert spec.cases == 200 and spec.scenario(0).duration == 50.0
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray → ImportError
    with pytest.raises(ScenarioError, match=r"backend = 'ray' needs Ray, which is not installed: pip install 'mjatt\[ray\]'"):
        sw.run_sweep(spec_of(), tmp_path, backend="ray")
    with pytest.raises(ScenarioError, match=r"--address 'auto' is not allowed with backend 'local'"):
        sw.run_sweep(spec_of(), tmp_path, address="auto")


def test_criterion_language():
    c = sw.parse_criterion("(final_error_angle < 0.1 or settling_time <= 30) and not peak_torque > 5")
    assert c.holds("completed", {"final_error_angle": 0.05, "settling_time": None, "peak_torque": 1.0})
    assert c.holds("completed", {"final_error_angle": 1.0, "settling_time": 30.0, "peak_torque": 1.0})
    assert not c.holds("completed", {"final_error_angle": 1.0, "settling_time": math.nan, "peak_torque": 1.0})
    assert not c.holds("completed", {"final_error_angle": 0.0, "peak_torque": 6.0})
    assert not c.success("diverged", {"final_error_angle": 0.0, "peak_torque": 1.0})  # completed is implicit
    assert sw.parse_criterion("status != 'error'").holds("diverged", {})
    assert sw.parse_criterion("settling_time < inf").comparisons() == [("settling_time", "<", math.inf)]
    for bad in ("", "final_error_angle <", "final_error_angle < 1 final_error_angle", "(itae_q < 1",
                "itae_q < 1 and", "os.system('x')"):
        with pytest.raises(ScenarioError):
            sw.parse_criterion(bad)


# ------------------------------------------------------------------ per-case inputs
def test_case_inputs_deterministic_order_free_and_within_the_dispersions():
    a, b = spec_of(cases=40), spec_of(cases=40)
    forward = [a.case(i) for i in range(40)]
    backward = [b.case(i) for i in reversed(range(40))][::-1]
    assert forward == backward
    assert forward[0] != forward[1]
    base = load_scenario("satellite-pd")
    for c in forward:
        sc = a.scenario(c.index)
        assert all(0.8 <= s <= 1.2 for s in sc.plant["inertia_scale"])
        ratio = np.array(sc.controller["kp"]) / np.array(base.controller["kp"])
        assert np.allclose(ratio, ratio[0]) and 0.5 <= ratio[0] <= 2.0  # one relative factor, log-uniform
        angle = math.degrees(error_angle(qmul(qconj(np.array(base.initial["quat"])), np.array(sc.initial["quat"]))))
        assert angle <= 30.0 + 1e-9 and abs(angle - c.inputs["initial.angle_from_base_deg"]) < 1e-9
        assert sc.seed == c.inputs["seed"]
    # another dispersion, or another master seed: the existing keys keep / change their draws
    more = spec_of(cases=40, dispersions={**BASE["dispersions"], "controller.kd": {"low": 50.0, "high": 60.0}})
    assert all(more.case(i).inputs["plant.inertia_scale[0]"] == forward[i].inputs["plant.inertia_scale[0]"]
               for i in range(40))
    assert spec_of(cases=40, seed=4).case(0).inputs != forward[0].inputs
    uni = spec_of(dispersions={"attitude": {"kind": "uniform"}})
    angles = [uni.case(i).inputs["initial.angle_from_base_deg"] for i in range(200)]
    assert max(angles) > 120 and np.median(angles) > 90  # Haar: median rotation angle ≈ 126°


def test_disturbance_key_and_values_dispersions():
    spec = sw.sweep_from_dict({"base": "satellite-pd-disturbance", "cases": 6, "overrides": ["duration=5"],
                               "dispersions": {"disturbances[0].sigma": {"low": [0.0, 0.0, 0.0], "high": [0.01, 0.02, 0.03]},
                                               "saturation": {"values": [True, False]}}}, source="t.toml")
    sats = set()
    for i in range(6):
        sc = spec.scenario(i)
        sig = sc.disturbances[0]["sigma"]
        assert all(0 <= s <= h for s, h in zip(sig, (0.01, 0.02, 0.03)))
        assert sc.disturbances[1:] == spec.base_raw["disturbances"][1:]
        sats.add(sc.saturation)
    assert sats == {True, False}


# ------------------------------------------------------------------ backends: identical results
@pytest.fixture(scope="module")
def serial_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("serial")
    return out, sw.run_sweep(spec_of(), out, backend="serial")


def test_serial_and_local_two_workers_identical_bit_for_bit(serial_run, tmp_path):
    from mjatt import provenance

    out_s, summary_s = serial_run
    summary_l = sw.run_sweep(spec_of(), tmp_path, backend="local", workers=2)
    assert summary_l["run"]["workers"] == 2 and summary_l["run"]["computed"] == 4
    assert summary_l["results_digest"] == summary_s["results_digest"]
    assert same(table(tmp_path), table(out_s))
    # each worker stamped its cases with what it ran on: this machine, these packages
    stamps = {r["environment"] for r in sw.read_cases(tmp_path / "cases.jsonl").values()}
    assert stamps == {provenance.fingerprint(provenance.environment())}


def test_ray_and_serial_identical_bit_for_bit(serial_run, tmp_path):
    pytest.importorskip("ray")
    out_s, summary_s = serial_run
    summary_r = sw.run_sweep(spec_of(), tmp_path, backend="ray", workers=2)
    assert summary_r["run"]["backend"] == "ray"
    assert summary_r["results_digest"] == summary_s["results_digest"]
    assert same(table(tmp_path), table(out_s))


def test_rerun_command_reproduces_a_case_alone(serial_run, tmp_path):
    from mjatt import cli

    out, _ = serial_run
    spec = spec_of()
    row = sw.read_cases(out / "cases.jsonl")[2]
    argv = shlex.split(sw.rerun_command(spec, 2, out=str(tmp_path / "c2.rrd")))
    assert argv[:3] == ["mjatt", "run", "satellite-pd"]
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert cli.main(argv[1:] + ["--json"]) == 0
    assert json.loads(buf.getvalue())["metrics"] == row["metrics"]  # NaN → null on both sides
    assert sw.run_case(spec, 2).metrics["itae_q"] == row["metrics"]["itae_q"]


# ------------------------------------------------------------------ summary and files
def test_summary_contents(serial_run):
    out, s = serial_run
    rows = table(out)
    assert [r["case"] for r in rows] == [0, 1, 2, 3]
    assert {"plant.inertia_scale[0]", "initial.quat.w", "seed", "controller.kp[0]", "itae_q", "settling_time",
            "success", "status", "overrides"} <= set(rows[0])
    assert s["complete"] and s["done"] == 4 and s["status_counts"] == {"completed": 4, "diverged": 0, "error": 0}
    n_ok = sum(r["success"] for r in rows)
    assert s["success"] == {"criterion": "final_error_angle < 80 and peak_torque < 40",
                            "rule": "status is 'completed' and the criterion holds",
                            "count": n_ok, "rate": n_ok / 4, "of": 4}
    fea = np.array([r["final_error_angle"] for r in rows])
    assert s["metrics"]["final_error_angle"]["p50"] == float(np.percentile(fea, 50))
    assert s["metrics"]["settling_time"]["nan"] == 4  # 5 s runs do not settle
    worst = s["worst"]
    assert worst["metric"] == "final_error_angle" and worst["order"] == "max"
    ranked = sorted(rows, key=lambda r: (r["success"], -r["final_error_angle"]))
    assert [c["case"] for c in worst["cases"]] == [r["case"] for r in ranked]
    assert worst["cases"][0]["seed"]["master"] == 3 and worst["cases"][0]["command"].startswith("mjatt run satellite-pd")
    md = (out / "summary.md").read_text()
    assert "final_error_angle < 80" in md and "mjatt run satellite-pd --set duration=5" in md
    assert json.loads((out / "summary.json").read_text())["results_digest"] == s["results_digest"]
    assert {Path(p).name for p in s["files"]["plots"]} == {"metrics_hist.png", "success_vs_inputs.png"}
    assert all(Path(p).stat().st_size > 1000 for p in s["files"]["plots"])
    assert "success" in sw.format_summary(s) and "cases/min" in sw.format_summary(s)


def test_summary_says_what_it_ran_on_and_which_cases_ran_elsewhere(serial_run, tmp_path):
    from mjatt import provenance

    out, s = serial_run
    env = provenance.environment()
    assert s["environment"] == env and json.loads((out / "summary.json").read_text())["environment"] == env
    assert f"- environment: {provenance.summary(env)}\n" in (out / "summary.md").read_text()
    assert f"\nenvironment: {provenance.summary(env)}\n" in sw.format_summary(s)
    assert not any("environment" in n for n in s["notes"])
    # a resumed sweep whose earlier cases ran elsewhere (case 1) or under an older mjatt (case 2) says so
    lines = [json.loads(ln) for ln in (out / "cases.jsonl").read_text().splitlines()]
    lines[1]["environment"] = "0123456789ab"
    del lines[2]["environment"]
    (tmp_path / "sweep.json").write_text((out / "sweep.json").read_text())
    (tmp_path / "cases.jsonl").write_text("".join(json.dumps(r) + "\n" for r in lines))
    again = sw.run_sweep(spec_of(), tmp_path, backend="serial")
    assert again["run"]["computed"] == 0 and again["results_digest"] == s["results_digest"]
    notes = [n for n in again["notes"] if "environment" in n or "older mjatt" in n]
    assert len(notes) == 2 and notes[0].startswith("1 of 4 cases ran in another environment than this run's")
    assert notes[1].startswith("1 of 4 cases were computed by an older mjatt")


def test_csv_results_record_and_progress_bar(tmp_path):
    stream = io.StringIO()
    stream.isatty = lambda: True  # the bar draws only on a terminal
    spec = spec_of(cases=2, results="csv")
    bar = CountProgress(2, 0, None, stream=stream)
    bar.update(1, 0, force=True)
    assert "1/2 cases" in stream.getvalue() and "cases/min" in stream.getvalue() and "ETA" in stream.getvalue()
    s = sw.run_sweep(spec, tmp_path, backend="serial", record=True, progress=False)
    import csv

    rows = list(csv.DictReader((tmp_path / "results.csv").open()))
    assert [r["case"] for r in rows] == ["0", "1"] and rows[0]["settling_time"] == "nan"
    assert sorted(p.name for p in (tmp_path / "recordings").iterdir()) == ["case-00000.rrd", "case-00001.rrd"]
    assert s["files"]["recordings"] == str(tmp_path / "recordings")


# ------------------------------------------------------------------ failures
def test_failing_cases_are_recorded_and_the_sweep_completes(tmp_path, monkeypatch):
    import mjatt.runner

    spec = spec_of(cases=6, dispersions={"controller.kp": {"values": [16.6, 1e6]}})
    real = mjatt.runner.simulate

    def flaky(scenario, **kw):
        if scenario.controller["kp"][0] == 16.6 and scenario.seed == 0 and not flaky.raised:
            flaky.raised = True
            raise RuntimeError("controller blew a fuse")
        return real(scenario, **kw)

    flaky.raised = False
    monkeypatch.setattr(mjatt.runner, "simulate", flaky)
    s = sw.run_sweep(spec, tmp_path, backend="serial", engine="single")  # (the single runs' failure path)
    rows = sw.read_cases(tmp_path / "cases.jsonl")
    by_status = {st: [i for i, r in rows.items() if r["status"] == st] for st in ("completed", "diverged", "error")}
    assert len(rows) == 6 and s["complete"]
    assert len(by_status["error"]) == 1 and len(by_status["diverged"]) >= 1
    assert rows[by_status["error"][0]]["message"] == "RuntimeError: controller blew a fuse"
    div = rows[by_status["diverged"][0]]
    assert div["inputs"]["controller.kp"] == 1e6 and "diverged" in div["message"]
    assert s["status_counts"]["error"] == 1 and s["success"]["count"] <= len(by_status["completed"])
    assert [c["status"] for c in s["worst"]["cases"][:1 + len(by_status["diverged"])]] == \
        ["error"] + ["diverged"] * len(by_status["diverged"])  # failures listed first


def test_the_batched_engine_gives_the_single_runs_results_bit_for_bit(tmp_path):
    """engine = "batch" (the default) and engine = "single" give the same rows (the results digest), cases
    that diverge included; each row says how it stepped, and the summary how many batches ran."""
    spec = spec_of(cases=6, dispersions={"controller.kp": {"values": [16.6, 1e6]},
                                         "inertia_scale": {"low": [0.8] * 3, "high": [1.2] * 3}})
    b = sw.run_sweep(spec, tmp_path / "b", backend="serial")
    s = sw.run_sweep(spec, tmp_path / "s", backend="serial", engine="single")
    assert b["results_digest"] == s["results_digest"]
    assert b["run"]["engine"] == "batch" and b["run"]["batches"] == 1 and s["run"]["engine"] == "single"
    rows = sw.read_cases(tmp_path / "b" / "cases.jsonl")
    assert {r["status"] for r in rows.values()} == {"completed", "diverged"}
    assert {r["engine"] for r in rows.values()} == {"batch, one law evaluation per period"}
    assert {r["engine"] for r in sw.read_cases(tmp_path / "s" / "cases.jsonl").values()} == {"single"}


def test_a_case_whose_law_raises_gives_the_same_row_batched_and_alone(tmp_path, monkeypatch):
    """A law that raises in one case (the PD^β law runs case by case in a batch): that case's row is
    "error" with the exception, as alone, and the others are untouched (the same digest both ways)."""
    from mjatt.runner import VehicleRun

    spec = sw.sweep_from_dict({"base": "satellite-pd-beta", "cases": 3, "seed": 2, "overrides": ["duration=1"],
                               "dispersions": {"attitude": {"kind": "uniform"}}}, source="t.toml")
    w = spec.case(1).inputs["initial.quat.w"]
    real = VehicleRun.sample

    def sample(self, data, k, t):
        if k == 30 and self.scenario.initial["quat"][0] == w:
            raise ZeroDivisionError("the law divided by zero")
        return real(self, data, k, t)

    monkeypatch.setattr(VehicleRun, "sample", sample)
    b = sw.run_sweep(spec, tmp_path / "b", backend="serial")
    s = sw.run_sweep(spec, tmp_path / "s", backend="serial", engine="single")
    rows = sw.read_cases(tmp_path / "b" / "cases.jsonl")
    assert [rows[i]["status"] for i in range(3)] == ["completed", "error", "completed"]
    assert rows[1]["message"] == "ZeroDivisionError: the law divided by zero" and rows[1]["metrics"] == {}
    assert b["results_digest"] == s["results_digest"]


def test_worst_record_writes_the_worst_cases_alone_as_intact_recordings(tmp_path):
    from mjatt.inspect import read_recording

    spec = spec_of(cases=5, worst={"metric": "final_error_angle", "count": 2, "record": True})
    s = sw.run_sweep(spec, tmp_path, backend="serial")
    paths = [c["recording"] for c in s["worst"]["cases"]]
    assert [Path(p).name for p in paths] == [f"case-{c['case']:05d}.rrd" for c in s["worst"]["cases"]]
    assert sorted(p.name for p in (tmp_path / "recordings").iterdir()) == sorted(Path(p).name for p in paths)
    rows = sw.read_cases(tmp_path / "cases.jsonl")
    for c, p in zip(s["worst"]["cases"], paths):
        rec = read_recording(p)
        assert rec.integrity == "intact" and rec.run_info["status"] == rows[c["case"]]["status"]
    assert not any("does not reproduce" in n for n in s["notes"])


def test_named_cases_come_out_as_recordings_of_their_runs_alone(tmp_path, monkeypatch):
    """record_cases (and --record-case) name cases to record: each is re-run alone after the batched sweep,
    written once even when it is a worst case too, and equals its row (status, message, metrics)."""
    from mjatt.inspect import read_recording
    from mjatt.sweeps import run as sweep_run

    calls = []
    real = sweep_run.record_alone
    monkeypatch.setattr(sweep_run, "record_alone", lambda *a: calls.append(a[2]) or real(*a))
    spec = spec_of(cases=5, worst={"count": 1, "record": True}, record_cases=[3, 0, 3])
    assert spec.record_cases == (3, 0)
    part = sw.run_sweep(spec, tmp_path, backend="serial", limit=2)  # cases 0 and 1 only
    assert [c["case"] for c in part["recorded"]] == [0] and any("case 3 of record_cases is not computed yet" in n
                                                                for n in part["notes"])
    calls.clear()
    s = sw.run_sweep(spec, tmp_path, backend="serial", record_cases=[4, 0])
    worst = s["worst"]["cases"][0]["case"]
    assert [c["case"] for c in s["recorded"]] == [3, 0, 4]
    assert sorted(calls) == sorted({worst, 3, 0, 4})  # a worst case that is named too is re-run once
    rows = sw.read_cases(tmp_path / "cases.jsonl")
    assert all(r["engine"].startswith("batch") for r in rows.values())
    for c in s["recorded"]:
        rec = read_recording(c["recording"])
        assert c["same"] and rec.integrity == "intact" and rec.run_info["status"] == rows[c["case"]]["status"]
        assert Path(c["recording"]).name == f"case-{c['case']:05d}.rrd"
    text = sw.format_summary(s)
    assert "cases recorded by name (record_cases):" in text and "case-00004.rrd" in text
    assert "case-00003.rrd" in (tmp_path / "summary.md").read_text()


@pytest.mark.parametrize("value, match", [
    ([7], r"t\.toml: record_cases: case 7 is not allowed: this sweep's cases are 0 to 4"),
    ("0", r"record_cases = '0' is not allowed: expected a list of case numbers"),
    ([True], r"expected a list of case numbers"),
])
def test_record_cases_outside_the_sweep_are_refused(value, match):
    with pytest.raises(ScenarioError, match=match):
        spec_of(cases=5, record_cases=value)


def test_record_case_on_the_command_line_outside_the_sweep_is_one_line_exit_2(tmp_path):
    spec_path = tmp_path / "s.toml"
    spec_path.write_text('base = "satellite-pd"\ncases = 3\noverrides = ["duration=1"]\n')
    p = _mjatt("sweep", str(spec_path), "--out", str(tmp_path / "out"), "--record-case", "3")
    assert p.returncode == 2 and p.stderr.strip().count("\n") == 0, p.stderr
    assert "--record-case: case 3 is not allowed: this sweep's cases are 0 to 2" in p.stderr


# ------------------------------------------------------------------ resume
def test_resume_skips_finished_cases_and_equals_an_uninterrupted_run(serial_run, tmp_path):
    out_s, summary_s = serial_run
    first = sw.run_sweep(spec_of(), tmp_path, backend="serial", limit=2)
    assert not first["complete"] and first["done"] == 2
    before = (tmp_path / "cases.jsonl").read_bytes()
    with open(tmp_path / "cases.jsonl", "ab") as f:
        f.write(b'{"case": 2, "status": "compl')  # a write cut short by a kill
    second = sw.run_sweep(spec_of(), tmp_path, backend="local", workers=2)
    assert second["run"]["reused"] == 2 and second["run"]["computed"] == 2
    after = (tmp_path / "cases.jsonl").read_bytes()
    assert after.startswith(before) and after.count(b"\n") == 4  # kept, not recomputed; the cut line gone
    assert second["results_digest"] == summary_s["results_digest"] and same(table(tmp_path), table(out_s))
    again = sw.run_sweep(spec_of(), tmp_path, backend="serial")
    assert again["run"]["computed"] == 0 and (tmp_path / "cases.jsonl").read_bytes() == after
    more = sw.run_sweep(spec_of(cases=5), tmp_path, backend="serial")  # more cases: only the new one runs
    assert more["run"]["computed"] == 1 and more["done"] == 5
    with pytest.raises(ScenarioError, match=r"holds the cases of another sweep .*changed: seed"):
        sw.run_sweep(spec_of(seed=9), tmp_path, backend="serial")


@pytest.mark.parametrize("engine", ["single", "batch"])
def test_resume_after_killing_the_process(tmp_path, engine, monkeypatch):
    """Killed after two cases are on disk, the same command computes only the rest.  Batched, a memory budget
    of 3 MiB (MJATT_BATCH_MEMORY; one worker) makes batches of two cases (~1.2 MB each: a window of samples
    and what a case holds besides, :func:`mjatt.batch.cases_per_batch`)."""
    spec_path = tmp_path / "kill.toml"
    spec_path.write_text(f'base = "satellite-pd"\ncases = 6\nseed = 5\noverrides = ["duration=20"]\n'
                         f'backend = "serial"\nengine = "{engine}"\n[dispersions]\nattitude = {{ kind = "uniform" }}\n')
    monkeypatch.setenv("MJATT_BATCH_MEMORY", "3M")
    out = tmp_path / "out"
    code = "import sys; from mjatt.sweep import run_sweep; run_sweep(sys.argv[1], sys.argv[2])"
    p = subprocess.Popen([sys.executable, "-c", code, str(spec_path), str(out)])
    cases = out / "cases.jsonl"
    deadline = time.time() + 60
    while time.time() < deadline and p.poll() is None:
        if cases.exists() and cases.read_bytes().count(b"\n") >= 2:
            break
        time.sleep(0.02)
    p.send_signal(signal.SIGKILL)
    p.wait()
    done = sw.read_cases(cases)
    assert 2 <= len(done) < 6, "the sweep finished before it could be killed"
    before = {i: json.dumps(r) for i, r in done.items()}
    resumed = sw.run_sweep(spec_path, out)
    assert resumed["run"]["reused"] == len(done) and resumed["run"]["computed"] == 6 - len(done)
    rows = sw.read_cases(cases)
    assert all(json.dumps(rows[i]) == before[i] for i in before)  # same wall_time: not recomputed
    fresh = sw.run_sweep(spec_path, tmp_path / "fresh")
    assert resumed["results_digest"] == fresh["results_digest"]
    if engine == "batch":
        assert fresh["run"]["batches"] == 3


def test_a_worker_killed_mid_sweep_loses_no_case(tmp_path):
    import multiprocessing
    import os
    import threading

    spec = spec_of(cases=4, overrides=["duration=10"])
    result = {}
    th = threading.Thread(target=lambda: result.update(s=sw.run_sweep(spec, tmp_path / "local", backend="local",
                                                                         workers=2)))
    th.start()
    cases = tmp_path / "local" / "cases.jsonl"
    deadline = time.time() + 60
    while time.time() < deadline and not (cases.exists() and cases.read_bytes().count(b"\n") >= 1):
        time.sleep(0.02)
    workers = multiprocessing.active_children()
    assert workers, "no worker process to kill"
    os.kill(workers[0].pid, signal.SIGKILL)
    th.join(600)  # the suspects re-run one by one in fresh workers: ~12 s alone, 2 min seen under the suite's load
    assert not th.is_alive(), "the sweep did not end after its worker was killed"
    s = result["s"]
    assert s["status_counts"] == {"completed": 4, "diverged": 0, "error": 0}  # in-flight cases were re-run
    assert s["results_digest"] == sw.run_sweep(spec, tmp_path / "serial", backend="serial")["results_digest"]


# ------------------------------------------------------------------ faults of the machine
def _mjatt(*args, preexec_fn=None, env=None, timeout=300):
    return subprocess.run([sys.executable, "-m", "mjatt.cli", *args], capture_output=True, text=True,
                          preexec_fn=preexec_fn, env=env, timeout=timeout)


def _file_size_limit(limit):
    import resource

    def set_limit():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # then a write past the limit fails with EFBIG
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
    return set_limit


@pytest.mark.parametrize("backend", ["serial", "local"])
def test_a_full_output_folder_is_exit_4_keeps_whole_cases_and_resumes(tmp_path, backend):
    """Before: ``internal error: OSError: [Errno 28] No space left on device``, exit 3.  A file size limit
    stands in for the full disk (the same failed write, EFBIG instead of ENOSPC)."""
    spec_path = tmp_path / "full.toml"
    spec_path.write_text(f'base = "satellite-pd"\ncases = 12\nseed = 5\noverrides = ["duration=2"]\n'
                         f'backend = "{backend}"\nworkers = 2\n[dispersions]\nattitude = {{ kind = "uniform" }}\n')
    out = tmp_path / "out"
    p = _mjatt("sweep", str(spec_path), "--out", str(out), preexec_fn=_file_size_limit(4000))
    lines = p.stderr.strip().splitlines()
    assert p.returncode == 4, p.stderr
    assert "Traceback" not in p.stderr and "cannot write case" in lines[-1] and "the file size limit" in lines[-1]
    data = (out / "cases.jsonl").read_bytes()
    kept = sw.read_cases(out / "cases.jsonl")
    assert data.endswith(b"\n") and data.count(b"\n") == len(kept) and 0 < len(kept) < 12  # whole lines only
    assert f"the {len(kept)} cases written before it are kept" in lines[-1]
    resumed = sw.run_sweep(spec_path, out, progress=False)
    assert resumed["run"]["reused"] == len(kept) and resumed["run"]["computed"] == 12 - len(kept)
    assert resumed["results_digest"] == sw.run_sweep(spec_path, tmp_path / "fresh", progress=False)["results_digest"]


def test_a_summary_that_cannot_be_written_is_exit_4_and_the_cases_are_kept(tmp_path, monkeypatch):
    import errno

    from mjatt.errors import OutputWriteError

    spec = spec_of(cases=2, backend="serial")
    real = Path.write_text

    def full(self, *a, **k):
        if self.name.startswith("summary"):
            raise OSError(errno.ENOSPC, "No space left on device")
        return real(self, *a, **k)

    monkeypatch.setattr(Path, "write_text", full)
    with pytest.raises(OutputWriteError, match=r"summary\.json: cannot write it: the disk is full; every finished "
                                               r"case is kept in .*cases\.jsonl"):
        sw.run_sweep(spec, tmp_path, progress=False)
    assert len(sw.read_cases(tmp_path / "cases.jsonl")) == 2
    assert not list(tmp_path.glob("*.tmp"))


@pytest.mark.slow
def test_a_ray_that_cannot_start_ends_in_bounded_time_with_one_line(tmp_path):
    """Before: under ``ulimit -v 8000000`` (shared and HPC login nodes) ``--backend ray`` printed nothing and
    hung until killed: Ray's processes cannot start, and ``ray.init`` waits inside its C++ core."""
    import os
    import resource

    pytest.importorskip("ray")
    spec_path = tmp_path / "ray.toml"
    spec_path.write_text('base = "satellite-pd"\ncases = 2\nseed = 5\noverrides = ["duration=2"]\n'
                         '[dispersions]\nattitude = { kind = "uniform" }\n')

    def limit():
        resource.setrlimit(resource.RLIMIT_AS, (8_000_000 * 1024, 8_000_000 * 1024))

    t0 = time.monotonic()
    p = _mjatt("sweep", str(spec_path), "--backend", "ray", "--workers", "2", "--out", str(tmp_path / "out"),
               preexec_fn=limit, env=os.environ | {"MJATT_RAY_START_TIMEOUT": "15"}, timeout=120)
    assert p.returncode == 2, p.stderr[:2000]
    assert time.monotonic() - t0 < 60
    last = p.stderr.strip().splitlines()[-1]
    # Ray's start either hangs (then the timeout ends it) or its processes die at once: both say so
    assert last.startswith("mjatt: error: ") and "backend = 'ray': could not start a local Ray" in last, last
    assert "ulimit -v: 8000000 kB" in last and "--backend local" in last
