"""Issue 13, the rest: bounds on input, deep `extends`, signals, one writer per file, outputs, full disks,
damaged and modified recordings, inspect on odd recordings.  Each test reproduced its defect on main
before the change (a traceback, exit -2 / -15, a corrupted or overwritten file, or "ok" on a modified
one)."""

import os
import re
import resource
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from mjatt.inspect import read_recording, whole_frames
from mjatt.runner import simulate
from mjatt.scenario import load_scenario

CLI = [sys.executable, "-m", "mjatt.cli"]


def _cli(*args, cwd, **kw):
    return subprocess.run([*CLI, *args], capture_output=True, text=True, cwd=cwd, timeout=300, **kw)


def _one_line(p, code):
    err = p.stderr.strip().splitlines()
    assert p.returncode == code, (p.returncode, p.stderr)
    assert len(err) == 1 and "Traceback" not in p.stderr, p.stderr
    return err[0]


# ------------------------------------------------------------------ 1. bounds
@pytest.mark.parametrize("override, needle", [
    ("duration=1e7", "would need about"),            # 1e9 samples: refused with the memory it needs
    ("duration=1e9", "<= 1e+08"),
    ("duration=1e300", "<= 1e+08"),
    ("control_rate=1e9", "<= 1e+06"),
    ("controller.kp=1e300", "of magnitude <= 1e+15"),
    ("controller.kd=[1,1,1e20]", "of magnitude <= 1e+15"),
    ("initial.omega=[1e300,0,0]", "of magnitude <= 1e+15"),
    ("initial.omega=[nan,0,0]", "initial.omega"),
    ("initial.quat=[inf,0,0,0]", "initial.quat"),
    ("reference.quat=[0,0,0,0]", "reference.quat"),
    ("seed=-1", "seed"),
    ("recording.chunk=0", "recording.chunk"),
])
def test_values_that_cannot_be_meant_are_exit_2(tmp_path, override, needle):
    p = _cli("run", "satellite-pd", "--set", override, "--out", str(tmp_path / "x.rrd"), cwd=tmp_path)
    assert needle in _one_line(p, 2)
    assert not (tmp_path / "x.rrd").exists()


def test_memory_refusal_names_what_the_run_needs(monkeypatch):
    import mjatt.runner as runner

    monkeypatch.setattr(runner, "memory_available", lambda: 50 * 2**20)  # 50 MiB free
    sc = load_scenario("satellite-pd", overrides=["control_rate=1000", "duration=1000"])  # 1e6 samples
    with pytest.raises(runner.ScenarioError, match=r"1,000,001 samples: the run would need about .* of memory"):
        simulate(sc)


def test_a_windowed_batch_case_is_refused_when_its_inputs_alone_do_not_fit(monkeypatch):
    """A sweep's batch holds a window of output rows per case, but each case's sample times, reference and
    disturbance for the whole run: a run whose inputs alone exceed the memory available is refused in one
    line, as a single run is, instead of failing to allocate; one that fits runs."""
    import mjatt.runner as runner
    from mjatt.batch import simulate_batch

    monkeypatch.setattr(runner, "memory_available", lambda: 50 * 2**20)  # 50 MiB free
    sc = load_scenario("satellite-pd", overrides=["control_rate=1000", "duration=1000"])  # 1e6 samples
    with pytest.raises(runner.ScenarioError, match=r"1,000,001 samples: the run would need about .* of memory"):
        simulate_batch([sc], progress=False, keep_signals=False)
    short = load_scenario("satellite-pd", overrides=["control_rate=1000", "duration=20"])  # 20 001: ~3 MiB of inputs
    assert simulate_batch([short], progress=False, keep_signals=False)[0].status == "completed"


def test_extends_chain_1500_deep_is_one_line(tmp_path):
    (tmp_path / "s0.toml").write_text('extends = "satellite-pd"\nduration = 1.0\n')
    for i in range(1, 1500):
        (tmp_path / f"s{i}.toml").write_text(f'extends = "s{i - 1}.toml"\n')
    p = _cli("run", "s1499.toml", cwd=tmp_path)
    assert "extends chain deeper than 64 files" in _one_line(p, 2)
    p = _cli("run", "s60.toml", "--out", "ok.rrd", cwd=tmp_path)  # 62 files: within the limit
    assert p.returncode == 0, p.stderr


