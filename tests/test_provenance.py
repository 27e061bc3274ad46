"""What a run ran on (mjatt.provenance): the environment dict, numpy's SIMD level under
NPY_DISABLE_CPU_FEATURES, the recording's ``environment`` property (covered by the digest, absent from
older files; that a run cut short has it is checked by test_recording's crash test), ``mjatt inspect``
and ``mjatt run --from`` on it."""

import json
import math
import shutil
import subprocess
import sys
from importlib import metadata
from pathlib import Path

import pytest

from mjatt import provenance
from mjatt.cli import main
from mjatt.inspect import read_recording
from mjatt.runner import simulate
from mjatt.scenario import load_scenario

ROOT = Path(__file__).resolve().parent.parent


def _short_run(out: Path, duration: float = 1.0):
    return simulate(load_scenario("satellite-pd", overrides=[f"duration={duration}"]), out=out)


# ------------------------------------------------------------------ the environment
def test_environment_names_the_versions_and_the_cpu():
    env = provenance.environment()
    assert all(isinstance(v, str) and v for v in env.values())
    for key, dist in {"mjatt": "mjatt", "mujoco": "mujoco", "numpy": "numpy", "scipy": "scipy",
                      "rerun_sdk": "rerun-sdk", "numba": "numba", "dm_control": "dm-control"}.items():
        assert env[key] == metadata.version(dist), key
    assert env["python"] == ".".join(map(str, sys.version_info[:3]))
    assert {"platform", "numpy_simd", "numpy_disabled", "numba_cpu"} <= set(env)
    env["numpy"] = "changed"
    assert provenance.environment()["numpy"] != "changed"  # a copy: the cached value stays


def test_commit_is_the_checkouts_and_omitted_without_git(monkeypatch):
    git = shutil.which("git")
    head = git and subprocess.run([git, "-C", str(ROOT), "rev-parse", "--short", "HEAD"], capture_output=True,
                                  text=True).stdout.strip()
    if not head:
        pytest.skip("no git, or this copy of mjatt is not a git checkout")
    dirty = subprocess.run([git, "-C", str(ROOT), "status", "--porcelain"], capture_output=True, text=True).stdout
    assert provenance._commit() == head + ("-dirty" if dirty.strip() else "")

    def no_git(*a, **k):
        raise FileNotFoundError("git")

    monkeypatch.setattr(provenance.subprocess, "run", no_git)
    assert provenance._commit() is None


def _cpu_flags() -> set[str]:
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return set()
    line = next((ln for ln in text.splitlines() if ln.startswith("flags")), "")
    return set(line.split(":", 1)[-1].split())


_PRINT_ENV = "import json; from mjatt.provenance import environment; print(json.dumps(environment()))"


def _env_in_child(**variables) -> dict:
    import os

    env = {k: v for k, v in os.environ.items() if not k.startswith(("NPY_", "NUMBA_", "GLIBC_TUNABLES", "OPENBLAS_CORETYPE"))}
    p = subprocess.run([sys.executable, "-c", _PRINT_ENV], capture_output=True, text=True, timeout=120,
                       env={**env, **variables})
    assert p.returncode == 0, p.stderr
    return json.loads(p.stdout)


def test_simd_level_follows_npy_disable_cpu_features():
    """On a CPU with AVX2 and no AVX-512 (this project's machines): X86_V3, and X86_V2 once X86_V3 is off."""
    flags = _cpu_flags()
    if "avx2" not in flags or "avx512f" in flags:
        pytest.skip("needs an x86-64 CPU with AVX2 and without AVX-512")
    default = _env_in_child()
    assert (default["numpy_simd"], default["numpy_disabled"]) == ("X86_V3", "none")
    off = _env_in_child(NPY_DISABLE_CPU_FEATURES="X86_V3", NUMBA_CPU_NAME="generic")
    assert (off["numpy_simd"], off["numpy_disabled"], off["numba_cpu"]) == ("X86_V2", "X86_V3", "generic")
    assert provenance.differences(default, off).keys() == {"numpy_simd", "numpy_disabled", "numba_cpu", "cpu_overrides"}
    assert off["cpu_overrides"] == "NPY_DISABLE_CPU_FEATURES=X86_V3 NUMBA_CPU_NAME=generic"


