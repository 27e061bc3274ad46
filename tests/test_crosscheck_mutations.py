"""Cross-checks that can fail (issue 14): the winged cone's analytic model has its own aerodynamics, and
deliberate modelling errors applied to the MuJoCo side through the ``perturb`` hook (CLI ``--perturb``,
scenario overrides) or by patching a constant make ``mjatt crosscheck`` fail, while the shipped models pass.

The independent transcription (``aero_data``) is checked here against the figures the spec prints for
paper 004's database (its "sanity figures at M = 15, α = 0.14 rad"), not only against ``aero``."""

from __future__ import annotations

import ast
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from mjatt.vehicles.winged_cone import aero, aero_data
from mjatt.vehicles.winged_cone import analytic as an

ROOT = Path(__file__).resolve().parents[1]
CMA_PERTURBATION = "plant.aero_offsets=[0, 0, 0, 0, 1.92e-3, 0]"   # Cma constant −2.192e-2 → −2.0e-2


# ---- the independent path is independent -----------------------------------------------------------------------
def test_analytic_model_never_imports_the_mujoco_side_aerodynamics():
    code = ("import sys, mjatt.vehicles.winged_cone.analytic; "
            "print([m for m in sys.modules if m.rsplit('.', 1)[-1] in ('aero', 'callback', 'compiled')])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"
    for name in ("analytic.py", "aero_data.py"):
        tree = ast.parse((ROOT / "mjatt/vehicles/winged_cone" / name).read_text())
        imported = {a.name for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) for a in n.names}
        imported |= {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
        assert not imported & {"aero", "callback", "compiled", "mujoco"}, (name, imported)


def test_analytic_model_runs_with_the_mujoco_side_aerodynamics_sabotaged(monkeypatch):
    """Every aerodynamic function of aero.py raising: the analytic model still flies (it calls none of them)."""
    def boom(*a, **k):
        raise AssertionError("the analytic model called aero.py")

    for name in ("aero_wrench", "coefficients", "coefficient_parts", "_parts", "density", "speed_of_sound", "mach",
                 "gravity", "dynamic_pressure", "wind_to_body", "attitude_from_flight"):
        monkeypatch.setattr(aero, name, boom)

    class Hold:
        def compute(self, t, state):
            return np.array([-0.1, -0.1, 0.0])

    r = an.simulate_hypersonic(Hold(), np.linspace(0.0, 0.05, 6), attitude=(0.14, 0.0, 0.0), alpha_scale=5.0)
    assert np.all(np.isfinite(r.attitude)) and r.attitude[-1, 0] != 0.14


# ---- the transcription against the spec's printed figures ----------------------------------------------------------
def test_aero_data_reproduces_the_printed_flight_condition_and_sanity_figures():
    """Spec for paper 004: ρ = 0.01347 kg/m³, q̄ ≈ 141 878 Pa, g ≈ 9.699 m/s², Ma ≈ 15.11 at 33 km, 4590 m/s;
    at M = 15, α = 0.14 rad, δ = 0: C_L = 0.0922, C_D = 0.0190 (L/D 4.85), C_m = −1.16e-3, Cmq −0.337,
    Clp −0.059, Cnr −0.438, CYβ −0.39, Clβ −0.022, Cnβ −0.068 /rad; Cm_RUD ≈ −7.4e-4 (cancelling Mach terms)."""
    assert an.density(33000.0) == pytest.approx(0.01347, rel=1e-3)
    assert 0.5 * an.density(33000.0) * 4590.0 ** 2 == pytest.approx(141878, rel=1e-4)
    assert an.gravity(33000.0) == pytest.approx(9.699, rel=1e-4)
    assert 4590.0 / an.speed_of_sound(33000.0) == pytest.approx(15.11, abs=0.01)
    A = math.degrees(0.14)
    c = an.coefficients(A, 15.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    assert c["CL"] == pytest.approx(0.0922, abs=5e-5) and c["CD"] == pytest.approx(0.0190, abs=5e-5)
    assert c["CL"] / c["CD"] == pytest.approx(4.85, abs=0.005)
    assert c["Cm"] == pytest.approx(-1.16e-3, abs=5e-6)
    poly = {k: an.polynomial(aero_data.TERMS[k], A, 15.0) for k in aero_data.TERMS}
    # within one unit of the last printed digit (the spec's −0.068 for Cnβ is −0.0675 rounded up)
    for k, (v, unit) in {"Cmq": (-0.337, 1e-3), "Clp": (-0.059, 1e-3), "Cnr": (-0.438, 1e-3), "CYb": (-0.39, 1e-2),
                         "Clb": (-0.022, 1e-3), "Cnb": (-0.068, 1e-3)}.items():
        assert poly[k] == pytest.approx(v, abs=unit), k
    assert poly["Cm_RUD"] == pytest.approx(-7.4e-4, abs=5e-6)


def test_aero_data_reproduces_the_printed_control_derivative_and_trim():
    """Spec: ∂CL_RE/∂RE = −4.14e-4 − 3.51e-6 A + 8.72e-6 M − 1.7e-7 A M at δ = 0; "trim α 6.2°" (the
    aerodynamic C_m = 0 at δ = 0, M = 15); "lift = weight near α = 1.3°" at the Table 1 condition."""
    from scipy.optimize import brentq

    for A, M in ((2.0, 10.0), (8.0, 15.0)):
        h = 1e-3
        up = an.polynomial(aero_data.TERMS["CL_E"], A, M, h)
        down = an.polynomial(aero_data.TERMS["CL_E"], A, M, -h)
        assert (up - down) / (2 * h) == pytest.approx(-4.14e-4 - 3.51e-6 * A + 8.72e-6 * M - 1.7e-7 * A * M, rel=1e-9)
    trim = brentq(lambda A: an.coefficients(A, 15.0, 0, 0, 0, 0, 0, 0, 0)["Cm"], 2.0, 12.0)
    assert trim == pytest.approx(6.2, abs=0.05)
    Ma = 4590.0 / an.speed_of_sound(33000.0)
    qS = 0.5 * an.density(33000.0) * 4590.0 ** 2 * aero_data.S_REF
    weight = aero_data.MASS * an.gravity(33000.0)
    level = brentq(lambda A: an.coefficients(A, Ma, 0, 0, 0, 0, 0, 0, 0)["CL"] * qS - weight, 0.0, 5.0)
    assert level == pytest.approx(1.3, abs=0.05)


@pytest.mark.parametrize("seed", range(3))
def test_both_transcriptions_agree(seed):
    """aero_data's tables and aero.py's hand-written functions (written separately) give the same six
    coefficients over the database's range (0–12°, M 5–24, ±20°, β and rates)."""
    rng = np.random.default_rng(seed)
    for _ in range(50):
        A, M, beta = rng.uniform(0, 12), rng.uniform(5, 24), rng.uniform(-0.05, 0.05)
        le, re, rud = rng.uniform(-20, 20, 3)
        ph, qh, rh = rng.uniform(-1e-3, 1e-3, 3)
        ref = aero.coefficients(A, M, beta, le, re, rud, ph, qh, rh)
        got = an.coefficients(A, M, beta, le, re, rud, ph, qh, rh)
        for k, v in got.items():
            assert v == pytest.approx(getattr(ref, k), rel=1e-10, abs=1e-16), (k, A, M)


def test_wind_axes_force_composition_agrees_with_the_mujoco_side_frame():
    """Own composition F_b = R_y(−α) R_z(β) (−D, Y, −L) and r × F against aero's C_bw and its site moments."""
    args = (0.12, 0.03, 4500.0, 32000.0, (0.01, -0.02, 0.015), (-0.1, 0.05, 0.02))
    for transfer in ("site", "eq1", "none"):
        ref = aero.aero_wrench(*args, aero.AeroConfig(alpha_scale=5.0, transfer=transfer))
        got = an.wind_axes_wrench(*args, alpha_scale=5.0, transfer=transfer, x_cg=aero_data.X_CG)
        np.testing.assert_allclose(got.force_body, ref.force, rtol=1e-11)
        np.testing.assert_allclose(got.moment_cg, ref.moment_cg, rtol=1e-9, atol=1e-6)


# ---- mutations on the MuJoCo side fail the cross-check; the shipped model passes ----------------------------------
def _hypersonic(perturb=(), duration=2.0):
    from mjatt.vehicles.winged_cone.crosscheck import crosscheck_hypersonic

    return crosscheck_hypersonic(duration=duration, sensitivity=False, cases=("free",), perturb=perturb)


def test_hypersonic_crosscheck_passes_unperturbed():
    r = _hypersonic()
    assert r["passed"], r["cases"]["free"]["failures"]


def test_hypersonic_crosscheck_fails_with_the_cma_constant_perturbed():
    """Cma's constant −2.192e-2 → −2.0e-2 (ΔC_m = +1.92e-3) in the MuJoCo plant only: the cross-check fails."""
    r = _hypersonic([CMA_PERTURBATION])
    c = r["cases"]["free"]
    assert not r["passed"] and {"alpha", "q"} <= set(c["failures"]), c["failures"]
    assert c["max_alpha_diff"] > 100 * c["targets"]["alpha"]


def test_hypersonic_crosscheck_fails_with_the_reference_area_changed_in_aero(monkeypatch):
    """S = 334.73 → 300 m² in aero.py (the Python backend reads it at every call): caught, because the
    analytic model's S is its own (aero_data.S_REF)."""
    monkeypatch.setattr(aero, "AREA", 300.0)
    assert aero_data.S_REF == 334.73
    r = _hypersonic(["plant.aero=python"], duration=1.0)
    assert not r["passed"], r["cases"]["free"]


def test_hypersonic_crosscheck_fails_with_the_mjcf_roll_inertia_changed():
    """J_x 637 234 → 537 234 kg m² in the plant: caught, the analytic model takes Table 1's inertia."""
    r = _hypersonic(["plant.inertia=[537234.0, 6101181.0, 6101181.0]"])
    assert not r["passed"] and "p" in r["cases"]["free"]["failures"], r["cases"]["free"]["failures"]


def test_satellite_crosscheck_fails_with_the_wheel_spin_inertia_left_inside_J():
    """J + I_s (paper 000: I_s = 0.7259e-4 kg m²) in the MuJoCo plant, the analytic model with J: the closed
    loop deviates ~1e-7 rad/s, far above its target (10 × the 2.8e-11 measured)."""
    from mjatt.vehicles.satellite.crosscheck import crosscheck_satellite

    Is = 0.7259e-4
    r = crosscheck_satellite(open_loop_duration=2.0, closed_loop_duration=50.0,
                             perturb=[f"plant.inertia=[{50 + Is!r}, {75 + Is!r}, {100 + Is!r}]"])
    c = r["cases"]["closed_loop_pd"]
    assert not r["passed"] and "omega" in c["failures"], c
    assert c["max_omega_diff"] > 100 * c["targets"]["omega"]


def test_cli_perturb_reaches_the_mujoco_side_and_bad_keys_exit_2():
    run = [sys.executable, "-m", "mjatt.cli", "crosscheck", "hypersonic", "--perturb", "plant.no_such_key=1"]
    p = subprocess.run(run, capture_output=True, text=True)
    assert p.returncode == 2 and "no_such_key" in p.stderr and "Traceback" not in p.stderr, p.stderr


def test_every_crosscheck_target_follows_the_rule():
    """Each target = MARGIN × its measured figure (floored at the rounding level), MARGIN ≤ 100, per case."""
    from mjatt.analytic import MARGIN, ROUNDING_FLOOR
    from mjatt.vehicles.crazyflie import crosscheck as cf
    from mjatt.vehicles.satellite import crosscheck as sat
    from mjatt.vehicles.winged_cone import crosscheck as wc

    assert MARGIN <= 100
    for mod in (sat, cf, wc):
        assert set(mod.TARGETS) == set(mod.MEASURED)
        for case, measured in mod.MEASURED.items():
            assert set(mod.TARGETS[case]) == set(measured) == set(mod.UNITS), (mod.__name__, case)
            for k, v in measured.items():
                t = mod.TARGETS[case][k]
                assert MARGIN * max(v, ROUNDING_FLOOR) <= t * (1 + 1e-12) <= 1.1 * MARGIN * max(v, ROUNDING_FLOOR), (case, k)
    json.dumps({m.__name__: m.TARGETS for m in (sat, cf, wc)})
