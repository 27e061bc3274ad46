"""A run never reports success on a wrong result (issue 13): a command MuJoCo would drop, a law that returns
NaN, and a state MuJoCo resets or refuses all end the run as *diverged* (CLI exit 1, reason named, partial
recording readable); an internal error has its own exit status (3), never 1.

Each case here completed with status "completed" (exit 0) before the fix.
"""

import subprocess
import sys

import numpy as np

from mjatt.controllers.pd import QuaternionPD
from mjatt.inspect import read_recording
from mjatt.runner import simulate
from mjatt.scenario import load_scenario


def _cli(*args, cwd):
    return subprocess.run([sys.executable, "-m", "mjatt.cli", *args], capture_output=True, text=True, cwd=cwd,
                          timeout=300)


def test_command_mujoco_would_drop_is_a_divergence(tmp_path):
    """kp = 1e11: |T| ~ 1e11 > MuJoCo's 1e10 (it zeroed the ctrl and the run "completed" unactuated)."""
    out = tmp_path / "k.rrd"
    p = _cli("run", "satellite-pd", "--set", "duration=20", "--set", "controller.kp=1e11", "--out", str(out),
             cwd=tmp_path)
    assert p.returncode == 1, p.stderr
    assert "the law's command" in p.stderr and "MuJoCo would drop it" in p.stderr
    rec = read_recording(out)
    assert rec.run_info["status"] == "diverged" and "command" in rec.run_info["message"]


def test_nan_from_a_law_is_a_divergence():
    class Broken(QuaternionPD):
        def compute(self, t, state):
            u = super().compute(t, state)
            return u * np.nan if t >= 0.5 else u

    sc = load_scenario("satellite-pd", overrides=["duration=2"])
    r = simulate(sc, controller=Broken(reference=sc.make_reference()))
    assert r.status == "diverged" and "not finite" in r.message
    assert abs(r.times[-1] - 0.5) < 1e-12  # stopped at the sample that produced it, kept up to it


def test_mujoco_bad_state_warning_is_a_divergence(tmp_path):
    """A huge wheel momentum (1e14 N m s, within the input bounds): MuJoCo warns (BADQVEL) and resets the data inside the one step of the period,
    so the time check alone did not see it."""
    p = _cli("run", "satellite-pd", "--controller", "open_loop", "--set", "control_rate=1000", "--set", "duration=1",
             "--set", "initial.h_w=[1e14, 0, 0]", "--out", str(tmp_path / "w.rrd"), cwd=tmp_path)
    assert p.returncode == 1, p.stderr
    assert "MuJoCo warnings: BADQVEL" in p.stderr


def test_internal_error_has_its_own_exit_status(monkeypatch, capsys):
    from mjatt import cli

    def boom(args):
        raise RuntimeError("a bug")

    monkeypatch.setattr(cli, "_cmd_list", boom)
    monkeypatch.delenv("MJATT_DEBUG", raising=False)
    assert cli.main(["list"]) == 3
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("mjatt: internal error: RuntimeError: a bug")


def test_outputs_stay_where_the_user_asked(tmp_path):
    """``--out ''`` is refused (it used to write to the default path), and a scenario's name cannot steer
    the default recording outside mjatt-runs/ (``name = "../escaped"`` used to write there)."""
    p = _cli("run", "satellite-pd", "--set", "duration=1", "--out", "", cwd=tmp_path)
    assert p.returncode == 2 and "--out ''" in p.stderr and not (tmp_path / "mjatt-runs").exists()
    for name in ("../escaped", "/tmp/abs", "a/b", ".."):
        (tmp_path / "s.toml").write_text(f'extends = "satellite-pd"\nname = "{name}"\nduration = 1.0\n')
        p = _cli("run", "s.toml", cwd=tmp_path)
        assert p.returncode == 2 and "is not allowed: expected a plain name" in p.stderr, (name, p.stderr)
    assert not (tmp_path.parent / "escaped.rrd").exists()
