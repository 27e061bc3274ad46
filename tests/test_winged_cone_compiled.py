"""The compiled winged-cone passive callback (mjatt.vehicles.winged_cone.compiled) against the Python
reference (callback.WingedConeAero, mj_applyFT): per call, per run, and its install/remove life cycle."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from mjatt.models import load_model
from mjatt.runner import simulate
from mjatt.scenario import load_scenario
from mjatt.vehicles.winged_cone import aero
from mjatt.vehicles.winged_cone import callback as cb
from mjatt.vehicles.winged_cone import compiled
from mjatt.vehicles.winged_cone.adapter import WingedConeAdapter

pytestmark = pytest.mark.skipif(not compiled.AVAILABLE, reason="numba not installed")

STATE = ("attitude", "rates", "flight", "pos", "quat", "deflection")
AERO_OUT = ("aero_force", "aero_moment", "mach_qbar")
CASES = {  # one factor at a time from the platform scenario (its own defaults: small case, site, free)
    "none": ["plant.uncertainty=none"],
    "small": [],
    "large": ["plant.uncertainty=large"],
    "physical": ["plant.alpha_scale=57.29577951308232"],
    "eq1": ["plant.transfer=eq1"],
    "transfer-none": ["plant.transfer=none"],
    "frozen": ["plant.flight_mode=frozen"],
}
WORST: dict = {}
SHORT = ["duration=1.0", "plant.uncertainty_start=0.2", "plant.uncertainty_stop=0.8"]


def _rel(a, b) -> float:
    return float(np.abs(a - b).max() / max(1.0, np.abs(b).max()))


def _pair(name: str, overrides: list[str]):
    runs = {b: simulate(load_scenario(name, overrides=overrides + [f"plant.aero={b}"]), progress=False)
            for b in ("compiled", "python")}
    return runs["compiled"], runs["python"]


def _assert_agree(c, p, tol=1e-12):
    assert c.status == p.status and len(c.times) == len(p.times)
    worst = {s: _rel(c.signals[s], p.signals[s]) for s in STATE + AERO_OUT}
    for s in STATE:
        assert worst[s] <= tol, (s, worst)
    for s in AERO_OUT:  # polynomials of the state: they magnify its last-bit differences
        assert worst[s] <= 10 * tol, (s, worst)
    return worst


def _random_state(m, d, rng):
    d.qpos[:3] = [rng.uniform(-100, 100), rng.uniform(-100, 100), rng.uniform(30000, 36000)]
    q = rng.normal(size=4)
    d.qpos[3:7] = q / np.linalg.norm(q)
    d.qvel[3:6] = rng.normal(0, 0.05, 3)
    d.act[:] = rng.uniform(-0.35, 0.35, 3)
    d.time = rng.uniform(0.0, 40.0)
    mujoco.mj_forward(m, d)
    # the airspeed within ±15° of the nose (the database's range and beyond), in the body's own frame
    R = d.xmat[1].reshape(3, 3)
    d.qvel[:3] = R @ (rng.uniform(4000, 5000) * np.array([1.0, *rng.uniform(-0.25, 0.25, 2)]))
    mujoco.mj_forward(m, d)


@pytest.mark.parametrize("preset", ["physical", "platform"])
@pytest.mark.parametrize("transfer", aero.TRANSFER_MODES)
@pytest.mark.parametrize("mode", cb.FLIGHT_MODES)
def test_per_call_qfrc_equals_mj_applyFT_reference(preset, transfer, mode):
    """At random states (times inside and outside the uncertainty window), the compiled handler's
    qfrc_passive equals the Python handler's (mj_applyFT) to 1e-12 of its magnitude (for every case; the
    largest seen is recorded in WORST).  mj_applyFT's Jacobian takes its lever arms through the subtree
    CoM at H ≈ 3.6e4 m, where one rounding is ~4e-12 m: times |F| ~ 3e6 N that is ~1e-12 of the
    moments — the bound is the reference's own rounding."""
    m = load_model("winged_cone")
    d = mujoco.MjData(m)
    cfg = aero.AeroConfig(alpha_scale=aero.PRESETS[preset].alpha_scale, transfer=transfer)
    rng = np.random.default_rng(4)
    for case in ("none", "small", "large"):
        unc = aero.UNCERTAINTY_CASES[case].window(5.0, 35.0)
        hp = cb.WingedConeAero(m, cfg, mode, unc)
        hc = compiled.CompiledWingedConeAero(m, cfg, mode, unc)
        for _ in range(30):
            _random_state(m, d, rng)
            ext = rng.normal(0, 1e5, 3)
            hp.set_moment(ext)
            hc.set_moment(ext)
            d.qfrc_passive[:] = 0.0
            hp(m, d)
            ref = d.qfrc_passive.copy()
            d.qfrc_passive[:] = 0.0
            hc.bind(d)
            try:
                hc(m, d)
            finally:
                hc.unbind()
            err = np.abs(d.qfrc_passive - ref).max() / np.abs(ref).max()
            WORST["qfrc"] = max(WORST.get("qfrc", 0.0), err)
            assert err <= 2e-12, (case, d.time)
        assert hc.calls == 30 and compiled.bound_rows() == 0


