"""The batched engine (mjatt.batch) against single runs: the same cases batched and one by one give the
same status, message, metrics and signals, bit for bit (MuJoCo's batch is bit-identical to one MjData per
simulation, and every case's Python is the same code), for every vehicle of the registry, including a
case that diverges mid-batch while the others go on."""

from __future__ import annotations

import numpy as np
import pytest

import golden_pins as gp
from mjatt import vehicles
from mjatt import batch as batch_mod
from mjatt.batch import BatchError, batch_blocker, simulate_batch
from mjatt.runner import prepare_plant, simulate
from mjatt.scenario import load_scenario

#: seconds of each case: long enough for the laws' memories and the noise to act
DURATION = {"satellite": 3.0, "crazyflie": 2.0, "winged_cone": 1.0}
#: overrides that bring a vehicle's events inside those seconds: the winged cone's uncertainty window
INSIDE = {"winged_cone": ["plant.uncertainty_start=0.3", "plant.uncertainty_stop=0.8"]}


def _scenario_of(vehicle: str) -> str:
    """The vehicle's noisiest shipped scenario (else its first)."""
    names = [n for n in gp.scenario_names() if gp.vehicle_of_scenario(n) == vehicle]
    return next((n for n in names if "noise" in n or "disturbance" in n), names[0])


def _case_axis_law(name: str) -> bool:
    from mjatt import controllers

    return getattr(controllers.REGISTRY[load_scenario(name).controller["name"]][0], "CASE_AXIS", False)


def _scenarios() -> list[tuple[str, str]]:
    """(vehicle, scenario): each vehicle's noisiest scenario, and a noisy one of each law written over a
    case axis (the batch evaluates it once per period for all cases) where that is another scenario."""
    out = []
    for vehicle in vehicles.names():
        out.append((vehicle, _scenario_of(vehicle)))
        names = [n for n in gp.scenario_names() if gp.vehicle_of_scenario(n) == vehicle]
        laws = {}
        for n in sorted(names, key=lambda n: ("noise" not in n and "disturbance" not in n, n)):
            law = load_scenario(n).controller["name"]
            if law not in laws and _case_axis_law(n):
                laws[law] = n
        out += [(vehicle, n) for n in laws.values() if n != out[-1][1]]
    return out


def _cases(vehicle: str, name: str) -> list:
    """Four cases of one scenario: other seeds and initial rates, and one whose rate limit it crosses
    mid-run (it diverges there; the limit is set from its own single run's peak rate)."""
    base = [f"duration={DURATION.get(vehicle, 2.0)}", *INSIDE.get(vehicle, [])]
    initial = load_scenario(name).initial
    key = "omega" if "omega" in initial else "rates"  # the body rate: an [initial] key and a logged signal
    omega0 = np.asarray(initial[key], float)
    scs = [load_scenario(name, overrides=base + [f"seed={7 + i}",
                                                 f"initial.{key}={(omega0 + 0.02 * i * np.array([1.0, -1.0, 0.5])).tolist()}"])
           for i in range(3)]
    over = base + ["seed=7"]
    rate = _rate(load_scenario(name, overrides=over), key)
    if not rate[1:].max() > rate[1]:  # the rate only falls from its start (the law damps it): from rest it rises
        over.append(f"initial.{key}=[0.0, 0.0, 0.0]")
        rate = _rate(load_scenario(name, overrides=over), key)
    k = int(np.argmax(rate > 0.5 * (rate[0] + rate.max()))) or 1
    if k < 2 * 24 and rate[2 * 24 + 1:].max() > rate[:2 * 24 + 1].max():
        k = 2 * 24  # past the streamed test's first two windows of 24 samples, where the rate still rises
    limit = float(rate[:k + 1].max()) * (1 - 1e-6)
    scs.insert(1, load_scenario(name, overrides=over + [f"limits.max_rate={limit!r}"]))
    return scs


def _rate(scenario, key: str) -> np.ndarray:
    """The largest body-rate component at each sample of ``scenario`` run alone."""
    return np.abs(simulate(scenario, progress=False).signals[key]).max(axis=1)


def _same(a, b) -> list[str]:
    diffs = [f"{w}: {x!r} != {y!r}" for w, x, y in (("status", a.status, b.status), ("message", a.message, b.message))
             if x != y]
    if a.metrics.keys() != b.metrics.keys():
        diffs.append(f"metric names {sorted(a.metrics)} != {sorted(b.metrics)}")
    diffs += [f"metric {k}: {a.metrics[k]!r} != {b.metrics[k]!r}" for k in a.metrics
              if k in b.metrics and gp._num(a.metrics[k]) != gp._num(b.metrics[k])]
    if a.signals.keys() != b.signals.keys():
        diffs.append(f"signals {sorted(a.signals)} != {sorted(b.signals)}")
    diffs += [f"signal {k}" for k in a.signals
              if k in b.signals and not np.array_equal(a.signals[k], b.signals[k], equal_nan=True)]
    if not np.array_equal(a.times, b.times):
        diffs.append("times")
    return diffs


