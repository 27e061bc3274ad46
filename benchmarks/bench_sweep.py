"""Sweep throughput against the machine's limit: the batched engine beside today's process pool of single
runs, as ratios to bare ``mj_step`` measured in the same run.

    python benchmarks/bench_sweep.py [--cases 256] [--repeat 1] [--only satellite-100hz ...] [--quick]
    PYTHONPATH=<a checkout from before the batched engine> python benchmarks/bench_sweep.py --engines single
        (the sweep as it ran then, on the same cases: a process pool of single runs; no summary column)

A benchmark, not a test: it asserts nothing about time.  For each case below, in one round-robin
(``--repeat`` rounds, medians reported):

  * B: one MjData of the case's model (after its ``[plant]`` changes, ``prepare_plant``) stepping the
    case's number of physics steps alone on one thread, in control-period batches (``mj_step(m, d, nstep)``),
    zero controls, the median of 5 runs, measured before the first sweep and after each sweep (a sweep's share
    uses the mean of the B just before and just after it); the machine's limit is ``nthread × B`` (nthread =
    the CPUs this process may use).
  * batch: ``run_sweep(spec, engine="batch")`` — the whole sweep call, worker start-up included, into a fresh
    folder; the cases step in ``mujoco.batch.Batch`` batches, one per worker process (``--workers``).
  * pool: ``run_sweep(spec, engine="single")`` — the same sweep as a process pool of single runs (what the
    sweep did before the batched engine).

Printed per case: each column's wall time, its share of the machine's limit
``(cases × B) / (nthread × wall)``, the seconds of that wall spent writing the summary after the last case
(the table, the plots, the reports: the parent process alone) and the share without them, the batch/pool ratio, and whether both gave the same results digest
(they must: the batch is bit-identical to single runs).  Cases (the sweep goals of issue 20):

  satellite-100hz   satellite-pd, 20 s, control 100 Hz, inertia ±20 %, attitude uniform
  satellite-1khz    the same at control_rate = 1000
  crazyflie-1khz    crazyflie-lqr-square, 10 s (its shipped 1 kHz), initial position ±0.1 m
  hypersonic        hypersonic-ippdsc-small-platform, 5 s, 1 kHz, initial α ±0.01 rad
  dual-loop         dual-loop-ismc, 5 s, 1 kHz, initial rate ±0.05 rad/s (no goal: paper 002's laws over
                    the case axis)
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import mujoco

from mjatt.runner import control_steps, prepare_plant
from mjatt.sweep import run_sweep, sweep_from_dict

try:
    from mjatt.sweeps import run as sweep_run
    from mjatt.sweeps.summary import write_summary
except ImportError:  # a checkout from before the batched engine (PYTHONPATH=...): the pool, its wall only
    sweep_run = write_summary = None


@dataclass
class Case:
    id: str
    base: str
    overrides: list[str]
    dispersions: dict
    times: dict = field(default_factory=dict)  # column → [wall seconds]
    digests: dict = field(default_factory=dict)


CASES = [
    Case("satellite-100hz", "satellite-pd", ["duration=20"],
         {"inertia_scale": {"low": [0.8] * 3, "high": [1.2] * 3}, "attitude": {"kind": "uniform"}}),
    Case("satellite-1khz", "satellite-pd", ["duration=20", "control_rate=1000"],
         {"inertia_scale": {"low": [0.8] * 3, "high": [1.2] * 3}, "attitude": {"kind": "uniform"}}),
    Case("crazyflie-1khz", "crazyflie-lqr-square", ["duration=10"],
         {"initial.pos": {"low": [-0.1, -0.1, 0.9], "high": [0.1, 0.1, 1.1]}}),
    Case("hypersonic", "hypersonic-ippdsc-small-platform", ["duration=5"],
         {"initial.attitude": {"low": [0.13, 0.0, 0.0], "high": [0.15, 0.0, 0.0]}}),
    Case("dual-loop", "dual-loop-ismc", ["duration=5"],
         {"initial.omega": {"low": [-0.05, -0.05, -0.05], "high": [0.05, 0.05, 0.05]}}),
]


def spec_of(case: Case, cases: int, quick: bool):
    overrides = list(case.overrides)
    if quick:
        overrides.append("duration=1")
    return sweep_from_dict({"base": case.base, "cases": cases, "seed": 1, "overrides": overrides,
                            "dispersions": case.dispersions}, source=f"bench:{case.id}")


def bare_seconds(spec, rounds: int = 5) -> float:
    """B for all of the sweep's cases: case 0's model stepped alone (the median of ``rounds`` runs from its
    initial state: one run of a fraction of a second moved by up to 1.8 x between calls), its steps × the
    case count."""
    sc = spec.scenario(0)
    m, adapter = prepare_plant(sc)
    nstep = control_steps(sc, m)
    walls = []
    for _ in range(rounds):
        d = mujoco.MjData(m)
        adapter.set_initial(d, sc.initial)
        t0 = time.perf_counter()
        for _ in range(sc.n_samples):
            mujoco.mj_step(m, d, nstep)
        walls.append(time.perf_counter() - t0)
    return statistics.median(walls) * spec.cases


def sweep_seconds(spec, engine: str, workers: int, root: Path) -> tuple[float, float, str]:
    """(the whole ``run_sweep`` call's wall, the part of it spent writing the summary (its table, plots and
    reports: the parent alone, after every case), the results digest)."""
    out = Path(tempfile.mkdtemp(prefix=f"{engine}-", dir=root))
    if sweep_run is None:  # before the batched engine: a process pool of single runs, nothing else
        if engine != "single":
            raise SystemExit("bench_sweep: this mjatt has no batched engine; run it with --engines single")
        t0 = time.perf_counter()
        s = run_sweep(spec, out, backend="local", workers=workers, progress=False)
        return time.perf_counter() - t0, float("nan"), s["results_digest"]
    spent = []

    def timed(*a, **k):
        t = time.perf_counter()
        try:
            return write_summary(*a, **k)
        finally:
            spent.append(time.perf_counter() - t)

    sweep_run.write_summary = timed
    try:
        t0 = time.perf_counter()
        s = run_sweep(spec, out, backend="local", workers=workers, engine=engine, progress=False)
        wall = time.perf_counter() - t0
    finally:
        sweep_run.write_summary = write_summary
    return wall, sum(spent), s["results_digest"]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cases", type=int, default=256, help="cases per sweep (default 256)")
    ap.add_argument("--repeat", type=int, default=1, help="rounds; medians reported")
    ap.add_argument("--workers", type=int, default=None, help="worker processes (default: every CPU)")
    ap.add_argument("--only", nargs="+", choices=[c.id for c in CASES], default=None, metavar="CASE")
    ap.add_argument("--engines", nargs="+", choices=("batch", "single"), default=["batch", "single"])
    ap.add_argument("--quick", action="store_true", help="1 s cases (a smoke check)")
    args = ap.parse_args(argv)
    cpus = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1
    workers = args.workers or cpus
    cases = [c for c in CASES if args.only is None or c.id in args.only]
    root = Path(tempfile.mkdtemp(prefix="bench-sweep-"))
    print(f"{args.cases} cases per sweep, {workers} workers, {cpus} CPUs (limit = {cpus} x B); "
          f"load average {os.getloadavg()[0]:.2f} at start")
    specs = {c.id: spec_of(c, args.cases, args.quick) for c in cases}
    for _ in range(args.repeat):
        for c in cases:
            c.times.setdefault("B", []).append(bare_seconds(specs[c.id]))
            for engine in args.engines:
                wall, summary, digest = sweep_seconds(specs[c.id], engine, workers, root)
                c.times.setdefault(engine, []).append(wall)
                c.times.setdefault(f"{engine} summary", []).append(summary)
                c.digests.setdefault(engine, set()).add(digest)
                # B again right after each sweep: this machine's speed moved by up to 2 x between calls, so a
                # share uses the B measured on either side of its own sweep
                c.times["B"].append(bare_seconds(specs[c.id]))
                c.times.setdefault(f"B {engine}", []).append(statistics.mean(c.times["B"][-2:]))
    print(f"{'case':<16} {'B [s]':>8} " + " ".join(f"{e + ' [s]':>11} {'share':>6} {'summary':>8} {'w/o':>5}"
                                                   for e in args.engines)
          + (f" {'batch/pool':>10} {'same results':>12}" if len(args.engines) == 2 else ""))
    for c in cases:
        B = statistics.median(c.times["B"])
        line = f"{c.id:<16} {B:8.2f} "
        for e in args.engines:
            w = statistics.median(c.times[e])
            share = statistics.median(b / (cpus * x) for b, x in zip(c.times[f"B {e}"], c.times[e]))
            rest = statistics.median(b / (cpus * (x - y)) for b, x, y in
                                     zip(c.times[f"B {e}"], c.times[e], c.times[f"{e} summary"]))
            line += f"{w:11.2f} {share:6.2f} {statistics.median(c.times[f'{e} summary']):8.2f} {rest:5.2f} "
        if len(args.engines) == 2:
            ratio = statistics.median(c.times["single"]) / statistics.median(c.times["batch"])
            same = len(c.digests["batch"] | c.digests["single"]) == 1
            line += f"{ratio:10.2f} {'yes' if same else 'NO':>12}"
        print(line)
    for c in cases:
        print(f"results digest, {c.id}: " + ", ".join(f"{e} {' '.join(sorted(d[:16] for d in c.digests[e]))}"
                                                       for e in args.engines))
    print(f"share = (cases x B) / ({cpus} x wall), with the B measured just before and after that sweep (the B "
          f"column: the median of all): 1.0 is every CPU stepping physics all the time, start-up included.  "
          f"summary: the seconds of that wall spent writing the summary (table, plots, reports) after the last "
          f"case; w/o: the share without them.  Load average at end {os.getloadavg()[0]:.2f}.")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
