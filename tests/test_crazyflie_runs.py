"""Crazyflie runs through the generic runner (paper 001): the MuJoCo-vs-analytic cross-check targets, the
recording round trip, yaw decoupling, the seeded noise, the measured claim outcomes that
``mjatt.studies.crazyflie001`` reports, and a short comparison that writes every file."""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest

from mjatt.studies.crazyflie001.study import (ACCEPT_MAX, ACCEPT_RMS, SETTLING_SPREAD, compare_crazyflie,
                                              format_compare_crazyflie, lqr_reproduction, run_metrics)
from mjatt.vehicles.crazyflie.crosscheck import (TARGETS, compare_crazyflie_engines, format_crosscheck_crazyflie,
                                        open_loop_scenario)
from mjatt.inspect import read_recording
from mjatt.runner import simulate
from mjatt.scenario import load_scenario

YAW_STEP = ["duration=5.0", "reference.stop=[0.0, 0.0, 1.0]", "reference.t_step=0.5", "reference.yaw_stop=0.5"]


def _run(name, *overrides, out=None):
    r = simulate(load_scenario(name, overrides=list(overrides)), out=out, progress=False)
    assert r.status == "completed", r.message
    return r


# ---- cross-check -------------------------------------------------------------------------------------------

def _within_targets(row, case):
    return {q: (row[f"max_{q}_diff"], tgt) for q, tgt in TARGETS[case].items() if not row[f"max_{q}_diff"] <= tgt}


def test_crosscheck_open_loop_within_targets_and_detects_the_omega_lag():
    sc = open_loop_scenario(1.0)
    row = compare_crazyflie_engines(sc)
    print(f"\nopen loop 1 s: excursion {row['excursion']:.2f} m, tilt {row['max_tilt_deg']:.0f} deg; "
          + ", ".join(f"{q} {row[f'max_{q}_diff']:.1e}" for q in TARGETS["open_loop"]))
    assert row["excursion"] > 0.5 and row["max_tilt_deg"] > 20  # the nonlinear terms are exercised
    assert not _within_targets(row, "open_loop")
    assert row["disturbance_table_diff"] == 0.0 and row["samples"] == 1001
    # the targets separate integration error from a modelling difference: the paper's Ω lag
    om = compare_crazyflie_engines(sc, lag="omega")
    tg = TARGETS["open_loop"]
    assert om["max_pos_diff"] > 1e3 * tg["pos"] and om["max_rate_diff"] > 1e2 * tg["rate"]


def test_crosscheck_pd_square_within_targets():
    """The shipped PD square, first 3 s (hover, then the first second of the first side; the CLI runs all 30 s)."""
    sc = load_scenario("crazyflie-pd-square", overrides=["duration=3.0"])
    row = compare_crazyflie_engines(sc)
    print("\nPD square 3 s: " + ", ".join(f"{q} {row[f'max_{q}_diff']:.1e}" for q in TARGETS["closed_loop_pd_square"]))
    assert row["excursion"] > 0.03
    assert not _within_targets(row, "closed_loop_pd_square")
    assert row["params"]["thrust_limit"][1] == pytest.approx(0.14977, rel=1e-4)
    # the formatter takes a crosscheck_crazyflie-shaped result
    row.update(targets=dict(TARGETS["closed_loop_pd_square"]), failures=[], passed=True)
    text = format_crosscheck_crazyflie({"vehicle": "crazyflie", "passed": True, "targets": dict(TARGETS),
                                        "cases": {"closed_loop_pd_square": row}})
    assert "closed_loop_pd_square" in text and "overall: pass" in text


# ---- recording, decoupling, noise seeding ----------------------------------------------------------------------

def test_recording_round_trips_the_metrics(tmp_path):
    path = tmp_path / "pd-noise.rrd"
    r = _run("crazyflie-pd-square-noise", "duration=2.0", out=path)
    rec = read_recording(path)
    assert rec.vehicle == "crazyflie" and len(rec.times) == len(r.times)
    again = rec.recompute_metrics()
    assert set(again) == set(r.metrics) and any(k.startswith("time_saturated_") for k in again)
    for k, v in r.metrics.items():
        assert again[k] == v, k
    assert rec.stored_metrics == pytest.approx(r.metrics, rel=0, abs=0)
    np.testing.assert_array_equal(rec.signals["disturbance"], r.signals["disturbance"])


@pytest.mark.parametrize("law,extra", [("pd", []), ("smc", []), ("lqr", ['controller.gain="riccati"'])])
def test_pure_yaw_step_gives_no_roll_or_pitch(law, extra):
    r = _run(f"crazyflie-{law}-step", *YAW_STEP, *extra)
    eul = r.signals["euler"]
    rp = np.abs(eul[:, :2]).max()
    print(f"\n{law} {extra} yaw step: max |roll|, |pitch| = {rp:.1e} rad, final yaw {eul[-1, 2]:.6f} rad")
    assert rp < 1e-12
    assert r.metrics["max_pos_error"] < 1e-12
    assert abs(eul[-1, 2] - 0.5) < 1e-4