def _blocker(vehicle: str) -> str:
    _, adapter = prepare_plant(load_scenario(_scenario_of(vehicle)))
    return batch_blocker(adapter)


@pytest.mark.parametrize("vehicle,name", _scenarios(), ids=[n for _, n in _scenarios()])
def test_batched_cases_equal_single_runs_bit_for_bit(vehicle, name, monkeypatch):
    if _blocker(vehicle):
        pytest.skip(f"{vehicle}: {_blocker(vehicle)} (test_a_case_whose_physics_callback_is_python_is_refused_in_one_line)")
    scs = _cases(vehicle, name)
    batched = simulate_batch(scs, nthread=2, progress=False)
    lane = "one law evaluation" in batched[0].extra["engine"]
    assert lane == _case_axis_law(name), batched[0].extra["engine"]
    alone = [simulate(s, progress=False) for s in scs]
    for i, (b, a) in enumerate(zip(batched, alone)):
        assert _same(b, a) == [], f"{vehicle} case {i}"
    statuses = [r.status for r in batched]
    assert statuses == ["completed", "diverged", "completed", "completed"], statuses
    assert 1 < len(batched[1].times) < len(batched[0].times), "it diverged mid-run, the others went on"
    # streaming metrics: windows of 24 samples folded into each case's metrics as the batch goes, the
    # diverging case's end inside a window, nothing of the samples kept: the same status, message and bits
    monkeypatch.setattr(batch_mod, "WINDOW", 24)
    streamed = simulate_batch(scs, nthread=2, progress=False, keep_signals=False)
    assert len(alone[0].times) > 3 * 24 and len(alone[1].times) > 24
    for i, (b, a) in enumerate(zip(streamed, alone)):
        assert b.signals == {} and b.times.tolist() == a.times[-1:].tolist(), f"{vehicle} case {i}"
        b.signals, b.times = a.signals, a.times
        assert _same(b, a) == [], f"{vehicle} case {i}, streamed"


def test_a_case_whose_physics_callback_is_python_is_refused_in_one_line():
    """MuJoCo's batch calls C callbacks only: the winged cone's Python aerodynamics (plant.aero = 'python')
    cannot step in it, and a vehicle without a batch callback at all neither."""
    sc = load_scenario("hypersonic-ippdsc", overrides=["duration=0.1", "plant.aero='python'"])
    with pytest.raises(BatchError, match="callback is Python") as e:
        simulate_batch([sc], progress=False)
    assert "\n" not in str(e.value)
    for v in vehicles.names():
        if _blocker(v):
            with pytest.raises(BatchError, match="callback"):
                simulate_batch([load_scenario(_scenario_of(v), overrides=["duration=0.1"])], progress=False)


def test_cases_of_other_lengths_cannot_share_a_batch():
    a = load_scenario("satellite-pd", overrides=["duration=1"])
    b = load_scenario("satellite-pd", overrides=["duration=2"])
    with pytest.raises(BatchError, match="sample count"):
        simulate_batch([a, b], progress=False)


def test_a_law_that_raises_ends_its_own_case_only(monkeypatch):
    """A case whose law (evaluated case by case) fails mid-run is an "error" with the exception named; the
    others complete."""
    from mjatt.runner import VehicleRun

    scs = [load_scenario("satellite-pd-beta", overrides=["duration=0.5"]) for _ in range(3)]
    real = VehicleRun.sample

    def sample(self, data, k, t):
        if self.scenario is scs[1] and k == 20:
            raise FloatingPointError("the law broke")
        return real(self, data, k, t)

    monkeypatch.setattr(VehicleRun, "sample", sample)
    res = simulate_batch(scs, progress=False)
    monkeypatch.undo()
    assert [r.status for r in res] == ["completed", "error", "completed"]
    assert "FloatingPointError('the law broke')" in res[1].message and "t = 0.200 s" in res[1].message
    assert isinstance(res[1].extra["error"], FloatingPointError)  # what a single run would raise
    assert len(res[1].times) == 20
    assert _same(res[0], simulate(scs[0], progress=False)) == []


