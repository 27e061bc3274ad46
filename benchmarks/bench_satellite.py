"""Loop overhead on the default scenario: our full run vs bare ``mj_step`` on the same model.

    python benchmarks/bench_satellite.py [--repeat 3]

Prints, measured in this one process (best of ``--repeat``):
  * the full ``mjatt`` run of ``satellite-pd`` with its Rerun recording,
  * the same run without a recording,
  * bare ``mujoco.mj_step`` for the same number of physics steps, in the same control-period
    batches (``mj_step(m, d, nstep)``) and in one call,
and the throughput ratios (bare time / our time; 1.0 would be no overhead at all).
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import mujoco

from mjatt.models import load_model
from mjatt.runner import simulate
from mjatt.scenario import load_scenario


def best(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--scenario", default="satellite-pd")
    args = ap.parse_args()

    sc = load_scenario(args.scenario)
    model = load_model(sc.model)
    steps_per = int(round(sc.control_period / model.opt.timestep))
    n = sc.n_samples
    tmp = Path(tempfile.mkdtemp())
    simulate(sc, model=model)  # warm-up: imports, first-call costs

    t_rec = best(lambda: simulate(sc, model=model, out=tmp / "bench.rrd", progress=False), args.repeat)
    t_run = best(lambda: simulate(sc, model=model, progress=False), args.repeat)

    def bare_batched():
        d = mujoco.MjData(model)
        mujoco.mj_resetDataKeyframe(model, d, 0)
        for _ in range(n):
            mujoco.mj_step(model, d, steps_per)

    def bare_single():
        d = mujoco.MjData(model)
        mujoco.mj_resetDataKeyframe(model, d, 0)
        mujoco.mj_step(model, d, n * steps_per)

    t_bare = best(bare_batched, args.repeat)
    t_bare1 = best(bare_single, args.repeat)
    print(f"scenario {sc.name}: {sc.duration:g} s, {n * steps_per} physics steps, {n} control samples "
          f"({steps_per} steps each), integrator RK4, dt = {model.opt.timestep:g} s")
    print(f"{'full run + recording':<34} {t_rec:8.3f} s")
    print(f"{'full run, no recording':<34} {t_run:8.3f} s")
    print(f"{'bare mj_step, control batches':<34} {t_bare:8.3f} s")
    print(f"{'bare mj_step, one call':<34} {t_bare1:8.3f} s")
    print(f"ratio bare/ours, with recording   {t_bare / t_rec:6.3f}   (throughput fraction of bare mj_step)")
    print(f"ratio bare/ours, no recording     {t_bare / t_run:6.3f}")
    print(f"per control sample: ours {1e6 * t_run / n:6.1f} us, bare {1e6 * t_bare / n:6.1f} us, "
          f"Python overhead {1e6 * (t_run - t_bare) / n:6.1f} us")


if __name__ == "__main__":
    main()
