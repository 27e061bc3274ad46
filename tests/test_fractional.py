"""Fractional operators (controllers/fractional.py) against closed forms.

Closed forms (Riemann–Liouville = Caputo for these, f(0) = 0 or integrals):
D^0.5 t = 2 sqrt(t/π);  D^(−γ) 1 = t^γ/Γ(1+γ);  D^(−γ) t = t^(1+γ)/Γ(2+γ);  D^α 1 = t^(−α)/Γ(1−α) (RL/GL),
Caputo D^α 1 = 0.
"""

import math

import numpy as np
import pytest

from mjatt.controllers.fractional import GrunwaldLetnikov, Oustaloup, gl_weights


def run_scalar(op, f, h, t_end=1.0):
    """Stream f(t_k), k = 0..t_end/h, through a one-channel operator; the value at t_end."""
    for k in range(round(t_end / h) + 1):
        v = op.update([f(k * h)])
    return v[0]


def batch_gl(order, x, h, memory=None):
    """The GL sum for every k, by convolution, with weights from the plain recursion (no cumprod)."""
    n = len(x)
    w = np.ones(n)
    for j in range(1, n):
        w[j] = (1.0 - (order + 1.0) / j) * w[j - 1]
    if memory is not None:
        w[memory + 1:] = 0.0
    return h ** (-order) * np.array([np.convolve(x[:, c], w)[:n] for c in range(x.shape[1])]).T


# --- Grünwald–Letnikov -------------------------------------------------------------------------

def test_weights_are_binomial():
    w = gl_weights(0.5, 5)
    expect = [(-1) ** j * math.gamma(1.5) / (math.gamma(j + 1) * math.gamma(1.5 - j)) for j in range(5)]
    assert np.allclose(w, expect, rtol=1e-14, atol=0)


def test_half_derivative_of_t_first_order():
    exact = 2.0 * math.sqrt(1.0 / math.pi)
    errs = [run_scalar(GrunwaldLetnikov(0.5, h, 1), lambda t: t, h) - exact for h in (1e-2, 1e-3)]
    assert errs[0] == pytest.approx(-1.41e-3, rel=0.01)
    assert errs[1] == pytest.approx(-1.41e-4, rel=0.01)
    assert 9.0 < errs[0] / errs[1] < 11.0  # first order: 10× per decade of h


@pytest.mark.parametrize("gamma", [0.3, 0.5])
def test_fractional_integrals_of_one_and_t(gamma):
    for f, exact in ((lambda t: 1.0, 1.0 / math.gamma(1 + gamma)), (lambda t: t, 1.0 / math.gamma(2 + gamma))):
        errs = []
        for h in (1e-2, 1e-3):
            err = run_scalar(GrunwaldLetnikov(-gamma, h, 1), f, h) - exact
            assert abs(err) < 0.5 * h  # first-order tolerance (measured ≤ 0.42 h)
            errs.append(err)
        assert 9.0 < errs[0] / errs[1] < 11.0


def test_caputo_drops_the_constant_and_gl_keeps_it():
    h = 1e-3
    d_t = 2.0 * math.sqrt(1.0 / math.pi)  # D^0.5 t at t = 1
    d_one = 1.0 / math.gamma(0.5)  # RL/GL D^0.5 1 = t^-0.5/Γ(0.5) at t = 1
    caputo = run_scalar(GrunwaldLetnikov(0.5, h, 1, caputo=True), lambda t: 1.0 + t, h)
    plain = run_scalar(GrunwaldLetnikov(0.5, h, 1), lambda t: 1.0 + t, h)
    assert caputo == pytest.approx(d_t, abs=0.5 * h)
    assert plain == pytest.approx(d_t + d_one, abs=0.5 * h)
    # the difference is exactly the GL image of the constant f(0) = 1
    n = round(1.0 / h) + 1
    assert plain - caputo == pytest.approx(h ** -0.5 * gl_weights(0.5, n).sum(), rel=1e-12)


