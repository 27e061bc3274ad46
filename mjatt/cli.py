"""The ``mjatt`` command.

    mjatt list [--json]
    mjatt run SCENARIO [--controller NAME] [--set KEY=VALUE ...] [--out FILE.rrd [--force]] [--json]
    mjatt run --from RUN.rrd [--set KEY=VALUE ...] [--out FILE.rrd [--force]] [--json]   (again, from the file alone)
    mjatt scene SCENE [--out FILE.rrd [--force]] [--json]
    mjatt sweep SWEEP.toml [--out DIR] [--backend serial|local|ray] [--workers N] [--address A]
                           [--engine batch|single] [--record] [--record-case N ...] [--limit N] [--json]
    mjatt inspect FILE.rrd [--json | --model]
    mjatt crosscheck VEHICLE [--perturb KEY=VALUE] [--set KEY=VALUE] [--json]   (every vehicle with an analytic model: mjatt list)
    mjatt tune satellite --method frequency [--kd thesis|optimal] [--json]
    mjatt tune satellite --method cost --controller NAME [--seed N] [--maxiter N] [--popsize N]
                         [--duration S] [--json]
    mjatt compare STUDY [--out DIR] [--no-record] [--json]      (STUDY: `mjatt compare --help`)

Exit status: 0 done; 1 the simulation diverged (the partial recording is kept and readable; a command
that is not finite or beyond MuJoCo's ±1e10, and any MuJoCo bad-state or bad-control warning, count as
diverged); 2 bad input (one line on stderr names what is wrong and what is allowed); 3 an internal error
(a bug, or an exception raised by a law: one line, ``MJATT_DEBUG=1`` shows the traceback); 4 the recording
or a sweep's output could not be written (a full disk, a file size limit: one line; a recording keeps its
intact prefix, which ``mjatt inspect`` reads; a sweep keeps its finished cases and resumes); 130 interrupted by Ctrl-C (SIGINT), 143 stopped by SIGTERM (both close the
recording first, status "interrupted").

Outputs: ``--out`` never writes through a symlink, refuses an existing file unless ``--force`` is given
(the default ``mjatt-runs/<name>.rrd`` is replaced, and said so), and refuses a file another run is
writing (an exclusive lock per recording).  Rerun's own log is off (``RUST_LOG=off``) unless RUST_LOG is
set: mjatt reports what failed in its one line.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import warnings
from inspect import signature
from pathlib import Path

from mjatt.errors import MjattInputError
from mjatt.progress import Heartbeat

__all__ = ["main", "viewer_hint"]

EXIT_DIVERGED, EXIT_BAD_INPUT, EXIT_INTERNAL, EXIT_WRITE_FAILED, EXIT_INTERRUPTED = 1, 2, 3, 4, 130


def _interrupted_status(e: KeyboardInterrupt) -> int:
    """128 + the signal: 130 for Ctrl-C (SIGINT), 143 for SIGTERM.  The process is on its way out, the
    recording closed: further Ctrl-Cs are ignored from here (they used to kill it with -2 in the
    recording stream's clean-up)."""
    import signal

    for s in (signal.SIGINT, signal.SIGTERM):
        signal.signal(s, signal.SIG_IGN)
    return 128 + getattr(e, "signum", 2)


class BadInput(Exception):
    """Raised for anything the user can fix; printed as one line, exit 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, no usage dump
        raise BadInput(f"{message} (see '{self.prog} --help')")


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="mjatt", description="MuJoCo attitude-control simulator (mjatt).",
                epilog="exit status: 0 done, 1 diverged, 2 bad input, 3 internal error, 4 the recording or a sweep's "
                       "output could not be written (what was written whole is kept), 130 Ctrl-C, 143 SIGTERM "
                       "(see README)")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser, metavar="COMMAND")

    ls = sub.add_parser("list", help="shipped scenarios, controllers and models")
    ls.add_argument("--json", action="store_true", help="machine-readable output")

    run = sub.add_parser("run", help="run a scenario and record it")
    run.add_argument("scenario", nargs="?", help="shipped scenario name (mjatt list) or a path to a .toml file")
    run.add_argument("--from", metavar="RUN.rrd", dest="from_rrd",
                     help="run again what a recording ran: its scenario and its embedded MJCF (instead of SCENARIO)")
    run.add_argument("--controller", metavar="NAME", help="replace the scenario's law (its defaults)")
    run.add_argument("--set", metavar="KEY=VALUE", action="append", default=[], dest="overrides",
                     help="override a scenario value, e.g. --set controller.kp=[10,20,30] (repeatable)")
    run.add_argument("--out", metavar="FILE.rrd", help="recording path (default mjatt-runs/<name>.rrd)")
    run.add_argument("--force", action="store_true", help="replace an existing recording at --out")
    run.add_argument("--json", action="store_true", help="print metrics and paths as JSON")

    sc = sub.add_parser("scene", help="fly several vehicles in one world and record them together")
    sc.add_argument("scene", help="shipped scene name (mjatt list) or a path to a scene .toml file")
    sc.add_argument("--out", metavar="FILE.rrd", help="recording path (default mjatt-runs/<name>.rrd)")
    sc.add_argument("--force", action="store_true", help="replace an existing recording at --out")
    sc.add_argument("--json", action="store_true", help="print per-vehicle metrics as JSON")

    sw = sub.add_parser("sweep", help="Monte Carlo sweep: a base scenario plus dispersions, N cases")
    sw.add_argument("spec", help="sweep .toml file (see examples/sweep-satellite-pd.toml)")
    sw.add_argument("--out", metavar="DIR", help="results folder (default mjatt-sweeps/<name>); re-run to resume")
    sw.add_argument("--backend", choices=("serial", "local", "ray"), help="override the spec's backend")
    sw.add_argument("--workers", type=int, help="processes (local) or Ray tasks in flight")
    sw.add_argument("--address", help="Ray cluster address (default: a local Ray)")
    sw.add_argument("--engine", choices=("batch", "single"),
                    help="override the spec's engine: cases together in mujoco.batch (default) or each alone")
    sw.add_argument("--record", action="store_true", help="write one .rrd per case")
    sw.add_argument("--record-case", type=int, action="append", metavar="N", dest="record_cases",
                    help="also record case N (re-run alone after the sweep, in OUT/recordings/); repeatable")
    sw.add_argument("--limit", type=int, help="run at most N new cases this time")
    sw.add_argument("--json", action="store_true")

    ins = sub.add_parser("inspect", help="read a recording back and recompute its metrics")
    ins.add_argument("file", help="an .rrd written by mjatt run")
    ins.add_argument("--json", action="store_true")
    ins.add_argument("--model", action="store_true", help="print only the MJCF the run compiled (as stored)")

    cc = sub.add_parser("crosscheck", help="compare the MuJoCo model with the analytic model")
    cc.add_argument("vehicle", help="vehicle to check (every vehicle with an analytic model; mjatt list)")
    cc.add_argument("--perturb", action="append", default=[], metavar="KEY=VALUE",
                    help="a scenario override applied to the MuJoCo side only (a deliberate modelling error the "
                         "cross-check must catch), e.g. plant.aero_offsets=[0,0,0,0,1.92e-3,0]; repeatable")
    cc.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", dest="overrides",
                    help="a scenario override of every case on both sides (e.g. model=my_spacecraft.xml, "
                         "model=my_quad.xml: check another model); repeatable")
    cc.add_argument("--json", action="store_true")

    tu = sub.add_parser("tune", help="design gains: frequency-domain (PD, PD^β) or eq 37 cost (any law)")
    tu.add_argument("vehicle", help="vehicle (satellite)")
    tu.add_argument("--method", choices=("frequency", "cost"), required=True)
    tu.add_argument("--controller", metavar="NAME", help="law to tune with --method cost (mjatt list)")
    tu.add_argument("--kd", default="thesis", choices=("thesis", "optimal"),
                    help="frequency method: Kd from the thesis (default) or the effort-optimal eq 13 bound")
    tu.add_argument("--seed", type=int, default=0, help="cost method: optimizer seed")
    tu.add_argument("--maxiter", type=int, help="cost method: optimizer generations")
    tu.add_argument("--popsize", type=int, help="cost method: population size multiplier")
    tu.add_argument("--duration", type=float, help="cost method: horizon [s] (default: the scenario's)")
    tu.add_argument("--json", action="store_true")

    from mjatt.studies import STUDIES

    co = sub.add_parser("compare", help="run a paper's laws over its cases and write the report")
    co.add_argument("study", help=", ".join(f"{s.name} (paper {s.paper})" for s in STUDIES))
    co.add_argument("--out", metavar="DIR", help="report folder (default mjatt-compare/<study>)")
    co.add_argument("--no-record", action="store_true", help="skip the per-run .rrd files")
    co.add_argument("--json", action="store_true")
    return p


# ---------------------------------------------------------------------------- formatting
def _num(v) -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "not reached"
    return f"{v:.6g}"


def _metrics_table(metrics: dict, vehicle: str) -> str:
    """Metric, value, unit and definition (the vehicle's ``metric_docs``)."""
    from mjatt import vehicles

    docs = vehicles.get(vehicle).get("metric_docs")
    rows = [(k, _num(v), docs.get(k, ("", ""))[1], docs.get(k, ("", ""))[0]) for k, v in metrics.items()]
    w = [max(len(r[i]) for r in rows + [("metric", "value", "unit", "definition")]) for i in range(4)]
    lines = [f"{'metric':<{w[0]}}  {'value':>{w[1]}}  {'unit':<{w[2]}}  definition",
             f"{'-' * w[0]}  {'-' * w[1]}  {'-' * w[2]}  {'-' * 10}"]
    lines += [f"{r[0]:<{w[0]}}  {r[1]:>{w[1]}}  {r[2]:<{w[2]}}  {r[3]}" for r in rows]
    return "\n".join(lines)


def _jsonable(d):
    if isinstance(d, dict):
        return {k: _jsonable(v) for k, v in d.items()}
    if isinstance(d, (list, tuple)):
        return [_jsonable(v) for v in d]
    if isinstance(d, float) and not math.isfinite(d):
        return None
    return d


# ---------------------------------------------------------------------------- commands
def _cmd_list(args) -> int:
    from mjatt import controllers, vehicles
    from mjatt.resources import model_names, scenario_names, scenes_dir
    from mjatt.scenario import load_scenario
    from mjatt.scene import load_scene

    from mjatt.schema import field, plain

    def keys(schema):  # a scenario table's keys as mjatt.schema describes them
        return {k: {"default": plain(field(spec).default), "doc": field(spec).doc, "allowed": field(spec).allowed()}
                for k, spec in schema.items()}

    fleet = {n: {"title": v.title, "aliases": list(v.aliases), "model": v.model, "default_controller": v.controller,
                 "references": list(v.get("references")), "initial": keys(v.adapter_cls.INITIAL),
                 "plant": keys(v.get("plant")), "metrics": list(v.get("metric_docs")),
                 "crosscheck": v.crosscheck is not None, "environment": v.env is not None}
             for n, v in vehicles.registry().items()}
    scen = {n: load_scenario(n).description for n in scenario_names()}
    ctrls = {n: {"vehicle": controllers.vehicle_of(n), "description": d,
                 "params": {k: {"default": (list(p.default) if isinstance(p.default, tuple) else plain(p.default)),
                                "doc": p.doc, "allowed": p.allowed()} for k, p in cls.PARAMS.items()}}
             for n, (cls, d) in sorted(controllers.REGISTRY.items())}
    from mjatt.models import model_description
    from mjatt.resources import model_path

    flown_by = {v.model: n for n, v in vehicles.registry().items()}
    models = {n: {"vehicle": flown_by.get(n), "file": str(model_path(n)),
                  "description": model_description(model_path(n))} for n in model_names()}
    scenes = {p.stem: load_scene(p.stem).description for p in sorted(scenes_dir().glob("*.toml"))}
    if args.json:
        print(json.dumps({"vehicles": fleet, "scenarios": scen, "controllers": ctrls, "models": models,
                          "scenes": scenes}, indent=2))
        return 0
    print("vehicles (scenario key 'vehicle'; also: mjatt crosscheck VEHICLE):")
    vw = max(map(len, fleet), default=0)
    for n, v in fleet.items():
        also = f" (also: {', '.join(v['aliases'])})" if v["aliases"] else ""
        print(f"  {n:<{vw}}  {v['title']}{also}")
        print(f"  {'':<{vw}}  [initial] {', '.join(v['initial']) or '-'};  [plant] {', '.join(v['plant']) or '-'};  "
              f"[reference] type = {' | '.join(v['references'])}")
    print("scenarios (mjatt run NAME):")
    width = max(map(len, scen), default=0)
    for n, d in scen.items():
        print(f"  {n:<{width}}  {d}")
    print("controllers (--controller NAME, parameters for --set controller.KEY=VALUE):")
    cw = max(map(len, ctrls), default=0)
    # one column layout for every law: the widest name and default (up to 34 characters) set it
    kw = max((len(k) for c in ctrls.values() for k in c["params"]), default=0)
    dw = min(34, max((len(str(p["default"])) for c in ctrls.values() for p in c["params"].values()), default=0))
    for n, c in ctrls.items():
        print(f"  {n:<{cw}}  [{c['vehicle']}] {c['description']}")
        for k, p in c["params"].items():
            default = "(the model's)" if p["default"] is None else str(p["default"])  # taken from the vehicle
            print(f"      {k:<{kw}}  default {default:<{dw}}  {p['doc']}" if len(default) <= dw else
                  f"      {k:<{kw}}  default {default}\n      {'':<{kw}}          {'':<{dw}}  {p['doc']}")
    print("models (scenario key 'model': a name below, or an MJCF path; docs/models.md says what it must contain):")
    mw = max(map(len, models), default=0)
    for n, m in models.items():
        print(f"  {n:<{mw}}  [{m['vehicle'] or '-'}] {m['description']}")
    print("scenes (mjatt scene NAME):")
    for n, d in scenes.items():
        print(f"  {n:<{width}}  {d}")
    return 0


def _cmd_run(args) -> int:
    from mjatt.runner import simulate

    from mjatt.scenario import ScenarioError

    if (args.scenario is None) == (args.from_rrd is None):
        raise BadInput("run: a SCENARIO or --from RUN.rrd is required (one of them; see 'mjatt run --help')")
    source = None
    if args.from_rrd:
        from mjatt.inspect import read_recording

        source = read_recording(args.from_rrd)
    scenario, model, model_xml, model_label = (_from_recording(args, source) if source else _from_scenario(args))
    same = "that is the recording being reproduced; give another --out FILE.rrd"
    if args.from_rrd and args.out and Path(args.out).resolve() == Path(args.from_rrd).resolve():
        raise BadInput(f"--out {args.out!r}: {same}")  # said before "exists: add --force", which would not help
    out = _out_path(args.out, scenario.name, args.force)
    if args.from_rrd and out.resolve() == Path(args.from_rrd).resolve():
        raise BadInput(f"--out {str(out)!r}: {same}")
    replaced = " (replaced the earlier file)" if out.exists() else ""
    try:
        result = simulate(scenario, out=out, model=model, model_xml=model_xml)
    except ScenarioError as e:  # e.g. a run whose sample buffers would not fit in memory
        raise BadInput(str(e)) from None
    except KeyboardInterrupt as e:
        code = _interrupted_status(e)
        print(f"mjatt: interrupted{f' by {e}' if str(e) else ''}; partial recording kept: {out}", file=sys.stderr)
        return code
    fields, env_note, metrics_note = _against_source(source, result.metrics, args) if source else ({}, "", "")
    if args.json:
        print(json.dumps(_jsonable({"scenario": scenario.name, "scenario_file": scenario.source, "model": model_label,
                                    "status": result.status, "message": result.message,
                                    "recording": str(out), "metrics": result.metrics,
                                    "sim_time": float(result.times[-1]), "wall_time": result.wall_time,
                                    "notes": result.extra.get("notes", []), **fields}), indent=2))
    else:
        print(f"scenario {scenario.name}: {scenario.description}" if scenario.description else f"scenario {scenario.name}")
        print(f"  from {scenario.source}\n  model {model_label}")
        if env_note:
            print(f"  {env_note}")
        for note in result.extra.get("notes", []):  # what the vehicle and the law took from the model
            print(f"  note: {note}")
        print(f"{result.status}: {result.times[-1]:g} s simulated in {result.wall_time:.2f} s wall")
        if result.metrics:
            print(_metrics_table(result.metrics, scenario.vehicle))
        if metrics_note:
            print(f"\n{metrics_note}")
        print(f"\nrecording: {out}{replaced}")
        print(viewer_hint(out))
    if result.status == "diverged":
        print(f"mjatt: {result.message}; partial recording kept: {out}", file=sys.stderr)
        return EXIT_DIVERGED
    return 0


def _from_scenario(args):
    """(scenario, compiled model, its MJCF text, how the header names the model) of ``mjatt run SCENARIO``."""
    from mjatt.models import load_model, model_source
    from mjatt.resources import model_path
    from mjatt.scenario import load_scenario

    scenario = load_scenario(args.scenario, overrides=args.overrides, controller=args.controller)
    try:
        model, text, path = load_model(scenario.model), model_source(scenario.model), model_path(scenario.model)
    except MjattInputError as e:
        raise BadInput(f"{scenario.source}: model = {scenario.model!r}: {e}") from None
    label = str(path) if str(path) == scenario.model else f"{scenario.model} ({path})"
    return scenario, model, text, label


def _from_recording(args, rec):
    """The same four for ``mjatt run --from RUN.rrd`` (read as ``rec``): the recording's scenario (``--set``
    applies on top) and the MJCF it embeds."""
    from mjatt.models import model_from_source
    from mjatt.recording import MODEL_ENTITY
    from mjatt.scenario import scenario_from_toml

    if rec.is_scene:
        raise BadInput(f"--from {args.from_rrd}: a scene recording; run it again with mjatt scene")
    text = rec.documents.get(MODEL_ENTITY)
    if text is None:
        raise BadInput(f"--from {args.from_rrd}: the file embeds no {MODEL_ENTITY} (written by an older mjatt); "
                       "run its scenario with mjatt run SCENARIO")
    where = f"{args.from_rrd}:{MODEL_ENTITY}"
    scenario = scenario_from_toml(rec.scenario_toml, f"{args.from_rrd}:/scenario", args.overrides, args.controller)
    return scenario, model_from_source(text, where), text, f"{where} (the run's {scenario.model!r})"


def _against_source(rec, metrics: dict, args) -> tuple[dict, str, str]:
    """How a ``run --from`` compares with the recording it re-ran: (the JSON fields, the environment note,
    the metrics note).  The environment note names the keys that differ (old → new); the metrics note
    says by how much the metrics then differ.  Both are "" when there is nothing to say (same
    environment, same metrics)."""
    from mjatt import provenance

    here = provenance.environment()
    diffs = provenance.differences(rec.environment, here) if rec.environment else {}
    env_note = ("the recording does not say what it ran on (written by an older mjatt)" if not rec.environment else
                f"environment differs from the recording's: {provenance.format_differences(diffs)}" if diffs else "")
    fields = {"environment": here, "environment_recorded": rec.environment,
              "environment_changes": {k: list(v) for k, v in diffs.items()}, "metrics_vs_recording": None}
    stored = rec.stored_metrics
    if args.overrides or args.controller:  # another scenario: its metrics are meant to differ
        return fields, env_note, ("metrics not compared with the recording's: --set/--controller changed the scenario"
                                  if env_note else "")
    if not stored:
        return fields, env_note, "the recording stores no metrics to compare with" if env_note else ""
    worst, name, n = provenance.compare_metrics(stored, metrics)
    fields["metrics_vs_recording"] = {"identical": n == 0, "differing": n, "largest_relative_difference": worst,
                                      "metric": name}
    if n == 0:
        return fields, env_note, f"metrics against the recording's: identical (all {len(metrics)})" if env_note else ""

    def shown(v):
        return "absent" if v is None else _num(v)

    return fields, env_note, (f"metrics against the recording's: {n} of {len(set(stored) | set(metrics))} differ; "
                              f"the largest relative difference is {worst:.3g}, in {name} "
                              f"({shown(stored.get(name))} → {shown(metrics.get(name))})")


def viewer_hint(out: Path) -> str:
    """How to open ``out``, as commands that work when pasted: the ``rerun`` and ``mjatt`` next to the
    running interpreter (a virtual environment's, which need not be on PATH), else the bare names."""
    import shlex

    def exe(name: str) -> str:
        here = Path(sys.executable).parent / name
        return shlex.quote(str(here)) if here.is_file() else name

    f = shlex.quote(str(out))
    return (f"open it with:  {exe('rerun')} {f}\n"
            f"  (joins a Rerun viewer already running on port 9876, if there is one; add --new for a window of its own)\n"
            f"headless:      {exe('rerun')} --serve-web {f}   (a web viewer: open the :9090 address it prints)\n"
            f"read it back:  {exe('mjatt')} inspect {f}")


RUNS_DIR = Path("mjatt-runs")


def _out_path(arg, name: str, force: bool = False) -> Path:
    if arg is not None and not arg.strip():
        raise BadInput("--out '': the recording path is empty; give a FILE.rrd (or leave --out out for "
                       f"{RUNS_DIR}/<name>.rrd)")
    out = Path(arg) if arg else RUNS_DIR / f"{name}.rrd"
    if arg is None and not out.resolve().is_relative_to(RUNS_DIR.resolve()):  # the name is a name, not a path
        raise BadInput(f"name = {name!r}: the default recording {str(out)!r} would lie outside {RUNS_DIR}/; "
                       "give --out FILE.rrd")
    if out.suffix != ".rrd":
        raise BadInput(f"--out {str(out)!r}: the recording file must end in .rrd")
    if out.is_symlink():  # never followed onto another file (the writer opens with O_NOFOLLOW too)
        raise BadInput(f"--out {str(out)!r}: is a symlink; mjatt never writes through one (give the real path)")
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise BadInput(f"--out {str(out)!r}: cannot create its folder ({e.strerror})") from None
    if out.is_dir() or not os.access(out.parent, os.W_OK):
        raise BadInput(f"--out {str(out)!r}: not a writable file path")
    if out.exists() and arg is not None and not force:
        raise BadInput(f"--out {str(out)!r}: the file exists; add --force to replace it (or choose another --out)")
    existed = out.exists()
    try:  # a folder can look writable and still refuse a new file (e.g. /proc): try, without truncating
        with open(out, "ab"):
            pass
    except OSError as e:
        raise BadInput(f"--out {str(out)!r}: cannot create the file ({e.strerror}); give a writable FILE.rrd") from None
    if not existed:
        out.unlink()
    return out


def _cmd_scene(args) -> int:
    from mjatt.models import ModelLoadError
    from mjatt.scene import load_scene, simulate_scene
    from mjatt.scenario import ScenarioError

    try:
        scene = load_scene(args.scene)
        out = _out_path(args.out, scene.name, args.force)
        result = simulate_scene(scene, out=out)
    except (ScenarioError, ModelLoadError) as e:
        raise BadInput(str(e)) from None
    except KeyboardInterrupt as e:
        code = _interrupted_status(e)
        print(f"mjatt: interrupted{f' by {e}' if str(e) else ''}; partial recording kept: {out}", file=sys.stderr)
        return code
    if args.json:
        print(json.dumps(_jsonable({"scene": scene.name, "status": result.status, "message": result.message,
                                    "recording": str(out), "wall_time": result.wall_time,
                                    "vehicles": {n: r.metrics for n, r in result.runs.items()}}), indent=2))
    else:
        print(f"scene {scene.name}: {scene.description}")
        print(f"{result.status}: {len(result.runs)} vehicles, {scene.duration:g} s simulated in {result.wall_time:.2f} s wall")
        for name, run in result.runs.items():
            print(f"\n{name} ({run.scenario.vehicle}, {run.scenario.controller['name']}):")
            print(_metrics_table(run.metrics, run.scenario.vehicle))
        print(f"\nrecording: {out}\n{viewer_hint(out)}")
    if result.status == "diverged":
        print(f"mjatt: {result.message}; partial recording kept: {out}", file=sys.stderr)
        return EXIT_DIVERGED
    return 0


def _cmd_sweep(args) -> int:
    from mjatt.scenario import ScenarioError
    from mjatt.sweeps.run import run_sweep
    from mjatt.sweeps.spec import load_sweep
    from mjatt.sweeps.store import default_out_dir
    from mjatt.sweeps.summary import format_summary

    for flag in ("workers", "limit"):
        if getattr(args, flag) is not None and getattr(args, flag) < 1:
            raise BadInput(f"--{flag} {getattr(args, flag)}: expected an integer >= 1")
    try:
        spec = load_sweep(args.spec)
        out = Path(args.out) if args.out else default_out_dir(args.spec)
        with Heartbeat(f"sweep {spec.name}"):
            summary = run_sweep(spec, out, backend=args.backend, workers=args.workers, address=args.address,
                                record=True if args.record else None, limit=args.limit, engine=args.engine,
                                record_cases=args.record_cases)
    except ScenarioError as e:
        raise BadInput(" ".join(str(e).split())) from None
    except KeyboardInterrupt as e:
        code = _interrupted_status(e)
        print("mjatt: sweep interrupted; finished cases are kept — run the same command to resume", file=sys.stderr)
        return code
    print(json.dumps(_jsonable(summary), indent=2) if args.json else format_summary(summary))
    return 0


def _cmd_inspect(args) -> int:
    from mjatt.inspect import RecordingError, read_recording

    try:
        rec = read_recording(args.file, isolated=True)  # a corrupted file must not abort this process
    except RecordingError as e:
        raise BadInput(str(e)) from None
    if args.model:
        from mjatt.recording import MODEL_ENTITY

        if MODEL_ENTITY not in rec.documents:
            raise BadInput(f"{args.file}: the recording embeds no {MODEL_ENTITY} (a scene, or written by an older mjatt)")
        print(rec.documents[MODEL_ENTITY], end="" if rec.documents[MODEL_ENTITY].endswith("\n") else "\n")
        return 0
    tracks = []
    for tr in rec.tracks:
        try:
            recomputed = tr.recompute_metrics()
        except RecordingError as e:  # e.g. a signal missing: say so, and where a damaged file stops
            raise BadInput(f"{args.file}: {e}" + (f" ({rec.damage})" if rec.damage else "")) from None
        same = bool(tr.stored_metrics) and all(_same(tr.stored_metrics.get(k), v) for k, v in recomputed.items())
        tracks.append((tr, recomputed, same))
    if args.json:
        per = {tr.name: {"vehicle": tr.vehicle, "samples": len(tr.times), "decimated": tr.decimated,
                         "metrics_stored": tr.stored_metrics, "metrics_recomputed": rc, "metrics_match": same}
               for tr, rc, same in tracks}
        out = {"file": str(rec.path), "scenario": rec.scenario, "vehicle": rec.vehicle, "entities": rec.entities,
               "samples": len(rec.times), "duration": rec.duration, "run": rec.run_info,
               "integrity": rec.integrity, "damage": rec.damage, "environment": rec.environment}
        if rec.is_scene:
            out["vehicles"] = per
        else:
            out.update({k: v for k, v in per[tracks[0][0].name].items() if k.startswith("metrics") or k == "decimated"})
        print(json.dumps(_jsonable(out), indent=2))
        return 0
    print(f"recording {rec.path}")
    if rec.damage:
        print(f"{rec.damage}: what follows is read from the part before it")
    print(f"run: {rec.run_info.get('status', 'unknown (file not closed: the writer stopped early)')}"
          + (f" — {rec.run_info['message']}" if rec.run_info.get("message") else ""))
    print("integrity: " + {
        "intact": "intact (the digest stored at close matches the logged samples and the scenario)",
        "modified": "MODIFIED (the logged samples, the scenario or the environment differ from what the run wrote)",
        "not closed": "not closed (no digest: the writer stopped before closing the file)",
        "damaged": "damaged (only the readable prefix was checked; no digest there)",
        "no digest": "no digest (written by an older mjatt)"}[rec.integrity])
    kind = f"scene of {len(tracks)} vehicles" if rec.is_scene else f"vehicle {rec.vehicle}"
    print(f"duration {rec.duration:g} s, {len(rec.times)} samples, {kind}")
    print("\n" + _environment_block(rec.environment))
    print("\nscenario:")
    print("  " + rec.scenario_toml.strip().replace("\n", "\n  "))
    from mjatt.recording import MODEL_ENTITY

    text = rec.documents.get(MODEL_ENTITY)
    print(f"\nmodel: the MJCF the run compiled, {len(text.splitlines())} lines at {MODEL_ENTITY} "
          f"(mjatt inspect {args.file} --model; mjatt run --from {args.file})" if text is not None
          else "\nmodel: not embedded (a scene, or a recording of an older mjatt)")
    print("\nentities:")
    for e in rec.entities:
        print(f"  {e}")
    for tr, recomputed, same in tracks:
        head = f" of {tr.name} ({tr.vehicle})" if rec.is_scene else ""
        print(f"\nmetrics{head} recomputed from the logged signals:")
        if tr.decimated > 1:
            print(f"  (a decimated recording: every {tr.decimated}th sample was recorded, so these only approximate "
                  "the run's metrics, which used every sample)")
        print(_metrics_table(recomputed, tr.vehicle) if recomputed else "  (fewer than two samples)")
        if tr.stored_metrics and tr.decimated == 1:
            print("\nequal to the run's stored metrics: " + ("yes" if same else _metrics_mismatch(tr, recomputed, rec)))
        elif tr.stored_metrics:
            print("\nthe run's stored metrics (from every sample):")
            print(_metrics_table(tr.stored_metrics, tr.vehicle))
    return 0


def _metrics_mismatch(tr, recomputed: dict, rec) -> str:
    """What "NO" means for a track whose recomputed metrics differ from those its run stored: by how much,
    and whether another mjatt wrote it (which may sum in another order: the last bits differ)."""
    from mjatt import provenance

    worst, name, n = provenance.compare_metrics(tr.stored_metrics, recomputed)
    text = f"NO ({n} differ, the largest by {worst:.3g} relative, in {name})"
    if rec.environment and {"mjatt", "commit"} & set(provenance.differences(rec.environment, provenance.environment())):
        text += "; the recording was written by another mjatt version, whose metrics may differ in the last bits"
    return text


def _environment_block(env: dict) -> str:
    """What a recording's run ran on, one "label  value" row each, and how this process differs from it."""
    from mjatt import provenance

    if not env:
        return "environment: not recorded (written by an older mjatt)"
    rows = provenance.rows(env)
    w = max(len(label) for label, _ in rows)
    lines = ["environment (what the run ran on):"] + [f"  {label:<{w}}  {value}" for label, value in rows]
    diffs = provenance.differences(env, provenance.environment())
    lines.append("  this process runs on the same" if not diffs else
                 f"  this process differs: {provenance.format_differences(diffs)}")
    return "\n".join(lines)


def _same(a, b) -> bool:
    if a is None or b is None:
        return False
    return (math.isnan(a) and math.isnan(b)) or a == b


def _cmd_crosscheck(args) -> int:
    from mjatt import vehicles

    checkable = [n for n, v in vehicles.registry().items() if v.crosscheck is not None]
    try:
        vehicle = vehicles.get(args.vehicle)
    except vehicles.UnknownVehicle as e:
        raise BadInput(f"crosscheck: {e}") from None
    if vehicle.crosscheck is None:
        raise BadInput(f"crosscheck: vehicle {vehicle.name!r} has no analytic model; allowed: {', '.join(checkable)}")
    check = vehicle.get("crosscheck")
    with Heartbeat(f"crosscheck {vehicle.name}", enabled=True if sys.stderr.isatty() else None):  # no bar of its own
        kwargs = {"perturb": list(args.perturb)} if args.perturb else {}
        if args.overrides:
            if "overrides" not in signature(check).parameters:
                raise BadInput(f"crosscheck: vehicle {vehicle.name!r} takes no --set")
            kwargs["overrides"] = list(args.overrides)
        result = check(**kwargs)
    print(json.dumps(_jsonable(result), indent=2) if args.json else vehicle.get("crosscheck_format")(result))
    return 0 if result.get("passed", True) else 1


def _need_satellite(command: str, vehicle: str) -> None:
    if vehicle != "satellite":
        raise BadInput(f"{command}: vehicle {vehicle!r} is not available; allowed: satellite")


def _cmd_tune(args) -> int:
    _need_satellite("tune", args.vehicle)
    if args.method == "frequency":
        if args.controller is not None:
            raise BadInput("tune --method frequency designs PD and PD^β together; --controller is for --method cost")
        from mjatt.studies.thesis000.tuning import design_satellite, format_design

        result = design_satellite(kd=args.kd)
        print(json.dumps(_jsonable(result), indent=2) if args.json else format_design(result))
        return 0
    from mjatt import controllers
    from mjatt.studies.thesis000.tuning_cost import format_tuning, tune_cost

    if args.controller is None:
        raise BadInput("tune --method cost needs --controller NAME; allowed: "
                       + ", ".join(n for n in sorted(controllers.REGISTRY) if n != "open_loop"))
    if args.controller not in controllers.REGISTRY or args.controller == "open_loop":
        from mjatt.schema import suggest

        raise BadInput(f"--controller {args.controller!r} is not a tunable law"
                       + suggest(args.controller, controllers.REGISTRY) + "; allowed: "
                       + ", ".join(n for n in sorted(controllers.REGISTRY) if n != "open_loop"))
    for flag in ("maxiter", "popsize"):
        if getattr(args, flag) is not None and getattr(args, flag) < 1:
            raise BadInput(f"--{flag} {getattr(args, flag)}: expected an integer >= 1")
    if args.duration is not None and not args.duration > 0:
        raise BadInput(f"--duration {args.duration:g}: expected a number > 0")
    kw = {k: getattr(args, k) for k in ("maxiter", "popsize", "duration") if getattr(args, k) is not None}
    try:
        result = tune_cost(args.controller, seed=args.seed, **kw)
    except ValueError as e:
        raise BadInput(" ".join(str(e).split())) from None
    print(json.dumps(_jsonable(result), indent=2) if args.json else format_tuning(result))
    return 0


def _cmd_compare(args) -> int:
    from mjatt.studies import REGISTRY

    if args.study not in REGISTRY:
        from mjatt.schema import suggest

        raise BadInput(f"compare: study {args.study!r} is not available{suggest(args.study, REGISTRY)}; "
                       f"allowed: {', '.join(REGISTRY)}")
    study = REGISTRY[args.study]
    out = Path(args.out) if args.out else Path("mjatt-compare") / args.study
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise BadInput(f"--out {str(out)!r}: cannot create the folder ({e.strerror})") from None
    with Heartbeat(f"compare {args.study}"):
        result = study.run(out, record=not args.no_record)
    print(json.dumps(_jsonable(result), indent=2) if args.json else study.format(result))
    print(f"\nreport: {out / 'report.md'}", file=sys.stderr)
    return 0


def _warning_line(message, category, filename, lineno, line=None, _plain=warnings.formatwarning) -> str:
    """mjatt's own warnings (a model's physics the laws do not model, ...) as one line, like its errors."""
    if category.__module__.startswith("mjatt"):
        return f"mjatt: warning: {' '.join(str(message).split())}\n"
    return _plain(message, category, filename, lineno, line)


def main(argv: list[str] | None = None) -> int:
    os.environ.setdefault("RUST_LOG", "off")  # before rerun loads: a failed write is reported in one line below
    warnings.formatwarning = _warning_line
    from mjatt.errors import MjattInputError, OutputWriteError, RecordingWriteError

    try:
        args = _parser().parse_args(argv)
        return {"list": _cmd_list, "run": _cmd_run, "inspect": _cmd_inspect, "crosscheck": _cmd_crosscheck,
                "tune": _cmd_tune, "compare": _cmd_compare, "scene": _cmd_scene,
                "sweep": _cmd_sweep}[args.command](args)
    except BadInput as e:
        print(f"mjatt: error: {e}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except MjattInputError as e:  # any input error raised below the commands (model, scenario, recording...)
        print(f"mjatt: error: {' '.join(str(e).split())}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except RecordingWriteError as e:  # the run stopped there; the file keeps its intact prefix
        print(f"mjatt: error: {' '.join(str(e).split())}; the samples written before it are kept (mjatt inspect "
              "reads them)", file=sys.stderr)
        return EXIT_WRITE_FAILED
    except OutputWriteError as e:
        print(f"mjatt: error: {' '.join(str(e).split())}", file=sys.stderr)
        return EXIT_WRITE_FAILED
    except KeyboardInterrupt as e:
        code = _interrupted_status(e)
        print("mjatt: interrupted", file=sys.stderr)
        return code
    except BrokenPipeError:  # e.g. `mjatt list | head`
        sys.stdout = None
        return 0
    except Exception as e:  # a bug (or a law that raised): its own exit status, never mistaken for a divergence
        if os.environ.get("MJATT_DEBUG"):
            raise
        print(f"mjatt: internal error: {type(e).__name__}: {' '.join(str(e).split())[:500]} (run again with "
              "MJATT_DEBUG=1 for the traceback)", file=sys.stderr)
        return EXIT_INTERNAL


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
