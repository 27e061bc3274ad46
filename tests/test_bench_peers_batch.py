"""benchmarks/bench_peers.py's crazyflie-batch case: what its columns count and what the RotorPy side flies.

Timing is not tested (a benchmark); these check the bookkeeping that its printed rates rest on.  The
RotorPy tests need torch and rotorpy's batched simulator (the bench extra) and skip without them."""

import math
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
import bench_peers  # noqa: E402

BATCH_CASE = next(c for c in bench_peers.CASES if c.batch)


def _columns(peers: dict, drones: int, duration: float) -> dict:
    case = bench_peers.Case(BATCH_CASE.id, BATCH_CASE.title, BATCH_CASE.scenario, BATCH_CASE.duration,
                            BATCH_CASE.quick, BATCH_CASE.overrides, batch=True)
    bench_peers.setup_batch_case(case, False, peers, drones, 1, duration)
    return case, {c.key: c for c in case.columns}


def test_mjatt_column_counts_drone_seconds_and_a_missing_peer_is_skipped():
    case, cols = _columns({"rotorpy_batch": "not installed: torch (hint)"}, drones=3, duration=0.05)
    assert set(cols) == {"mjatt_batch"} and case.skipped == {"rotorpy_batch": "not installed: torch (hint)"}
    r = cols["mjatt_batch"].run()
    assert r["sim"] == pytest.approx(3 * 0.05)  # drones × simulated seconds
    assert r["wall"] > 0 and np.isfinite(r["check"]["rms_pos_error"])


def test_cases_differ_in_start_only_and_fly_one_reference():
    scenarios = bench_peers.batch_scenarios(BATCH_CASE, 0.05, 4)
    starts = np.array([sc.initial["pos"] for sc in scenarios])
    assert len({tuple(p) for p in starts}) == 4
    assert np.all(np.abs(starts - [0.0, 0.0, 1.0]) <= 0.1 + 1e-12)
    assert all(sc.reference == scenarios[0].reference for sc in scenarios)


def test_rotorpy_batch_starts_from_each_case_and_hovers_at_its_start():
    torch = pytest.importorskip("torch")
    if bench_peers._probe(bench_peers._import_rotorpy_batch, "rotorpy"):
        pytest.skip("rotorpy's batched simulator is not installed")
    from rotorpy.simulate import simulate_batch

    scenarios = bench_peers.batch_scenarios(BATCH_CASE, 0.02, 2)
    half = math.radians(30.0) / 2  # mjatt's w-first quaternion of a 30° yaw, RotorPy's is [x, y, z, w]
    scenarios[1].initial["quat"] = [math.cos(half), 0.0, 0.0, math.sin(half)]
    args = bench_peers.rotorpy_crazyflie_batch(scenarios)
    x0 = args["initial_states"]
    assert np.allclose(x0["x"].numpy(), [sc.initial["pos"] for sc in scenarios])
    assert np.allclose(x0["q"].numpy(), [[0, 0, 0, 1], [0, 0, math.sin(half), math.cos(half)]])
    p = bench_peers.rotorpy_params()
    # at the hover speed the four rotors carry the weight exactly: 4 k_eta w² = m g
    assert 4 * p["k_eta"] * x0["rotor_speeds"][0, 0].item() ** 2 == pytest.approx(p["mass"] * 9.81)

    flat = args["trajectories"].update(np.zeros(2))
    again = args["trajectories"].update(np.full(2, 3.0))  # a later step must not overwrite the first's dict
    ref = scenarios[0].make_reference()
    assert np.allclose(flat["x"].numpy(), ref(0.0).pos) and np.allclose(again["x"].numpy(), ref(3.0).pos)
    assert flat["x"].shape == (2, 3) and flat["yaw"].shape == (2,)

    out = simulate_batch(**args, t_final=np.full(2, 0.02), t_step=0.001, safety_margin=0.25, terminate=False)
    state = out[1]
    # before the square starts (t < 2 s) the reference is the hover point: each drone starts off it by
    # its dispersion and, in 20 ms, has moved by far less than that (a wrong start or sign would not)
    drift = np.linalg.norm(state["x"][-1] - state["x"][0], axis=-1)
    assert np.all(drift < 1e-3), drift
    assert torch.is_tensor(x0["x"]) and all(e.name == "TIMEOUT" for e in out[6])
