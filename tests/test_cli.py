"""The mjatt command: runs, JSON, and one clear line with exit status 2 for every class of bad input."""

import json
import subprocess

import pytest


def run(cmd, *args, cwd=None):
    return subprocess.run(cmd + list(args), capture_output=True, text=True, cwd=cwd, timeout=300)


def test_run_prints_metrics_and_recording(mjatt_cmd, tmp_path):
    out = tmp_path / "r.rrd"
    p = run(mjatt_cmd, "run", "satellite-pd", "--set", "duration=20", "--out", str(out))
    assert p.returncode == 0, p.stderr
    assert "itae_omega" in p.stdout and str(out) in p.stdout and "rerun " in p.stdout
    assert out.stat().st_size > 0
    assert p.stderr == ""  # no progress bar when stderr is not a terminal


def test_run_json_and_inspect_agree(mjatt_cmd, tmp_path):
    """Round trip: metrics recomputed by inspect from the logged signals equal the run's own."""
    out = tmp_path / "r.rrd"
    p = run(mjatt_cmd, "run", "satellite-pd", "--set", "duration=30", "--out", str(out), "--json")
    assert p.returncode == 0, p.stderr
    ran = json.loads(p.stdout)
    q = run(mjatt_cmd, "inspect", str(out), "--json")
    assert q.returncode == 0, q.stderr
    got = json.loads(q.stdout)
    assert got["metrics_match"] is True
    assert got["metrics_recomputed"] == ran["metrics"]
    assert got["duration"] == 30.0 and got["scenario"]["name"] == "satellite-pd"
    assert "/satellite/rate/omega" in got["entities"] and "/world/satellite" in got["entities"]
    text = run(mjatt_cmd, "inspect", str(out))
    assert "equal to the run's stored metrics: yes" in text.stdout


def test_inspect_says_by_how_much_stored_metrics_differ_and_who_wrote_them():
    """A recording whose stored metrics differ from those recomputed (an older mjatt, which summed in
    another order) gets the size of the difference, and the note when its mjatt is not this one."""
    from types import SimpleNamespace

    from mjatt import provenance
    from mjatt.cli import _metrics_mismatch

    here = provenance.environment()
    track = SimpleNamespace(stored_metrics={"itae_q": 1.0, "peak_torque": 2.0})
    recomputed = {"itae_q": 1.0 + 2.0 ** -51, "peak_torque": 2.0}  # two ulps above 1
    text = _metrics_mismatch(track, recomputed, SimpleNamespace(environment=here))
    assert text.startswith("NO (1 differ, the largest by 4.44e-16 relative, in itae_q)") and "another mjatt" not in text
    older = dict(here, mjatt="0.0.1", commit="0" * 40)
    assert "written by another mjatt version" in _metrics_mismatch(track, recomputed, SimpleNamespace(environment=older))


def test_list(mjatt_cmd):
    p = run(mjatt_cmd, "list", "--json")
    data = json.loads(p.stdout)
    assert "satellite-pd" in data["scenarios"] and "pd" in data["controllers"] and "satellite" in data["models"]


BAD = [
    (["run", "no-such-scenario"], "unknown scenario"),
    (["run", "/nonexistent/x.toml"], "does not exist"),
    (["run", "satellite-pd", "--set", "durration=3"], "did you mean 'duration'"),
    (["run", "satellite-pd", "--set", "duration=abc"], "expected a number > 0"),
    (["run", "satellite-pd", "--set", "duration=-5"], "expected a number > 0"),
    (["run", "satellite-pd", "--set", "initial.omega=[1,2]"], "list of 3 numbers"),
    (["run", "satellite-pd", "--controller", "pdx"], "did you mean 'pd'"),
    (["run", "satellite-pd", "--set", "controller.kp=-1"], ">= 0"),
    (["run", "satellite-pd", "--set", "model=nomodel"], "unknown model"),
    (["run", "satellite-pd", "--set", "control_rate=333"], "whole number of model timesteps"),
    (["run", "satellite-pd", "--out", "x.txt"], "must end in .rrd"),
    (["run", "satellite-pd", "--set", "nokeyvalue"], "KEY=VALUE"),
    (["inspect", "/nonexistent.rrd"], "does not exist"),
    (["crosscheck", "rocket"], "allowed: crazyflie, satellite, winged_cone"),
    (["frobnicate"], "invalid choice"),
    (["tune", "satellite", "--method", "cost"], "needs --controller"),
    (["tune", "satellite", "--method", "cost", "--controller", "pdsmc"], "did you mean 'pd_smc'"),
    (["tune", "satellite", "--method", "guess"], "invalid choice"),
    (["tune", "rocket", "--method", "frequency"], "allowed: satellite"),
    (["compare", "rocket"], "allowed: satellite, dual-loop, hinf, crazyflie, hypersonic"),
    (["compare", "hinff"], "did you mean 'hinf'"),
    (["run", "satellite-pd", "--controller", "quad_pd"], "flies the crazyflie"),
    (["run"], "required"),
]


