"""Metrics accumulated as the run goes (:class:`mjatt.metrics.MetricStream`): a run's samples fed in any
chunking give the same bits as fed at once, and the same values as the indices' array definitions
(numpy over the whole record, the code the streams replaced) to a few units of rounding."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mjatt import metrics as M
from mjatt.runner import simulate
from mjatt.scenario import load_scenario
from mjatt.vehicles.crazyflie.metrics import QuadMetrics
from mjatt.vehicles.satellite.metrics import SatelliteMetrics
from mjatt.vehicles.winged_cone import aero
from mjatt.vehicles.winged_cone.metrics import HypersonicMetrics, WingedConeMetrics


def _chunkings(n: int, seed: int):
    """Ways to cut n samples: at once, one by one (short runs only), around BLOCK, every 97, random cuts."""
    rng = np.random.default_rng(seed)
    yield [n]
    if n <= 3000:
        yield [1] * n
    yield [M.BLOCK - 1, M.BLOCK + 1, n]
    yield [97] * (n // 97 + 1)
    for _ in range(3):
        yield list(rng.integers(1, max(2, n // 3), size=n))


def _fed(cls, scenario: dict, t: np.ndarray, signals: dict, sizes) -> dict:
    stream, k = cls(scenario), 0
    for m in sizes:
        if k >= len(t):
            break
        stream.update(t[k:k + m], {name: v[k:k + m] for name, v in signals.items()})
        k += m
    return stream.result()


def _same_bits(a: dict, b: dict) -> bool:
    return a.keys() == b.keys() and all((math.isnan(a[k]) and math.isnan(b[k])) or a[k] == b[k] for k in a)


def _close(got: dict, want: dict, rel: float) -> None:
    assert got.keys() == want.keys()
    for k, w in want.items():
        g = got[k]
        if math.isnan(w):
            assert math.isnan(g), k
        else:
            assert abs(g - w) <= rel * max(abs(w), 1e-300), (k, g, w)


@pytest.fixture(scope="module")
def runs():
    """Short runs of each vehicle with the signals their metrics read (sliding surface, saturation flags,
    the winged cone's funnel, window and command ramp)."""
    out = {}
    for name, overrides, cls in (
        ("satellite-pd-beta-smc", ["duration=12"], SatelliteMetrics),
        ("crazyflie-smc-square-noise", ["duration=4"], QuadMetrics),
        ("hypersonic-ippdsc-small", ["duration=1.5", "plant.uncertainty_start=0.5",
                                     "plant.uncertainty_stop=1.0"], WingedConeMetrics),
    ):
        r = simulate(load_scenario(name, overrides=overrides), progress=False)
        assert r.status == "completed"
        out[name] = (cls, r.scenario.raw, r.times, r.signals, r.metrics)
    return out


@pytest.mark.parametrize("name", ["satellite-pd-beta-smc", "crazyflie-smc-square-noise", "hypersonic-ippdsc-small"])
def test_a_runs_metrics_do_not_depend_on_how_its_samples_are_chunked(runs, name):
    cls, scenario, t, signals, reported = runs[name]
    for i, sizes in enumerate(_chunkings(len(t), seed=len(name))):
        assert _same_bits(_fed(cls, scenario, t, signals, sizes), reported), (name, i)


def test_a_sum_is_exact_across_blocks_and_pairwise_inside_one():
    rng = np.random.default_rng(3)
    x = rng.standard_normal(5 * M.BLOCK + 17) * 10.0 ** rng.integers(-8, 8, 5 * M.BLOCK + 17)
    s = M.Sum()
    s.add(x)
    blocks = [float(np.sum(x[i:i + M.BLOCK])) for i in range(0, x.size, M.BLOCK)]
    assert s.value() == math.fsum(blocks)
    assert abs(s.value() - math.fsum(x.tolist())) <= 1e-15 * np.abs(x).sum()
    for bad, want in (([1e308, 1e308], math.inf), ([math.inf, -math.inf], None), ([math.nan, 1.0], None)):
        s = M.Sum()
        s.add(np.array(bad))
        with np.errstate(all="ignore"):
            assert (math.isnan(s.value()) if want is None else s.value() == want)


# ---- against the array definitions the streams replaced ------------------------------------------------

def _reference_satellite(t, signals, config):
    def trapz(y):
        return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t)))

    w_e, q_e, u = signals["omega_error"], signals["q_e"], signals["torque_cmd"]
    y = signals["error_angle"] if config["settling_signal"] == "error_angle" else np.linalg.norm(w_e, axis=1)
    thr = config["settling_band"] * y[0] if config["settling_mode"] == "relative" else config["settling_band"]
    outside = np.nonzero(y > thr)[0]
    if outside.size == 0:
        settle = 0.0
    elif outside[-1] == len(y) - 1:
        settle = math.nan
    else:
        j = outside[-1]
        settle = float(t[j] + (y[j] - thr) / (y[j] - y[j + 1]) * (t[j + 1] - t[j]))
    mag = np.max(np.abs(signals["sliding"]), axis=1)
    hit = np.nonzero(mag <= config["reach_tol"] * mag[0])[0]
    return {"itae_omega": trapz(t * np.abs(w_e).sum(axis=1)), "itae_q": trapz(t * np.abs(q_e).sum(axis=1)),
            "ise_omega": trapz((w_e * w_e).sum(axis=1)),
            "control_effort": float(np.sum((u[:-1] * u[:-1]).sum(axis=1) * np.diff(t))),
            "peak_torque": float(np.max(np.abs(u))), "settling_time": settle,
            "final_error_angle": float(np.degrees(signals["error_angle"][-1])),
            "reaching_time": float(t[hit[0]]) if hit.size else math.nan}


