"""The compiled winged-cone callback inside ``mujoco.batch.Batch`` (batch mode of
mjatt.vehicles.winged_cone.compiled): every case finds its own parameters by its model, and a batch of
different cases steps bit-identically to each case stepped alone with the bound single-run callback."""

from __future__ import annotations

import types

import mujoco
import numpy as np
import pytest

from mjatt.errors import CallbackError
from mjatt.runner import prepare_plant
from mjatt.scenario import load_scenario
from mjatt.vehicles.winged_cone import compiled
from mjatt.vehicles.winged_cone.adapter import WingedConeAdapter

batch_mod = pytest.importorskip("mujoco.batch")
pytestmark = pytest.mark.skipif(not compiled.AVAILABLE, reason="numba not installed")

STEPS = 600            # 0.6 s at the model's 1 ms
DIST_EVERY = 50        # the runner holds a disturbance moment over a control period; here 50 steps
# four cases of different configurations; each uncertainty window opens mid-run (or is open from the start)
CASES = {
    "small-platform, window 0.1-0.4 s": ("hypersonic-ippdsc-small-platform",
                                         ["plant.uncertainty_start=0.1", "plant.uncertainty_stop=0.4",
                                          "initial.attitude=[0.10, 0.01, 0.02]"]),
    "large physical, eq1, window 0.05-0.45 s": ("hypersonic-ippdsc-large",
                                                ["plant.transfer=eq1", "plant.uncertainty_start=0.05",
                                                 "plant.uncertainty_stop=0.45", "initial.rates=[0.01, 0.0, -0.02]"]),
    "frozen, window 0-0.3 s": ("hypersonic-ippdsc-frozen",
                               ["plant.uncertainty_start=0.0", "plant.uncertainty_stop=0.3",
                                "initial.attitude=[0.12, -0.01, 0.0]"]),
    "nominal platform, inertia scaled": ("hypersonic-ippdsc-platform",
                                         ["plant.inertia_scale=[1.2, 0.9, 1.1]", "initial.speed=4500.0"]),
}


