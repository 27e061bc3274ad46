"""Several vehicles in one MuJoCo world: scene files, composition with dm_control.mjcf, one run.

A scene file (TOML)::

    name = "constellation-8"
    description = "..."
    duration = 200.0            # s, for every vehicle
    control_rate = 100.0        # Hz, for every vehicle
    seed = 0                    # vehicle i's scenario seed is default_rng([seed, i]).integers(2**31)

    [[vehicles]]
    name = "sat1"               # entity prefix in the model ("sat1/bus") and in the recording
    scenario = "satellite-pd"   # any scenario (name or path): model, law, initial state, reference,
                                # disturbances, plant changes, saturation
    set = ["initial.quat=[0.9, 0.1, 0.3, 0.3]"]   # overrides, as `mjatt run --set`
    position = [0.0, 0.0, 0.0]  # m: where the vehicle's frame sits in the world (drawing, and the
                                # satellite's position; a Crazyflie's position is its [initial] pos)

Each vehicle's MJCF is attached under its own name prefix with ``mjcf.attach``; its own free joint is
stripped and a free joint added on the attachment frame (``dm_control`` cannot compile a free joint
inside an attached model), and its keyframes are dropped.  All vehicles must share one timestep and
integrator.  **Gravity**: MuJoCo has one gravity vector per world.  The world takes the gravity of the
vehicles whose models have one (they must agree); a vehicle whose own model has none (the satellite in
space; the winged cone, which applies its own g(H) in its callback) gets ``gravcomp = 1`` on every one of
its bodies, so that MuJoCo's gravity compensation cancels the world's gravity on it body by body and it
flies as it flies alone.  Plant changes ([plant]) are applied per vehicle.
"""

from __future__ import annotations

import os
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np

from mjatt import vehicles
from mjatt.errors import ModelError, ModelLoadError, ResourceError, ScenarioError
from mjatt.resources import model_path, scenes_dir
from mjatt.runner import RunResult, VehicleRun, apply_plant, control_steps, run_loop
from mjatt.scenario import check_value, load_scenario
from mjatt.schema import suggest, to_toml

__all__ = ["Scene", "SceneResult", "load_scene", "simulate_scene", "compose"]

TOP = {"name": "str", "description": "str", "duration": "pos", "control_rate": "pos", "seed": "int"}
VEHICLE = {"name": "str", "scenario": "str", "set": "list", "position": "vec3"}


@dataclass
class Scene:
    name: str
    description: str
    duration: float
    control_rate: float
    seed: int
    vehicles: list[dict]               # name, scenario (validated Scenario), position
    source: str = "<dict>"
    raw: dict = field(default_factory=dict, repr=False)


@dataclass
class SceneResult:
    scene: Scene
    runs: dict[str, RunResult]         # vehicle name → its samples and metrics
    status: str
    message: str
    recording: Path | None
    wall_time: float


def scene_path(name_or_path) -> Path:
    p = Path(name_or_path)
    if p.is_file():
        return p
    shipped = scenes_dir() / f"{p.name}.toml" if p.suffix != ".toml" else scenes_dir() / p.name
    if p.parent == Path(".") and shipped.is_file():
        return shipped
    names = sorted(f.stem for f in scenes_dir().glob("*.toml"))
    raise ScenarioError(f"unknown scene {str(p)!r}{suggest(str(p), names)}; shipped scenes: {', '.join(names)}, "
                        "or give a path to a .toml file")


