"""Cases into batches for the batched engine (:mod:`mjatt.batch`), and a batch's worker entry point.

A sweep with ``engine = "batch"`` (the default) groups its cases by what one ``mujoco.batch.Batch`` needs
them to share (:func:`mjatt.batch.batch_key`: vehicle, model file, sample count and rate) and cuts each
group into batches:

* no bigger than the **memory budget** allows — the batches running at one time (one per worker) share
  ``MJATT_BATCH_MEMORY`` bytes (default 256 MiB).  Where the vehicle accumulates its metrics as the run
  goes (its ``metric_stream``: every shipped vehicle), a case holds a window of :data:`mjatt.batch.WINDOW`
  samples at a time, so a batch's size does not depend on run length; otherwise a case holds every
  sample until the batch ends, and longer runs make smaller batches.  Either way a sweep's memory does
  not grow with run length;
* and about two per worker (``ceil(cases / (2 workers))``, but at least :data:`MIN_BATCH` cases where there
  are that many per worker), their count a multiple of the workers': every worker is busy to the end, the
  progress line moves as batches finish, and a batch is big enough that one law evaluation serves many
  cases (a 1 kHz Crazyflie batch ran at 0.47, 0.64 and 0.83 of one MjData's speed per case with 32, 64
  and 128 cases).

Each batch is one task on the backend (a process of the local pool, a Ray task), and its cases come back
one result each, exactly what each would give alone (the engine is bit-identical to single runs).  A
batch whose cases cannot share a batch after all (:class:`mjatt.batch.BatchError`, e.g. a model whose
physics callback is Python) runs its cases alone, one by one, and says so in each result's ``engine``.
"""

from __future__ import annotations

import math
import os
import time

from mjatt import provenance
from mjatt.scenario import ScenarioFiles
from mjatt.sweeps.worker import _clean_metrics, _run_case, one_line

#: how a sweep's cases step: together in batches of the batched engine, or each alone
ENGINES = ("batch", "single")
#: bytes of sample buffers the batches running at one time may hold together (MJATT_BATCH_MEMORY overrides it)
BATCH_MEMORY = 256 * 2**20
#: the smallest batch worth making while a worker has that many cases (one law evaluation serves them all)
MIN_BATCH = 64
#: scenario keys a dispersion may set that change what cases must share to batch together
_KEY_FIELDS = ("vehicle", "model", "duration", "control_rate", "parts", "extends")


def batch_memory() -> int:
    """The memory budget of the sample buffers of the batches running at one time [bytes]:
    ``MJATT_BATCH_MEMORY`` (bytes, or with a K/M/G suffix) or :data:`BATCH_MEMORY`."""
    text = os.environ.get("MJATT_BATCH_MEMORY", "").strip()
    if not text:
        return BATCH_MEMORY
    scale = {"K": 2**10, "M": 2**20, "G": 2**30}.get(text[-1].upper(), 1)
    try:
        value = float(text[:-1] if scale > 1 else text) * scale
    except ValueError:
        value = math.nan
    if not value >= 2**20:
        from mjatt.errors import ScenarioError

        raise ScenarioError(f"MJATT_BATCH_MEMORY = {text!r} is not allowed: expected bytes >= 1M, e.g. 512M or 2G")
    return int(value)


def _varies_batch_key(spec) -> bool:
    keys = [d.target for d in spec.dispersions]
    return any(k.split(".")[0].split("[")[0] in _KEY_FIELDS for k in keys)


def make_batches(spec, tasks: list[dict], workers: int | None) -> list[dict]:
    """``tasks`` (one per case) as batch tasks ``{"batch": [case tasks], "case": first case}``: grouped by
    :func:`mjatt.batch.batch_key` (looked up per case only when a dispersion can change it), each group cut
    by the memory budget and the worker count."""
    from mjatt.batch import batch_key, cases_per_batch, streaming_window
    from mjatt.runner import prepare_plant

    if not tasks:
        return []
    groups: dict = {}
    files = ScenarioFiles()
    if _varies_batch_key(spec):
        for t in tasks:
            try:
                key = batch_key(files.scenario(t["base"], t["overrides"]))
            except Exception:  # noqa: BLE001  (the case fails alone, with its own error, in the worker)
                key = ("alone", t["case"])
            groups.setdefault(key, []).append(t)
    else:
        groups[None] = list(tasks)
    first = files.scenario(tasks[0]["base"], tasks[0]["overrides"])
    model, adapter = prepare_plant(first)
    w = max(1, workers or 1)
    budget = batch_memory() // w  # one batch per worker at a time
    out = []
    for group in groups.values():
        fit = cases_per_batch(first, adapter, model.nq, budget, streaming_window(first))
        share = min(MIN_BATCH, math.ceil(len(group) / w))
        size = max(1, min(fit, max(share, math.ceil(len(group) / (2 * w)))))
        # as many batches as a whole number of rounds of the workers: none waits for the last one alone
        count = math.ceil(math.ceil(len(group) / size) / w) * w
        size = math.ceil(len(group) / count)
        out += [{"case": g[0]["case"], "batch": g} for g in (group[i:i + size] for i in range(0, len(group), size))]
    return out


def cases_of(task: dict) -> list[dict]:
    """The case tasks of a task (a batch's, or the task itself)."""
    return task["batch"] if "batch" in task else [task]


def run_task(task: dict):
    """Worker entry point (top-level, picklable): a case task → its result; a batch task → the list of its
    cases' results, in order.  Never raises for a case's own failure."""
    if "batch" not in task:
        return _run_case(task)
    return _run_batch(task["batch"])


def _run_batch(tasks: list[dict]) -> list[dict]:
    from mjatt.batch import simulate_batch

    t0 = time.perf_counter()
    stamp = provenance.fingerprint(provenance.environment())
    results: dict[int, dict] = {}
    ready = []
    files = ScenarioFiles()  # each base file read once for the batch's cases
    for t in tasks:
        try:
            ready.append((t, files.scenario(t["base"], t["overrides"])))
        except Exception:  # noqa: BLE001  (its own error, as alone)
            results[t["case"]] = _run_case(t)
    try:
        runs = simulate_batch([sc for _, sc in ready], nthread=1, progress=False, keep_signals=False) if ready else []
    except Exception as e:  # noqa: BLE001  (BatchError, or a case the batch cannot build: each alone)
        why = one_line(f"{type(e).__name__}: {e}")
        for t, _ in ready:
            results[t["case"]] = dict(_run_case(t), engine=f"single (the batch could not run: {why})")
    else:
        wall = (time.perf_counter() - t0) / max(1, len(ready))
        for (t, _), r in zip(ready, runs):
            res = {"status": r.status, "message": r.message, "metrics": _clean_metrics(r.metrics),
                   "end_time": float(r.times[-1]) if len(r.times) else 0.0, "wall_time": wall,
                   "environment": stamp, "engine": r.extra["engine"]}
            if "error" in r.extra:  # as a single run reports the exception it raised
                e = r.extra["error"]
                res.update(message=one_line(f"{type(e).__name__}: {e}"), metrics={}, end_time=None)
            results[t["case"]] = res
    return [results[t["case"]] for t in tasks]