# ------------------------------------------------------------------ 3. signals
def _start(tmp_path, out, *sets, **kw):
    args = [*CLI, "run", "satellite-pd", "--set", "control_rate=1000", *sum((["--set", s] for s in sets), []),
            "--out", str(out)]
    # a user's Ctrl-C reaches a foreground run; a shell that starts the test suite in the background
    # (`cmd &`) has its children ignore SIGINT, which Python then keeps: give the run SIGINT's default back
    return subprocess.Popen(args, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=_sigint_default, **kw)


def _sigint_default() -> None:
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _wait_for_samples(out, timeout=60.0):
    """Until the run has written its first chunks (the file grows past its header).  Before the run
    starts, the CLI creates the path to prove it writable and removes it again, so the file may vanish
    between two looks: one stat, and a missing file is "not yet"."""
    t0 = time.time()
    while time.time() - t0 < timeout:
        try:
            if out.stat().st_size > 200_000:
                return
        except FileNotFoundError:
            pass
        time.sleep(0.05)
    raise AssertionError("the run wrote nothing")


def _rows_per_entity(path):
    """Raw rows and duplicated time stamps per scalar entity, as the file holds them (inspect would hide
    a chunk cut in two: it reads every entity up to the shortest one)."""
    import warnings

    import rerun as rr

    stamps: dict[str, list] = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for ch in rr.chunk.RrdReader(str(path)).stream().to_chunks():
            b = ch.to_record_batch()
            if "Scalars:scalars" in b.schema.names and "sim_time" in b.schema.names:
                ns = b.column(b.schema.names.index("sim_time")).cast("int64").to_numpy()
                stamps.setdefault(str(ch.entity_path), []).append(ns)
    rows = {e: sum(map(len, v)) for e, v in stamps.items()}
    dups = {e: len(np.concatenate(v)) - len(np.unique(np.concatenate(v))) for e, v in stamps.items()}
    return rows, dups


def _assert_prefix_of_a_clean_run(rec, **overrides):
    """Every row of the recording is the uninterrupted run's row at the same time stamp: no row twice,
    none off its time stamp, every entity the same length."""
    rows, dups = _rows_per_entity(rec.path)
    assert len(set(rows.values())) == 1 and not any(dups.values()), (rows, dups)
    n = len(rec.times)
    assert n >= 2
    assert np.array_equal(rec.times, np.arange(n) / 1000.0)
    sc = load_scenario("satellite-pd", overrides=["control_rate=1000", f"duration={(n - 1) / 1000.0!r}"]
                       + [f"{k}={v}" for k, v in overrides.items()])
    clean = simulate(sc)
    for name, arr in rec.signals.items():
        assert arr.shape[0] == n, name
        assert np.array_equal(arr, clean.signals[name][:n]), name


@pytest.mark.parametrize("delay", [0.0, 0.1, 0.25, 0.4, 0.7])
def test_sigint_during_chunk_writes_keeps_the_recording_exact(tmp_path, delay):
    """recording.chunk = 1: most of the time goes to chunk writes and flushes, so the signal lands in
    one; before the fix 2 of 6 such runs left a chunk cut in two (one entity a row ahead of the others),
    and with larger chunks rows were written twice (the issue's 999 rows)."""
    out = tmp_path / "i.rrd"
    proc = _start(tmp_path, out, "duration=200", "recording.chunk=1")
    _wait_for_samples(out)
    time.sleep(delay)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    rec = read_recording(out)
    assert rec.run_info["status"] == "interrupted" and rec.integrity == "intact"
    _assert_prefix_of_a_clean_run(rec)


def test_second_ctrl_c_still_closes_the_file_and_exits_130(tmp_path):
    out = tmp_path / "ii.rrd"
    proc = _start(tmp_path, out, "duration=200", "recording.chunk=1")
    _wait_for_samples(out)
    for _ in range(5):  # a burst: the later ones arrive while the run closes the file
        proc.send_signal(signal.SIGINT)
        time.sleep(0.002)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "Traceback" not in err
    rec = read_recording(out)
    assert rec.run_info["status"] == "interrupted" and rec.integrity == "intact"