def test_caputo_small_beta_of_constant_is_zero_gl_is_about_the_constant():
    """β = 0.001 (PD^β-SMC): Caputo D^β of a constant is 0; GL gives ≈ the constant itself."""
    f0 = np.array([0.02, -0.07, 0.05])
    c, g = GrunwaldLetnikov(0.001, 0.01, caputo=True), GrunwaldLetnikov(0.001, 0.01)
    for _ in range(1000):
        vc, vg = c.update(f0), g.update(f0)
    assert np.all(vc == 0.0)
    assert np.allclose(vg, f0 * 10.0 ** -0.001 / math.gamma(0.999), rtol=1e-4)


def test_caputo_flag_is_a_no_op_for_integrals():
    x = np.random.default_rng(0).normal(size=(50, 3)) + 1.0
    a, b = GrunwaldLetnikov(-0.3, 0.01, caputo=True), GrunwaldLetnikov(-0.3, 0.01)
    assert np.array_equal([a.update(v) for v in x], [b.update(v) for v in x])


@pytest.mark.parametrize("order", [0.5, -0.2561, 0.001, 1.3])
def test_streaming_equals_batch_full_memory(order):
    """Full memory, across several doublings of the preallocated history (max_samples = 16)."""
    h, x = 0.01, np.random.default_rng(1).normal(size=(300, 3))
    op = GrunwaldLetnikov(order, h, 3, max_samples=16)
    out = np.array([op.update(v) for v in x])
    ref = batch_gl(order, x, h)
    assert np.max(np.abs(out - ref)) <= 1e-12 * max(1.0, np.max(np.abs(ref)))


@pytest.mark.parametrize("memory", [0, 1, 37, 299, 1000])
def test_finite_memory_equals_truncated_sum(memory):
    h, x = 0.01, np.random.default_rng(2).normal(size=(300, 3))
    op = GrunwaldLetnikov(-0.3, h, 3, memory=memory)
    out = np.array([op.update(v) for v in x])
    ref = batch_gl(-0.3, x, h, memory=memory)
    assert np.max(np.abs(out - ref)) <= 1e-12 * max(1.0, np.max(np.abs(ref)))


def test_gl_reset_restarts_the_history():
    x = np.random.default_rng(3).normal(size=(40, 3))
    for kw in ({}, {"memory": 7}, {"caputo": True}):
        op = GrunwaldLetnikov(0.4, 0.01, max_samples=8, **kw)
        first = [op.update(v) for v in x]
        op.reset()
        assert op.n_samples == 0
        assert np.array_equal(first, [op.update(v) for v in x]), kw


def test_gl_channels_are_independent():
    x = np.random.default_rng(4).normal(size=(100, 3))
    vec = GrunwaldLetnikov(-0.3, 0.01, 3)
    out = np.array([vec.update(v) for v in x])
    for c in range(3):
        sc = GrunwaldLetnikov(-0.3, 0.01, 1)
        ref = np.array([sc.update(v[c:c + 1])[0] for v in x])
        assert np.allclose(out[:, c], ref, rtol=1e-14, atol=1e-14)  # same sums, BLAS rounding only


@pytest.mark.parametrize("kwargs, name", [
    ({"order": float("nan"), "h": 0.01}, "order"),
    ({"order": 0.5, "h": 0.0}, "h"),
    ({"order": 0.5, "h": 0.01, "n_channels": 0}, "n_channels"),
    ({"order": 0.5, "h": 0.01, "memory": -1}, "memory"),
    ({"order": 1.5, "h": 0.01, "caputo": True}, "caputo"),
])
def test_gl_rejects_bad_arguments(kwargs, name):
    with pytest.raises(ValueError, match=name):
        GrunwaldLetnikov(**kwargs)


def test_gl_rejects_wrong_input_shape():
    with pytest.raises(ValueError, match="f_k"):
        GrunwaldLetnikov(0.5, 0.01, 3).update([1.0, 2.0])


# --- Oustaloup ---------------------------------------------------------------------------------

def _db_deg(ratio):
    return abs(20.0 * np.log10(np.abs(ratio))), abs(np.degrees(np.angle(ratio)))


