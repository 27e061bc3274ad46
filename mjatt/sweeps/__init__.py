"""Monte Carlo sweeps: one base scenario, N dispersed cases, run serially, on a local process pool or on Ray.

This docstring is the sweep file format's documentation (the one place for it).  The public API is
re-exported by :mod:`mjatt.sweep`; the modules here hold one concern each:

* :mod:`~mjatt.sweeps.criterion` — the success-criterion language
* :mod:`~mjatt.sweeps.dispersions` — ``[dispersions]`` entries: parsing, validation, the per-case draws
* :mod:`~mjatt.sweeps.spec` — the validated sweep file (:class:`SweepSpec`), its cases and re-run commands
* :mod:`~mjatt.sweeps.worker` — one case in a worker process
* :mod:`~mjatt.sweeps.batching` — cases into batches of the batched engine, one batch in a worker process
* :mod:`~mjatt.sweeps.backends` — where the cases run: serial, a local process pool, Ray
* :mod:`~mjatt.sweeps.store` — the output folder: ``sweep.json``, ``cases.jsonl``, atomic writes
* :mod:`~mjatt.sweeps.results` — the per-case results table (parquet / csv) and its digest
* :mod:`~mjatt.sweeps.summary` — percentiles, worst cases, ``summary.json`` / ``.md``, terminal text
* :mod:`~mjatt.sweeps.plots` — the summary's figures
* :mod:`~mjatt.sweeps.run` — :func:`run_sweep`, the orchestration, and :func:`run_case`

A sweep file (TOML)::

    base = "satellite-pd"          # shipped scenario name, or a path (relative to this file)
    cases = 200                    # N
    seed = 1                       # master seed (integer >= 0)
    overrides = ["duration=50"]    # applied to the base first, exactly like `mjatt run --set`
    success = "final_error_angle < 0.1 and settling_time < 40"     # see "Success" below
    worst = { metric = "final_error_angle", order = "max", count = 5, record = true }   # optional;
                                   # record: the worst cases re-run alone, one .rrd each in OUT/recordings/
    record_cases = [0, 17]         # optional: these cases too, each re-run alone with a recording after the
                                   # sweep (as worst.record; `mjatt sweep --record-case N` adds one)
    backend = "local"              # "serial" | "local" (process pool, default) | "ray"
    workers = 2                    # local: processes (default: the CPUs this process may use);
                                   # ray: CPUs of the local Ray it starts / tasks in flight
    address = "auto"               # ray only: connect to this cluster; absent: start a local Ray
    engine = "batch"               # "batch" (default): cases step together in mujoco.batch | "single"
    record = false                 # true: one .rrd per case in OUT/recordings/ (each case then runs alone)
    results = "parquet"            # or "csv" (parquet needs pyarrow; csv is the fallback)

    [dispersions]
    inertia_scale = { low = [0.8, 0.8, 0.8], high = [1.2, 1.2, 1.2] }   # alias of "plant.inertia_scale"
    attitude = { kind = "uniform" }                     # initial.quat uniform (Haar) on SO(3)
    # attitude = { kind = "cone", half_angle_deg = 30 } # uniform among the rotations within 30° of the base's
    disturbance_seed = true                             # scenario `seed` drawn per case (noise disturbances)
    "controller.kp" = { low = 10.0, high = 20.0, scale = "log" }    # any scenario key (scalar or vector)
    "controller.kd" = { low = 0.8, high = 1.2, relative = true }    # factor on the base's value
    "disturbances[0].sigma" = { low = [0, 0, 0], high = [0.01, 0.01, 0.01] }   # a key of one disturbance
    saturation = { values = [true, false] }             # one of the listed values, equally likely

A range draws uniformly (``scale = "linear"``, default) or log-uniformly (``"log"``, needs low > 0) in
[low, high]; list bounds draw each component independently, scalar bounds draw one number (a scalar
for a vector key broadcasts, as ``--set controller.kp=12`` does).  ``relative = true`` multiplies the
base scenario's value by the draw.

**Seeds.**  Case ``i`` draws dispersion ``key`` from
``numpy.random.default_rng(SeedSequence(seed, spawn_key=(i, crc32(key))))``: the same case always gets
the same inputs whatever the backend, the worker count or the order the cases run in, and adding
a dispersion does not change the others' draws.  The inputs of each case are recorded as the
``--set`` list that produces it, so ``mjatt run BASE --set ...`` (printed for the worst cases, and
:func:`rerun_command`) re-runs any case alone, bit for bit.

**Success.**  A case succeeds when it completed (did not diverge, raised no error) *and* the
criterion holds.  The criterion is either a string in a tiny language — comparisons
``NAME OP VALUE`` with OP one of ``< <= > >= == !=``, NAME a metric (``mjatt run`` prints them) or
``status``, VALUE a number (or ``'completed'`` etc. for status), joined with ``and``/``or``/``not`` and
parentheses — or a list of tables ``[{metric = "final_error_angle", op = "<", value = 0.1}, ...]`` that
must all hold.  Nothing is evaluated as Python.  A metric a case lacks (or NaN, e.g. a settling time
never reached) fails every comparison except ``!=``.  Default: ``status == 'completed'``.

**Output folder** (``OUT``)::

    sweep.json      the spec, its hash and the resolved base scenario (resume refuses another spec)
    cases.jsonl     one JSON line per finished case, appended (flush + fsync) as the case finishes:
                    case, status, message, inputs, overrides, metrics (non-finite → null), end_time,
                    wall_time, environment (the fingerprint of what the case ran on), engine (how it stepped).  Re-running the same
                    sweep skips the cases already there.
    results.parquet one row per case: case, status, success, message, the inputs, the metrics, end_time,
                    wall_time, overrides (a JSON list)  (results.csv when pyarrow is missing or asked for)
    summary.json    success rate, status counts, metric percentiles (completed cases), worst cases with
    summary.md      their seeds and re-run commands, the results digest (sha256 of every row without
                    wall_time: equal digests = bit-for-bit equal results), and what this run ran on
                    (``environment``, :mod:`mjatt.provenance`; a note counts the cases whose fingerprint
                    differs: resumed from a run elsewhere, or computed on another Ray node)
    plots/          metrics_hist.png, success_vs_inputs.png (when matplotlib is importable)
    recordings/     case-00012.rrd ... (``record = true``: every case; ``worst.record = true``: the worst cases,
                    and ``record_cases``: the cases named, each re-run alone after the sweep, as its re-run
                    command would; the summary says whether each one reproduced its row exactly)

**Engine.**  ``batch`` (the default) steps the cases together on the batched engine (:mod:`mjatt.batch`):
cases that share a vehicle, model file, duration and control rate go into batches of one
``mujoco.batch.Batch`` each, sized by a memory budget (``MJATT_BATCH_MEMORY``, default 256 MiB shared by
the batches running at one time, one per worker) and about two per worker; each batch is one task of
the backend.  A case accumulates its metrics as it runs and holds only a window of samples
(:data:`mjatt.batch.WINDOW`), so a batch's size and a sweep's memory do not depend on run length.  Every case's status,
message and metrics are those of its single run, bit for bit (the
results digest is the same as with ``engine = "single"``, which runs each case alone).  A batch's cases
reach ``cases.jsonl`` together when the batch ends.  A batch that cannot run (e.g. a winged cone with
``plant.aero = 'python'``: MuJoCo's batch calls C callbacks only) runs its cases alone and a summary note
says so; ``record = true`` runs every case alone (a recording is written as the run goes).

**Backends.**  ``serial`` runs the cases in this process; ``local`` on a process pool (``spawn``: each
worker builds its own MuJoCo objects from the base name and the override list — nothing compiled
crosses a process boundary; a script calling it needs ``if __name__ == "__main__":``); ``ray`` as Ray
tasks (one CPU each) on a local Ray it starts (``workers`` CPUs) or on the cluster at ``address``,
whose nodes need the same mjatt, numpy and mujoco versions for identical results.  Results are the
same bit for bit on every backend, worker count and completion order (the table is sorted by case).
A worker that dies (crash, OOM kill) costs nothing: the cases it held re-run, one at a time, and one
that kills its worker again is recorded as failed.  Ctrl-C stops submitting, lets the running cases
finish and keeps them.  Ray is first started (or connected to) in a child process that is ended after
``MJATT_RAY_START_TIMEOUT`` seconds (default 60): a Ray that cannot start — under an address-space
limit, ``ulimit -v``, its processes fail — would otherwise keep ``ray.init`` waiting without end; the
sweep then stops with one line (exit status 2) that says so and suggests ``--backend local``.

**Faults.**  A write that fails (a full disk, a file size limit, a quota) stops the sweep with
:class:`mjatt.errors.OutputWriteError` (exit status 4) naming the file; ``cases.jsonl`` keeps every case
written before it as whole lines, and the same command resumes once there is space.

Every mistake in a sweep file raises :class:`mjatt.scenario.ScenarioError` with one line naming the
file, the key, the value and what is allowed (the CLI turns it into exit status 2).
"""
