"""One case in a worker process: the entry point every backend runs (top-level and picklable: a
``spawn`` worker imports it by module path) and the pool workers' start-up."""

from __future__ import annotations

import math
import os
import time
from pathlib import Path

from mjatt import provenance
from mjatt.scenario import load_scenario

def _clean_metrics(metrics: dict) -> dict:
    return {k: (float(v) if v is not None and math.isfinite(float(v)) else None) for k, v in metrics.items()}


def one_line(text: str) -> str:
    """``text`` with its whitespace runs (newlines too) made single spaces."""
    return " ".join(str(text).split())


def _run_case(task: dict) -> dict:
    """Worker entry point (top-level, picklable): build the scenario from the base and the override
    list, simulate it, return status, metrics and timings.  Never raises for a case's own failure."""
    t0 = time.perf_counter()
    stamp = provenance.fingerprint(provenance.environment())  # the worker's, not the caller's
    try:
        from mjatt.runner import simulate

        scenario = load_scenario(task["base"], overrides=task["overrides"])
        out = task.get("record")
        if out:
            Path(out).parent.mkdir(parents=True, exist_ok=True)
        r = simulate(scenario, out=out, progress=False)
        return {"status": r.status, "message": r.message, "metrics": _clean_metrics(r.metrics),
                "end_time": float(r.times[-1]) if len(r.times) else 0.0, "wall_time": time.perf_counter() - t0,
                "environment": stamp}
    except Exception as e:  # noqa: BLE001  (the case failed; the sweep goes on)
        return {"status": "error", "message": one_line(f"{type(e).__name__}: {e}"), "metrics": {},
                "end_time": None, "wall_time": time.perf_counter() - t0, "environment": stamp}


def worker_init() -> None:
    """Start-up of a pool worker: Ctrl-C ignored, the simulator imported."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's: it stops submitting and drains
    import mjatt.runner  # noqa: F401  (import once, at pool start, in every worker at the same time)


def ping() -> int:
    """A task that only shows a worker process started."""
    return os.getpid()
