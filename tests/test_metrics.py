"""mjatt.metrics: each index against its closed form on synthetic signals (axes summed, exact rules)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mjatt import metrics

T_END = 10.0
DT = 1e-3


def _grid(t_end=T_END, dt=DT):
    return np.linspace(0.0, t_end, round(t_end / dt) + 1)


# ---- integral indices ------------------------------------------------------------------------------

def test_itae_constant_error():
    """ITAE of e = 1 on 3 axes over [0, T] is 3 T²/2 (trapezoid exact for a linear integrand)."""
    t = _grid()
    e = np.ones((t.size, 3))
    assert metrics.itae(t, e) == pytest.approx(3 * T_END**2 / 2, rel=1e-13)


def test_itae_uses_absolute_value_and_sums_axes():
    """ITAE takes |e_i|: e = (1, −2, 0.5) gives (1 + 2 + 0.5) T²/2."""
    t = _grid()
    e = np.tile([1.0, -2.0, 0.5], (t.size, 1))
    assert metrics.itae(t, e) == pytest.approx(3.5 * T_END**2 / 2, rel=1e-13)


def test_itae_exponential():
    """ITAE of e = e^(−t) on one axis is 1 − (1 + T) e^(−T), to the trapezoid's O(dt²)."""
    t = _grid()
    e = np.exp(-t)[:, None]
    exact = 1 - (1 + T_END) * math.exp(-T_END)
    assert metrics.itae(t, e) == pytest.approx(exact, abs=DT**2)


def test_ise_constant_error():
    """ISE of e = (a, b, c) constant over [0, T] is (a² + b² + c²) T."""
    t = _grid()
    e = np.tile([0.1, -0.2, 0.3], (t.size, 1))
    assert metrics.ise(t, e) == pytest.approx(0.14 * T_END, rel=1e-13)


def test_ise_exponential():
    """ISE of e = e^(−t) on two axes is 2 (1 − e^(−2T))/2, to the trapezoid's O(dt²)."""
    t = _grid()
    e = np.column_stack([np.exp(-t), -np.exp(-t)])
    exact = 1 - math.exp(-2 * T_END)
    assert metrics.ise(t, e) == pytest.approx(exact, abs=DT**2)


def test_indices_on_uneven_samples():
    """The trapezoid uses the actual sample spacing: e = 1 on t = (0, 1, 3, 6) gives ITAE 18, ISE 6."""
    t = np.array([0.0, 1.0, 3.0, 6.0])
    e = np.ones((4, 1))
    assert metrics.itae(t, e) == pytest.approx(18.0, rel=1e-15)
    assert metrics.ise(t, e) == pytest.approx(6.0, rel=1e-15)


def test_control_effort_zero_order_hold_step():
    """Effort of a held step u = 0 → (2, −1, 0) at t = 1 s on [0, 3] is (4 + 1)·2 = 10 (ZOH)."""
    t = np.linspace(0.0, 3.0, 3001)
    u = np.zeros((t.size, 3))
    u[t >= 1.0 - 1e-12] = [2.0, -1.0, 0.0]
    assert metrics.control_effort(t, u) == pytest.approx(10.0, rel=1e-12)


def test_control_effort_ignores_last_sample():
    """ZOH: the last command is held past the record, so it adds nothing; first one holds for Δt₀."""
    t = np.array([0.0, 0.5, 2.0])
    u = np.array([[1.0], [3.0], [100.0]])
    assert metrics.control_effort(t, u) == pytest.approx(1.0 * 0.5 + 9.0 * 1.5, rel=1e-15)


def test_peak_torque():
    """Peak torque is the largest |T_i| over samples and axes."""
    u = np.array([[0.1, -0.7, 0.2], [0.3, 0.4, -0.5]])
    assert metrics.peak_torque(u) == 0.7


# ---- settling time ---------------------------------------------------------------------------------

def test_settling_time_exponential_decay():
    """e^(−t) enters the 2 % band of its start at ln 50, found within the sample spacing."""
    for dt in (1e-3, 0.05, 0.25):
        t = _grid(dt=dt)
        ts = metrics.settling_time(t, np.exp(-t), band=0.02)
        assert abs(ts - math.log(50.0)) <= dt, dt


def test_settling_time_absolute_band():
    """mode='absolute': 0.5 e^(−t) falls below 0.01 at ln 50."""
    t = _grid()
    ts = metrics.settling_time(t, 0.5 * np.exp(-t), band=0.01, mode="absolute")
    assert abs(ts - math.log(50.0)) <= DT