def _rms(x):
    return float(np.sqrt(np.mean(np.square(x)))) if np.size(x) else math.nan


def _reference_quad(t, signals):
    e, dt, f, U = signals["pos_error"], np.diff(t), signals["thrust_cmd"], signals["wrench_cmd"]
    out = {"rms_pos_error": _rms(np.linalg.norm(e, axis=1)), "max_pos_error": float(np.max(np.linalg.norm(e, axis=1)))}
    for i, ax in enumerate("xyz"):
        out[f"rms_{ax}"], out[f"max_{ax}"] = _rms(e[:, i]), float(np.max(np.abs(e[:, i])))
    out["rms_tilt_deg"], out["rms_yaw_error_deg"] = _rms(np.degrees(signals["tilt"])), _rms(np.degrees(signals["yaw_error"]))
    out["thrust_effort"] = float(np.sum((f[:-1] ** 2).sum(axis=1) * dt))
    out["torque_effort"] = float(np.sum((U[:-1, 1:] ** 2).sum(axis=1) * dt))
    for name, arr in signals.items():
        if name.startswith("sat_"):
            active = np.any(np.nan_to_num(np.atleast_2d(arr.T).T) != 0, axis=1)[:-1]
            out[f"time_saturated_{name[4:]}"] = float(np.sum(dt[active]))
    return out


def _reference_hypersonic(t, signals, window, band):
    e, nan = signals["attitude_error"], math.nan
    out = {"end_time": float(t[-1])}
    w0, w1 = window
    inwin = (t >= w0) & (t <= w1)
    for i, c in enumerate(("alpha", "beta", "mu")):
        out[f"rms_{c}"], out[f"max_{c}"] = _rms(e[:, i]), float(np.max(np.abs(e[:, i])))
        out[f"max_{c}_window"] = float(np.max(np.abs(e[inwin, i]))) if inwin.any() else nan
    out["rms_alpha_window"] = _rms(e[inwin, 0]) if inwin.any() else nan
    moving = np.nonzero(signals["ref_attitude_rate"][:, 0] != 0.0)[0]
    t_ramp0 = float(t[moving[0]]) if moving.size else np.inf
    t_ramp1 = float(t[moving[-1]]) if moving.size else np.inf
    transient = t < min(t_ramp0, w0)
    e0 = float(e[0, 0])
    if e0 != 0.0 and transient.sum() > 1:
        ea = e[transient, 0]
        out["overshoot_alpha"] = max(float(np.max(-math.copysign(1.0, e0) * ea)), 0.0)
        out["overshoot_alpha_pct"] = 100.0 * out["overshoot_alpha"] / abs(e0)
        idx = np.nonzero(np.abs(ea) > band * abs(e0))[0]
        out["settling_alpha"] = float(t[transient][idx[-1]]) if idx.size else 0.0
        if idx.size and idx[-1] == len(ea) - 1:
            out["settling_alpha"] = nan
    else:
        out["overshoot_alpha"] = out["overshoot_alpha_pct"] = out["settling_alpha"] = nan
    ramp = (t >= t_ramp0) & (t <= t_ramp1 + 2.0) & (t < w0)
    out["max_alpha_ramp"] = float(np.max(np.abs(e[ramp, 0]))) if ramp.any() else nan
    pre = (t >= 5.0) & (t < w0)
    out["max_alpha_pre_window"] = float(np.max(np.abs(e[pre, 0]))) if pre.any() else nan
    d = np.diff(signals["deflection"], axis=0)
    dur = float(t[-1] - t[0])
    for i, s in enumerate(("de", "da", "dr")):
        out[f"tv_{s}"] = float(np.sum(np.abs(d[:, i])))
        nz = d[:, i][np.abs(d[:, i]) > 1e-7]
        out[f"chatter_{s}"] = float(np.sum(np.diff(np.sign(nz)) != 0) / dur) if nz.size > 1 else 0.0
    dt = np.diff(t)
    active = np.any(np.nan_to_num(signals["sat_range"]) != 0, axis=1)[:-1]
    out["time_saturated"] = float(np.sum(dt[active]))
    clipped = np.clip(signals["deflection_demand"], -aero.DELTA_MAX, aero.DELTA_MAX)
    active = np.any(np.abs(signals["deflection_cmd"] - clipped) > 1e-12, axis=1)[:-1]
    out["time_rate_limited"] = float(np.sum(dt[active]))
    up, lo = signals["ppf_upper"], signals["ppf_lower"]
    if np.all(np.isfinite(up[:-1])):
        out["ppf_violations"] = float(np.sum(np.any(np.nan_to_num(signals["ppf_violation"]) != 0, axis=1)))
        bound = np.where(e >= 0, up, -lo)
        with np.errstate(all="ignore"):
            out["ppf_worst_margin"] = float(np.nanmin((bound - np.abs(e)) / bound))
        out["scaling_expansions"] = float(np.sum(np.nan_to_num(signals["scaling_event"]) > 0))
    return out


