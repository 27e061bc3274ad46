"""Eq 37 time-domain tuning (mjatt.studies.thesis000.tuning_cost): the cost, determinism, the start bound, bad inputs."""

import json
import math

import numpy as np
import pytest

from mjatt import metrics as metrics_mod
from mjatt.runner import RunResult, simulate
from mjatt.scenario import load_scenario
from mjatt.studies.thesis000.tuning_cost import EQ37_WEIGHTS, eq37_cost, format_tuning, tune_cost

KNOWN = {"itae_omega": 1.0, "control_effort": 2.0, "ise_omega": 3.0, "itae_q": 4.0, "peak_torque": 99.0}


def _strip_times(result: dict) -> dict:
    """The result without the wall-clock fields (everything else must repeat exactly)."""
    out = json.loads(json.dumps(result, allow_nan=False))
    out.pop("wall_time_s")
    for h in out["history"]:
        h.pop("elapsed_s")
    return out


# ------------------------------------------------------------------ the cost
def test_eq37_cost_by_hand():
    # 0.31·1 + 0.15·2 + 0.18·3 + 0.36·4 = 0.31 + 0.30 + 0.54 + 1.44; other metrics are ignored
    assert eq37_cost(KNOWN) == pytest.approx(2.59, rel=1e-15)
    assert eq37_cost(KNOWN, weights=(1, 0, 0, 0)) == 1.0
    assert eq37_cost(KNOWN, weights=(0, 0, 0, 1)) == 4.0
    assert EQ37_WEIGHTS == (0.31, 0.15, 0.18, 0.36)


def test_eq37_cost_diverged_or_incomplete_is_inf():
    assert eq37_cost(KNOWN, status="diverged") == math.inf
    assert eq37_cost(KNOWN, status="completed") == pytest.approx(2.59)
    assert eq37_cost({**KNOWN, "itae_q": math.nan}) == math.inf
    assert eq37_cost({}) == math.inf  # a run that stopped before two samples
    with pytest.raises(ValueError, match="itae_q"):
        eq37_cost({k: v for k, v in KNOWN.items() if k != "itae_q"})
    with pytest.raises(ValueError, match="weights"):
        eq37_cost(KNOWN, weights=(1, 2, 3))


def test_eq37_cost_of_a_run_uses_its_metrics_and_status():
    r = simulate(load_scenario("satellite-pd-smc-rl", overrides=["duration=5.0"]), progress=False)
    t, s = r.times, r.signals
    by_hand = (0.31 * metrics_mod.itae(t, s["omega_error"]) + 0.15 * metrics_mod.control_effort(t, s["torque_cmd"])
               + 0.18 * metrics_mod.ise(t, s["omega_error"]) + 0.36 * metrics_mod.itae(t, s["q_e"]))
    assert eq37_cost(r) == pytest.approx(by_hand, rel=1e-12)
    diverged = RunResult(r.scenario, r.times, r.signals, r.metrics, status="diverged")
    assert eq37_cost(diverged) == math.inf


# ------------------------------------------------------------------ a short tuning, twice
@pytest.fixture(scope="module")
def short_runs():
    calls = []
    kw = {"duration": 20.0, "maxiter": 1, "popsize": 2, "seed": 0}
    first = tune_cost("pd_smc_rl", progress=calls.append, **kw)
    second = tune_cost("pd_smc_rl", progress=False, **kw)
    return first, second, calls


def test_short_tuning_is_deterministic(short_runs):
    first, second, _ = short_runs
    assert _strip_times(first) == _strip_times(second)


def test_short_tuning_never_worse_than_the_table2_start(short_runs):
    r, _, _ = short_runs
    assert r["start"]["label"] == "thesis Table 2"
    assert r["start"]["params"] == {"kp": 2.5338, "kd": 10.3046, "km": 0.21542}
    assert r["optimizer"]["x0_in_population"] is True
    assert r["best"]["status"] == "completed"
    assert r["best"]["cost"] <= r["start"]["cost"]
    for point in (r["start"], r["best"]):
        w = point["weighted"]
        assert sum(w.values()) == pytest.approx(point["cost"], rel=1e-12)
        for n, (lo, hi) in r["bounds"].items():
            assert lo <= point["scalars"][n] <= hi


def test_short_tuning_start_cost_is_the_shipped_scenario_cost(short_runs):
    r, _, _ = short_runs
    ref = simulate(load_scenario("satellite-pd-smc-rl", overrides=["duration=20.0"]), progress=False)
    assert r["start"]["cost"] == eq37_cost(ref)  # same simulation, bit for bit


