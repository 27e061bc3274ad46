"""Multi-vehicle scenes: composition, independence of the vehicles, recording, bad input."""

import numpy as np
import pytest

from mjatt.runner import simulate
from mjatt.scenario import ScenarioError
from mjatt.scene import compose, load_scene, simulate_scene


def _write(tmp_path, text, name="scene.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_constellation_composes_eight_prefixed_satellites():
    """Eight satellites, each under its own prefix with a free joint on the attachment frame."""
    import mujoco

    m = compose(load_scene("constellation-8"))
    names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, b) for b in range(m.nbody)]
    for i in range(1, 9):
        assert f"sat{i}/bus" in names and f"sat{i}/wheel_z" in names
    assert sum(m.jnt_type == mujoco.mjtJoint.mjJNT_FREE) == 8
    assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4


def test_a_vehicle_in_a_scene_flies_exactly_as_alone(tmp_path):
    """Two satellites share one physics without coupling: each equals its own single run to 1e-12."""
    scene = load_scene(_write(tmp_path, '''
name = "two"
duration = 20.0
[[vehicles]]
name = "a"
scenario = "satellite-pd"
position = [0.0, 0.0, 0.0]
[[vehicles]]
name = "b"
scenario = "satellite-pd-smc-rl"
set = ["initial.quat=[0.8, 0.2, -0.4, 0.4]"]
position = [3.0, 0.0, 0.0]
'''))
    out = tmp_path / "two.rrd"
    result = simulate_scene(scene, out=out)
    assert result.status == "completed"
    for v in scene.vehicles:
        alone = simulate(v["scenario"])
        together = result.runs[v["name"]]
        assert np.abs(alone.signals["omega"] - together.signals["omega"]).max() < 1e-12
        assert alone.metrics.keys() == together.metrics.keys()
    # the recording holds both under /world/<name> and /<name>/...
    import rerun as rr

    ents = {str(c.entity_path) for c in rr.chunk.RrdReader(str(out)).stream().to_chunks()}
    for n in ("a", "b"):
        assert f"/world/{n}" in ents and f"/{n}/rate/omega" in ents and f"/world/{n}/bus/wheel_x" in ents


@pytest.mark.slow
def test_four_crazyflies_fly_their_offset_squares():
    """The shipped 4-Crazyflie scene: every vehicle tracks its own square to a few cm."""
    result = simulate_scene(load_scene("crazyflie-4-squares"))
    assert result.status == "completed" and len(result.runs) == 4
    for run in result.runs.values():
        assert run.metrics["rms_pos_error"] < 0.05
    origins = [run.signals["ref_pos"][0][:2] for run in result.runs.values()]
    assert len({tuple(o) for o in origins}) == 4


def _short_scene(tmp_path, name, duration):
    import re
    from mjatt.resources import scenes_dir

    text = (scenes_dir() / f"{name}.toml").read_text(encoding="utf-8")
    return load_scene(_write(tmp_path, re.sub(r"(?m)^duration\s*=.*$", f"duration = {duration!r}", text),
                             f"{name}.toml"))


def test_mixed_scene_each_vehicle_flies_as_alone(tmp_path):
    """Satellite (model without gravity), Crazyflie (9.81 m/s²) and winged cone (its own g(H) in its
    callback) in one world: the world has the Crazyflie's gravity, the other two are compensated body by
    body (gravcomp = 1), and every logged state signal equals the vehicle's own single run to 1e-12
    (relative to the signal's magnitude, at least 1)."""
    import mujoco

    scene = _short_scene(tmp_path, "mixed-fleet", 3.0)
    model = compose(scene)
    assert np.allclose(model.opt.gravity, [0.0, 0.0, -9.81])
    for b in range(1, model.nbody):
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, b)
        if model.body_mass[b] == 0.0:  # an attachment frame: gravity has nothing to act on
            continue
        if name.startswith(("satellite/", "winged_cone/")):
            assert model.body_gravcomp[b] == 1.0, name
        if name.startswith("crazyflie/"):
            assert model.body_gravcomp[b] == 0.0, name
    result = simulate_scene(scene)
    assert result.status == "completed"
    from mjatt import vehicles

    for v in scene.vehicles:
        alone = simulate(v["scenario"])
        together = result.runs[v["name"]]
        assert alone.status == together.status == "completed"
        for sig in vehicles.adapter(v["scenario"].vehicle).SIGNALS:
            a, b = alone.signals[sig], together.signals[sig]
            # the winged cone's aerodynamic outputs (forces ~5e5 N, moments ~2e6 N m, q̄) are not state:
            # polynomials of the state, they magnify its last-bit differences (measured 1.3e-12 relative)
            tol = 1e-11 if sig in ("aero_force", "aero_moment", "mach_qbar") else 1e-12
            assert np.abs(a - b).max() <= tol * max(1.0, np.abs(a).max()), (v["name"], sig)
        assert alone.metrics.keys() == together.metrics.keys()


def test_conflicting_gravity_is_refused(tmp_path):
    """Two vehicles whose models have different non-zero gravity cannot share MuJoCo's one vector."""
    from mjatt.resources import model_path

    moon = tmp_path / "crazyflie_moon.xml"
    moon.write_text(model_path("crazyflie").read_text().replace('gravity="0 0 -9.81"', 'gravity="0 0 -1.62"'))
    assert "-1.62" in moon.read_text()
    scene = load_scene(_write(tmp_path, f'''
[[vehicles]]
name = "earth"
scenario = "crazyflie-pd-hover"
[[vehicles]]
name = "moon"
scenario = "crazyflie-pd-hover"
set = ['model="{moon}"']
'''))
    with pytest.raises(ScenarioError, match="one gravity vector"):
        compose(scene)


@pytest.mark.parametrize("text,needle", [
    ("duration = 1.0\n", "needs [[vehicles]]"),
    ('[[vehicles]]\nscenario = "satellite-pd"\n', "needs 'name'"),
    ('[[vehicles]]\nname = "a"\nscenario = "satellite-pd"\n[[vehicles]]\nname = "a"\nscenario = "satellite-pd"\n',
     "unique name"),
    ('[[vehicles]]\nname = "a"\nscenario = "nosuch"\n', "unknown scenario"),
    ('[[vehicles]]\nname = "a"\nscenario = "satellite-pd"\nsett = []\n', "did you mean 'set'"),
    ('durration = 3\n[[vehicles]]\nname = "a"\nscenario = "satellite-pd"\n', "did you mean 'duration'"),
])
def test_bad_scene_files(tmp_path, text, needle):
    with pytest.raises(ScenarioError, match=needle.replace("[", r"\[")):
        load_scene(_write(tmp_path, text))