@pytest.mark.parametrize("r", [0.5, -0.3])
def test_oustaloup_continuous_matches_s_to_the_r_at_band_centre(r):
    op = Oustaloup(r, 1e-3, 1e3, 5, h=1e-4)  # small h only so that w_high = 1e3 is allowed
    h_cont, _ = op.frequency_response([1.0])
    db, deg = _db_deg(h_cont[0] / (1j) ** r)
    assert db < 0.1 and deg < 1.0
    # two decades inside the edges it is still within 0.3°; one decade inside, 2.75° (r = 0.5) —
    # the "band a decade beyond the frequencies of interest" rule; at the edges themselves, 22.5°.
    for lo, hi, tol_db, tol_deg in ((1e-1, 1e1, 0.01, 0.3), (1e-2, 1e2, 0.03, 3.0)):
        w = np.logspace(np.log10(lo), np.log10(hi), 41)
        db, deg = _db_deg(op.frequency_response(w)[0] / (1j * w) ** r)
        assert np.max(db) < tol_db and np.max(deg) < tol_deg


@pytest.mark.parametrize("r", [0.5, -0.3])
def test_oustaloup_discrete_close_to_continuous_below_nyquist(r):
    op = Oustaloup(r, 1e-3, 1e2, 5, h=0.01)  # Nyquist 314 rad/s
    w = np.logspace(-3, 1, 41)
    h_cont, h_disc = op.frequency_response(w)
    db, deg = _db_deg(h_disc / h_cont)
    assert np.max(db) < 0.5 and np.max(deg) < 2.0
    assert op.sos.shape == (6, 6)  # 2N+1 = 11 real poles in 6 sections


def test_oustaloup_step_response_is_a_half_integral():
    op = Oustaloup(-0.5, 1e-3, 1e2, 5, h=0.01, n_channels=1)
    y = run_scalar(op, lambda t: 1.0, 0.01)
    assert y == pytest.approx(1.0 / math.gamma(1.5), rel=0.03)  # t^0.5/Γ(1.5) at t = 1


def test_oustaloup_channels_independent_and_reset():
    x = np.random.default_rng(5).normal(size=(200, 3))
    vec = Oustaloup(-0.3, 1e-3, 1e2, h=0.01)
    out = np.array([vec.update(v) for v in x])
    for c in range(3):
        sc = Oustaloup(-0.3, 1e-3, 1e2, h=0.01, n_channels=1)
        assert np.allclose(out[:, c], [sc.update(v[c:c + 1])[0] for v in x], rtol=0, atol=1e-15)
    vec.reset()
    assert np.array_equal(out, [vec.update(v) for v in x])


def test_oustaloup_prewarp_matches_exactly_at_its_frequency():
    op = Oustaloup(0.5, 1e-3, 1e2, h=0.01, prewarp=50.0)
    # bilinear with prewarp maps jω_c exactly: each first-order factor agrees, so the product does
    h_cont, h_disc = op.frequency_response([50.0])
    assert h_disc[0] == pytest.approx(h_cont[0], rel=1e-9)


@pytest.mark.parametrize("args, kwargs, name", [
    ((1.0, 1e-3, 1e2), {"h": 0.01}, "order"),
    ((-1.2, 1e-3, 1e2), {"h": 0.01}, "order"),
    ((0.5, 0.0, 1e2), {"h": 0.01}, "w_low"),
    ((0.5, 1e2, 1e1), {"h": 0.01}, "w_high"),
    ((0.5, 1e-3, 1e3), {"h": 0.01}, "w_high"),  # above Nyquist π/h = 314
    ((0.5, 1e-3, 1e2), {"h": -0.01}, "h"),
    ((0.5, 1e-3, 1e2, 2.5), {"h": 0.01}, "n"),
    ((0.5, 1e-3, 1e2), {"h": 0.01, "prewarp": 1e4}, "prewarp"),
])
def test_oustaloup_rejects_bad_arguments(args, kwargs, name):
    with pytest.raises(ValueError, match=f"^{name} "):
        Oustaloup(*args, **kwargs)