def test_sigterm_closes_the_file_and_exits_143(tmp_path):
    out = tmp_path / "t.rrd"
    proc = _start(tmp_path, out, "duration=200")
    _wait_for_samples(out)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 143, err
    assert "interrupted by SIGTERM" in err
    rec = read_recording(out)
    assert rec.run_info["status"] == "interrupted" and "SIGTERM" in rec.run_info["message"]
    assert rec.integrity == "intact"
    _assert_prefix_of_a_clean_run(rec)


# ------------------------------------------------------------------ 4. one writer per recording
def test_a_second_run_on_the_same_out_is_refused(tmp_path):
    out = tmp_path / "same.rrd"
    first = _start(tmp_path, out, "duration=100")
    _wait_for_samples(out)
    p = _cli("run", "satellite-pd", "--set", "duration=1", "--out", str(out), "--force", cwd=tmp_path)
    assert first.poll() is None, "the first run ended before the second tried"
    assert "another run is writing this recording" in _one_line(p, 2)
    _, err = first.communicate(timeout=300)
    assert first.returncode == 0, err
    rec = read_recording(out)
    assert rec.run_info["status"] == "completed" and rec.integrity == "intact" and rec.times[-1] == 100.0


# ------------------------------------------------------------------ 5. outputs
def test_out_symlink_existing_file_and_uncreatable_path(tmp_path):
    victim = tmp_path / "victim.txt"
    victim.write_text("precious")
    (tmp_path / "link.rrd").symlink_to(victim)
    for extra in ((), ("--force",)):
        p = _cli("run", "satellite-pd", "--set", "duration=1", "--out", "link.rrd", *extra, cwd=tmp_path)
        assert "is a symlink" in _one_line(p, 2)
    assert victim.read_text() == "precious"

    assert _cli("run", "satellite-pd", "--set", "duration=1", "--out", "a.rrd", cwd=tmp_path).returncode == 0
    before = (tmp_path / "a.rrd").read_bytes()
    p = _cli("run", "satellite-pd", "--set", "duration=2", "--out", "a.rrd", cwd=tmp_path)
    assert "the file exists; add --force" in _one_line(p, 2)
    assert (tmp_path / "a.rrd").read_bytes() == before
    p = _cli("run", "satellite-pd", "--set", "duration=2", "--out", "a.rrd", "--force", cwd=tmp_path)
    assert p.returncode == 0 and "replaced the earlier file" in p.stdout
    assert read_recording(tmp_path / "a.rrd").times[-1] == 2.0

    p = _cli("run", "satellite-pd", "--set", "duration=1", "--out", "/proc/x.rrd", cwd=tmp_path)
    assert "/proc/x.rrd" in _one_line(p, 2)


def test_the_default_recording_is_replaced_and_said(tmp_path):
    for _ in range(2):
        p = _cli("run", "satellite-pd", "--set", "duration=1", cwd=tmp_path)
        assert p.returncode == 0, p.stderr
    assert "recording: mjatt-runs/satellite-pd.rrd (replaced the earlier file)" in p.stdout


# ------------------------------------------------------------------ 6. disk full, damaged files
def _file_size_limit(limit):
    def set_limit():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # then a write past the limit fails with EFBIG
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
    return set_limit


@pytest.mark.parametrize("trial", range(3))
def test_disk_full_is_one_line_exit_4_and_leaves_the_intact_prefix(tmp_path, trial):
    """Before: a traceback, and the file unreadable as a whole.  Three trials: rerun's writer, once dead,
    left a blocking flush (or the disconnect) waiting for good in 4 of 6 runs of the first fix."""
    out = tmp_path / "full.rrd"
    p = _cli("run", "satellite-pd", "--set", "control_rate=1000", "--set", "duration=60", "--set",
             "recording.chunk=500", "--out", str(out), cwd=tmp_path, preexec_fn=_file_size_limit(1_500_000))
    line = _one_line(p, 4)
    assert "cannot write the recording: the file size limit" in line and "are kept" in line
    length, _, size, _ = whole_frames(out)
    assert size <= 1_500_000 and length == size  # cut back to whole frames
    rec = read_recording(out)
    assert rec.damage is None and rec.integrity == "not closed"
    _assert_prefix_of_a_clean_run(rec)


