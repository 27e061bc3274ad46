"""Running a sweep: :func:`run_sweep` (check the run's options, open the output folder, skip the cases
already there, hand the rest to a backend, append each result, write the summary) and :func:`run_case`
(one case alone)."""

from __future__ import annotations

import itertools
import json
import os
import time
from pathlib import Path

from mjatt.errors import ScenarioError
from mjatt.progress import CountProgress
from mjatt.schema import suggest
from mjatt.sweeps.backends import BACKENDS, require_ray, run_tasks, worker_count
from mjatt.sweeps.batching import ENGINES, make_batches
from mjatt.sweeps.spec import SweepSpec, load_sweep, record_cases_of
from mjatt.sweeps.store import CasesLog, default_out_dir, open_out_dir, read_cases
from mjatt.sweeps.summary import write_summary
from mjatt.sweeps.worker import _clean_metrics


def run_sweep(spec: SweepSpec | str | Path, out_dir: str | Path | None = None, *, backend: str | None = None,
              workers: int | None = None, address: str | None = None, progress: bool | None = None,
              record: bool | None = None, limit: int | None = None, engine: str | None = None,
              record_cases: list[int] | None = None) -> dict:
    """Run (or resume) a sweep and write its results; returns the summary (see :func:`format_summary`).

    Args:
        spec: a sweep file path or a :class:`SweepSpec`.
        out_dir: the output folder (default ``mjatt-sweeps/<spec file stem>``).  If it holds earlier
            cases of the same spec they are kept and not recomputed; another spec is refused.
        backend, workers, address, record, engine: override the spec's values (None: the spec's).
        progress: progress bar on stderr (None: only when stderr is a terminal).
        limit: compute at most this many new cases, then write a partial summary (``complete`` false).
        record_cases: case numbers to record besides the spec's ``record_cases`` (each re-run alone after
            the sweep, one .rrd in ``OUT/recordings/``, checked against its row as worst.record's are).

    Raises ScenarioError for bad input (exit status 2 in the CLI).  Ctrl-C stops the sweep: the cases
    finished so far are on disk, and the same command resumes.
    """
    spec = spec if isinstance(spec, SweepSpec) else load_sweep(spec)
    src = spec.source
    backend = backend if backend is not None else spec.backend
    if backend not in BACKENDS:
        raise ScenarioError(f"--backend {backend!r} is not allowed{suggest(str(backend), BACKENDS)}; "
                            f"expected one of: {', '.join(BACKENDS)}")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise ScenarioError(f"--workers {workers!r} is not allowed: expected an integer >= 1")
    if limit is not None and (isinstance(limit, bool) or not isinstance(limit, int) or limit < 0):
        raise ScenarioError(f"limit = {limit!r} is not allowed: expected an integer >= 0")
    engine = engine if engine is not None else spec.engine
    if engine not in ENGINES:
        raise ScenarioError(f"--engine {engine!r} is not allowed{suggest(str(engine), ENGINES)}; "
                            f"expected one of: {', '.join(ENGINES)}")
    workers = workers if workers is not None else spec.workers
    address = address if address is not None else spec.address
    if address is not None and backend != "ray":
        raise ScenarioError(f"--address {address!r} is not allowed with backend {backend!r}: it is for backend 'ray'")
    record = spec.record if record is None else record
    asked = record_cases_of(list(record_cases or []), spec.cases, "--record-case")
    named = tuple(dict.fromkeys((*spec.record_cases, *asked)))
    if backend == "ray":
        require_ray(src)
    out = Path(out_dir) if out_dir is not None else default_out_dir(src if src != "<dict>" else "sweep")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise ScenarioError(f"--out {str(out)!r}: cannot create the folder ({e.strerror})") from None
    if not os.access(out, os.W_OK):
        raise ScenarioError(f"--out {str(out)!r}: the folder is not writable")
    open_out_dir(spec, out)
    cases_path = out / "cases.jsonl"
    rows = read_cases(cases_path, repair=True)
    reused = sum(1 for i in rows if i < spec.cases)
    todo = list(itertools.islice((i for i in range(spec.cases) if i not in rows), limit))
    rec_dir = out / "recordings"
    tasks = []
    for i in todo:
        c = spec.case(i)
        tasks.append({"case": i, "base": spec.base_ref, "overrides": spec.all_overrides(c),
                      "record": str(rec_dir / f"case-{i:05d}.rrd") if record else None})

    n_workers = worker_count(backend, workers)
    batched = engine == "batch" and not record
    if batched:
        tasks = make_batches(spec, tasks, n_workers)
    failed = sum(1 for i, r in rows.items() if i < spec.cases and r.get("status") != "completed")
    bar = CountProgress(spec.cases, reused, progress)
    computed = 0
    log = CasesLog(cases_path)

    def emit(task: dict, res: dict) -> None:
        nonlocal computed, failed
        i = task["case"]
        c = spec.case(i)
        row = {"case": i, "status": res["status"], "message": res["message"], "inputs": c.inputs,
               "overrides": list(c.overrides), "metrics": res["metrics"], "end_time": res["end_time"],
               "wall_time": res["wall_time"], "environment": res.get("environment"),
               "engine": res.get("engine", "single")}
        log.append(row, kept=len(rows))
        rows[i] = json.loads(json.dumps(row))
        computed += 1
        failed += res["status"] != "completed"
        bar.update(reused + computed, failed)

    t0 = time.perf_counter()
    try:
        bar.update(reused, failed, force=True)
        if tasks:
            run_tasks(backend, tasks, emit, workers=workers, n_workers=n_workers, address=address, source=src)
    finally:
        log.close()
        bar.close()
    wall = time.perf_counter() - t0
    run_info = {"backend": backend, "workers": n_workers, "address": address, "computed": computed, "reused": reused,
                "wall_time": wall, "cases_per_min": 60.0 * computed / wall if computed and wall > 0 else None,
                "engine": engine if batched else "single", "batches": len(tasks) if batched else None}
    return write_summary(spec, out, rows, run_info, record, named=named, record_alone=record_alone)


def run_case(spec: SweepSpec | str | Path, index: int, out: str | Path | None = None):
    """Re-run case ``index`` alone in this process; returns the :class:`mjatt.runner.RunResult`."""
    from mjatt.runner import simulate

    spec = spec if isinstance(spec, SweepSpec) else load_sweep(spec)
    return simulate(spec.scenario(index), out=out, progress=False)


def record_alone(spec: SweepSpec, out: Path, case: int, row: dict) -> dict:
    """Case ``case`` re-run alone with a recording (``OUT/recordings/case-NNNNN.rrd``), as ``mjatt run`` with
    its re-run command would; returns {"recording": path, "same": whether status and every metric equal the
    sweep's row (they must: the batched engine is bit-identical to a single run)}."""
    from mjatt.errors import RecordingWriteError
    from mjatt.runner import simulate
    from mjatt.sweeps.store import unwritable

    path = out / "recordings" / f"case-{case:05d}.rrd"
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.unlink(missing_ok=True)  # an earlier run's recording of this case: made again
    except OSError as e:
        raise unwritable(path, e) from None
    try:
        r = simulate(spec.scenario(case), out=path, progress=False)
    except RecordingWriteError:
        raise
    except Exception as e:  # noqa: BLE001  (it failed alone as in the sweep: its recording is closed readable)
        return {"recording": str(path), "same": row.get("status") == "error" and
                row.get("message") == " ".join(f"{type(e).__name__}: {e}".split())}
    same = r.status == row.get("status") and r.message == row.get("message") and \
        _clean_metrics(r.metrics) == row.get("metrics")
    return {"recording": str(path), "same": same}