def load_scene(name_or_path) -> Scene:
    """Load and validate a scene file (one clear line per mistake, as for scenarios)."""
    path = scene_path(name_or_path)
    src = str(path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as e:
        raise ScenarioError(f"{src}: cannot read the file ({e})") from None
    except tomllib.TOMLDecodeError as e:
        raise ScenarioError(f"{src}: not valid TOML: {e}") from None
    for k in data:
        if k not in TOP and k != "vehicles":
            raise ScenarioError(f"{src}: unknown key {k!r}{suggest(k, list(TOP) + ['vehicles'])}; allowed: "
                                f"{', '.join(list(TOP) + ['vehicles'])}")
    top = {"name": path.stem, "description": "", "duration": 10.0, "control_rate": 100.0, "seed": 0}
    top.update({k: check_value(kind, data[k], k, src) for k, kind in TOP.items() if k in data})
    vehicles = data.get("vehicles")
    if not isinstance(vehicles, list) or not vehicles or not all(isinstance(v, dict) for v in vehicles):
        raise ScenarioError(f"{src}: a scene needs [[vehicles]] tables (at least one)")
    out, names = [], set()
    rng_seeds = [int(np.random.default_rng([top["seed"], i]).integers(2**31)) for i in range(len(vehicles))]
    for i, v in enumerate(vehicles):
        where = f"vehicles[{i}]"
        for k in v:
            if k not in VEHICLE:
                raise ScenarioError(f"{src}: unknown key {where}.{k}{suggest(k, VEHICLE)}; allowed: {', '.join(VEHICLE)}")
        for k in ("name", "scenario"):
            if k not in v:
                raise ScenarioError(f"{src}: {where} needs {k!r}")
        name = check_value("str", v["name"], f"{where}.name", src)
        if not name.replace("_", "").replace("-", "").isalnum() or name in names:
            raise ScenarioError(f"{src}: {where}.name = {name!r} is not allowed: expected a unique name of letters, "
                                "digits, '-' or '_'")
        names.add(name)
        sets = v.get("set", [])
        if not isinstance(sets, list) or not all(isinstance(x, str) for x in sets):
            raise ScenarioError(f"{src}: {where}.set = {sets!r} is not allowed: expected a list of \"KEY=VALUE\" strings")
        base = v["scenario"]
        if not Path(base).is_absolute() and (path.parent / base).is_file():
            base = str(path.parent / base)
        overrides = [f"duration={top['duration']!r}", f"control_rate={top['control_rate']!r}",
                     f"seed={rng_seeds[i]}", f'name="{name}"'] + list(sets)
        try:
            sc = load_scenario(base, overrides=overrides)
        except ScenarioError as e:
            raise ScenarioError(f"{src}: {where} ({name}): {e}") from None
        position = check_value("vec3", v["position"], f"{where}.position", src) if "position" in v else [0.0, 0.0, 0.0]
        out.append({"name": name, "scenario": sc, "position": position, "set": sets, "base": v["scenario"]})
    raw = dict(top, vehicles=[{"name": v["name"], "scenario": v["base"], "set": v["set"], "position": v["position"]}
                              for v in out])
    return Scene(**top, vehicles=out, source=src, raw=raw)


def compose(scene: Scene) -> mujoco.MjModel:
    """One MjModel with every vehicle attached under ``<name>/`` (dm_control.mjcf)."""
    if not os.environ.get("DISPLAY"):  # mjatt renders nothing; stop dm_control's GLFW probe warning
        os.environ.setdefault("MUJOCO_GL", "disable")
    from dm_control import mjcf

    paths, options = [], []
    for v in scene.vehicles:
        try:
            path = model_path(v["scenario"].model)
        except ResourceError as e:
            raise ModelLoadError(f"{scene.source}: {v['name']}: {e}") from None
        m = mujoco.MjModel.from_xml_path(str(path))
        paths.append(path)
        options.append((v["name"], m.opt.timestep, int(m.opt.integrator), tuple(m.opt.gravity)))
    first = options[0]
    for name, dt, integ, grav in options[1:]:
        if dt != first[1] or integ != first[2]:
            raise ScenarioError(f"{scene.source}: vehicle {name!r} steps with timestep {dt:g} / integrator {integ}, "
                                f"{first[0]!r} with {first[1]:g} / {first[2]}: one MuJoCo world has one of each")
    world_gravity = world_gravity_of(scene, options)
    arena = mjcf.RootElement(model=scene.name.replace("/", "_"))
    for v, path, (_name, _dt, _integ, own_gravity) in zip(scene.vehicles, paths, options):
        child = mjcf.from_path(str(path))
        for key in child.find_all("key"):
            key.remove()
        for joint in child.find_all("joint"):
            if joint.tag == "freejoint" or joint.type == "free":
                joint.remove()
        for body in child.worldbody.body:  # the attachment frame places the vehicle
            body.pos, body.quat = None, None
        if np.any(world_gravity != 0) and not np.any(np.asarray(own_gravity) != 0):
            for body in child.worldbody.find_all("body"):  # the world's gravity must not act on this vehicle
                body.gravcomp = 1.0
        child.option.gravity = None  # the world's (set below); dm_control refuses differing values
        child.model = v["name"]
        frame = arena.attach(child)
        frame.pos = v["position"]
        frame.add("freejoint")
    arena.option.timestep = first[1]
    arena.option.integrator = mujoco.mjtIntegrator(first[2]).name.removeprefix("mjINT_")
    arena.option.gravity = list(world_gravity)
    arena.option.flag.contact = "disable"
    return mjcf.Physics.from_mjcf_model(arena).model.ptr.__copy__()


def world_gravity_of(scene: Scene, options) -> np.ndarray:
    """The scene's gravity: that of the vehicles whose models have one (they must agree), else zero."""
    felt = [(name, np.asarray(grav)) for name, _dt, _integ, grav in options if np.any(np.asarray(grav) != 0)]
    for name, grav in felt[1:]:
        if not np.allclose(grav, felt[0][1]):
            raise ScenarioError(f"{scene.source}: vehicle {name!r} needs gravity {grav.tolist()} and {felt[0][0]!r} "
                                f"{felt[0][1].tolist()}: one MuJoCo world has one gravity vector")
    return felt[0][1] if felt else np.zeros(3)


def simulate_scene(scene: Scene, out=None, progress: bool | None = None) -> SceneResult:
    """Fly every vehicle of ``scene`` in one physics; one recording with all of them."""
    model = compose(scene)
    members = []
    for v in scene.vehicles:
        sc = v["scenario"]
        try:
            adapter = vehicles.adapter(sc.vehicle)(model, prefix=f"{v['name']}/", name=v["name"])
        except ModelError as e:  # name the scene file, the vehicle and its model file
            raise ModelError(f"{scene.source}: vehicle {v['name']!r}: model = {sc.model!r}: {e}") from None
        adapter.set_saturation(sc.saturation)
        apply_plant(sc, adapter)
        members.append((sc, adapter))
    steps = control_steps(members[0][0], model)
    d = mujoco.MjData(model)
    runs = [VehicleRun(sc, adapter, sc.make_controller(getattr(adapter, "law_model", None)), d)
            for sc, adapter in members]
    recorder = None
    if out is not None:
        from mjatt.recording import Recorder

        recorder = Recorder(out, [r.recording_spec() for r in runs], scene_toml(scene), model,
                            vehicle_scenarios={v["name"]: v["scenario"].to_toml() for v in scene.vehicles})
    status, message, done, wall = run_loop(model, d, runs, members[0][0], steps, recorder, progress,
                                           label=scene.name)
    results = {v["name"]: r.result(done, status, message, wall) for v, r in zip(scene.vehicles, runs)}
    if recorder is not None:
        recorder.close([res.metrics for res in results.values()],
                       {"status": status, "message": message, "end_time": float(runs[0].times[done - 1])})
    return SceneResult(scene, results, status, message, Path(out) if out is not None else None, wall)


def scene_toml(scene: Scene) -> str:
    """The scene file and each vehicle's resolved scenario, as one TOML text for the recording."""
    parts = [to_toml(scene.raw)]
    for v in scene.vehicles:
        parts.append(f"# ---- vehicle {v['name']}: resolved scenario\n" + "\n".join(
            f"# {line}" for line in v["scenario"].to_toml().splitlines()))
    return "\n".join(parts) + "\n"
