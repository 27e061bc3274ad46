"""mjatt.studies.thesis000: the thesis comparison runs every case, writes its files, and puts the thesis beside us.

The full comparison is 200 s per run; here every scenario is shortened to 20 s (numbers not comparable
with the thesis, only the machinery is checked), without recordings — one small run checks those.
"""

import csv
import importlib.util
import json
import math

import numpy as np
import pytest

from mjatt.studies.thesis000 import published as TT
from mjatt.studies.thesis000.study import (compare_satellite, format_compare, ideal_reaching_time, pd_linear_poles,
                                           total_variation)

DURATION = 20.0


@pytest.fixture(scope="module")
def short(tmp_path_factory):
    out = tmp_path_factory.mktemp("compare")
    return out, compare_satellite(out, record=False, progress=False, duration=DURATION)


def _rows(path):
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def test_all_files_written(short):
    out, res = short
    for name in ("report.md", "table3.csv", "table4.csv", "table5.csv", "settling.csv", "robustness.csv",
                 "sensitivity.csv", "chattering.csv"):
        assert (out / name).is_file(), name
    assert not (out / "recordings").exists()
    # 32 case scenarios + 3 PD^β operator variants + 1 Caputo run + 2 sat(S/φ) with ±1 N m, all completed
    assert len(res["runs"]) == 38
    assert {"pd_smc/boundary+saturation", "pd_beta_smc/boundary+saturation"} <= set(res["runs"])
    assert {r["status"] for r in res["runs"].values()} == {"completed"}
    assert {r["scenario"] for r in res["runs"].values()} >= {
        f"satellite-{law.replace('_', '-')}{suffix}" for law in TT.LAWS
        for suffix in ("", "-disturbance", "-saturation", "-inertia140", "-inertia160")}


def test_result_is_strict_json(short):
    _, res = short
    text = json.dumps(res, allow_nan=False)
    assert json.loads(text)["duration"] == DURATION


def test_table3_csv_has_ours_and_thesis(short):
    out, _ = short
    rows = _rows(out / "table3.csv")
    assert [r["law"] for r in rows] == list(TT.LAWS)
    for r in rows:
        for idx in TT.TABLE3_INDICES:
            assert {f"{idx}_ours", f"{idx}_thesis", f"{idx}_ratio"} <= set(r)
        th = TT.TABLE3[r["law"]]
        assert float(r["itae_omega_thesis"]) == pytest.approx(th["itae_omega"])
        assert float(r["control_effort_thesis"]) == pytest.approx(th["control_effort"])
        ours, ratio = float(r["itae_omega_ours"]), float(r["itae_omega_ratio"])
        assert ratio == pytest.approx(ours / th["itae_omega"], rel=1e-5)
    pd = rows[0]
    assert pd["reaching_time_ours"] == "" and pd["reaching_time_thesis"] == ""
    assert float(_rows(out / "table3.csv")[2]["reaching_time_thesis"]) == 23.74


def test_tables_4_5_and_settling(short):
    out, _ = short
    t4 = _rows(out / "table4.csv")
    assert [r["law"] for r in t4] == list(TT.LAWS)
    by = {r["law"]: r for r in t4}
    # the saturation-function column exists for the two boundary-layer laws only
    for law in TT.LAWS:
        has = law in ("pd_smc", "pd_beta_smc")
        assert (by[law]["saturation_function_ours"] != "") == has
        assert (by[law]["saturation_function_thesis"] != "") == has
        assert float(by[law]["input_saturation_thesis"]) == TT.TABLE4[law]["input_saturation"]
        assert float(by[law]["input_saturation_ours"]) > 0
    t5 = _rows(out / "table5.csv")
    assert [r["law"] for r in t5] == ["pd_smc", "pd_smc_rl", "pd_beta_smc", "pd_beta_smc_rl"]
    assert float({r["law"]: r for r in t5}["pd_beta_smc"]["saturation_function_thesis"]) == 54.5
    st = _rows(out / "settling.csv")
    assert [r["law"] for r in st] == list(TT.LAWS)
    assert float(st[0]["nominal_thesis"]) == 9.748 and float(st[0]["saturation_thesis"]) == 27.36