@pytest.mark.parametrize("args,needle", BAD, ids=[" ".join(a) for a, _ in BAD])
def test_bad_input_one_line_exit_2(mjatt_cmd, tmp_path, args, needle):
    p = run(mjatt_cmd, *args, cwd=tmp_path)
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("mjatt: error:"), p.stderr
    assert needle in lines[0]
    assert "Traceback" not in p.stderr and p.stdout == ""
    assert not list(tmp_path.rglob("*.rrd"))  # bad input never leaves a recording behind


def test_bad_files(mjatt_cmd, tmp_path):
    """Malformed TOML, an MJCF that does not compile, a file that is not a recording."""
    bad_toml = tmp_path / "bad.toml"
    bad_toml.write_text("duration = \n")
    bad_xml = tmp_path / "bad.xml"
    bad_xml.write_text("<mujoco><worldbody><body><geom type='box'/></body></worldbody></mujoco>")
    scen = tmp_path / "s.toml"
    scen.write_text(f'model = "{bad_xml}"\nduration = 1.0\n')
    junk = tmp_path / "junk.rrd"
    junk.write_bytes(b"not a recording")
    for args, needle in [(["run", str(bad_toml)], "not valid TOML"), (["run", str(scen)], "does not compile"),
                         (["inspect", str(junk)], "not a readable Rerun recording")]:
        p = run(mjatt_cmd, *args, cwd=tmp_path)
        assert p.returncode == 2 and needle in p.stderr and len(p.stderr.strip().splitlines()) == 1, p.stderr


def test_diverged_run_exits_1_and_keeps_recording(mjatt_cmd, tmp_path):
    out = tmp_path / "d.rrd"
    p = run(mjatt_cmd, "run", "satellite-pd", "--set", "controller.kd=[1e5,1e5,1e5]", "--out", str(out))
    assert p.returncode == 1
    assert "diverged at t = " in p.stderr and "Traceback" not in p.stderr
    q = run(mjatt_cmd, "inspect", str(out), "--json")
    assert q.returncode == 0 and json.loads(q.stdout)["run"]["status"] == "diverged"


def test_tune_frequency_json(mjatt_cmd):
    """`mjatt tune satellite --method frequency --json` reproduces the thesis K_P within 0.5 %."""
    p = run(mjatt_cmd, "tune", "satellite", "--method", "frequency", "--json")
    assert p.returncode == 0, p.stderr
    axes = json.loads(p.stdout)["axes"]
    for a in axes:
        assert abs(a["rel_diff"]["kp"]) < 0.005 and abs(a["beta_diff"]) < 0.002


@pytest.mark.parametrize("edit, scenario, needle", [
    (("<general name=\"disturbance_z\"", "<general name=\"disturbance_w\""), "satellite-pd",
     "satellite model: no actuator named 'disturbance_z'"),
    (None, "crazyflie-pd-hover", "crazyflie model: no actuator acts on body 'bus'"),
])
def test_model_errors_are_one_line_exit_2(mjatt_cmd, tmp_path, edit, scenario, needle):
    """A custom MJCF that lacks what its vehicle needs: one line naming the vehicle and the element, exit 2."""
    from mjatt.resources import model_path

    text = model_path("satellite").read_text()
    if edit is not None:
        assert edit[0] in text
        text = text.replace(*edit)
    (tmp_path / "my.xml").write_text(text)
    p = run(mjatt_cmd, "run", scenario, "--set", 'model="my.xml"', "--set", "duration=1", "--out",
            str(tmp_path / "x.rrd"), cwd=tmp_path)
    assert p.returncode == 2, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("mjatt: error:") and needle in lines[0], p.stderr
