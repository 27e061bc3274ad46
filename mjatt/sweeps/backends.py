"""Where a sweep's cases run: ``serial`` (this process), ``local`` (a process pool that survives its workers'
deaths) and ``ray`` (Ray tasks, started or connected to in bounded time).

Each backend is one function taking the task list and ``emit(task, result)``, called once per finished
case in whatever order the cases finish; :func:`run_tasks` picks one by name.  A task is one case or a
batch of cases (:mod:`mjatt.sweeps.batching`: one Batch of the batched engine, one worker task); a batch's
results are emitted case by case, and a batch whose worker dies is re-run as single cases, so the crash
recovery finds the one case to blame."""

from __future__ import annotations

import os
import sys
from collections import deque
from collections.abc import Callable

from mjatt.errors import ScenarioError
from mjatt.sweeps.batching import cases_of, run_task
from mjatt.sweeps.worker import one_line, ping, worker_init

BACKENDS = ("serial", "local", "ray")


def _default_workers() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover (not Linux)
        return max(1, os.cpu_count() or 1)


def _emit(emit: Callable, task: dict, res) -> None:
    """A task's result(s) to ``emit``, case by case."""
    if "batch" in task:
        for t, r in zip(task["batch"], res):
            emit(t, r)
    else:
        emit(task, res)


def _run_serial(tasks: list[dict], emit: Callable) -> None:
    for t in tasks:
        _emit(emit, t, run_task(t))


def _drain_pool(tasks: list[dict], workers: int, emit: Callable, probe: bool = False,
                cap: int | None = None) -> tuple[list[dict], list[dict]]:
    """Run ``tasks`` on a fresh process pool, at most ``cap`` (2·workers) in flight.  If a worker dies (the pool
    breaks) return (the tasks that were in flight, the tasks not yet submitted); else ([], []).
    ``probe``: first check that a worker starts at all (else raise: no case is to blame)."""
    import multiprocessing
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
    from concurrent.futures.process import BrokenProcessPool

    ctx = multiprocessing.get_context("spawn")  # MuJoCo and BLAS state are built fresh in each worker
    queue = deque(tasks)
    inflight: dict = {}
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=worker_init)
    try:
        if probe:
            try:
                pool.submit(ping).result()
            except BrokenProcessPool:
                raise RuntimeError(
                    "the local sweep backend cannot start its worker processes (multiprocessing 'spawn'); "
                    "a script that calls run_sweep must do so under `if __name__ == \"__main__\":` — "
                    "or use backend 'serial'") from None
        while queue or inflight:
            while queue and len(inflight) < (cap or 2 * workers):
                t = queue.popleft()
                try:
                    inflight[pool.submit(run_task, t)] = t
                except BrokenProcessPool:
                    queue.appendleft(t)
                    return list(inflight.values()), list(queue)
            done, _ = wait(list(inflight), return_when=FIRST_COMPLETED)
            broken = False
            for fut in done:
                t = inflight.pop(fut)
                try:
                    res = fut.result()
                except BrokenProcessPool:
                    inflight[fut] = t
                    broken = True
                    continue
                _emit(emit, t, res)
            if broken:  # keep what finished before the break; the rest are suspects
                for fut, t in list(inflight.items()):
                    if fut.done() and not fut.cancelled() and fut.exception() is None:
                        _emit(emit, t, fut.result())
                        del inflight[fut]
                return list(inflight.values()), list(queue)
        return [], []
    except KeyboardInterrupt:
        # stop submitting; the cases already running finish (workers ignore SIGINT) and are kept
        for fut in inflight:
            fut.cancel()
        for fut, t in list(inflight.items()):
            if not fut.cancelled():
                try:
                    _emit(emit, t, fut.result(timeout=60))
                except Exception:  # noqa: BLE001, S110  (it failed while stopping: recomputed on resume)
                    pass
        raise
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def _crash_result(t: dict) -> dict:
    return {"status": "error", "message": "the worker process died while running this case (crash or killed)",
            "metrics": {}, "end_time": None, "wall_time": 0.0}


def _run_local(tasks: list[dict], workers: int, emit: Callable) -> None:
    todo = list(tasks)
    while todo:
        suspects, rest = _drain_pool(todo, workers, emit)
        suspects = [c for t in suspects for c in cases_of(t)]  # a batch's cases one by one
        while suspects:  # one at a time in one fresh worker: the case in flight when it dies is the culprit
            culprit, suspects = _drain_pool(suspects, 1, emit, probe=True, cap=1)
            for t in culprit:
                emit(t, _crash_result(t))
        todo = rest


def _ray_missing(source: str) -> ScenarioError:
    return ScenarioError(f"{source}: backend = 'ray' needs Ray, which is not installed: "
                         "pip install 'mjatt[ray]' (or 'ray>=2.40'), or use backend = 'local'")


def require_ray(source: str) -> None:
    """Ray is installed — checked without importing it: importing Ray starts threads and reserves address
    space, which under a tight ``ulimit -v`` can end this process before any line is printed."""
    import importlib.util

    if "ray" in sys.modules:
        if sys.modules["ray"] is None:
            raise _ray_missing(source)
        return
    if importlib.util.find_spec("ray") is None:
        raise _ray_missing(source)


def _import_ray(source: str):
    try:
        import ray
    except ImportError:
        raise _ray_missing(source) from None
    return ray


