"""The winged cone's compiled aerodynamics in ``mujoco.batch.Batch`` against one MjData stepped alone.

    python benchmarks/bench_winged_cone_batch.py [--cases 256] [--nthread 2] [--steps 200] [--repeat 3]

A benchmark, not a test: it asserts nothing about time.  Cases: hypersonic-ippdsc-small-platform built by
``mjatt.runner.prepare_plant`` (one model per case, as the batched engine builds them), each from its own
initial attitude, with the uncertainty window open over the timed steps (its most expensive branch) and
fixed surface commands.  Columns, interleaved round by round (medians over ``--repeat`` rounds), in µs per
simulation-step (one mj_step of one case):

  * batch + callback: ``Batch(nsim=cases, nthread)`` with ``set_models`` and
    ``WingedConeAdapter.batch_session`` (the compiled callback in batch mode), ``--steps`` steps of all cases;
  * batch, bare: the same batch with no passive callback (the aerodynamics are what mjatt adds);
  * alone + callback: one MjData of case 0 with today's bound single-run callback (``adapter.session``),
    ``cases × steps / nthread`` steps, one thread;
  * alone, bare: the same MjData with no callback.

The goal of issue 20 is stated against B = one MjData alone on one thread: the machine's limit is
nthread × B, so "batch share" = (alone µs) / (batch µs × nthread) is printed (1.0 = the limit).
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import mujoco
import mujoco.batch
import numpy as np

from mjatt.runner import prepare_plant
from mjatt.scenario import load_scenario
from mjatt.vehicles.winged_cone.adapter import WingedConeAdapter

SCENARIO = "hypersonic-ippdsc-small-platform"


def build(n: int):
    """n (model, adapter, data at its initial state) of SCENARIO, window open from t = 0."""
    cases = []
    for i in range(n):
        a0 = 0.10 + 0.04 * i / max(n - 1, 1)
        sc = load_scenario(SCENARIO, overrides=["plant.aero=compiled", "plant.uncertainty_start=0.0",
                                                "plant.uncertainty_stop=1000.0", f"initial.attitude=[{a0}, 0.0, 0.0]"])
        m, adapter = prepare_plant(sc)
        d = mujoco.MjData(m)
        adapter.set_initial(d, sc.initial)
        adapter.command(d, np.radians([2.0, -1.0, 0.5]))
        cases.append((m, adapter, d))
    return cases


def integration_state(m, d) -> np.ndarray:
    row = np.empty(mujoco.mj_stateSize(m, mujoco.mjtState.mjSTATE_INTEGRATION))
    mujoco.mj_getState(m, d, row, mujoco.mjtState.mjSTATE_INTEGRATION)
    return row


def time_batch(cases, nthread: int, steps: int, with_callback: bool) -> float:
    b = mujoco.batch.Batch(cases[0][0], nsim=len(cases), nthread=nthread)
    b.set_models([m for m, _, _ in cases])
    for i, (m, _, d) in enumerate(cases):
        b.state[i] = integration_state(m, d)
    if with_callback:
        with WingedConeAdapter.batch_session([a for _, a, _ in cases]):
            t0 = time.perf_counter()
            b.step(nstep=steps)
            wall = time.perf_counter() - t0
    else:
        t0 = time.perf_counter()
        b.step(nstep=steps)
        wall = time.perf_counter() - t0
    if not np.all(np.isfinite(b.bind("qvel"))):
        raise SystemExit("a batch case diverged: the timing would not be of the winged cone's flight")
    return wall / (len(cases) * steps) * 1e6


def time_alone(case, steps: int, with_callback: bool) -> float:
    m, adapter, d0 = case
    d = mujoco.MjData(m)
    mujoco.mj_setState(m, d, integration_state(m, d0), mujoco.mjtState.mjSTATE_INTEGRATION)
    if with_callback:
        with adapter.session(m, d):
            t0 = time.perf_counter()
            mujoco.mj_step(m, d, steps)
            wall = time.perf_counter() - t0
    else:
        t0 = time.perf_counter()
        mujoco.mj_step(m, d, steps)
        wall = time.perf_counter() - t0
    return wall / steps * 1e6


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--cases", type=int, default=256)
    p.add_argument("--nthread", type=int, default=2)
    p.add_argument("--steps", type=int, default=200, help="steps of every case in the batch columns")
    p.add_argument("--repeat", type=int, default=3)
    args = p.parse_args()
    cases = build(args.cases)
    alone_steps = args.cases * args.steps // args.nthread
    columns = {
        "batch + callback": lambda: time_batch(cases, args.nthread, args.steps, True),
        "batch, bare": lambda: time_batch(cases, args.nthread, args.steps, False),
        "alone + callback": lambda: time_alone(cases[0], alone_steps, True),
        "alone, bare": lambda: time_alone(cases[0], alone_steps, False),
    }
    for f in columns.values():  # warm-up round (numba's entry point, page faults)
        f()
    runs: dict[str, list[float]] = {k: [] for k in columns}
    for _ in range(args.repeat):
        for k, f in columns.items():
            runs[k].append(f())
    med = {k: statistics.median(v) for k, v in runs.items()}
    print(f"{SCENARIO}: {args.cases} cases x {args.steps} steps, nthread = {args.nthread}, "
          f"median of {args.repeat} (µs per simulation-step)")
    for k, v in med.items():
        print(f"  {k:18s} {v:8.2f}   (runs: {', '.join(f'{x:.2f}' for x in runs[k])})")
    share = med["alone + callback"] / (med["batch + callback"] * args.nthread)
    print(f"  batch share of the limit nthread x B (B = alone + callback): {share:.2f}")
    print(f"  callback's cost: batch {med['batch + callback'] - med['batch, bare']:.2f} µs, "
          f"alone {med['alone + callback'] - med['alone, bare']:.2f} µs per simulation-step")
    print(f"  load average: {', '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