def test_logged_aero_outputs_equal_aero_wrench():
    """The compiled wrench (logged by the adapter) is aero.aero_wrench's arithmetic: the polynomials are
    compiled from aero's own source (their powers written as products), so the numbers are the same to the
    last bit."""
    m = load_model("winged_cone")
    rng = np.random.default_rng(7)
    for cfg in (aero.PHYSICAL, aero.PLATFORM, aero.AeroConfig(transfer="eq1"), aero.AeroConfig(transfer="none")):
        for unc in (aero.NO_UNCERTAINTY, aero.SMALL, aero.LARGE):
            h = compiled.CompiledWingedConeAero(m, cfg, "free", unc)
            for _ in range(50):
                a, b, V, H = rng.uniform(-0.1, 0.3), rng.uniform(-0.05, 0.05), rng.uniform(4e3, 5e3), rng.uniform(3e4, 3.6e4)
                pqr, de, t = rng.normal(0, 0.05, 3), rng.uniform(-0.35, 0.35, 3), rng.uniform(19.0, 31.0)
                w = aero.aero_wrench(a, b, V, H, pqr, de, cfg, unc.factors(t))
                o = compiled.aero_outputs(h, a, b, V, H, pqr, de, t)
                want = np.r_[w.force, w.moment_ref, w.moment_cg, w.L, w.D, w.Y, w.qbar, w.mach]
                assert np.array_equal(o[:14], want), (cfg, unc.name)


def test_shipped_scenario_compiled_equals_python():
    """hypersonic-ippdsc-small-platform with the uncertainty window and the α ramp moved into a 3 s run
    (the golden test's shortening): every state signal agrees to 1e-12.  (The full 40 s run agrees as
    well — measured by benchmarks/bench_winged_cone.py --agreement, ~30 s of runs: too slow for every CI run.)"""
    c, p = _pair("hypersonic-ippdsc-small-platform",
                 ["duration=3.0", "plant.uncertainty_start=1.0", "plant.uncertainty_stop=2.0",
                  "reference.t_start=0.5", "reference.t_ramp=1.0"])
    assert c.status == "completed"
    _assert_agree(c, p)


@pytest.mark.parametrize("case", list(CASES))
def test_each_case_compiled_equals_python(case):
    c, p = _pair("hypersonic-ippdsc-small-platform", SHORT + CASES[case])
    _assert_agree(c, p)


def test_plant_aero_key_is_checked():
    a = WingedConeAdapter(load_model("winged_cone"))
    with pytest.raises(ValueError, match="plant.aero"):
        a.configure({"aero": "fortran"})
    a.configure({"aero": "python"})
    assert type(a.handler) is cb.WingedConeAero
    a.configure({})
    assert isinstance(a.handler, compiled.CompiledWingedConeAero)


def test_without_numba_compiled_is_refused_python_runs(monkeypatch):
    """Without numba: the compiled backend is refused with one line (no silent switch: the backends agree
    only to rounding), the adapter itself and plant.aero = "python" still work."""
    monkeypatch.setattr(compiled, "AVAILABLE", False)
    a = WingedConeAdapter(load_model("winged_cone"))
    assert type(a.handler) is cb.WingedConeAero
    with pytest.raises(ValueError, match="needs numba"):
        a.configure({"aero": "compiled"})
    a.configure({"aero": "python"})


def _data_flying(m):
    d = mujoco.MjData(m)
    d.qpos[2] = aero.H0
    d.qvel[0] = aero.V0
    mujoco.mj_forward(m, d)
    return d


