"""The batch lane's compiled per-period checks (mjatt.lane_checks, the rotor envelope of the Crazyflie's
batch IO) flag exactly the cases the numpy forms they replaced flag, on inputs built to sit on each bound,
beyond it, non-finite, and in stopped rows (never flagged)."""

import math

import numpy as np
import pytest

from mjatt import lane_checks
from mjatt.runner import _BAD, MAX_COMMAND
from mjatt.vehicles.crazyflie import batch_io

N = 400


def _values(rng, scale, shape):
    """Values around ``scale``: on it, just inside and beyond (either sign), 0, NaN, ±inf."""
    pool = np.array([0.0, scale, -scale, np.nextafter(scale, 0), -np.nextafter(scale, 0), 2 * scale, np.nan,
                     np.inf, -np.inf, 0.5 * scale, -0.25 * scale])
    out = rng.uniform(-0.9 * scale, 0.9 * scale, shape)
    pick = rng.random(shape) < 0.08
    out[pick] = rng.choice(pool, pick.sum())
    return out


@pytest.mark.parametrize("compiled", [True, False], ids=["compiled", "python"])
def test_bad_commands_flags_what_the_single_runs_check_does(compiled):
    rng = np.random.default_rng(1)
    u = _values(rng, MAX_COMMAND, (N, 4))
    alive = rng.random(N) < 0.8
    bad = np.ones(N, bool)
    f = lane_checks.bad_commands if compiled else lane_checks._bad_commands
    hit = f(u, MAX_COMMAND, alive, bad)
    # the single run: not Σ|c| < bound and not every -bound < c < bound
    single = np.array([not sum(map(abs, row)) < MAX_COMMAND and not all(-MAX_COMMAND < c < MAX_COMMAND for c in row)
                       for row in u.tolist()])
    assert np.array_equal(bad, single & alive) and hit == bool((single & alive).any())
    assert 10 < bad.sum() < N - 10 and (single & ~alive).any()  # both outcomes, and a stopped row it skips


@pytest.mark.parametrize("compiled", [True, False], ids=["compiled", "python"])
def test_gone_after_step_flags_rate_clock_and_warnings_as_numpy_did(compiled):
    rng = np.random.default_rng(2)
    nv, w0 = 9, 3
    max_rate = rng.choice([5.0, 50.0, np.inf], N)
    qvel = np.asfortranarray(_values(rng, 5.0, (N, nv)))  # strided rows, as the batch's (N, nv) view
    time = rng.choice([1.0, 1.0 - 1e-4, 0.0], N, p=[0.9, 0.05, 0.05])
    warning = np.zeros((N, 7, 2), np.int32)
    warning[rng.random(N) < 0.05, rng.choice(_BAD), 1] = 1
    warning[rng.random(N) < 0.05, 6, 1] = 3  # a warning that does not mean a bad state: not a stop
    alive = rng.random(N) < 0.8
    gone = np.ones(N, bool)
    f = lane_checks.gone_after_step if compiled else lane_checks._gone_after_step
    hit = f(qvel, w0, max_rate, time, 1.0 - 0.5e-3, warning, _BAD[0], _BAD[-1] + 1, alive, gone)
    numpy = (~(np.abs(qvel[:, w0:w0 + 3]).max(axis=1) <= max_rate) | (time < 1.0 - 0.5e-3)
             | warning[:, _BAD, 1].any(axis=1))  # the lane's numpy form before
    assert np.array_equal(gone, numpy & alive) and hit == bool((numpy & alive).any())
    assert 10 < gone.sum() < N - 10 and (numpy & ~alive).any()


@pytest.mark.parametrize("compiled", [True, False], ids=["compiled", "python"])
def test_the_rotor_envelope_flags_what_its_numpy_form_did(compiled):
    rng = np.random.default_rng(3)
    nq, p0, q0 = 9, 2, 5
    qpos = rng.normal(0.0, 1.0, (N, nq))
    qpos[:, p0:p0 + 3] = _values(rng, 1.0, (N, 3)) + [0.0, 0.0, 1.0]
    qpos[:, q0:q0 + 4] = _values(rng, 1.0, (N, 4))
    ref = np.array([0.1, -0.2, 1.0])
    bound = rng.choice([0.3, 1.0], N)
    bound2, floor = bound * bound, rng.choice([0.0, 0.5, -np.inf], N)
    min_cos = np.cos(rng.choice([0.3, 1.2, math.pi], N))
    alive = rng.random(N) < 0.8
    out = np.ones(N, bool)
    f = batch_io._outside_kernel() if compiled else batch_io._outside_rows
    with np.errstate(all="ignore"):  # a zero or non-finite quaternion among the inputs (the lane ignores them too)
        hit = f(qpos, p0, q0, ref, bound2, floor, min_cos, alive, out)
        p, q = qpos[:, p0:p0 + 3], qpos[:, q0:q0 + 4]  # the numpy form before
        d = p - ref
        e2 = d[:, 0] ** 2 + d[:, 1] ** 2 + d[:, 2] ** 2
        qw, qx, qy, qz = q.T
        cos_tilt = 1.0 - 2.0 * (qx * qx + qy * qy) / (qw * qw + qx * qx + qy * qy + qz * qz)
        numpy = ~((e2 <= bound2) & (p[:, 2] >= floor) & (cos_tilt >= min_cos))
    assert np.array_equal(out, numpy & alive) and hit == bool((numpy & alive).any())
    assert 10 < out.sum() < N - 10 and (numpy & ~alive).any()