def test_short_tuning_result_fields(short_runs):
    r, _, calls = short_runs
    json.dumps(r, allow_nan=False)
    assert r["law"] == "pd_smc_rl" and r["horizon_s"] == 20.0 and r["seed"] == 0
    assert r["tuned"] == ["kp", "kd", "km"] and r["fixed"]["alpha"] == 0.5
    assert r["bounds"]["kp"] == pytest.approx([0.25338, 25.338])
    assert r["optimizer"]["method"] == "differential_evolution"
    assert r["optimizer"]["polish"] is False and r["optimizer"]["workers"] == 1
    members = r["optimizer"]["members"]
    assert members == 6
    # the start (x0 member) is simulated once and then found in the cache
    assert r["evaluations"] == 2 * members and r["cache_hits"] >= 1
    assert len(r["evaluated"]) == r["evaluations"] and r["evaluated"][0]["scalars"] == r["start"]["scalars"]
    assert min(e["cost"] for e in r["evaluated"]) == r["best"]["cost"]
    assert any("different objective" in n for n in r["notes"])
    assert [c["iteration"] for c in calls] == [0, 1]
    assert calls[-1]["evaluations"] == r["evaluations"]
    assert calls[-1]["best_cost"] == r["best"]["cost"]
    text = format_tuning(r)
    assert "thesis Table 2" in text and f"{r['best']['cost']:.6g}" in text and f"{r['start']['cost']:.6g}" in text


def test_progress_true_prints_a_line_per_generation(capsys):
    tune_cost("pd_smc", duration=2.0, maxiter=1, popsize=2, progress=True)
    err = capsys.readouterr().err.splitlines()
    assert err[0].startswith("[tune pd_smc] start: best eq37 cost")
    assert err[1].startswith("[tune pd_smc] gen 1/1: best eq37 cost") and "evaluations" in err[1]


def test_powell_from_the_start():
    r = tune_cost("pd_smc", duration=5.0, optimizer="powell", maxfev=8, progress=False)
    assert r["optimizer"]["method"] == "powell"
    assert r["best"]["cost"] <= r["start"]["cost"]
    assert r["evaluations"] <= 10


def test_pd_gains_tuned_as_a_common_factor():
    r = tune_cost("pd", duration=2.0, maxiter=1, popsize=2, progress=False)
    assert r["modes"] == {"kp": "factor", "kd": "factor"}
    assert r["start"]["label"] == "thesis design"
    f = r["best"]["scalars"]["kp"]
    np.testing.assert_allclose(r["best"]["params"]["kp"], np.multiply(r["start"]["params"]["kp"], f), rtol=1e-11)


# ------------------------------------------------------------------ bad inputs
@pytest.mark.parametrize("kw, match", [
    ({"controller": "pd_smcc"}, "unknown controller 'pd_smcc'"),
    ({"controller": "open_loop"}, "no gains to tune"),
    ({"controller": "pd_smc", "params": ["kq"]}, "unknown parameter 'kq'"),
    ({"controller": "pd_smc", "params": "kp"}, "list of parameter names"),
    ({"controller": "pd_smc", "params": ["inertia"]}, "cannot be tuned"),
    ({"controller": "pd_smc", "bounds": {"kp": [-1.0, 3.0]}}, "outside what pd_smc"),
    ({"controller": "pd_smc", "bounds": {"kd": [0.0, 30.0]}}, "outside what pd_smc"),
    ({"controller": "pd_smc_rl", "params": ["kp", "alpha"], "bounds": {"alpha": [0.2, 1.5]}}, "outside what"),
    ({"controller": "pd_smc", "bounds": {"km": [0.1, 1.0]}}, "not tuned"),
    ({"controller": "pd_smc", "bounds": {"kp": [3.0, 1.0]}}, "low < high"),
    ({"controller": "pd_smc", "optimizer": "nelder"}, "optimizer"),
    ({"controller": "pd_smc", "maxiter": 0}, "maxiter"),
    ({"controller": "pd_smc", "duration": -1.0}, "duration"),
    ({"controller": "pd_smc", "duration": 0.005}, "duration"),
])
def test_bad_inputs_raise_one_line_value_errors(kw, match):
    kw = {"maxiter": 1, **kw}
    with pytest.raises(ValueError, match=match) as info:
        tune_cost(**kw, popsize=1, progress=False)
    assert "\n" not in str(info.value)