def test_removed_after_run_and_on_errors_other_models_unaffected():
    """The compiled callback is installed for its run only (also removed when the run raises), applies
    nothing to other models or data, and two compiled handlers (two models) coexist."""
    m1, m2 = load_model("winged_cone"), load_model("winged_cone")
    assert mujoco.get_mjcb_passive() is None
    h1 = compiled.CompiledWingedConeAero(m1, aero.PLATFORM)
    d1, d2 = _data_flying(m1), _data_flying(m2)
    with pytest.raises(RuntimeError, match="boom"):
        with h1.session(m1, d1):
            assert mujoco.get_mjcb_passive() is h1.c_callback  # the C function itself, no Python dispatch
            mujoco.mj_step(m1, d1)
            assert h1.calls == 4 and np.abs(d1.qfrc_passive).max() > 0
            mujoco.mj_step(m2, d2)                          # another model: nothing applied
            assert not d2.qfrc_passive.any()
            d1b = _data_flying(m1)
            mujoco.mj_step(m1, d1b)                         # the same model, another data: nothing
            assert not d1b.qfrc_passive.any() and h1.calls == 4
            raise RuntimeError("boom")
    assert mujoco.get_mjcb_passive() is None and cb.active_models() == 0 and compiled.bound_rows() == 0
    mujoco.mj_step(m1, d1)
    assert not d1.qfrc_passive.any() and h1.calls == 4
    # two models, each with its handler, stepped alternately: each as the Python reference alone
    ref = {}
    for m in (m1, m2):
        d = _data_flying(m)
        with cb.installed(m, cb.WingedConeAero(m, aero.PLATFORM)):
            mujoco.mj_step(m, d, 5)
        ref[m._address] = d.qpos.copy()
    ha, hb = (compiled.CompiledWingedConeAero(m, aero.PLATFORM) for m in (m1, m2))
    da, db = _data_flying(m1), _data_flying(m2)
    with ha.session(m1, da), hb.session(m2, db):
        for _ in range(5):
            mujoco.mj_step(m1, da)
            mujoco.mj_step(m2, db)
    assert _rel(da.qpos, ref[m1._address]) <= 1e-14 and _rel(db.qpos, ref[m2._address]) <= 1e-14
    assert (ha.calls, hb.calls) == (20, 20) and mujoco.get_mjcb_passive() is None


def test_next_to_a_foreign_callback_and_python_handlers():
    """With an earlier foreign callback (or a Python handler) installed, the Python dispatcher runs and
    calls the compiled handler's own row: the same numbers."""
    m1, m2 = load_model("winged_cone"), load_model("winged_cone")
    seen = []
    mujoco.set_mjcb_passive(lambda m, d: seen.append(m._address))
    try:
        hc = compiled.CompiledWingedConeAero(m1, aero.PLATFORM)
        hp = cb.WingedConeAero(m2, aero.PLATFORM)
        d1, d2, d3 = _data_flying(m1), _data_flying(m2), _data_flying(m1)
        seen.clear()  # their mj_forward ran the foreign callback
        with hc.session(m1, d1), cb.installed(m2, hp):
            assert mujoco.get_mjcb_passive() is cb._dispatch
            mujoco.mj_step(m1, d1)
            mujoco.mj_step(m2, d2)
        assert (hc.calls, hp.calls) == (4, 4) and seen == []
        assert _rel(d1.qpos, d2.qpos) <= 1e-14
        mujoco.mj_step(m1, d3)
        assert seen == [m1._address] * 4
    finally:
        mujoco.set_mjcb_passive(None)


def test_compiled_flight_state_equals_adapter_flight_state():
    """The adapter's state read (compiled backend) is adapter.flight_state to rounding, at random poses."""
    from mjatt.vehicles.winged_cone.adapter import flight_state

    rng = np.random.default_rng(11)
    for _ in range(500):
        quat = rng.normal(size=4) * rng.uniform(0.5, 2.0)   # not normalised: both normalise
        v, w = rng.normal(0, 3000, 3), rng.normal(0, 0.5, 3)
        ref = flight_state(quat, v, w)
        got = compiled.flight_state(quat, v, w)
        want = (ref["alpha"], ref["beta"], ref["mu"], ref["V"], ref["gamma"], ref["chi"], *ref["pqr"])
        assert np.allclose(got, want, rtol=0, atol=1e-12 * max(1.0, ref["V"])), (got, want)
        assert np.allclose(got, want, rtol=1e-12, atol=1e-13) or abs(abs(ref["mu"]) - np.pi) < 1e-9


_FRESH_PROCESS = """
import json, sys
import numpy as np
from mjatt.runner import simulate
from mjatt.scenario import load_scenario
from mjatt.vehicles.winged_cone import compiled
r = simulate(load_scenario("hypersonic-ippdsc-small-platform", overrides=["duration=0.2"]), progress=False)
print(json.dumps({"hits": compiled._build()["passive"]._cache_hits, "status": r.status,
                  "moment": r.signals["aero_moment"][-1].tolist(), "pos": r.signals["pos"][-1].tolist()}))
"""


def test_the_c_entry_point_loads_from_the_cache_in_a_new_process_and_acts():
    """The C callback holds none of a process's addresses (it reads them from mjatt.jit.process_words), so
    a new process loads it from numba's cache instead of compiling it: the second of two fresh processes
    reports a cache hit, and both step the winged cone to what this process's run gives (the same bits)."""
    import json
    import subprocess
    import sys

    ref = simulate(load_scenario("hypersonic-ippdsc-small-platform", overrides=["duration=0.2"]), progress=False)
    runs = [json.loads(subprocess.run([sys.executable, "-c", _FRESH_PROCESS], capture_output=True, text=True,
                                      check=True).stdout.splitlines()[-1]) for _ in range(2)]
    assert runs[1]["hits"] == 1
    for r in runs:
        assert r["status"] == "completed"
        assert r["moment"] == ref.signals["aero_moment"][-1].tolist()
        assert r["pos"] == ref.signals["pos"][-1].tolist()
