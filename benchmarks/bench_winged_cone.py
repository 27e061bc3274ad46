"""Winged cone (paper 004): the compiled passive callback vs the Python reference vs bare ``mj_step``.

    python benchmarks/bench_winged_cone.py [--repeat 3] [--duration 10] [--agreement]

Prints wall times (medians of ``--repeat``, the variants interleaved round by round so that a loaded
machine slows them alike) for ``hypersonic-ippdsc-small-platform`` shortened to ``--duration``:

* ``mjatt run ... --set duration=D --out x.rrd`` (a fresh process: start-up, numba cache load, recording),
  with ``plant.aero = compiled`` and ``python``;
* the same run through the Python API (:func:`mjatt.runner.simulate`), no recording, both backends;
* stepping only: the same number of ``mj_step(m, d, steps)`` calls on the scenario's model, with the
  compiled callback bound (disturbance and controller absent), and bare (no callback at all);

and the ratios bare / variant (1.0 would be no cost over bare MuJoCo).  ``--agreement`` also runs the
full 40 s scenario with both backends and prints the largest difference of every logged signal relative
to its magnitude (at least 1).
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import mujoco
import numpy as np

from mjatt.runner import control_steps, prepare_plant, simulate
from mjatt.scenario import load_scenario

SCENARIO = "hypersonic-ippdsc-small-platform"
#: the console script next to this interpreter (mjatt has no ``python -m`` entry)
MJATT = str(Path(sys.executable).with_name("mjatt"))


def timed(fn) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--agreement", action="store_true", help="also compare the full 40 s runs")
    args = ap.parse_args()
    tmp = Path(tempfile.mkdtemp())
    dur = f"duration={args.duration!r}"
    sc = {b: load_scenario(SCENARIO, overrides=[dur, f"plant.aero={b}"]) for b in ("compiled", "python")}
    m, adapter = prepare_plant(sc["compiled"])
    steps = control_steps(sc["compiled"], m)
    n = sc["compiled"].n_samples

    def cli(backend):
        subprocess.run([MJATT, "run", SCENARIO, "--set", dur, "--set",
                        f"plant.aero={backend}", "--out", str(tmp / f"{backend}.rrd"), "--force"],
                       check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)

    def start():
        d = mujoco.MjData(m)
        adapter.set_initial(d, {k: v[1] for k, v in adapter.INITIAL.items()})
        return d

    def stepping_compiled():
        d = start()
        with adapter.session(m, d):
            for _ in range(n):
                mujoco.mj_step(m, d, steps)

    def bare():
        d = start()
        for _ in range(n):
            mujoco.mj_step(m, d, steps)

    variants = {
        "mjatt run --out (compiled)": lambda: cli("compiled"),
        "mjatt run --out (python)": lambda: cli("python"),
        "simulate() (compiled)": lambda: simulate(sc["compiled"], progress=False),
        "simulate() (python)": lambda: simulate(sc["python"], progress=False),
        "mj_step + compiled callback": stepping_compiled,
        "bare mj_step": bare,
    }
    simulate(sc["compiled"], progress=False)  # warm-up: imports, numba, first-call costs
    times = {k: [] for k in variants}
    for _ in range(args.repeat):
        for k, fn in variants.items():
            times[k].append(timed(fn))
    med = {k: statistics.median(v) for k, v in times.items()}
    t_bare = med["bare mj_step"]
    print(f"{SCENARIO}, {args.duration:g} s = {n} control periods x {steps} step(s), RK4 "
          f"(4 passive calls per step); medians of {args.repeat}, interleaved")
    print(f"{'variant':32s} {'wall [s]':>9s} {'bare / variant':>15s}")
    for k, t in med.items():
        print(f"{k:32s} {t:9.3f} {t_bare / t:15.4f}")

    if args.agreement:
        full = {b: simulate(load_scenario(SCENARIO, overrides=[f"plant.aero={b}"]), progress=False)
                for b in ("compiled", "python")}
        c, p = full["compiled"], full["python"]
        print(f"\nfull run agreement ({c.times[-1]:g} s, status {c.status} / {p.status}; "
              f"wall {c.wall_time:.1f} s compiled, {p.wall_time:.1f} s python): max |c - p| / max(1, max |p|)")
        for sig in sorted(c.signals):
            a, b = np.asarray(c.signals[sig], float), np.asarray(p.signals[sig], float)
            if a.shape == b.shape and np.all(np.isfinite(b)):
                print(f"  {sig:22s} {np.abs(a - b).max() / max(1.0, np.abs(b).max()):.3e}")


if __name__ == "__main__":
    main()