def test_a_law_evaluated_over_the_case_axis_that_raises_ends_every_running_case(monkeypatch):
    """One evaluation serves every case, so its exception ends them all as "error", the samples before it
    kept (a single run would raise it)."""
    from mjatt.controllers.pd import QuaternionPD

    scs = [load_scenario("satellite-pd", overrides=["duration=0.5", f"seed={i}"]) for i in range(3)]
    real = QuaternionPD.compute

    def compute(self, t, state):
        if t >= 0.2:
            raise FloatingPointError("the law broke")
        return real(self, t, state)

    monkeypatch.setattr(QuaternionPD, "compute", compute)
    res = simulate_batch(scs, progress=False)
    assert [r.status for r in res] == ["error"] * 3
    assert all("FloatingPointError('the law broke')" in r.message and "t = 0.200 s" in r.message for r in res)
    assert all(isinstance(r.extra["error"], FloatingPointError) for r in res)
    assert [len(r.times) for r in res] == [20] * 3


def test_quadrotors_leaving_their_envelope_mid_batch_end_as_alone():
    """The Crazyflie's lane (QuadLQR over the case axis, the vehicle's batch IO) checks the envelope of
    every case at once: the cases a single run ends end at the same sample with the same reason, the
    others go on; a case with a gain of its own (K stacked over the case axis) stays bit-identical."""
    base = ["duration=4"]  # the square's first leg starts at 2 s
    probe = simulate(load_scenario("crazyflie-lqr-square", overrides=base), progress=False)
    err = np.linalg.norm(probe.signals["pos_error"], axis=1)
    tilt = probe.signals["tilt"]
    scs = [load_scenario("crazyflie-lqr-square", overrides=base + o) for o in (
        [],
        [f"limits.max_position_error={0.5 * float(err.max())!r}"],
        ["controller.gain='riccati'", "controller.q_diag=[2, 2, 2, 0, 0, 0, 1, 1, 2, 0, 0, 0]"],
        [f"limits.max_tilt={0.5 * float(tilt.max())!r}"],
    )]
    batched = simulate_batch(scs, progress=False)
    assert "one law evaluation" in batched[0].extra["engine"]
    for i, s in enumerate(scs):
        assert _same(batched[i], simulate(s, progress=False)) == [], f"case {i}"
    assert [r.status for r in batched] == ["completed", "diverged", "completed", "diverged"]
    assert "max_position_error" in batched[1].message and "max_tilt" in batched[3].message
    assert all(1 < len(batched[i].times) < len(batched[0].times) for i in (1, 3)), "mid-run"
    assert batched[2].metrics != batched[0].metrics  # its own gain flew


def _failing_case_ends_as_alone(monkeypatch, scs, batched, failing: int, exc, match: str) -> None:
    """Case ``failing``'s law raises ``exc`` alone; every other case of the lane's ``batched`` equals its single
    run, and every case (the failing one's "error" included) equals the batch with each case's law alone."""
    for i in range(len(scs)):
        if i != failing:
            assert _same(batched[i], simulate(scs[i], progress=False)) == [], f"case {i}"
    with pytest.raises(exc, match=match):
        simulate(scs[failing], progress=False)
    monkeypatch.setattr(batch_mod._Lane, "of", classmethod(lambda cls, *a: None))  # each case's law alone
    per_case = simulate_batch(scs, progress=False)
    assert "law per case" in per_case[0].extra["engine"]
    for i in range(len(scs)):
        assert _same(batched[i], per_case[i]) == [], f"case {i}, per case"


def test_winged_cones_leaving_the_envelope_or_failing_their_law_mid_batch_end_as_alone(monkeypatch):
    """The winged cone's lane (its batch IO reads every case in one compiled call, the laws run over the
    case axis): a case whose read finds it outside the flight envelope stops at that sample with the single
    run's reason and samples, also when its end falls inside a window of streamed metrics; a case whose law
    fails at its first sample (ρ0 ≤ ψ2 with ψ2 dispersed) ends as an "error" exactly as when the batch
    evaluates each case's law alone; the others go on, bit-identical to alone."""
    base = ["duration=0.2", "limits.max_rate=50"]
    scs = [load_scenario("hypersonic-ippdsc", overrides=base + o) for o in (
        [],
        ["plant.aero_offsets=[0, 0, 0, 0, 8.0, 0]"],   # a pitching moment the surfaces cannot hold: α > 45°
        ["seed=3", "initial.rates=[0.05, 0.0, 0.0]"],
        ["controller.psi2=1.5"],                        # ρ0 = l|e0| + ψ1 = 1.044 ≤ ψ2: the law refuses at t = 0
    )]
    batched = simulate_batch(scs, progress=False)
    assert "one law evaluation" in batched[0].extra["engine"]
    assert [r.status for r in batched] == ["completed", "diverged", "completed", "error"]
    assert "left the flight envelope" in batched[1].message and 1 < len(batched[1].times) < len(batched[0].times)
    assert "rho0" in batched[3].message
    _failing_case_ends_as_alone(monkeypatch, scs, batched, 3, Exception, "rho0")
    monkeypatch.undo()
    monkeypatch.setattr(batch_mod, "WINDOW", 24)   # the envelope is left at sample 34: in the second window
    streamed = simulate_batch(scs, progress=False, keep_signals=False)
    for i in range(4):
        b, a = streamed[i], batched[i]
        assert b.signals == {} and b.times.tolist() == a.times[-1:].tolist(), f"case {i}"
        b.signals, b.times = a.signals, a.times
        assert _same(b, a) == [], f"case {i}, streamed"


