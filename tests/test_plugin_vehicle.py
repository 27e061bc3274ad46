"""A vehicle is one folder: the toy vehicle of ``tests/toy_vehicle/`` (a free disc with one flywheel motor,
its MJCF, adapter, law, reference, metrics, scenario and dm_env task, nothing outside that folder) gets
``list``, ``run``, ``inspect``, sweep criteria, scenes and a dm_env environment from the registry alone.

Everything runs in fresh interpreters with ``MJATT_VEHICLE_PATH`` pointing at the folder, so the toy never
joins the registry of the other tests.  Its physics is checked against a closed form: with the law
τ = −k_p ψ − k_d r on the yaw of a body whose flywheel has a spin inertia, the reaction torque turns the
body alone, so the recorded yaw must decay as the damped oscillator J_eff ψ̈ + k_d ψ̇ + k_p ψ = 0.
"""

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path


TOY = Path(__file__).resolve().parent / "toy_vehicle"


def _env():
    return dict(os.environ, MJATT_VEHICLE_PATH=str(TOY), MUJOCO_GL="disable")


def mjatt(*args, cwd):
    return subprocess.run([sys.executable, "-m", "mjatt.cli", *args], capture_output=True, text=True, cwd=cwd,
                          env=_env(), timeout=600)


def test_list_shows_the_toy(tmp_path):
    p = mjatt("list", "--json", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert "toy" in out["vehicles"] and "toy-hold" in out["scenarios"] and "toy" in out["models"]
    assert out["controllers"]["toy_pd"]["vehicle"] == "toy"


def test_run_inspect_and_its_physics(tmp_path):
    rrd = tmp_path / "toy.rrd"
    p = mjatt("run", "toy-hold", "--out", str(rrd), "--json", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    run = json.loads(p.stdout)
    assert run["status"] == "completed" and set(run["metrics"]) == {"final_yaw_error", "rms_yaw_error"}
    p = mjatt("inspect", str(rrd), "--json", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    rec = json.loads(p.stdout)
    assert rec["vehicle"] == "toy" and rec["metrics_match"] and rec["metrics_recomputed"] == run["metrics"]
    # closed form: ψ(t) of the sampled PD is close to the continuous damped oscillator
    code = textwrap.dedent(f"""
        import numpy as np, mujoco
        from mjatt.inspect import read_recording
        from mjatt import vehicles
        m = mujoco.MjModel.from_xml_path({str(TOY / 'toy.xml')!r})
        # the flywheel spins freely about z on its own hinge: the motor torque −τ on it reacts as +τ on
        # the disc alone, so J_eff is the disc's z inertia (the flywheel's spin inertia is not in it)
        J = m.body_inertia[1][2]
        kp, kd = 2.0, 4.0
        rec = read_recording({str(rrd)!r})
        t, yaw = rec.times, rec.signals["yaw"][:, 0]
        s = np.roots([J, kd, kp])
        # ψ(0) = 0.5, ψ'(0) = 0: ψ = a e^(s1 t) + b e^(s2 t)
        a, b = np.linalg.solve([[1, 1], s], [0.5, 0.0])
        ref = np.real(a * np.exp(s[0] * t) + b * np.exp(s[1] * t))
        print(float(np.max(np.abs(yaw - ref))))
    """)
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=_env(), timeout=300)
    assert p.returncode == 0, p.stderr
    # zero-order hold at 100 Hz against the continuous law: agreement to the hold's first-order error
    assert float(p.stdout) < 5e-3


def test_sweep_criterion_on_a_toy_metric(tmp_path):
    spec = tmp_path / "sweep.toml"
    spec.write_text('name = "toy-sweep"\nbase = "toy-hold"\ncases = 3\nbackend = "serial"\nresults = "csv"\n'
                    'overrides = ["duration=5"]\nsuccess = "final_yaw_error < 0.1"\n\n'
                    '[dispersions]\n"initial.yaw" = { low = -0.5, high = 0.5 }\n', encoding="utf-8")
    p = mjatt("sweep", str(spec), "--out", str(tmp_path / "out"), "--json", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    summary = json.loads(p.stdout)
    assert summary["cases"] == 3 and summary["success"]["count"] == 3
    bad = tmp_path / "bad.toml"
    bad.write_text(spec.read_text().replace("final_yaw_error", "final_yaw_eror"), encoding="utf-8")
    p = mjatt("sweep", str(bad), "--out", str(tmp_path / "out2"), cwd=tmp_path)
    assert p.returncode == 2 and "did you mean 'final_yaw_error'" in p.stderr


def test_scene_of_toys_and_inspect(tmp_path):
    scene = tmp_path / "toys.toml"
    scene.write_text('name = "toys"\nduration = 2.0\ncontrol_rate = 100.0\n\n'
                     '[[vehicles]]\nname = "t1"\nscenario = "toy-hold"\nposition = [0.0, 0.0, 0.0]\n\n'
                     '[[vehicles]]\nname = "t2"\nscenario = "toy-hold"\nset = ["initial.yaw=-0.3"]\n'
                     'position = [2.0, 0.0, 0.0]\n', encoding="utf-8")
    rrd = tmp_path / "toys.rrd"
    p = mjatt("scene", str(scene), "--out", str(rrd), "--json", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert set(json.loads(p.stdout)["vehicles"]) == {"t1", "t2"}
    p = mjatt("inspect", str(rrd), "--json", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert all(v["metrics_match"] and v["vehicle"] == "toy" for v in json.loads(p.stdout)["vehicles"].values())


def test_dm_env_and_law_protocol():
    code = textwrap.dedent("""
        import numpy as np
        from mjatt import envs, vehicles, controllers
        assert "toy" in envs.environments()
        env = envs.load("toy", seed=1, time_limit=0.5)
        spec = env.action_spec()
        ts = env.reset()
        n = 0
        while not ts.last():
            ts = env.step(np.clip(np.array([0.3]), spec.minimum, spec.maximum))
            n += 1
        assert n == 50 and 0.0 <= ts.reward <= 1.0
        law = controllers.make("toy_pd")
        u = law.compute(0.0, vehicles.get("toy").get("sample_state")())
        assert u.shape == (1,) and controllers.vehicle_of("toy_pd") == "toy"
        print("ok")
    """)
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=_env(), timeout=300)
    assert p.returncode == 0 and p.stdout.strip() == "ok", p.stderr
