"""The simulate loop: convergence, disturbances in the body frame, saturation, divergence, determinism."""

import numpy as np
import pytest

from mjatt.runner import simulate
from mjatt.scenario import load_scenario, scenario_from_dict


def test_pd_converges_from_thesis_state():
    """Thesis PD law (eq 18) brings the Table 1 state to rest at the identity within 200 s."""
    r = simulate(load_scenario("satellite-pd"))
    assert r.status == "completed"
    assert r.signals["error_angle"][-1] < 1e-6
    assert np.abs(r.signals["omega"][-1]).max() < 1e-6
    assert 10.0 < r.metrics["settling_time"] < 60.0


@pytest.mark.parametrize("axis", [0, 1, 2])
def test_constant_body_disturbance_gives_body_frame_rate_change(axis):
    """A body-axis torque window on a tilted bus, no control: Δω = T_d Δt / J_axis about that *body*
    axis (a world-frame torque would spread over all three)."""
    torque = [0.0, 0.0, 0.0]
    torque[axis] = 0.5
    sc = scenario_from_dict({
        "duration": 3.0, "initial": {"quat": [0.8, 0.2, -0.4, 0.4]},
        "controller": {"name": "open_loop", "amplitude": 0.0},
        "disturbances": [{"type": "constant", "torque": torque, "start": 1.0, "stop": 2.0}],
    })
    r = simulate(sc)
    expected = np.zeros(3)
    expected[axis] = 0.5 * 1.0 / (50.0, 75.0, 100.0)[axis]
    assert np.allclose(r.signals["omega"][-1], expected, rtol=1e-9, atol=1e-12)


def test_saturation_limits_the_command():
    """With saturation on, the wheel command never exceeds ±1 N m; with it off PD asks for ~50 N m."""
    sc = load_scenario("satellite-pd", overrides=["duration=30", "saturation=true"])
    r = simulate(sc)
    assert np.abs(r.signals["torque_cmd"]).max() <= 1.0
    assert np.abs(r.signals["torque_applied"]).max() <= 1.0 + 1e-12
    assert np.abs(r.signals["torque_demand"]).max() > 10.0


def test_noise_disturbance_is_seeded():
    """Same scenario and seed → identical results; another seed → different noise."""
    over = ['disturbances=[{type="noise", sigma=[0.05,0.05,0.05], hold=0.1, start=1.0, stop=3.0}]',
            "duration=4"]
    a = simulate(load_scenario("satellite-pd", overrides=over))
    b = simulate(load_scenario("satellite-pd", overrides=over))
    c = simulate(load_scenario("satellite-pd", overrides=over + ["seed=1"]))
    assert np.array_equal(a.signals["omega"], b.signals["omega"])
    assert not np.array_equal(a.signals["disturbance"], c.signals["disturbance"])
    d = a.signals["disturbance"]
    on = (a.times >= 1.0) & (a.times < 3.0)
    assert np.all(d[~on] == 0.0) and np.all(d[on] != 0.0)
    assert len(np.unique(d[on][:, 0])) == 20  # redrawn every 0.1 s over 2 s


def test_divergence_stops_with_time_and_keeps_recording(tmp_path):
    """An unstable gain blows up: status 'diverged', message names the time, partial file readable."""
    from mjatt.inspect import read_recording

    sc = load_scenario("satellite-pd", overrides=["controller.kd=[1e5,1e5,1e5]", "duration=50"])
    r = simulate(sc, out=tmp_path / "d.rrd")
    assert r.status == "diverged" and "diverged at t = " in r.message
    assert r.times[-1] < 50.0
    rec = read_recording(tmp_path / "d.rrd")
    assert rec.run_info["status"] == "diverged"
    assert len(rec.times) == len(r.times)


def test_inertia_scale_changes_the_plant_only():
    """[plant] inertia_scale: ω̇ = T_d / (s J) on the plant, and the caller's model is left as it was."""
    from mjatt.models import load_model
    from mjatt.vehicles.satellite.adapter import SatelliteAdapter

    model = load_model("satellite")
    before = model.body_inertia.copy()
    for axis, j_scaled in enumerate([1.4 * 50, 1.6 * 75, 2.0 * 100]):  # one axis at a time: no gyroscopic term
        torque = [0.0, 0.0, 0.0]
        torque[axis] = 0.5
        sc = scenario_from_dict({
            "duration": 2.0, "plant": {"inertia_scale": [1.4, 1.6, 2.0]},
            "controller": {"name": "open_loop", "amplitude": 0.0},
            "disturbances": [{"type": "constant", "torque": torque, "start": 0.0, "stop": 1.0}],
        })
        r = simulate(sc, model=model)
        assert r.signals["omega"][-1][axis] == pytest.approx(0.5 / j_scaled, rel=1e-9)
    assert np.array_equal(model.body_inertia, before)
    assert np.allclose(SatelliteAdapter(model).inertia(), np.diag([50.0, 75.0, 100.0]))


def test_mujoco_reset_in_the_first_period_is_a_divergence():
    """A gain so large that MuJoCo resets the data during the first control period (BADQACC) must be
    reported as diverged, not as a perfect run that 'reached' the reset state."""
    r = simulate(load_scenario("satellite-pd", overrides=["controller.kp=1e7", "duration=5"]))
    assert r.status == "diverged" and "BADQACC" in r.message


def test_packed_telemetry_logs_what_the_telemetry_dict_says():
    """A law that packs its telemetry (``telemetry_packed``, one copy per sample) logs the same signals as
    through its ``telemetry`` dict, bit for bit; a subclass that adds a signal after the packed row is made
    falls back to the dict (the extra signal is logged too)."""
    from mjatt.controllers.quadrotor import QuadLQR
    from mjatt.runner import prepare_plant

    sc = load_scenario("crazyflie-lqr-square", ["duration=0.3"])

    class Unpacked(QuadLQR):
        def compute(self, t, state):
            u = super().compute(t, state)
            self.telemetry_packed = None
            return u

    class Extra(QuadLQR):
        def compute(self, t, state):
            u = super().compute(t, state)
            self.telemetry["thrust_sum"] = np.array([u.sum()])
            return u

    runs = {}
    for name, cls in (("packed", QuadLQR), ("unpacked", Unpacked), ("extra", Extra)):
        _, adapter = prepare_plant(sc)
        law = sc.make_controller(adapter.law_model)
        law.__class__ = cls
        runs[name] = simulate(sc, controller=law)
    names = {"u_demand", "sat_rotor", "state_error", "euler", "u_alloc"}
    for run in runs.values():
        assert run.status == "completed" and names <= set(run.signals)
    for k in names:
        assert runs["packed"].signals[k].tobytes() == runs["unpacked"].signals[k].tobytes(), k
        assert runs["extra"].signals[k].tobytes() == runs["packed"].signals[k].tobytes(), k
    np.testing.assert_array_equal(runs["extra"].signals["thrust_sum"][:, 0],
                                  runs["packed"].signals["thrust_demand"].sum(axis=1))