def test_published_lqr_leaks_yaw_into_roll_and_pitch():
    """What the report says about the printed ψ column (eq 22–24): a 0.5 rad yaw step tilts the vehicle."""
    r = _run("crazyflie-lqr-step", *YAW_STEP)
    m = run_metrics(r.times, r.signals, load_scenario("crazyflie-lqr-step", overrides=YAW_STEP))
    print(f"\npublished K yaw step: max roll {m['max_roll_deg']:.3f} deg, pitch {m['max_pitch_deg']:.3f} deg, "
          f"max |e| {m['max_pos_error']:.4f} m")
    assert 0.1 < m["max_roll_deg"] < 2.0 and 0.05 < m["max_pitch_deg"] < 1.0  # measured 0.49, 0.23 deg
    assert 2e-3 < m["max_pos_error"] < 3e-2                                   # measured 9.6 mm
    lq = lqr_reproduction()
    assert abs(lq["yaw_column_leak_published"][1]) > 1e-5 and abs(lq["yaw_column_leak_riccati"][1]) < 1e-12
    assert lq["rel_fro"] < 0.05 and lq["max_abs_diff"] < 0.002 and lq["published_stable"]


def test_noise_case_is_seeded():
    a = _run("crazyflie-lqr-square-noise", "duration=1.0")
    b = _run("crazyflie-lqr-square-noise", "duration=1.0")
    c = _run("crazyflie-lqr-square-noise", "duration=1.0", "seed=1")
    np.testing.assert_array_equal(a.signals["disturbance"], b.signals["disturbance"])
    np.testing.assert_array_equal(a.signals["pos"], b.signals["pos"])
    assert a.metrics == b.metrics
    assert np.abs(a.signals["disturbance"] - c.signals["disturbance"]).max() > 1e-4
    assert np.abs(a.signals["quat"] - c.signals["quat"]).max() > 1e-6
    sigma = np.std(a.signals["disturbance"][:-1:10], axis=0)  # one draw per 10 ms hold
    np.testing.assert_allclose(sigma, math.sqrt(1e-9 / 0.01), rtol=0.3)


# ---- the measured claim outcomes (full-length runs, seed 0) -------------------------------------------------------
# The thresholds below are REGRESSION PINS: they come from this project's own seed-0 runs (the measured
# figures are in the comments), not from the paper, which prints no such numbers.  The independent check
# beside them: the noise verdict is recomputed on another noise realisation (seed 1), so it is a property
# of the laws, not of the one realisation the pins were read from.

@pytest.fixture(scope="module")
def measured():
    runs = {
        "pd/square": ("crazyflie-pd-square", []), "lqr/square": ("crazyflie-lqr-square", []),
        "pd/noise": ("crazyflie-pd-square-noise", []), "smc/noise": ("crazyflie-smc-square-noise", []),
        "lqr/noise": ("crazyflie-lqr-square-noise", []),
        "pd_noclip/noise": ("crazyflie-pd-square-noise", ["controller.angle_max=1.5"]),
        "pd/step": ("crazyflie-pd-step", []), "smc/step": ("crazyflie-smc-step", []),
        "lqr/step": ("crazyflie-lqr-step", []),
    }
    out = {}
    for key, (name, ov) in runs.items():
        sc = load_scenario(name, overrides=ov)
        r = simulate(sc, progress=False)
        assert r.status == "completed", (key, r.message)
        out[key] = run_metrics(r.times, r.signals, sc)
    return out


def test_regression_pin_seed0_pd_and_lqr_acceptable_without_disturbance(measured):
    for law in ("pd", "lqr"):
        m = measured[f"{law}/square"]
        print(f"\n{law} square: RMS {m['rms_pos_error']:.4f} m, max {m['max_pos_error']:.4f} m")
        assert m["rms_pos_error"] < 0.6 * ACCEPT_RMS      # measured 0.019 (PD), 0.021 (LQR)
        assert m["max_pos_error"] < 0.5 * ACCEPT_MAX      # measured 0.032, 0.036
        assert m["time_saturated_any"] == 0.0


def test_regression_pin_seed0_smc_best_under_noise_holds_against_pd_only(measured):
    pd, smc, lqr = (measured[f"{k}/noise"]["rms_pos_error"] for k in ("pd", "smc", "lqr"))
    print(f"\nnoise seed 0 RMS: PD {pd:.4f}, SMC {smc:.4f}, LQR {lqr:.4f} m")
    assert smc < 0.3 * pd       # measured 0.045 vs 0.446: SMC far better than PD
    assert lqr < 0.85 * smc     # measured 0.028 vs 0.045: but LQR beats SMC
    assert measured["lqr/noise"]["max_pos_error"] < measured["smc/noise"]["max_pos_error"]