def test_simd_level_of_other_numpys_and_cpus():
    old_numpy = {"SSSE3": True, "SSE41": True, "SSE42": True, "POPCNT": True, "AVX": True, "AVX2": True,
                 "FMA3": True, "F16C": True, "AVX512F": False}  # numpy < 2.4: features, no X86_Vn groups
    assert provenance.simd_level(old_numpy, ["SSE", "SSE2", "SSE3"], ["SSE41", "AVX2", "AVX512F"]) == "X86_V3"
    icelake = {"X86_V2": True, "X86_V3": True, "X86_V4": True, "AVX512_ICL": True, "AVX512_SPR": False}
    assert provenance.simd_level(icelake, ["X86_V2"], ["X86_V3", "X86_V4", "AVX512_ICL", "AVX512_SPR"]) == \
        "X86_V4 (+AVX512_ICL)"
    arm = {"NEON": True, "ASIMD": True, "ASIMDHP": True, "ASIMDDP": True, "SVE": False}
    assert provenance.simd_level(arm, ["NEON", "ASIMD"], ["ASIMDHP", "ASIMDDP", "SVE"]) == "ASIMDDP"
    assert provenance.simd_level({"ASIMDHP": False}, ["NEON", "ASIMD"], ["ASIMDHP"]) == "ASIMD"
    assert provenance.simd_level({}, [], []) == "baseline"


def test_differences_summary_and_metric_comparison():
    old = {"numpy": "2.3.0", "numpy_simd": "X86_V3", "mjatt": "0.1.0", "gone": "x"}
    new = {"numpy": "2.4.6", "numpy_simd": "X86_V3", "mjatt": "0.1.0", "numpy_disabled": "X86_V4"}
    d = provenance.differences(old, new)
    assert d == {"gone": ("x", None), "numpy": ("2.3.0", "2.4.6"), "numpy_disabled": (None, "X86_V4")}
    assert provenance.format_differences(d) == "gone x → —; numpy 2.3.0 → 2.4.6; numpy_disabled — → X86_V4"
    assert provenance.differences(old, dict(old)) == {}
    line = provenance.summary(new)
    assert line.startswith("mjatt 0.1.0, numpy 2.4.6 (SIMD X86_V3, disabled X86_V4)") and "\n" not in line
    nan = math.nan
    assert provenance.compare_metrics({"a": 1.0, "s": nan}, {"a": 1.0, "s": nan}) == (0.0, None, 0)
    worst, name, n = provenance.compare_metrics({"a": 1.0, "b": 4.0}, {"a": 1.0 + 1e-15, "b": 5.0})
    assert (name, n) == ("b", 2) and worst == pytest.approx(0.2)
    assert provenance.compare_metrics({"s": 3.0}, {"s": nan})[0] == math.inf  # settled → not reached


# ------------------------------------------------------------------ recordings
def test_recording_stores_it_and_the_digest_covers_it(tmp_path):
    out = tmp_path / "a.rrd"
    _short_run(out)
    rec = read_recording(out)
    assert rec.environment == provenance.environment() and rec.integrity == "intact"
    data = bytearray(out.read_bytes())
    value = next(v for v in rec.environment.values() if len(v) >= 4 and data.count(v.encode()) == 1)
    at = data.find(value.encode())
    data[at + len(value) - 1] ^= 0x01  # its last letter: another valid value, e.g. znver3 → znver2
    edited = tmp_path / "edited.rrd"
    edited.write_bytes(bytes(data))
    changed = read_recording(edited)
    assert changed.environment != rec.environment and changed.integrity == "modified"


def test_a_recording_without_it_reads_as_before(tmp_path, monkeypatch, capsys):
    """What an older mjatt wrote (no environment property, nothing about it in the digest) is intact, has
    no environment, and inspect and run --from say so in one line."""
    with monkeypatch.context() as m:
        m.setattr(provenance, "environment", lambda: {})
        _short_run(tmp_path / "old.rrd")
    rec = read_recording(tmp_path / "old.rrd")
    assert rec.environment == {} and rec.integrity == "intact"
    assert main(["inspect", str(tmp_path / "old.rrd")]) == 0
    assert "environment: not recorded (written by an older mjatt)" in capsys.readouterr().out
    assert main(["run", "--from", str(tmp_path / "old.rrd"), "--out", str(tmp_path / "again.rrd")]) == 0
    out = capsys.readouterr().out
    assert "the recording does not say what it ran on" in out and "metrics against the recording's: identical" in out