def _controls(i: int, k: int) -> np.ndarray:
    """Fixed, per-case surface commands [rad] that change over the run."""
    return np.radians([2.0 + i, -1.0 * (i % 2), 0.5 * i]) * (1.0 if k < STEPS // 2 else -0.5)


def _moment(i: int, k: int) -> np.ndarray:
    """Disturbance moment (l, m, n) [N m] of case i in control period k // DIST_EVERY."""
    j = k // DIST_EVERY
    return np.array([1.0e4 * (i + 1) * np.sin(j), -2.0e4 * np.cos(j + i), 5.0e3 * j])


def _case(name: str, overrides: list[str]):
    """(scenario, model, adapter, data at the scenario's initial state) as the runner builds them."""
    sc = load_scenario(name, overrides=["plant.aero=compiled", *overrides])
    m, adapter = prepare_plant(sc)
    d = mujoco.MjData(m)
    adapter.set_initial(d, sc.initial)
    return sc, m, adapter, d


def _state_row(m, d) -> np.ndarray:
    row = np.empty(mujoco.mj_stateSize(m, mujoco.mjtState.mjSTATE_INTEGRATION))
    mujoco.mj_getState(m, d, row, mujoco.mjtState.mjSTATE_INTEGRATION)
    return row


def _alone(name, overrides, i):
    """Case i stepped alone in its own MjData with today's bound callback: its (qpos, qvel, act) after every
    step, the calls counted, and the adapter's logged signals at the end."""
    sc, m, adapter, d = _case(name, overrides)
    out = []
    with adapter.session(m, d):
        for k in range(STEPS):
            if k % DIST_EVERY == 0:
                adapter.set_disturbance(d, _moment(i, k))
            adapter.command(d, _controls(i, k))
            mujoco.mj_step(m, d)
            out.append((d.qpos.copy(), d.qvel.copy(), d.act.copy()))
        logged = _read(adapter, d, float(d.time))
        calls = adapter.handler.calls
    return out, calls, logged


def _read(adapter, data, t) -> dict:
    buffers = {s: np.zeros((1, w)) for s, w in adapter.SIGNALS.items()}
    adapter.read(data, t, buffers, 0)
    return buffers


@pytest.mark.parametrize("persistent", [False, True])
def test_batch_of_different_cases_is_bit_identical_to_each_alone(persistent):
    """Four cases (two plant presets, three uncertainty windows that open mid-run or at once, free and
    frozen flight, other initial states and inertias) in one Batch on two threads, each on its own model:
    qpos, qvel and act after every step equal each case's single run exactly, as do the calls counted
    (four RK4 stages a step) and the adapter's logged signals (read from the batch's rows).  Both kinds of
    batch: MjData shared by the simulations of a thread, and one MjData per simulation (``persistent``)."""
    built = [_case(name, ov) for name, ov in CASES.values()]
    models = [m for _, m, _, _ in built]
    adapters = [a for _, _, a, _ in built]
    assert len({mm._address for mm in models}) == len(models)
    b = batch_mod.Batch(models[0], nsim=len(built), nthread=2, persistent=persistent)
    b.set_models(models)
    for i, (_, m, _, d) in enumerate(built):
        b.state[i] = _state_row(m, d)
    qpos, qvel, act, ctrl = b.bind("qpos"), b.bind("qvel"), b.bind("act"), b.bind("ctrl")
    before = mujoco.get_mjcb_passive()
    batched = []
    with WingedConeAdapter.batch_session(adapters):
        assert compiled.bound_rows() == len(adapters)
        for k in range(STEPS):
            for i, a in enumerate(adapters):
                if k % DIST_EVERY == 0:
                    a.set_disturbance(None, _moment(i, k))
                a.command(types.SimpleNamespace(ctrl=ctrl[i]), _controls(i, k))
            b.step()
            batched.append((qpos.copy(), qvel.copy(), act.copy()))
        calls = [a.handler.calls for a in adapters]
        t = float(b.bind("time")[0])
        logged = [_read(a, types.SimpleNamespace(qpos=qpos[i], qvel=qvel[i], act=act[i]), t)
                  for i, a in enumerate(adapters)]
    assert compiled.bound_rows() == 0 and mujoco.get_mjcb_passive() is before
    moved = set()
    for i, (name, ov) in enumerate(CASES.values()):
        alone, alone_calls, alone_logged = _alone(name, ov, i)
        for k in range(STEPS):
            for f, (got, want) in enumerate(zip((x[i] for x in batched[k]), alone[k])):
                assert np.array_equal(got, want), (list(CASES)[i], k, ("qpos", "qvel", "act")[f])
        assert calls[i] == alone_calls == 4 * STEPS
        for s, v in alone_logged.items():
            assert np.array_equal(logged[i][s], v), (list(CASES)[i], s)
        moved.add(tuple(alone[-1][0]))
    # the cases are really different (a table keyed wrongly would give some the same trajectory)
    assert len(moved) == len(CASES)


def test_every_uncertainty_window_is_open_during_the_run():
    """The cases above exercise the uncertainty factors: each window (but the nominal case's) opens and
    (but the frozen one's, open at t = 0) starts after the run does."""
    windows = []
    for name, ov in CASES.values():
        a = _case(name, ov)[2]
        windows.append((a.handler.uncertainty.active_any, a.handler.uncertainty.start, a.handler.uncertainty.stop))
    opened = [(s, e) for on, s, e in windows if on]
    assert len(opened) == 3 and all(e < STEPS * 1e-3 for _, e in opened)
    assert sum(s > 0.0 for s, _ in opened) == 2


def test_batch_session_that_raises_leaves_nothing_bound():
    """A batch session whose body raises unbinds every case and restores the global callback; so does one
    refused at the start (a Python-backend case; another mjcb_passive already installed), binding nothing."""
    before = mujoco.get_mjcb_passive()
    built = [_case(name, ov) for name, ov in list(CASES.values())[:2]]
    adapters = [a for _, _, a, _ in built]
    with pytest.raises(RuntimeError, match="boom"):
        with WingedConeAdapter.batch_session(adapters):
            assert compiled.bound_rows() == 2
            raise RuntimeError("boom")
    assert compiled.bound_rows() == 0 and mujoco.get_mjcb_passive() is before
    python = _case("hypersonic-ippdsc-platform", ["plant.aero=python"])[2]
    assert not python.batchable and all(a.batchable for a in adapters)
    with pytest.raises(CallbackError, match="plant.aero = 'python'"):
        WingedConeAdapter.batch_session([adapters[0], python])
    assert compiled.bound_rows() == 0

    def foreign(m, d):  # a Python mjcb_passive of someone else's: the batch could not call it
        pass

    mujoco.set_mjcb_passive(foreign)
    try:
        with pytest.raises(CallbackError, match="another mjcb_passive"):
            with WingedConeAdapter.batch_session(adapters):
                pass
        assert compiled.bound_rows() == 0 and mujoco.get_mjcb_passive() is foreign
    finally:
        mujoco.set_mjcb_passive(before)
    # the handlers came back with their parameters: a single run binds them again
    for _, m, a, d in built:
        with a.session(m, d):
            mujoco.mj_step(m, d)
        assert a.handler.calls == 4


def test_moment_set_in_a_batch_reaches_the_case_row():
    """set_disturbance writes the case's own row of the batch table (the callback reads it there), and the
    handler takes the value with it when the session ends."""
    adapters = [_case(name, ov)[2] for name, ov in list(CASES.values())[:3]]
    with WingedConeAdapter.batch_session(adapters):
        for i, a in enumerate(adapters):
            a.set_disturbance(None, _moment(i, 7 * DIST_EVERY))
        rows = compiled._batch_table[0][1]
        for i, a in enumerate(adapters):
            assert np.array_equal(rows[a.handler.case, compiled.P_EXT:compiled.P_EXT + 3], _moment(i, 7 * DIST_EVERY))
    for i, a in enumerate(adapters):
        assert np.array_equal(a.handler.params[compiled.P_EXT:compiled.P_EXT + 3], _moment(i, 7 * DIST_EVERY))
