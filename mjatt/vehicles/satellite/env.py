"""The satellite's dm_env task (:mod:`mjatt.envs`).

Action: the wheel motor torque commands T_w [N m] (ctrl of the wheel actuators; the shipped model's
``wheel_x/y/z``, ±1 N m; note T_w = −T for a desired body torque T on that model).  Observation: ``quat`` (w-first), ``omega`` [rad/s],
``h_w`` [N m s].  Episode start: a seeded attitude uniform on SO(3), rate uniform in ±0.05 rad/s per
axis.  Reward: 1 − θ_e/π with θ_e the attitude-error angle to the identity (in [0, 1]).  Control
timestep 0.01 s, time limit 200 s.
"""

from __future__ import annotations

import numpy as np

from mjatt.envs import VehicleTask, make_environment
from mjatt.rotations import error_angle, from_axis_angle
from mjatt.vehicles.satellite.adapter import SatelliteAdapter

__all__ = ["SatelliteAttitudeTask", "make_env"]


class SatelliteAttitudeTask(VehicleTask):
    adapter_cls = SatelliteAdapter

    def actuators(self, physics):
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


def make_env(seed=0, time_limit=None):
    return make_environment("satellite", SatelliteAttitudeTask(random=np.random.RandomState(seed)),
                            200.0 if time_limit is None else time_limit, 0.01)