def test_settling_time_linear_interpolation_exact():
    """A linear signal 1 − t/4 crosses 2 % exactly at t = 3.92, even on a coarse grid."""
    t = np.linspace(0.0, 4.0, 9)
    assert metrics.settling_time(t, 1 - t / 4, band=0.02) == pytest.approx(3.92, abs=1e-12)


def test_settling_time_counts_last_exit():
    """A signal that dips into the band and leaves it again settles only at its last crossing."""
    t = _grid()
    y = np.exp(-t)
    y[(t > 5.0) & (t < 6.0)] = 0.5  # a late excursion
    ts = metrics.settling_time(t, y, band=0.02)
    assert 6.0 - DT <= ts <= 6.0  # between the last sample outside and the next


def test_settling_time_nan_when_not_settled():
    """Still outside the band at the last sample → NaN."""
    t = _grid()
    assert math.isnan(metrics.settling_time(t, np.ones_like(t), band=0.02))
    assert math.isnan(metrics.settling_time(t, np.exp(-0.1 * t), band=0.02))  # e^(−1) > 2 % at T


def test_settling_time_zero_when_always_inside():
    """Never outside the band → 0."""
    t = _grid()
    assert metrics.settling_time(t, 0.005 * np.exp(-t), band=0.01, mode="absolute") == 0.0
    assert metrics.settling_time(t, np.zeros_like(t), band=0.02) == 0.0


# ---- reaching time ---------------------------------------------------------------------------------

def test_reaching_time_exponential():
    """S = (3, −1, 2)·e^(−t): max|S| ≤ 2 % of max|S(0)| first at the first sample ≥ ln 50."""
    t = _grid()
    s = np.exp(-t)[:, None] * np.array([3.0, -1.0, 2.0])
    expected = t[np.searchsorted(t, math.log(50.0))]
    assert metrics.reaching_time(t, s, tol=0.02) == expected
    assert expected - math.log(50.0) < DT


def test_reaching_time_uses_worst_axis():
    """The surface is reached only when every axis is inside: the slowest axis decides."""
    t = _grid()
    s = np.column_stack([np.exp(-2 * t), np.exp(-t)])  # axis 2 is slower
    assert abs(metrics.reaching_time(t, s, tol=0.02) - math.log(50.0)) < DT


def test_reaching_time_nan_when_never_reached():
    """Never within the tolerance → NaN."""
    t = _grid()
    s = np.ones((t.size, 3))
    assert math.isnan(metrics.reaching_time(t, s, tol=0.02))


# ---- the satellite's metric set -----------------------------------------------------------------------------------

def test_compute_all_matches_the_single_indices():
    """compute_all reports exactly what the single functions give, with the configured band."""
    t = _grid()
    decay = np.exp(-t)
    signals = {
        "omega_error": decay[:, None] * np.array([0.02, -0.07, 0.05]),
        "q_e": decay[:, None] * np.array([0.5, 0.5, 0.5]),
        "error_angle": 2 * np.arcsin(np.minimum(1.0, decay * math.sqrt(0.75))),
        "torque_cmd": decay[:, None] * np.array([1.0, -0.5, 0.25]),
        "sliding": decay[:, None] * np.array([1.0, 2.0, 3.0]),
    }
    config = {"settling_signal": "error_angle", "settling_band": 0.02, "settling_mode": "relative",
              "reach_tol": 0.02}
    from mjatt.vehicles.satellite import metrics as satellite

    out = satellite.compute_all(t, signals, config)
    assert out["itae_omega"] == metrics.itae(t, signals["omega_error"])
    assert out["itae_q"] == metrics.itae(t, signals["q_e"])
    assert out["ise_omega"] == metrics.ise(t, signals["omega_error"])
    assert out["control_effort"] == metrics.control_effort(t, signals["torque_cmd"])
    assert out["peak_torque"] == 1.0
    assert out["settling_time"] == metrics.settling_time(t, signals["error_angle"], 0.02)
    assert out["final_error_angle"] == pytest.approx(math.degrees(signals["error_angle"][-1]))
    assert out["reaching_time"] == metrics.reaching_time(t, signals["sliding"], 0.02)
    assert set(out) <= set(satellite.METRIC_DOCS)
    assert satellite.satellite_metrics(t, signals, {"metrics": config}) == out
