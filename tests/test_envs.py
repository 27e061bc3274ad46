"""dm_env tasks: each vehicle's environment steps under a random policy within its action spec."""

import numpy as np
import pytest

from mjatt import envs


@pytest.mark.parametrize("name", list(envs.ENVIRONMENTS))
def test_random_policy_episode(name):
    """Random actions inside the spec for 2 s: finite observations, rewards in [0, 1], seeded resets."""
    env = envs.load(name, seed=3, time_limit=2.0)
    spec = env.action_spec()
    assert np.all(spec.minimum < spec.maximum)
    rng = np.random.default_rng(0)
    ts = env.reset()
    first = {k: v.copy() for k, v in ts.observation.items()}
    steps = 0
    while not ts.last():
        ts = env.step(rng.uniform(spec.minimum, spec.maximum))
        steps += 1
        assert all(np.all(np.isfinite(v)) for v in ts.observation.values())
        assert 0.0 <= ts.reward <= 1.0
    assert steps == 200
    again = envs.load(name, seed=3, time_limit=2.0).reset()
    assert all(np.array_equal(first[k], again.observation[k]) for k in first)


def test_satellite_action_is_the_wheel_command():
    """The satellite's action drives the wheel actuators only (±1 N m from the model)."""
    env = envs.load("satellite", seed=0, time_limit=0.1)
    spec = env.action_spec()
    assert spec.shape == (3,) and np.allclose(spec.maximum, 1.0)
    env.reset()
    env.step(np.array([0.5, 0.0, 0.0]))
    ctrl = env.physics.data.ctrl
    assert ctrl[0] == 0.5 and np.all(ctrl[3:] == 0.0)  # disturbance actuators untouched


def test_unknown_environment():
    with pytest.raises(ValueError, match="allowed: crazyflie, satellite"):
        envs.load("rocket")