def test_cases_hold_one_model_or_per_simulation_fields_where_that_is_exact():
    """A batch keeps one model for cases whose plants are equal, per-simulation values of the fields that
    differ (a dispersed inertia), and each case's own copy only where something a batch cannot hold per
    simulation differs (here the statistics mj_setConst derives) or the vehicle's callback needs it."""
    import copy

    from mjatt.batch import Stepper, differing_fields

    m, _ = prepare_plant(load_scenario("satellite-pd"))
    same = [copy.copy(m) for _ in range(3)]
    assert differing_fields(same) == {} and Stepper(same, 1).models == "one"
    inertia = [copy.copy(m) for _ in range(3)]
    inertia[2].body_inertia[1] *= 1.1
    fields = differing_fields(inertia)
    assert list(fields) == ["body_inertia"] and fields["body_inertia"].shape == (3, *m.body_inertia.shape)
    stepper = Stepper(inertia, 1)
    assert stepper.models == "fields"
    np.testing.assert_array_equal(stepper.batch.expanded("body_inertia")[2], inertia[2].body_inertia)
    signed = [copy.copy(m) for _ in range(2)]  # compared bit for bit: -0.0 is not the first model's 0.0
    assert signed[0].dof_damping[0] == 0.0
    signed[1].dof_damping[0] = -0.0
    assert list(differing_fields(signed)) == ["dof_damping"]
    assert np.signbit(Stepper(signed, 1).batch.expanded("dof_damping")[1, 0])
    stat = [copy.copy(m) for _ in range(2)]
    stat[1].stat.meaninertia *= 2.0
    assert differing_fields(stat) is None and Stepper(stat, 1).models == "own"
    assert Stepper(same, 1, distinct=True).models == "own"


class _FlaggingLQR:
    """QuadLQR that logs a saturation flag ``sat_test`` by name: on (1) for samples [100, 200), off (0)
    elsewhere, and left out for samples [WINDOW + 100, WINDOW + 200).  Alone those rows stay NaN (off); a
    windowed batch reuses its rows, so unless the fold resets them they still hold the first window's 1s."""

    def compute(self, t, state):
        u = super().compute(t, state)
        k = round(t * 1000.0)
        if not batch_mod.WINDOW + 100 <= k < batch_mod.WINDOW + 200:
            self.telemetry["sat_test"] = np.full((1,) if state.pos.ndim == 1 else (len(state.pos), 1),
                                                 1.0 if 100 <= k < 200 else 0.0)
        return u


def test_a_telemetry_signal_a_law_leaves_out_is_nan_in_every_window_as_alone(monkeypatch):
    """The fold resets each window's telemetry rows to NaN: a signal the law leaves out at a sample counts as
    off there, in a windowed batch as alone, whether the law's other signals are packed or not."""
    from mjatt import controllers
    from mjatt.controllers.quadrotor import QuadLQR

    cls = type("FlaggingLQR", (_FlaggingLQR, QuadLQR), {})
    # registered for this test only (the registry's table; monkeypatch restores it)
    monkeypatch.setitem(controllers.REGISTRY._entries, "test_flagging_lqr", (cls, "QuadLQR with a test flag"))
    scs = [load_scenario("crazyflie-lqr-square", ["duration=1.5", "controller.name=test_flagging_lqr",
                                                  f"initial.pos=[{0.01 * i}, 0, 1]"]) for i in range(2)]
    alone = [simulate(sc) for sc in scs]
    windowed, whole = simulate_batch(scs, keep_signals=False), simulate_batch(scs)
    assert windowed[0].extra["engine"] == "batch, one law evaluation per period"
    for a, b, c in zip(alone, windowed, whole):
        assert np.isnan(a.signals["sat_test"][batch_mod.WINDOW + 100:batch_mod.WINDOW + 200]).all()
        assert a.metrics["time_saturated_test"] == pytest.approx(0.1, rel=1e-9)  # 100 samples of 1 ms
        assert b.status == a.status == "completed" and b.metrics == a.metrics
        # the packed signals too, though the law logged them by name at some samples and packed at others
        for name in ("sat_test", *QuadLQR.TELEMETRY, "u_demand", "sat_rotor"):
            np.testing.assert_array_equal(c.signals[name], a.signals[name], err_msg=name)


