"""dm_env environments of each vehicle's attitude task, for learning-based controllers.

    env = mjatt.envs.load("satellite", seed=0)      # or "crazyflie"
    spec = env.action_spec()                        # from the vehicle's actuator ctrlranges
    ts = env.reset()
    while not ts.last():
        ts = env.step(policy(ts.observation))

Each environment is a :class:`dm_control.rl.control.Environment` over a :class:`dm_control.mujoco.Physics`
of the shipped MJCF and a :class:`dm_control.suite.base.Task`:

* **satellite** — action: the three wheel motor torque commands T_w [N m] (ctrl of ``wheel_x/y/z``,
  ±1 N m from the model; note T_w = −T for a desired body torque T).  Observation: ``quat`` (w-first),
  ``omega`` [rad/s], ``h_w`` [N m s].  Episode start: a seeded attitude uniform on SO(3), rate
  uniform in ±0.05 rad/s per axis.  Reward: 1 − θ_e/π with θ_e the attitude-error angle to the identity
  (in [0, 1]).  Control timestep 0.01 s, time limit 200 s.
* **crazyflie** — action: the four rotor thrust commands [N] (ctrl of ``rotor1..4``, [0, K_F Ω_max²]).
  Observation: ``pos`` [m], ``vel`` [m/s] (world), ``quat``, ``omega``.  Start: hover thrust, a seeded
  offset uniform in ±0.2 m from the target (0, 0, 1) m.  Reward: exp(−‖p − p_d‖ / 0.1 m).  Control
  timestep 0.01 s, time limit 10 s.

The disturbance actuators of the models are not part of the action (they stay 0).
"""

from __future__ import annotations

import os

import numpy as np

__all__ = ["load", "ENVIRONMENTS"]

if not os.environ.get("DISPLAY"):  # nothing is rendered here; avoid dm_control's GLFW probe warning
    os.environ.setdefault("MUJOCO_GL", "disable")

from dm_control import mujoco as dm_mujoco  # noqa: E402
from dm_control.rl import control  # noqa: E402
from dm_control.suite import base  # noqa: E402
from dm_env import specs  # noqa: E402

from mjatt.resources import model_path  # noqa: E402
from mjatt.rotations import error_angle, from_axis_angle  # noqa: E402
from mjatt.vehicles import CrazyflieAdapter, SatelliteAdapter  # noqa: E402


class _VehicleTask(base.Task):
    """Shared pieces: the adapter, the action actuators and their spec."""

    adapter_cls = None

    def __init__(self, random=None):
        super().__init__(random=random)
        self._adapter = None

    def adapter(self, physics):
        if self._adapter is None or self._adapter.model is not physics.model.ptr:
            self._adapter = self.adapter_cls(physics.model.ptr)
        return self._adapter

    def _actuators(self, physics) -> np.ndarray:
        raise NotImplementedError

    def action_spec(self, physics):
        act = self._actuators(physics)
        lo, hi = physics.model.actuator_ctrlrange[act].T
        return specs.BoundedArray(shape=(len(act),), dtype=np.float64, minimum=lo, maximum=hi, name="ctrl")

    def before_step(self, action, physics):
        physics.data.ctrl[self._actuators(physics)] = action


class SatelliteAttitudeTask(_VehicleTask):
    adapter_cls = SatelliteAdapter

    def _actuators(self, physics):
        return self.adapter(physics).wheel_act

    def initialize_episode(self, physics):
        a = self.adapter(physics)
        q = from_axis_angle(self.random.normal(size=3), self.random.uniform(0.0, np.pi))
        a.set_state(physics.data.ptr, q, self.random.uniform(-0.05, 0.05, size=3))
        super().initialize_episode(physics)

    def get_observation(self, physics):
        a = self.adapter(physics)
        d = physics.data.ptr
        return {"quat": a.quat(d), "omega": a.omega(d), "h_w": a.wheel_momentum(d).copy()}

    def get_reward(self, physics):
        q = self.adapter(physics).quat(physics.data.ptr)
        return float(1.0 - error_angle(q) / np.pi)


class CrazyflieHoverTask(_VehicleTask):
    adapter_cls = CrazyflieAdapter
    TARGET = np.array([0.0, 0.0, 1.0])

    def _actuators(self, physics):
        return self.adapter(physics).rotor_act

    def initialize_episode(self, physics):
        a = self.adapter(physics)
        a.set_initial(physics.data.ptr, {"pos": self.TARGET + self.random.uniform(-0.2, 0.2, size=3),
                                          "vel": [0.0, 0.0, 0.0], "quat": [1.0, 0.0, 0.0, 0.0],
                                          "omega": [0.0, 0.0, 0.0], "thrust": None})
        super().initialize_episode(physics)

    def get_observation(self, physics):
        a = self.adapter(physics)
        qp, qv = physics.data.qpos, physics.data.qvel
        return {"pos": qp[a.qpos_pos].copy(), "vel": qv[a.qvel_vel].copy(), "quat": qp[a.qpos_quat].copy(),
                "omega": qv[a.qvel_omega].copy()}

    def get_reward(self, physics):
        e = physics.data.qpos[self.adapter(physics).qpos_pos] - self.TARGET
        return float(np.exp(-np.linalg.norm(e) / 0.1))


#: name → (model, task class, time limit [s], control timestep [s])
ENVIRONMENTS = {
    "satellite": ("satellite", SatelliteAttitudeTask, 200.0, 0.01),
    "crazyflie": ("crazyflie", CrazyflieHoverTask, 10.0, 0.01),
}


def load(name: str, seed: int | None = 0, time_limit: float | None = None) -> control.Environment:
    """The dm_env environment of vehicle ``name`` (see :data:`ENVIRONMENTS`), seeded."""
    if name not in ENVIRONMENTS:
        raise ValueError(f"unknown environment {name!r}; allowed: {', '.join(ENVIRONMENTS)}")
    model, task_cls, limit, dt = ENVIRONMENTS[name]
    physics = dm_mujoco.Physics.from_xml_path(str(model_path(model)))
    task = task_cls(random=np.random.RandomState(seed))
    return control.Environment(physics, task, time_limit=limit if time_limit is None else time_limit,
                               control_timestep=dt)