def test_a_recording_cut_anywhere_reads_up_to_the_cut(tmp_path):
    full = tmp_path / "full.rrd"
    r = simulate(load_scenario("satellite-pd", overrides=["duration=100", "recording.chunk=500"]), out=full)
    data = full.read_bytes()
    rng = np.random.default_rng(13)
    for cut in sorted(rng.integers(200_000, len(data) - 1, 6)):
        part = tmp_path / f"cut{cut}.rrd"
        part.write_bytes(data[:cut])
        rec = read_recording(part)
        assert rec.integrity in ("damaged", "not closed")
        n = len(rec.times)
        assert n > 0 and np.array_equal(rec.times, r.times[:n])
        for name, arr in rec.signals.items():
            assert np.array_equal(arr, r.signals[name][:n]), (cut, name)
        if rec.damage is not None:
            assert f"of {cut}" in rec.damage
    p = _cli("inspect", str(part), cwd=tmp_path)
    assert p.returncode == 0 and ("damaged: the readable part stops at byte" in p.stdout or "not closed" in p.stdout)


# ------------------------------------------------------------------ 7. integrity
def _flip(path, value_bytes, tmp, name):
    data = bytearray(path.read_bytes())
    at = data.find(value_bytes)
    assert at > 0 and data.count(value_bytes) == 1
    data[at + 3] ^= 0x01
    flipped = tmp / name
    flipped.write_bytes(bytes(data))
    return flipped


def test_a_flipped_byte_in_the_samples_or_poses_is_reported(tmp_path):
    out = tmp_path / "ok.rrd"
    r = simulate(load_scenario("satellite-pd", overrides=["duration=20"]), out=out)
    assert read_recording(out).integrity == "intact"
    omega = _flip(out, np.asarray(r.signals["omega"][700:703]).tobytes(), tmp_path, "omega.rrd")
    rec = read_recording(omega)
    assert rec.integrity in ("modified", "damaged")
    p = _cli("inspect", str(omega), cwd=tmp_path)
    assert p.returncode == 0 and "integrity: MODIFIED" in p.stdout
    # a body pose (float32 xyzw of the bus, as the recorder sends it)
    q = r.signals["quat"][1234]
    pose = _flip(out, np.array([q[1], q[2], q[3], q[0]], dtype=np.float32).tobytes(), tmp_path, "pose.rrd")
    assert read_recording(pose).integrity in ("modified", "damaged")