def test_robustness_sensitivity_chattering(short):
    out, res = short
    rob = _rows(out / "robustness.csv")
    assert len(rob) == 6 * 4
    assert {r["case"] for r in rob} == {"nominal", "disturbance", "inertia140", "inertia160"}
    assert all(r["final_error_deg"] != "" and r["control_effort"] != "" for r in rob)
    sens = {r["run"] for r in _rows(out / "sensitivity.csv")}
    assert sens == {"pd_beta/nominal", "pd_beta/gl-memory10", "pd_beta/gl-memory50", "pd_beta/oustaloup",
                    "pd_beta_smc/nominal", "pd_beta_smc/caputo"}
    ch = {r["run"]: r for r in _rows(out / "chattering.csv")}
    assert float(ch["pd_smc/nominal"]["torque_tv"]) > float(ch["pd_smc/boundary"]["torque_tv"])
    # the Caputo stall prediction is the closed form K_D ω_e(0) / (2 K_P)
    c = res["caputo"]
    assert c["predicted_q_e"] == pytest.approx(
        list(22.6834 * np.array([-0.02, 0.07, -0.05]) / (2 * 2.3811)), rel=1e-9)


def test_report_marks_every_reconstruction_and_defines_indices(short):
    out, _ = short
    text = (out / "report.md").read_text(encoding="utf-8")
    for needle in ("σ = 1 N m", "hold 0.1 s", "φ = 0.05", "control rate 100 Hz", "full memory", "RECONSTRUCTION",
                   "Caputo", "Axes are summed", "[0, 20] s", "trapezoidal", "2 % of its initial value",
                   "torque **command**", "shortened for a test"):
        assert needle in text, needle
    # the thesis's numbers are printed beside ours
    for v in ("7.582", "403.1", "0.1382", "22.66", "23.74", "9.748", "27.36", "18.37", "54.5"):
        assert v in text, v
    if importlib.util.find_spec("matplotlib") is None:
        assert "matplotlib is not installed" in text


def test_figures_when_matplotlib_is_there(short):
    out, res = short
    if importlib.util.find_spec("matplotlib") is None:
        assert res["figures"] == [] and "matplotlib" in res["figures_note"]
        pytest.skip("matplotlib not installed: the no-figure path was checked instead")
    names = {p.rsplit("/", 1)[-1] for p in res["figures"]}
    assert {f"fig_{law}_nominal.png" for law in TT.LAWS} <= names
    assert {"cmp_error_angle_nominal.png", "pd_beta_sensitivity.png", "pd_beta_smc_caputo.png",
            "chattering.png"} <= names
    for p in res["figures"]:
        assert (out / p.rsplit("/", 1)[-1]).stat().st_size > 10_000


def test_format_compare(short):
    _, res = short
    text = format_compare(res)
    assert "PD^β-SMC modified" in text and "7.582" in text and "report:" in text


def test_recordings_and_law_filter(tmp_path, capsys):
    res = compare_satellite(tmp_path, record=True, progress=True, duration=2.0, laws=["pd"], figures=False)
    assert set(res["runs"]) == {"pd/nominal", "pd/disturbance", "pd/saturation", "pd/inertia140", "pd/inertia160"}
    recs = sorted(p.name for p in (tmp_path / "recordings").glob("*.rrd"))
    assert recs == sorted(f"pd__{c}.rrd" for c in ("nominal", "disturbance", "saturation", "inertia140",
                                                   "inertia160"))
    assert capsys.readouterr().err.count("\n") == 5  # one progress line per run
    with pytest.raises(ValueError, match="unknown law"):
        compare_satellite(tmp_path, laws=["pid"])


def test_pd_poles_and_ideal_reaching():
    """The linearised PD loop (thesis gains, J, 0.1 s lag) has its slow poles near −K_P/K_D."""
    kp, kd = (16.6086, 20.9914, 43.3096), (99.0545, 149.493, 196.867)
    axes = pd_linear_poles(kp, kd, (50.0, 75.0, 100.0), (0.1, 0.1, 0.1))
    slow = [a["slowest"] for a in axes]
    assert slow[0] == pytest.approx(-0.185, abs=0.005)
    assert max(slow) == slow[1]  # axis 2 is the slowest
    for a, p, d in zip(axes, kp, kd):
        assert a["eigenvalues_no_lag"][0][0] == pytest.approx(-p / d, rel=0.15)
        assert a["implied_settling"] == pytest.approx(math.log(50) / -a["slowest"])

    class Ctrl:
        kd, k, inertia = np.full(3, 12.452), 0.72167, np.array([50.0, 75.0, 100.0])
    e = ideal_reaching_time("pd_smc", Ctrl, np.array([1.0, 2.0, 4.0]), tol=0.0)
    assert e["per_axis"] == pytest.approx(list(np.array([1.0 * 50, 2.0 * 75, 4.0 * 100]) / (12.452 * 0.72167)))
    assert total_variation(np.array([[0.0, 1, 0], [1, -1, 0], [1, -1, 2]])) == 5.0
