"""How a batch's physics scales with its threads: µs per simulation-step of one MjData alone against the
batched engine's :class:`mjatt.batch.Stepper` on 1 and on ``--threads`` threads, for one scenario per vehicle.

    python benchmarks/bench_batch_threads.py [--sims 64] [--steps 1000] [--repeat 3] [--threads 2] [--only ID ...]

A benchmark, not a test: it asserts nothing about time.  Per case, round-robin over the columns
(``--repeat`` rounds, medians), every simulation from its case's initial state, zero controls:

  * alone: one MjData of the case's model stepped ``sims × steps`` times with ``mj_step`` (the vehicle's
    physics callback bound, as a single run has it: the winged cone's compiled aerodynamics);
  * batch T: the engine's set-up of ``sims`` cases (``mjatt.batch._set_up``: its models held as in a sweep)
    stepped ``steps`` times, one physics step per call, inside the vehicle's batch session, on T threads.

Printed: thread-µs per simulation-step (wall × threads / simulation-steps) and the speed-up of T threads
over one.  A callback that shares work between threads (e.g. a heap allocation per call) shows as a
speed-up well below T where the callback-free satellite's is close to it.

Cases: ``satellite`` (satellite-pd, 1 kHz), ``crazyflie`` (crazyflie-lqr-square), ``winged-cone``
(hypersonic-ippdsc-small-platform), each with its initial state dispersed slightly per simulation.
"""

from __future__ import annotations

import argparse
import statistics
import time

import mujoco
import numpy as np

from mjatt import batch
from mjatt.runner import prepare_plant
from mjatt.scenario import load_scenario

CASES = {
    "satellite": ("satellite-pd", lambda i: ["control_rate=1000", f"seed={i}"]),
    "crazyflie": ("crazyflie-lqr-square", lambda i: [f"initial.pos=[{0.001 * i}, 0.0, 1.0]"]),
    "winged-cone": ("hypersonic-ippdsc-small-platform", lambda i: [f"initial.attitude=[{0.13 + 1e-4 * i}, 0.0, 0.0]"]),
}


def alone(sc, n: int) -> float:
    m, adapter = prepare_plant(sc)
    d = mujoco.MjData(m)
    adapter.set_initial(d, sc.initial)
    with adapter.session(m, d):
        t0 = time.perf_counter()
        for _ in range(n):
            mujoco.mj_step(m, d)
        return (time.perf_counter() - t0) / n * 1e6


def batched(scs, steps: int, nthread: int) -> tuple[float, str]:
    cases, stepper, _, _, _ = batch._set_up(scs, nthread, True)
    ids = np.arange(len(scs), dtype=np.int64)
    with batch._physics_session([c.run.adapter for c in cases]):
        t0 = time.perf_counter()
        for _ in range(steps):
            stepper.step(ids, 1)
        wall = time.perf_counter() - t0
    return wall * nthread / (len(scs) * steps) * 1e6, stepper.models


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sims", type=int, default=64)
    ap.add_argument("--steps", type=int, default=1000)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--only", nargs="+", choices=sorted(CASES), default=None, metavar="ID")
    args = ap.parse_args()
    for cid in args.only or CASES:
        name, over = CASES[cid]
        scs = [load_scenario(name, overrides=["duration=5", *over(i)]) for i in range(args.sims)]
        batched(scs[:2], 2, 1)  # compile and warm up
        cols: dict[str, list[float]] = {"alone": [], "batch 1": [], f"batch {args.threads}": []}
        models = ""
        for _ in range(args.repeat):
            cols["alone"].append(alone(scs[0], args.sims * args.steps))
            cols["batch 1"].append(batched(scs, args.steps, 1)[0])
            us, models = batched(scs, args.steps, args.threads)
            cols[f"batch {args.threads}"].append(us)
        med = {k: statistics.median(v) for k, v in cols.items()}
        print(f"[{cid}] {name}: {args.sims} simulations x {args.steps} steps, models held: {models}, "
              f"medians of {args.repeat}")
        for k, v in med.items():
            print(f"  {k:10s} {v:8.2f} thread-us per simulation-step")
        print(f"  speed-up of {args.threads} threads over 1: "
              f"{args.threads * med['batch 1'] / med[f'batch {args.threads}']:.2f}")


if __name__ == "__main__":
    main()
