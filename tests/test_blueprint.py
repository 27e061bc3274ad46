"""The default blueprint refers only to what the recording logged: for every shipped scenario and scene,
each view's origin, contents and per-entity overrides, read back from the .rrd's blueprint, name entity
paths that the recording holds (no rendering).  An empty panel, e.g. a "telemetry:NAME" resolved to
``/<vehicle>/telemetry:NAME`` instead of ``/<vehicle>/control/NAME``, fails here."""

from __future__ import annotations

import re
from pathlib import Path

import mujoco
import numpy as np
import pytest
import rerun as rr

from mjatt.blueprint import SCALE_FACTOR
from mjatt.runner import simulate
from mjatt.scenario import load_scenario
from mjatt.scene import compose, load_scene, simulate_scene

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = sorted(p.stem for p in (ROOT / "mjatt" / "scenarios").glob("*.toml"))
SCENES = sorted(p.stem for p in (ROOT / "mjatt" / "scenes").glob("*.toml"))
SHORT = 0.02  # s: a few samples; what is logged does not depend on the length


def blueprint_refs(rrd: Path) -> dict[str, list[str]]:
    """View id → the entity paths (or ``PATH/**`` subtrees) its origin, contents and overrides name."""
    reader = rr.chunk.RrdReader(str(rrd))
    (bp,) = reader.blueprints()
    refs: dict[str, list[str]] = {}
    origins: dict[str, str] = {}
    queries: dict[str, list[str]] = {}
    for chunk in reader.stream(store=bp):
        path = str(chunk.entity_path)
        if not path.startswith("/view/"):
            continue
        view = path.split("/")[2]
        batch = chunk.to_record_batch()
        names = batch.schema.names
        if "ViewBlueprint:space_origin" in names:
            origins[view] = batch.column("ViewBlueprint:space_origin").to_pylist()[-1][0]
        if "ViewContents:query" in names:
            queries[view] = batch.column("ViewContents:query").to_pylist()[-1]
        if "/ViewContents/overrides/" in path:
            target = path.split("/ViewContents/overrides", 1)[1].split("/visualizers", 1)[0]
            refs.setdefault(view, []).append(target)
    for view, origin in origins.items():
        refs.setdefault(view, []).append(origin + "/**")
        for q in queries.get(view, []):
            q = q.removeprefix("+ ").strip().replace("$origin", origin)
            assert not q.startswith("-"), q
            refs[view].append(q)
    return refs


def logged_paths(rrd: Path) -> set[str]:
    reader = rr.chunk.RrdReader(str(rrd))
    (rec,) = reader.recordings()
    return {str(c.entity_path) for c in reader.stream(store=rec) if not c.is_empty}


def dangling(rrd: Path) -> list[str]:
    """The blueprint's references that name nothing the recording logged."""
    logged = logged_paths(rrd)
    bad = []
    for view, paths in blueprint_refs(rrd).items():
        for p in paths:
            root = p.removesuffix("/**")
            ok = (root in logged or any(e.startswith(root.rstrip("/") + "/") for e in logged)) if p.endswith("/**") \
                else p in logged
            if not ok:
                bad.append(p)
    return bad


def test_dangling_detects_a_panel_on_an_entity_never_logged(tmp_path):
    """The check itself: a blueprint naming /satellite/telemetry:sliding (the old bug) is caught."""
    import rerun.blueprint as rrb

    rec = rr.RecordingStream("t", recording_id="t")
    rec.save(str(tmp_path / "t.rrd"), default_blueprint=rrb.Blueprint(rrb.TimeSeriesView(
        origin="/satellite", contents=["/satellite/rate/omega", "/satellite/telemetry:sliding"])))
    rec.log("/satellite/rate/omega", rr.Scalars([0.0]))
    rec.flush()
    rec.disconnect()
    assert dangling(tmp_path / "t.rrd") == ["/satellite/telemetry:sliding"]


@pytest.mark.parametrize("name", SCENARIOS)
def test_every_view_of_a_scenario_shows_logged_entities(name, tmp_path):
    out = tmp_path / f"{name}.rrd"
    simulate(load_scenario(name, overrides=[f"duration={SHORT}"]), out=out, progress=False)
    assert not dangling(out), f"{name}: blueprint refers to entities not in the recording"


def short_scene(name: str, tmp_path: Path):
    """The shipped scene ``name`` cut to SHORT seconds, recorded: (scene, .rrd path)."""
    text = (ROOT / "mjatt" / "scenes" / f"{name}.toml").read_text(encoding="utf-8")
    short = re.sub(r"(?m)^duration = .*$", f"duration = {SHORT}", text)
    assert short != text
    (tmp_path / f"{name}.toml").write_text(short, encoding="utf-8")
    out = tmp_path / f"{name}.rrd"
    scene = load_scene(tmp_path / f"{name}.toml")
    simulate_scene(scene, out=out, progress=False)
    return scene, out