def test_inspect_prints_the_versions_and_the_simd_level(tmp_path, capsys):
    _short_run(tmp_path / "a.rrd")
    env = provenance.environment()
    assert main(["inspect", str(tmp_path / "a.rrd")]) == 0
    text = capsys.readouterr().out
    block = text.split("environment (what the run ran on):\n", 1)[1].split("\n\n", 1)[0].splitlines()
    shown = {ln[:19].strip(): ln[19:].strip() for ln in block[:-1]}
    assert shown["numpy SIMD"] == env["numpy_simd"] and shown["MuJoCo"] == env["mujoco"]
    assert shown["numpy"] == env["numpy"] and shown["mjatt"] == env["mjatt"]
    assert block[-1] == "  this process runs on the same"
    assert main(["inspect", str(tmp_path / "a.rrd"), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["environment"] == env


# ------------------------------------------------------------------ mjatt run --from
def _recorded_elsewhere(tmp_path, monkeypatch, nudge: float = 0.0) -> tuple[Path, dict]:
    """A recording that says it ran on numpy 1.26.4 at X86_V4; ``nudge``: its stored itae_q off by that
    relative amount (as if that machine's last digits differed)."""
    from mjatt.recording import Recorder

    real = provenance.environment()
    fake = {**real, "numpy": "1.26.4", "numpy_simd": "X86_V4"}
    close = Recorder.close

    def nudged_close(self, metrics, run_info):
        return close(self, {**metrics, "itae_q": metrics["itae_q"] * (1 + nudge)}, run_info)

    with monkeypatch.context() as m:
        m.setattr(provenance, "environment", lambda: dict(fake))
        m.setattr(Recorder, "close", nudged_close)
        _short_run(tmp_path / "there.rrd", duration=2.0)
    assert read_recording(tmp_path / "there.rrd").environment == fake
    return tmp_path / "there.rrd", real


def test_run_from_names_what_differs_and_compares_the_metrics(tmp_path, monkeypatch, capsys):
    src, real = _recorded_elsewhere(tmp_path, monkeypatch)
    assert main(["run", "--from", str(src), "--out", str(tmp_path / "here.rrd")]) == 0
    out = capsys.readouterr().out
    assert (f"  environment differs from the recording's: numpy 1.26.4 → {real['numpy']}; "
            f"numpy_simd X86_V4 → {real['numpy_simd']}\n") in out
    assert "\nmetrics against the recording's: identical (all 7)\n" in out
    assert main(["run", "--from", str(src), "--out", str(tmp_path / "j.rrd"), "--json"]) == 0
    j = json.loads(capsys.readouterr().out)
    assert j["environment_changes"] == {"numpy": ["1.26.4", real["numpy"]],
                                        "numpy_simd": ["X86_V4", real["numpy_simd"]]}
    assert j["metrics_vs_recording"] == {"identical": True, "differing": 0, "largest_relative_difference": 0.0,
                                         "metric": None}
    # the reproduction ran here: run --from on it says nothing about the environment or the metrics
    assert main(["run", "--from", str(tmp_path / "here.rrd"), "--out", str(tmp_path / "again.rrd")]) == 0
    out = capsys.readouterr().out
    assert "environment" not in out and "against the recording" not in out


def test_run_from_gives_the_largest_metric_difference(tmp_path, monkeypatch, capsys):
    src, _ = _recorded_elsewhere(tmp_path, monkeypatch, nudge=1e-12)
    assert main(["run", "--from", str(src), "--out", str(tmp_path / "here.rrd")]) == 0
    line = next(ln for ln in capsys.readouterr().out.splitlines() if ln.startswith("metrics against"))
    assert line.startswith("metrics against the recording's: 1 of 7 differ; the largest relative difference is 1e-12, "
                           "in itae_q ("), line
    assert main(["run", "--from", str(src), "--set", "duration=1", "--out", str(tmp_path / "short.rrd")]) == 0
    assert "metrics not compared with the recording's: --set/--controller changed the scenario" in capsys.readouterr().out