# ------------------------------------------------------------------ 8. sweeps
def test_sweep_resume_refuses_a_changed_model_or_base_file(tmp_path):
    from mjatt.resources import model_path

    (tmp_path / "sat.xml").write_text(model_path("satellite").read_text())
    (tmp_path / "base.toml").write_text('extends = "satellite-pd"\nmodel = "sat.xml"\nduration = 1.0\n')
    (tmp_path / "b2.toml").write_text('extends = "base.toml"\n')
    (tmp_path / "sw.toml").write_text('base = "b2.toml"\ncases = 3\nbackend = "serial"\n'
                                      '[dispersions]\ninertia_scale = {low = [0.9, 0.9, 0.9], high = [1.1, 1.1, 1.1]}\n')
    p = _cli("sweep", "sw.toml", "--out", "o", "--limit", "1", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    xml = (tmp_path / "sat.xml").read_text()
    (tmp_path / "sat.xml").write_text(xml.replace("<mujoco", "<!-- edited -->\n<mujoco", 1))
    p = _cli("sweep", "sw.toml", "--out", "o", cwd=tmp_path)
    assert f"file {tmp_path / 'sat.xml'} (content changed)" in _one_line(p, 2)
    (tmp_path / "sat.xml").write_text(xml)
    (tmp_path / "base.toml").write_text('extends = "satellite-pd"\nmodel = "sat.xml"\nduration = 1.0 # same\n')
    p = _cli("sweep", "sw.toml", "--out", "o", cwd=tmp_path)
    assert f"file {tmp_path / 'base.toml'} (content changed)" in _one_line(p, 2)


def test_sweep_with_absurd_case_count_is_refused_up_front(tmp_path):
    (tmp_path / "sw.toml").write_text('base = "satellite-pd"\ncases = 1000000000000000\n')
    t0 = time.time()
    p = _cli("sweep", "sw.toml", "--out", "o", "--limit", "1", cwd=tmp_path)
    assert "cases = 1000000000000000 is not allowed" in _one_line(p, 2)
    assert time.time() - t0 < 60


# ------------------------------------------------------------------ 9. inspect on odd recordings
def _recording_with(tmp_path, name, scenario_toml, drop=()):
    """A recording of a short satellite run whose stored scenario is ``scenario_toml`` and whose signals
    lack ``drop``."""
    import mujoco

    from mjatt.recording import Recorder
    from mjatt.runner import VehicleRun, prepare_plant

    sc = load_scenario("satellite-pd", overrides=["duration=2"])
    r = simulate(sc)
    m, adapter = prepare_plant(sc)
    v = VehicleRun(sc, adapter, sc.make_controller(), mujoco.MjData(m))
    spec = v.recording_spec()
    path = tmp_path / name
    rec = Recorder(path, [(spec[0], {k: w for k, w in spec[1].items() if k not in drop}, None)], scenario_toml, m)
    ns = np.round(r.times * 1e9).astype(np.int64)
    rec.write(ns, {k: a for k, a in v.recorded(r.signals).items() if k not in drop}, np.zeros((len(ns), m.nq)))
    rec.close(r.metrics, {"status": "completed", "message": "", "end_time": float(r.times[-1])})
    return path, sc


def test_inspect_on_malformed_documents_and_missing_signals_is_one_line(tmp_path):
    sc = load_scenario("satellite-pd", overrides=["duration=2"])
    cases = {
        "bad.rrd": ("this is [not toml", (), "is not valid TOML"),
        "novehicle.rrd": ('name = "x"\nduration = 2.0\n', (), "names no vehicle"),
        "unknown.rrd": ('vehicle = "zeppelin"\n', (), "zeppelin"),
        "nosignal.rrd": (sc.to_toml(), ("omega_error",), "has no signal 'omega_error'"),
        "badtable.rrd": (re.sub(r"(?m)^settling_band = .*$", 'settling_band = "wide"', sc.to_toml()), (),
                         "cannot recompute the metrics"),
    }
    for name, (doc, drop, needle) in cases.items():
        path, _ = _recording_with(tmp_path, name, doc, drop)
        p = _cli("inspect", str(path), cwd=tmp_path)
        assert needle in _one_line(p, 2), name


def test_inspect_reads_scene_and_hypersonic_recordings(tmp_path):
    p = _cli("run", "hypersonic-ippdsc-small-platform", "--set", "duration=0.5", "--out", "h.rrd", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    p = _cli("inspect", "h.rrd", cwd=tmp_path)
    assert p.returncode == 0 and "integrity: intact" in p.stdout and "equal to the run's stored metrics: yes" in p.stdout
    from mjatt.resources import scenes_dir

    text = (scenes_dir() / "mixed-fleet.toml").read_text()
    (tmp_path / "fleet.toml").write_text(re.sub(r"(?m)^duration\s*=.*$", "duration = 0.5", text))
    assert _cli("scene", "fleet.toml", "--out", "s.rrd", cwd=tmp_path).returncode == 0
    p = _cli("inspect", "s.rrd", cwd=tmp_path)
    assert p.returncode == 0 and "integrity: intact" in p.stdout, p.stderr
    assert os.path.getsize(tmp_path / "s.rrd") > 0


def test_inspect_survives_bytes_flipped_anywhere_in_the_data(tmp_path):
    """Flips spread over the data frames: inspect says modified / damaged / what it cannot recompute, in
    one line at worst — never a crash.  (Some flips make rerun's decoder panic, which aborts the process
    that decodes: found by such a scan, exit 134 with a Rust backtrace; the CLI now decodes in a child
    process first.)"""
    out = tmp_path / "two.rrd"
    simulate(load_scenario("satellite-pd", overrides=["duration=2"]), out=out)
    data = out.read_bytes()
    _, ends, _, _ = whole_frames(out)
    for i in range(8):
        pos = int(12 + (ends[-2] - 12) * (i + 0.5) / 8)
        flipped = bytearray(data)
        flipped[pos] ^= 0x10
        (tmp_path / "f.rrd").write_bytes(bytes(flipped))
        p = _cli("inspect", "f.rrd", cwd=tmp_path)
        assert p.returncode in (0, 2) and "panicked" not in p.stderr and "Traceback" not in p.stderr, (pos, p.stderr)
        if p.returncode == 2:
            _one_line(p, 2)