#: how long a Ray start or connection may take [s] (MJATT_RAY_START_TIMEOUT): a Ray whose processes cannot
#: start (e.g. under an address-space limit, ``ulimit -v``) or whose cluster does not answer otherwise
#: makes ``ray.init`` wait without end
RAY_START_TIMEOUT = 60.0


def _address_space_limit() -> str | None:
    import resource

    soft, _ = resource.getrlimit(resource.RLIMIT_AS)
    return None if soft == resource.RLIM_INFINITY else f"{soft // 1024} kB"


def _ray_hint(otherwise: str) -> str:
    """Why Ray could not start, as far as this process can tell."""
    limit = _address_space_limit()
    if limit:
        return (f"this process's address space is limited (ulimit -v: {limit}) and Ray's processes need more; "
                "raise the limit")
    return otherwise


def _start_ray(kwargs: dict, address: str | None, source: str) -> None:
    """``ray.init(**kwargs)`` in bounded time.  A Ray that cannot start blocks inside its C++ core while
    holding the GIL, so no thread or signal handler of this process can time it out: the same start is
    first tried in a child process of its own session, which is ended (with every process it started)
    when it takes longer than the timeout.  That costs one extra Ray start or connection (~5 s)."""
    import subprocess

    timeout = float(os.environ.get("MJATT_RAY_START_TIMEOUT", RAY_START_TIMEOUT))
    what = f"connect to Ray at address = {address!r}" if address else "start a local Ray"
    probe = ("import ast, logging, ray, sys; kw = ast.literal_eval(sys.argv[1]); kw['logging_level'] = logging.WARNING; "
             "ray.init(**kw); ray.shutdown()")
    plain = {k: v for k, v in kwargs.items() if k != "logging_level"}
    child = subprocess.Popen([sys.executable, "-c", probe, repr(plain)], stdin=subprocess.DEVNULL,
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, start_new_session=True)
    try:
        _, err = child.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(child.pid, 9)  # the probe and the Ray processes it started share its session
        child.wait()
        raise ScenarioError(f"{source}: backend = 'ray': could not {what} within {timeout:g} s: "
                            f"{_ray_hint(f'no answer (MJATT_RAY_START_TIMEOUT={timeout:g} waits longer); check the cluster')}"
                            "; or run with --backend local") from None
    if child.returncode != 0:
        lines = [ln.strip() for ln in err.decode(errors="replace").splitlines() if ln.strip()]
        said = next((ln for ln in reversed(lines) if "Error" in ln or "error" in ln), lines[-1] if lines else "")
        raise ScenarioError(f"{source}: backend = 'ray': could not {what} (exit status {child.returncode}): "
                            f"{_ray_hint(one_line(said)[:300])}; or run with --backend local")
    ray = _import_ray(source)  # only now: the probe showed that Ray can start here
    try:
        ray.init(**kwargs)
    except (ConnectionError, RuntimeError, ValueError) as e:
        raise ScenarioError(f"{source}: backend = 'ray': could not {what}: {one_line(e)}; "
                            "run with --backend local") from None


def _run_ray(tasks: list[dict], workers: int | None, address: str | None, emit: Callable, source: str) -> None:
    import logging

    require_ray(source)
    started = False
    if "ray" not in sys.modules or not sys.modules["ray"].is_initialized():  # else: this process's Ray, as it is
        kw = {"include_dashboard": False, "log_to_driver": False, "logging_level": logging.WARNING}
        _start_ray(dict(kw, address=address) if address else dict(kw, num_cpus=workers), address, source)
        started = True
    ray = _import_ray(source)
    try:
        fn = ray.remote(num_cpus=1)(run_task)
        cap = 2 * (workers or max(1, int(ray.cluster_resources().get("CPU", 1))))
        queue = deque(tasks)
        inflight: dict = {}
        try:
            while queue or inflight:
                while queue and len(inflight) < cap:
                    t = queue.popleft()
                    inflight[fn.remote(t)] = t
                done, _ = ray.wait(list(inflight), num_returns=1)
                for ref in done:
                    t = inflight.pop(ref)
                    try:
                        res = ray.get(ref)
                    except Exception as e:  # noqa: BLE001  (worker crash, node lost: recorded as failed)
                        fail = {"status": "error", "message": one_line(f"Ray task failed: {type(e).__name__}: {e}"),
                                "metrics": {}, "end_time": None, "wall_time": 0.0}
                        res = [fail] * len(t["batch"]) if "batch" in t else fail
                    _emit(emit, t, res)
        except KeyboardInterrupt:
            for ref in inflight:
                ray.cancel(ref, force=True)
            raise
    finally:
        if started:
            ray.shutdown()


def worker_count(backend: str, workers: int | None) -> int | None:
    """The workers a run reports: serial 1, local the given count or the CPUs this process may use, ray the
    given count (None: the cluster's CPUs)."""
    if backend == "serial":
        return 1
    return workers if workers is not None else (_default_workers() if backend == "local" else None)


def run_tasks(backend: str, tasks: list[dict], emit: Callable, *, workers: int | None, n_workers: int | None,
              address: str | None, source: str) -> None:
    """Run ``tasks`` on ``backend`` (one of :data:`BACKENDS`), calling ``emit(task, result)`` per case."""
    if backend == "serial":
        _run_serial(tasks, emit)
    elif backend == "local":
        _run_local(tasks, max(1, min(n_workers, len(tasks))), emit)
    else:
        _run_ray(tasks, workers, address, emit, source)
