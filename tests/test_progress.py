"""Long commands say they are alive when stderr is not a terminal: a plain line every few seconds."""

import io
import os
import re
import subprocess
import time

from mjatt.progress import Heartbeat, status


class _Pipe(io.StringIO):
    def isatty(self):
        return False


class _Tty(io.StringIO):
    def isatty(self):
        return True


def test_heartbeat_writes_lines_with_the_status():
    out = _Pipe()
    with Heartbeat("compare demo", every=0.05, stream=out):
        status("run 1 of 2")
        time.sleep(0.3)
        status("run 2 of 2")
        time.sleep(0.3)
    lines = out.getvalue().splitlines()
    assert len(lines) >= 4, lines
    assert all(re.fullmatch(r"mjatt compare demo: \d+ s elapsed( — run [12] of 2)?", line) for line in lines), lines
    assert any(line.endswith("run 1 of 2") for line in lines) and lines[-1].endswith("run 2 of 2")
    n = len(lines)
    time.sleep(0.2)
    assert len(out.getvalue().splitlines()) == n  # nothing after the block ends


def test_heartbeat_is_quiet_on_a_terminal_unless_asked():
    tty = _Tty()
    with Heartbeat("sweep x", every=0.05, stream=tty):
        time.sleep(0.2)
    assert tty.getvalue() == ""
    with Heartbeat("crosscheck x", every=0.05, stream=tty, enabled=True):
        time.sleep(0.2)
    assert tty.getvalue().startswith("mjatt crosscheck x: ")


def test_sweep_reports_progress_on_a_pipe(mjatt_cmd, tmp_path):
    """The real command, stderr a pipe: heartbeat lines with the case count; stdout is the summary alone.
    (Cases one by one, engine = "single": a batch's cases finish together, so their count moves per batch.)"""
    spec = tmp_path / "hb.toml"
    spec.write_text('name = "hb"\nbase = "satellite-pd"\ncases = 4\nseed = 1\noverrides = ["duration=20"]\n'
                    'backend = "serial"\nengine = "single"\n[dispersions]\nattitude = { kind = "uniform" }\n')
    env = dict(os.environ, MJATT_PROGRESS_EVERY="0.2")
    p = subprocess.run(mjatt_cmd + ["sweep", str(spec), "--out", str(tmp_path / "out")], capture_output=True,
                       text=True, env=env, timeout=600)
    assert p.returncode == 0, p.stderr
    lines = p.stderr.splitlines()
    assert len(lines) >= 2, p.stderr
    assert all(re.fullmatch(r"mjatt sweep hb: \d+ s elapsed( — \d/4 cases)?", line) for line in lines), lines
    assert any(line.endswith("/4 cases") for line in lines)
    assert "mjatt sweep" not in p.stdout and p.stdout.startswith("sweep hb: 4 of 4 cases")


def _slow(seconds, result):
    def work(*args, **kwargs):
        status("working")
        time.sleep(seconds)
        return result
    return work


def test_crosscheck_and_compare_beat_on_a_pipe(monkeypatch, capsys, tmp_path):
    """The CLI wraps crosscheck and compare in a heartbeat (their work replaced here by a 0.6 s stand-in;
    the real commands take minutes)."""
    import importlib

    from mjatt import cli, vehicles
    from mjatt.studies import REGISTRY

    monkeypatch.setenv("MJATT_PROGRESS_EVERY", "0.1")
    sat = vehicles.get("satellite")
    for field, fake in (("crosscheck", _slow(0.6, {"passed": True})), ("crosscheck_format", lambda r: "table")):
        module, attr = getattr(sat, field).split(":")
        monkeypatch.setattr(importlib.import_module(module), attr, fake)
    assert cli.main(["crosscheck", "satellite"]) == 0
    out = capsys.readouterr()
    assert out.out == "table\n"
    beats = out.err.splitlines()
    assert len(beats) >= 3 and all(re.fullmatch(r"mjatt crosscheck satellite: \d+ s elapsed — working", b)
                                   for b in beats), beats

    study = REGISTRY["hinf"]
    monkeypatch.setattr(importlib.import_module(study.module), study.run_function, _slow(0.6, {}))
    monkeypatch.setattr(importlib.import_module(study.module), study.format_function, lambda r: "report")
    assert cli.main(["compare", "hinf", "--out", str(tmp_path / "c"), "--no-record"]) == 0
    err = capsys.readouterr().err.splitlines()
    beats = [line for line in err if line.startswith("mjatt compare hinf: ")]
    assert len(beats) >= 3 and all(b.endswith("s elapsed — working") for b in beats), err


def test_a_first_run_says_numba_is_compiling_and_a_warm_one_says_nothing(mjatt_cmd, tmp_path):
    """numba compiles a vehicle's kernels on their first use (an empty cache: NUMBA_CACHE_DIR); that pause
    is no longer silent.  The next run loads them from the cache and says nothing of it."""
    from mjatt.progress import COMPILING

    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "numba-cache"))
    said = []
    for i in range(2):
        p = subprocess.run([*mjatt_cmd, "run", "crazyflie-lqr-square", "--set", "duration=0.05",
                            "--out", str(tmp_path / f"run{i}.rrd")],
                           capture_output=True, text=True, env=env, timeout=600)
        assert p.returncode == 0, p.stderr[-2000:]
        said.append(p.stderr.count(COMPILING))
    assert said == [1, 0], said


def test_a_slow_start_is_named_once_and_a_quick_one_not_at_all(capsys, monkeypatch):
    import threading

    import numba  # noqa: F401  (the line names numba's compiling: it is said only with numba loaded)

    from mjatt import progress

    monkeypatch.setattr(progress, "_compiling_said", threading.Event())  # as in a fresh process
    with progress.slow_start(after=5.0):
        pass
    assert capsys.readouterr().err == ""
    with progress.slow_start(after=0.05):
        time.sleep(0.3)
    assert capsys.readouterr().err == progress.COMPILING + "\n"
    with progress.slow_start(after=0.05):
        time.sleep(0.3)
    assert capsys.readouterr().err == ""  # once per process