def test_noise_verdict_is_the_same_on_another_noise_realisation():
    """Independent of the seed-0 pins: seed 1 (measured: PD 0.291, SMC 0.037, LQR 0.028 m RMS) gives the same
    order — SMC far better than PD, LQR better than SMC in RMS and in peak error."""
    m = {}
    for law in ("pd", "smc", "lqr"):
        sc = load_scenario(f"crazyflie-{law}-square-noise", overrides=["seed=1"])
        r = simulate(sc, progress=False)
        assert r.status == "completed"
        m[law] = run_metrics(r.times, r.signals, sc)
    assert m["smc"]["rms_pos_error"] < 0.3 * m["pd"]["rms_pos_error"]
    assert m["lqr"]["rms_pos_error"] < m["smc"]["rms_pos_error"]
    assert m["lqr"]["max_pos_error"] < m["smc"]["max_pos_error"]


def test_regression_pin_seed0_pd_degradation_is_not_the_angle_clip(measured):
    clip, noclip = measured["pd/noise"], measured["pd_noclip/noise"]
    print(f"\nPD noise: clip RMS {clip['rms_pos_error']:.3f} m ({clip['time_saturated_angle']:.2f} s clipped), "
          f"clip 1.5 rad {noclip['rms_pos_error']:.3f} m ({noclip['time_saturated_angle']:.2f} s)")
    assert clip["time_saturated_angle"] > 0.5 and noclip["time_saturated_angle"] == 0.0
    assert noclip["rms_pos_error"] > 0.6 * clip["rms_pos_error"]                 # measured 0.367 vs 0.446
    assert noclip["rms_pos_error"] > 4 * measured["smc/noise"]["rms_pos_error"]
    assert clip["rms_tilt_deg"] > 3 * measured["smc/noise"]["rms_tilt_deg"]       # soft attitude loop: 14° vs 2.4°


def test_step_settling_times_are_not_equal(measured):
    ts = {k: measured[f"{k}/step"]["settling_3d"] for k in ("pd", "smc", "lqr")}
    print(f"\nstep settling: {ts}")
    assert all(np.isfinite(v) for v in ts.values())
    mean = np.mean(list(ts.values()))
    assert max(abs(v / mean - 1) for v in ts.values()) > SETTLING_SPREAD + 0.05  # measured 0.34 (LQR)
    assert ts["lqr"] < ts["smc"] < ts["pd"]                                      # 2.0, 3.3, 3.8 s


# ---- a short comparison ---------------------------------------------------------------------------------------------

def test_short_compare_writes_all_files(tmp_path):
    out = tmp_path / "cf"
    res = compare_crazyflie(out, record=False, progress=False, duration=1.0, seeds=(0,), crosscheck_duration=0.2)
    json.dumps(res, allow_nan=False)
    for name in ("report.md", "runs.csv", "summary.csv", "claims.csv", "lqr_gain.csv", "crosscheck.csv"):
        assert (out / name).is_file() and (out / name).stat().st_size > 0, name
    assert not res["recordings"] and not list(out.glob("recordings/*.rrd"))
    with open(out / "runs.csv", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    ids = {r["run"] for r in rows}
    for law in ("pd", "smc", "lqr"):
        for case in ("square", "square_noise/seed0", "hover", "step", "yaw_step"):
            assert f"{law}/{case}" in ids
    assert all(r["status"] == "completed" for r in rows)
    with open(out / "lqr_gain.csv", encoding="utf-8") as f:
        assert len(list(csv.DictReader(f))) == 48
    pytest.importorskip("matplotlib")
    names = {p.rsplit("/", 1)[-1] for p in res["figures"]}
    for law in ("pd", "smc", "lqr"):
        for kind in ("trajectory", "errors", "forces"):
            assert f"fig_{law}_square_{kind}.png" in names and f"fig_{law}_square_noise_{kind}.png" in names
    assert {"fig_pd_square_angles.png", "cmp_square_noise.png", "cmp_yaw_step.png", "cmp_rms_bars.png"} <= names
    assert all((out / n).stat().st_size > 10_000 for n in names)
    report = (out / "report.md").read_text(encoding="utf-8")
    for phrase in ("RECONSTRUCTION (ours)", "T_s = 0.01 s", "1000 Hz", "Rotor lag on thrust", "I_z correction",
                   "desired-angle derivative", "LQR K source", "Square (PD and SMC runs)", "mean ± standard deviation",
                   "Acceptably", "Cross-check", "published K against K from (Q, R)"):
        assert phrase in report, phrase
    assert res["crosscheck"]["passed"]
    text = format_compare_crazyflie(res)
    assert "claim: SMC better than PD and LQR under the noise" in text and "report:" in text
