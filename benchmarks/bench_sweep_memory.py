"""Peak resident memory of whole sweeps (every process of the sweep together), for run lengths and case
counts: does a sweep's memory grow with run length?

    python benchmarks/bench_sweep_memory.py [--cases 1000] [--durations 20 80] [--rate 100] [--engine batch] [--worst 5]

A benchmark, not a test.  Each setting runs ``mjatt sweep`` in a child process (satellite-pd at ``--rate`` Hz,
inertia ±20 % per axis, attitude uniform on SO(3), ``worst = {count = --worst, record = true}``) into a
fresh folder, and samples every 0.1 s the summed VmRSS of that process and all its descendants (the
worker processes) from /proc; printed: the peak of that sum, the wall time, and for the worst cases'
recordings whether ``mjatt inspect`` reads each as intact.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path


#: the mjatt command of this interpreter's environment
MJATT = str(Path(sys.executable).parent / "mjatt")


def tree_rss(pid: int) -> int:
    """Bytes resident in ``pid`` and its descendants now (0 for a process that has gone)."""
    children: dict[int, list[int]] = {}
    rss: dict[int, int] = {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/status") as fh:
                fields = dict(line.split(":", 1) for line in fh if ":" in line)
        except OSError:
            continue
        p = int(entry)
        children.setdefault(int(fields.get("PPid", "0").strip()), []).append(p)
        rss[p] = int(fields.get("VmRSS", "0 kB").split()[0]) * 1024 if "VmRSS" in fields else 0
    total, todo = 0, [pid]
    while todo:
        p = todo.pop()
        total += rss.get(p, 0)
        todo += children.get(p, [])
    return total


def run(cases: int, duration: float, engine: str, worst: int, root: Path, rate: float = 100.0) -> dict:
    spec = root / f"mem-{cases}-{duration:g}-{rate:g}-{engine}.toml"
    spec.write_text(f'base = "satellite-pd"\ncases = {cases}\nseed = 1\n'
                    f'overrides = ["duration={duration:g}", "control_rate={rate:g}"]\n'
                    f'engine = "{engine}"\nworst = {{ metric = "final_error_angle", count = {worst}, record = true }}\n'
                    '[dispersions]\ninertia_scale = { low = [0.8, 0.8, 0.8], high = [1.2, 1.2, 1.2] }\n'
                    'attitude = { kind = "uniform" }\n')
    out = root / spec.stem
    t0 = time.perf_counter()
    p = subprocess.Popen([MJATT, "sweep", str(spec), "--out", str(out)],
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    peak = 0
    while p.poll() is None:
        peak = max(peak, tree_rss(p.pid))
        time.sleep(0.1)
    wall = time.perf_counter() - t0
    summary = json.loads((out / "summary.json").read_text()) if p.returncode == 0 else {}
    intact = []
    for c in summary.get("worst", {}).get("cases", []):
        q = subprocess.run([MJATT, "inspect", c["recording"], "--json"], capture_output=True, text=True)
        intact.append(q.returncode == 0 and json.loads(q.stdout).get("integrity") == "intact")
    return {"cases": cases, "duration": duration, "engine": engine, "exit": p.returncode, "peak": peak, "wall": wall,
            "status": summary.get("status_counts"), "intact": intact,
            "batches": summary.get("run", {}).get("batches")}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, nargs="+", default=[1000])
    ap.add_argument("--durations", type=float, nargs="+", default=[20.0, 80.0])
    ap.add_argument("--rate", type=float, default=100.0, help="control rate [Hz] (default 100)")
    ap.add_argument("--engine", choices=("batch", "single"), default="batch")
    ap.add_argument("--worst", type=int, default=5)
    args = ap.parse_args(argv)
    root = Path(tempfile.mkdtemp(prefix="bench-sweep-memory-"))
    print(f"satellite-pd sweeps at {args.rate:g} Hz, engine {args.engine}; load average {os.getloadavg()[0]:.2f} at start")
    print(f"{'cases':>6} {'duration [s]':>12} {'batches':>8} {'peak RSS [MiB]':>15} {'wall [s]':>9}  worst recordings intact")
    for n in args.cases:
        for dur in args.durations:
            r = run(n, dur, args.engine, args.worst, root, args.rate)
            ok = f"{sum(r['intact'])}/{len(r['intact'])}" if r["intact"] else "none"
            print(f"{n:>6} {dur:>12g} {r['batches'] or '-':>8} {r['peak'] / 2**20:>15.0f} {r['wall']:>9.1f}  {ok}"
                  + ("" if r["exit"] == 0 else f"  (exit {r['exit']})") + f"  {r['status']}", flush=True)
    print(f"peak RSS = the largest sum of VmRSS over the sweep's process tree, sampled every 0.1 s.  Load "
          f"average at end {os.getloadavg()[0]:.2f}.")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
