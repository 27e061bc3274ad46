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


def test_mixed_gravity_is_refused(tmp_path):
    """A satellite (0 g) and a Crazyflie (9.81 m/s²) cannot share MuJoCo's one gravity vector."""
    scene = load_scene(_write(tmp_path, '''
[[vehicles]]
name = "sat"
scenario = "satellite-pd"
[[vehicles]]
name = "cf"
scenario = "crazyflie-pd-hover"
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