def _one_evaluation_as_alone(scs) -> list:
    """The batch of ``scs`` evaluates their law once per period and every case equals its single run (those
    returned)."""
    batched = simulate_batch(scs, progress=False)
    assert "one law evaluation" in batched[0].extra["engine"]
    alone = [simulate(sc, progress=False) for sc in scs]
    for i, (b, a) in enumerate(zip(batched, alone)):
        assert _same(b, a) == [], f"case {i}"
    return alone


@pytest.mark.parametrize("name,weights", [("hinf-dalsmo-egeland", "b"), ("hinf-proposed", "b1")])
def test_hinf_cases_with_their_own_weights_share_one_evaluation_as_alone(name, weights):
    """Paper 003's laws over the case axis with each case's own a, ρ, γ, attitude weight and J (so its own
    c1, c2 of eq 9 and V of eq 7): one evaluation per period, and every case the bits of its single run."""
    scs = [load_scenario(name, overrides=["duration=2", f"controller.a={80.0 + 5 * i}", f"controller.rho={1.0 + 0.1 * i}",
                                          f"controller.gamma={8.0 + i}", f"controller.{weights}={20.0 - i}",
                                          f"controller.inertia=[{4.0 + 0.2 * i}, 4.0, 7.0]"]) for i in range(3)]
    alone = _one_evaluation_as_alone(scs)
    assert not np.array_equal(alone[0].signals["V"], alone[2].signals["V"])


@pytest.mark.parametrize("name,gains", [
    ("dual-loop-ismc", ("c1", "k1", "c2", "k2", "eta")), ("dual-loop-smc", ("lam", "k", "eta")),
    ("dual-loop-pd", ("kp", "kd"))])
def test_paper002_cases_with_their_own_gains_share_one_evaluation_as_alone(name, gains):
    """Paper 002's Euler-angle laws over the case axis with each case's own gains, boundary layer and J (its
    own inertia products too): one evaluation per period, every case the bits of its single run."""
    def over(i):
        out = [f"controller.{g}={[1.0 + 0.1 * i + 0.05 * a for a in range(3)]}" for g in gains]
        if name != "dual-loop-pd":
            out += [f"controller.delta={0.05 + 0.01 * i}", f"controller.inertia=[{20.0 + i}, 17.0, 15.0]",
                    f"controller.inertia_products=[{0.1 * i}, 0.0, {-0.2 * i}]"]
        return out
    scs = [load_scenario(name, overrides=["duration=1.5", *over(i)]) for i in range(3)]
    alone = _one_evaluation_as_alone(scs)
    assert not np.array_equal(alone[0].signals["torque_cmd"], alone[2].signals["torque_cmd"])


def test_a_paper002_case_reaching_the_euler_singularity_ends_alone_as_alone(monkeypatch):
    """One case yawing towards ψ = 90° − margin: its law refuses the attitude there mid-run (a single run
    raises EulerSingularityError), that case ends as "error" exactly as when the batch evaluates each case's
    law alone, the others go on, bit-identical to alone (one evaluation per period)."""
    from mjatt.errors import EulerSingularityError
    from mjatt.euler import euler_to_quat

    base = ["duration=1.0", "controller.singularity_margin=0.5"]
    yawed = [f"initial.quat={euler_to_quat([0.0, 1.0, 0.0]).tolist()}", "initial.omega=[0.0, 0.0, 1.0]"]
    scs = [load_scenario("dual-loop-pd", overrides=base + (yawed if i == 1 else [f"seed={i}"])) for i in range(3)]
    batched = simulate_batch(scs, progress=False)
    assert "one law evaluation" in batched[0].extra["engine"]
    assert [r.status for r in batched] == ["completed", "error", "completed"]
    assert "EulerSingularityError" in batched[1].message and 1 < len(batched[1].times) < len(batched[0].times)
    _failing_case_ends_as_alone(monkeypatch, scs, batched, 1, EulerSingularityError, "within 28.6479 deg")
