"""The Crazyflie's dm_env task (:mod:`mjatt.envs`).

Action: the four rotor thrust commands [N] (ctrl of ``rotor1..4``, [0, K_F Ω_max²]).  Observation:
``pos`` [m], ``vel`` [m/s] (world), ``quat``, ``omega``.  Start: hover thrust, a seeded offset uniform
in ±0.2 m from the target (0, 0, 1) m.  Reward: exp(−‖p − p_d‖ / 0.1 m).  Control timestep 0.01 s,
time limit 10 s.
"""

from __future__ import annotations

import numpy as np

from mjatt.envs import VehicleTask, make_environment
from mjatt.vehicles.crazyflie.adapter import CrazyflieAdapter

__all__ = ["CrazyflieHoverTask", "make_env"]


class CrazyflieHoverTask(VehicleTask):
    adapter_cls = CrazyflieAdapter
    TARGET = np.array([0.0, 0.0, 1.0])

    def actuators(self, physics):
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


def make_env(seed=0, time_limit=None):
    return make_environment("crazyflie", CrazyflieHoverTask(random=np.random.RandomState(seed)),
                            10.0 if time_limit is None else time_limit, 0.01)
