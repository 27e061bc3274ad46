"""Sweep throughput: cases per minute for the local backend at 1, 2, ... workers, and the parallel efficiency.

    python benchmarks/bench_sweep.py [--cases 8] [--duration 50] [--workers 1 2] [--ray]

A fixed sweep (satellite-pd, ``--duration`` s, inertia ±20 % per axis, attitude uniform on SO(3),
master seed 1) runs from scratch in a fresh folder for each setting.  Printed per setting: the wall
time of the whole ``run_sweep`` call (worker start-up included), the throughput (cases/min), the
parallel efficiency ``E_n = T_1 / (n · T_n)`` against the 1-worker local run, and the summed per-case
compute time (what the workers spent inside the cases).  The serial backend (no worker processes) is
the reference for the start-up cost.  Every run must give the same results digest; the script says so.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

from mjatt.sweeps.run import run_sweep
from mjatt.sweeps.spec import sweep_from_dict
from mjatt.sweeps.store import read_cases


def spec(cases: int, duration: float, scenario: str):
    return sweep_from_dict({
        "base": scenario, "cases": cases, "seed": 1, "overrides": [f"duration={duration!r}"],
        "success": "final_error_angle < 1",
        "dispersions": {"inertia_scale": {"low": [0.8, 0.8, 0.8], "high": [1.2, 1.2, 1.2]},
                        "attitude": {"kind": "uniform"}},
    }, source="bench")


def timed(sp, backend: str, workers: int | None, root: Path) -> tuple[float, float, str]:
    out = root / f"{backend}-{workers}"
    t0 = time.perf_counter()
    s = run_sweep(sp, out, backend=backend, workers=workers, progress=False)
    wall = time.perf_counter() - t0
    compute = sum(r["wall_time"] for r in read_cases(out / "cases.jsonl").values())
    return wall, compute, s["results_digest"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=8)
    ap.add_argument("--duration", type=float, default=50.0)
    ap.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--scenario", default="satellite-pd")
    ap.add_argument("--ray", action="store_true", help="also time the ray backend (local Ray) at the largest count")
    args = ap.parse_args()

    sp = spec(args.cases, args.duration, args.scenario)
    root = Path(tempfile.mkdtemp(prefix="bench-sweep-"))
    cpus = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    print(f"sweep: {args.cases} cases of {args.scenario} at {args.duration:g} s (inertia ±20 %, uniform attitude); "
          f"{cpus} CPUs, load average {os.getloadavg()[0]:.2f} at start")
    rows = [("serial", None, *timed(sp, "serial", None, root))]
    for n in args.workers:
        rows.append(("local", n, *timed(sp, "local", n, root)))
    if args.ray:
        rows.append(("ray", max(args.workers), *timed(sp, "ray", max(args.workers), root)))
    t1 = next((w for b, n, w, _c, _d in rows if b == "local" and n == 1), None)
    print(f"{'backend':<8} {'workers':>7} {'wall [s]':>9} {'cases/min':>10} {'efficiency':>10} {'compute [s]':>12}")
    for b, n, wall, compute, _d in rows:
        eff = f"{t1 / (n * wall):10.2f}" if (t1 and b != "serial") else f"{'—':>10}"
        print(f"{b:<8} {n or 1:>7} {wall:9.2f} {60 * args.cases / wall:10.1f} {eff} {compute:12.2f}")
    digests = {d for *_x, d in rows}
    print("results identical across every run: " + ("yes" if len(digests) == 1 else f"NO ({len(digests)} digests)"))
    print(f"efficiency E_n = T_1 / (n · T_n) against local with 1 worker; wall includes starting the worker "
          f"processes (spawn + import, compare serial); compute = Σ per-case wall time.  Load average at end "
          f"{os.getloadavg()[0]:.2f}.")


if __name__ == "__main__":
    main()