def test_the_vehicles_streams_equal_their_array_definitions(runs):
    cls, sc, t, sig, got = runs["satellite-pd-beta-smc"]
    _close(got, _reference_satellite(t, sig, sc["metrics"]), 1e-14)
    cls, sc, t, sig, got = runs["crazyflie-smc-square-noise"]
    assert any(k.startswith("time_saturated_") for k in got)
    _close(got, _reference_quad(t, sig), 1e-14)
    cls, sc, t, sig, got = runs["hypersonic-ippdsc-small"]
    _close(got, _reference_hypersonic(t, sig, (0.5, 1.0), sc["metrics"].get("settling_band", 0.02)), 1e-14)


def _synthetic_hypersonic(seed: int, n: int = 9000):
    """Winged-cone signals with what the real runs rarely show together: two separate command ramps
    (samples between them belong to the ramp), a window, NaN and inf in the funnel, a switching surface."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) * 0.01
    e = 0.05 * np.sin(t[:, None] * [0.7, 1.3, 2.1]) + 0.01 * rng.standard_normal((n, 3))
    early = t < 8.5  # the initial transient: a damped oscillation from 0.2 rad that settles
    e[early, 0] = 0.2 * np.exp(-2 * t[early]) * np.cos(3 * t[early]) + 1e-5 * rng.standard_normal(early.sum())
    e[(t > 11.5) & (t < 11.6), 0] = 0.3  # between the ramps, > 2 s after the first: in the ramp
    e[(t > 16.0) & (t < 16.1), 0] = 0.4  # > 2 s after the last ramp: not in it
    rate = np.zeros((n, 3))
    rate[(t > 8) & (t < 9), 0] = 0.01
    rate[(t > 13) & (t < 13.5), 0] = -0.01
    defl = np.cumsum(rng.choice([-1e-6, 0.0, 1e-6, 2e-3], size=(n, 3)), axis=0)
    up = 0.1 + 0.5 * np.exp(-t)[:, None] * np.ones(3)
    up[rng.integers(0, n, 20), rng.integers(0, 3, 20)] = np.nan
    sig = {"attitude_error": e, "ref_attitude_rate": rate, "deflection": defl,
           "sat_range": (rng.random((n, 3)) < 0.1).astype(float),
           "deflection_demand": defl * 1.01, "deflection_cmd": defl,
           "ppf_upper": up, "ppf_lower": -up, "ppf_violation": (np.abs(e) > up).astype(float),
           "scaling_event": (rng.random((n, 3)) < 0.01).astype(float)}
    return t, sig


@pytest.mark.parametrize("seed", [0, 1])
def test_the_winged_cones_stream_through_two_ramps_and_a_window(seed):
    t, sig = _synthetic_hypersonic(seed)
    window = (20.0, 30.0) if seed == 0 else (60.0, 70.0)
    want = _reference_hypersonic(t, sig, window, 0.02)
    assert want["max_alpha_ramp"] == 0.3 and math.isfinite(want["settling_alpha"])

    class Stream(HypersonicMetrics):
        def __init__(self, scenario):
            super().__init__(scenario, window, 0.02)

    got = Stream.of(t, sig, {})
    _close(got, want, 1e-13)
    for sizes in _chunkings(len(t), seed):
        assert _same_bits(_fed(Stream, {}, t, sig, sizes), got)