@pytest.mark.parametrize("name", SCENES)
def test_every_view_of_a_scene_shows_logged_entities(name, tmp_path):
    _scene, out = short_scene(name, tmp_path)
    assert not dangling(out), f"{name}: blueprint refers to entities not in the recording"


def spatial_views(rrd: Path) -> dict[str, list[str]]:
    """3-D view name → what it draws: its contents queries, ``$origin`` resolved."""
    reader = rr.chunk.RrdReader(str(rrd))
    (bp,) = reader.blueprints()
    views: dict[str, dict] = {}
    for chunk in reader.stream(store=bp):
        path = str(chunk.entity_path)
        if not path.startswith("/view/") or "/ViewContents/overrides" in path:
            continue
        batch = chunk.to_record_batch()
        view = views.setdefault(path.split("/")[2], {})
        for col in ("ViewBlueprint:class_identifier", "ViewBlueprint:display_name", "ViewBlueprint:space_origin",
                    "ViewContents:query"):
            if col in batch.schema.names:
                view[col.split(":")[1]] = batch.column(col).to_pylist()[-1]
    return {v["display_name"][0]: [q.removeprefix("+ ").strip().replace("$origin", v["space_origin"][0])
                                   for q in v.get("query", ["$origin/**"])]
            for v in views.values() if v.get("class_identifier") == ["3D"]}


def draws_bodies_of(queries: list[str], vehicle: str) -> bool:
    """Whether a view with these contents draws the bodies of ``vehicle`` (entity /world/<vehicle>)."""
    target = f"/world/{vehicle}/"
    return any(target.startswith(q.removesuffix("**")) if q.endswith("/**") else q == target[:-1] for q in queries)


def drawing_size(model: mujoco.MjModel, vehicle: str) -> float:
    """Radius [m] of a scene vehicle's geoms about its root body (their bounding spheres, rest pose)."""
    d = mujoco.MjData(model)
    mujoco.mj_kinematics(model, d)
    bodies = [b for b in range(model.nbody) if model.body(b).name.startswith(f"{vehicle}/")]
    root = min(bodies)
    return max(np.linalg.norm(d.geom_xpos[g] - d.xpos[root]) + model.geom_rbound[g]
               for g in range(model.ngeom) if model.geom_bodyid[g] in bodies)


def test_vehicles_of_very_different_scale_get_a_3d_view_each(tmp_path):
    """mixed-fleet: the Crazyflie, the satellite and the winged cone differ in size by more than
    SCALE_FACTOR pairwise (measured here from MuJoCo's geoms), so each has exactly one 3-D view drawing its
    bodies, and that view draws no other vehicle's; the eight equal satellites of constellation-8 share one."""
    scene, out = short_scene("mixed-fleet", tmp_path)
    names = [v["name"] for v in scene.vehicles]
    model = compose(scene)
    sizes = sorted(drawing_size(model, n) for n in names)
    assert all(big > SCALE_FACTOR * small for small, big in zip(sizes, sizes[1:])), sizes
    views = spatial_views(out)
    for name in names:
        own = [v for v, q in views.items() if draws_bodies_of(q, name)]
        assert len(own) == 1, (name, own)
        others = [n for n in names if n != name and draws_bodies_of(views[own[0]], n)]
        assert not others, (name, own[0], others)
    _scene, out = short_scene("constellation-8", tmp_path)
    views = spatial_views(out)
    assert len(views) == 1 and all(draws_bodies_of(q, f"sat{i}") for q in views.values() for i in range(1, 9)), views


def test_panels_follow_the_run(tmp_path):
    """Panels only for signals the run has: no disturbance panel without a disturbance, one with it;
    the winged cone's NDO and PPF-bound panels name the control/ entities; the recording carries the
    scenario's name."""
    plain, disturbed, cone = tmp_path / "p.rrd", tmp_path / "d.rrd", tmp_path / "c.rrd"
    simulate(load_scenario("satellite-pd", overrides=[f"duration={SHORT}"]), out=plain, progress=False)
    simulate(load_scenario("satellite-pd-disturbance", overrides=[f"duration={SHORT}", "disturbances=[{type='noise', sigma=[1.0, 1.0, 1.0], hold=0.01}]"]),
             out=disturbed, progress=False)
    simulate(load_scenario("hypersonic-ippdsc", overrides=[f"duration={SHORT}"]), out=cone, progress=False)
    refs = [p for paths in blueprint_refs(plain).values() for p in paths]
    assert not any("disturbance" in p for p in refs)
    assert any(p.startswith("/satellite/disturbance") for paths in blueprint_refs(disturbed).values() for p in paths)
    cone_refs = {p for paths in blueprint_refs(cone).values() for p in paths}
    assert {"/winged_cone/control/ppf_upper", "/winged_cone/control/ppf_lower",
            "/winged_cone/control/ndo_outer", "/winged_cone/control/ndo_inner"} <= cone_refs
    assert rr.chunk.RrdReader(str(plain)).recordings()[0].application_id == "satellite-pd"
