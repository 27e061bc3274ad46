"""What holding the cases' models costs a batch's physics: MuJoCo's ``Batch`` stepping N simulations of one
scenario's model, held the three ways :class:`mjatt.batch.Stepper` can hold them, against one MjData alone.

    python benchmarks/bench_batch_models.py [--sims 256] [--steps 300] [--repeat 5] [--only ID ...]

A benchmark, not a test: it asserts nothing about time.  Per case, in one round-robin (``--repeat``
rounds, medians), on one thread, ``--steps`` calls of one physics step each (a 1 kHz law's period):

  * alone: one MjData of the model, ``mj_step(m, d)``, as many steps as the batch's simulations make;
  * one model: ``Batch(m, N)``, every simulation on the batch's model;
  * fields: the same, with ``body_inertia`` given per-simulation values (``Batch.expand``), ±20 %
    (what an inertia-dispersed sweep holds now);
  * own copies: ``Batch.set_models`` with a copy of the model per simulation (what every batch held
    before, and still holds where nothing else is exact).

Printed: µs per simulation-step and the share of "alone" (1.0: the batch steps as fast as one MjData).
Every simulation starts from the scenario's initial state with zero controls.
"""

from __future__ import annotations

import argparse
import copy
import statistics
import time

import mujoco
import numpy as np

from mjatt.runner import prepare_plant
from mjatt.scenario import load_scenario

CASES = {"satellite": ("satellite-pd", ["control_rate=1000"]), "crazyflie": ("crazyflie-lqr-square", [])}
_STATE = mujoco.mjtState.mjSTATE_INTEGRATION


def batches(m: mujoco.MjModel, sims: int) -> dict:
    from mujoco import batch

    one = batch.Batch(m, sims, 1)
    fields = batch.Batch(m, sims, 1)
    scale = np.random.default_rng(0).uniform(0.8, 1.2, (sims, 1, 1))
    fields.expand("body_inertia")[:] = m.body_inertia * scale
    own = batch.Batch(m, sims, 1)
    own.set_models([copy.copy(m) for _ in range(sims)])
    return {"one model": one, "fields": fields, "own copies": own}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sims", type=int, default=256, help="simulations per batch (default 256)")
    ap.add_argument("--steps", type=int, default=300, help="one-step calls per measurement (default 300)")
    ap.add_argument("--repeat", type=int, default=5, help="rounds; medians reported (default 5)")
    ap.add_argument("--only", nargs="+", choices=sorted(CASES), default=None, metavar="ID")
    args = ap.parse_args(argv)
    if min(args.sims, args.steps, args.repeat) < 1:
        ap.error("--sims, --steps and --repeat must be at least 1")
    for cid in args.only or CASES:
        name, overrides = CASES[cid]
        sc = load_scenario(name, overrides=overrides)
        m, adapter = prepare_plant(sc)
        d = mujoco.MjData(m)
        adapter.set_initial(d, sc.initial)
        state = np.empty(mujoco.mj_stateSize(m, _STATE))
        mujoco.mj_getState(m, d, state, _STATE)
        held = batches(m, args.sims)
        times: dict[str, list[float]] = {"alone": [], **{k: [] for k in held}}
        for _ in range(args.repeat):
            alone = mujoco.MjData(m)
            mujoco.mj_setState(m, alone, state, _STATE)
            t0 = time.perf_counter()
            for _ in range(args.steps * args.sims):  # as many simulation-steps as a batch call makes
                mujoco.mj_step(m, alone)
            times["alone"].append((time.perf_counter() - t0) / (args.steps * args.sims))
            for k, b in held.items():
                b.state[:] = state
                t0 = time.perf_counter()
                for _ in range(args.steps):
                    b.step()
                times[k].append((time.perf_counter() - t0) / (args.steps * args.sims))
        ref = statistics.median(times["alone"])
        print(f"[{cid}] {name} {' '.join(overrides)}: {args.sims} simulations, one thread, "
              f"{args.steps} one-step calls, {args.repeat} rounds (medians)")
        for k, v in times.items():
            med = statistics.median(v)
            print(f"  {k:12s} {med * 1e6:7.2f} us per simulation-step   share of alone {ref / med:.2f}")


if __name__ == "__main__":
    main()
