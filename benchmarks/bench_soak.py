"""Soak: 10^6 control samples with recording (satellite-pd at 1 kHz for 1000 s); RSS over the run.

    python benchmarks/bench_soak.py [--duration 1000] [--rate 1000] [--every 2.0] [--out DIR]

A thread samples the process's resident memory (``/proc/self/statm``) and the recording's size every
``--every`` seconds of wall time and prints them as a table, then the peak against the prediction: the
sample buffers (``mjatt.runner.bytes_per_sample`` × samples, allocated up front and filled as the run
goes, so RSS climbs to them once) plus the baseline.  With ``--touch`` the buffers are committed before
the run starts, so a flat curve means nothing else grows.  What the curve shows: whether anything *besides*
those buffers grows with the run — the recording (sent chunk by chunk and flushed, so it must not), the
MuJoCo data, the law.  Linux only (``/proc``).
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import threading
import time
from pathlib import Path

import mujoco
import numpy as np


def rss() -> int:
    with open("/proc/self/statm") as fh:
        return int(fh.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=1000.0, help="simulated seconds (default 1000)")
    ap.add_argument("--rate", type=float, default=1000.0, help="control rate [Hz] (default 1000)")
    ap.add_argument("--every", type=float, default=2.0, help="seconds of wall time between RSS samples")
    ap.add_argument("--out", help="folder for the recording (default: a temporary one, removed after)")
    ap.add_argument("--no-record", action="store_true", help="run without a recording (the buffers alone)")
    ap.add_argument("--touch", action="store_true",
                    help="commit the sample buffers up front (numpy.zeros filled explicitly), so that the curve "
                         "shows only what grows besides them")
    args = ap.parse_args()

    from mjatt.references import reference_signals
    from mjatt.runner import bytes_per_sample, prepare_plant, simulate
    from mjatt.scenario import load_scenario

    sc = load_scenario("satellite-pd", overrides=[f"duration={args.duration!r}", f"control_rate={args.rate!r}"])
    m, adapter = prepare_plant(sc)
    ref = reference_signals(sc.make_reference(), np.array([0.0, sc.control_period]))
    per = bytes_per_sample(adapter, sum(v.shape[1] if v.ndim == 2 else 1 for v in ref.values()), m.nq)
    rows = sc.n_samples + 1
    tmp = tempfile.TemporaryDirectory() if args.out is None else None
    folder = Path(tmp.name if tmp else args.out)
    folder.mkdir(parents=True, exist_ok=True)
    out = folder / "soak.rrd"
    if out.exists():
        out.unlink()

    samples: list[tuple[float, int, int]] = []
    stop = threading.Event()

    def watch():
        t0 = time.perf_counter()
        while not stop.is_set():
            samples.append((time.perf_counter() - t0, rss(), out.stat().st_size if out.exists() else 0))
            stop.wait(args.every)

    if args.touch:
        zeros = np.zeros

        def touched(*a, **k):
            out = zeros(*a, **k)
            out.fill(0)  # the pages are written now, not when the run reaches them
            return out

        np.zeros = touched
    base = rss()
    print(f"satellite-pd, {sc.duration:g} s at {sc.control_rate:g} Hz: {rows:,} samples{' without' if args.no_record else ' with'} recording; mujoco "
          f"{mujoco.__version__}, Python {sys.version.split()[0]}")
    print(f"baseline RSS {base / 2**20:.0f} MiB; predicted sample buffers {per} B/sample x {rows:,} = "
          f"{per * rows / 2**20:.0f} MiB")
    th = threading.Thread(target=watch, daemon=True)
    th.start()
    t0 = time.perf_counter()
    r = simulate(sc, out=None if args.no_record else out, progress=False)
    wall = time.perf_counter() - t0
    stop.set()
    th.join()
    samples.append((wall, rss(), out.stat().st_size if out.exists() else 0))
    print(f"\n{'wall [s]':>9} {'RSS [MiB]':>10} {'RSS - baseline':>15} {'recording [MiB]':>16}")
    for t, m_, size in samples:
        print(f"{t:9.1f} {m_ / 2**20:10.0f} {(m_ - base) / 2**20:15.0f} {size / 2**20:16.1f}")
    peak = max(s[1] for s in samples)
    size = f"recording {out.stat().st_size / 2**20:.1f} MiB" if out.exists() else "no recording"
    print(f"\n{r.status}: {r.times[-1]:g} s simulated in {wall:.1f} s wall; {size}")
    print(f"peak RSS {peak / 2**20:.0f} MiB = baseline + {(peak - base) / 2**20:.0f} MiB; predicted buffers "
          f"{per * rows / 2**20:.0f} MiB (ratio {(peak - base) / (per * rows):.2f})")
    if tmp:
        tmp.cleanup()
    return 0


if __name__ == "__main__":
    sys.exit(main())
