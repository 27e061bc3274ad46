"""The winged cone's dm_env task (:mod:`mjatt.envs`): hold the angle of attack.

Action: the three surface deflection commands (δe, δa, δr) [rad] (ctrl of ``elevon_left``,
``elevon_right``, ``rudder``, ±20° from the model).  Observation: ``attitude`` (α, β, μ) [rad], ``rates``
(q, r, p) [rad/s], ``flight`` (V [m/s], γ [rad], χ [rad], H [m]) and ``deflection`` (the actual
deflections) [rad].  Episode start: the paper's flight condition (V = 4590 m/s, H = 33 km, γ = 0) with
α uniform in 0.14 ± 0.02 rad and β, μ uniform in ±0.01 rad, at rest.  Reward: exp(−|α − 0.14 rad| /
0.02 rad) (in [0, 1]).  Control timestep 0.01 s, time limit 10 s.

The airframe uses the authors' platform's α factor 5 (``alpha_scale = 5``), with which α = 0.14 rad can
be trimmed within the ±20° surfaces (with physical degrees it cannot: see the hypersonic scenarios).
The aerodynamics callback is installed around every physics step of the environment and removed after.
"""

from __future__ import annotations

import numpy as np
from dm_control import mujoco as dm_mujoco

from mjatt.envs import VehicleTask, make_environment
from mjatt.vehicles.winged_cone import aero
from mjatt.vehicles.winged_cone.adapter import PLANT, WingedConeAdapter, flight_state

__all__ = ["AlphaHoldTask", "make_env"]

ALPHA_TARGET = 0.14


class _AeroPhysics(dm_mujoco.Physics):
    """A Physics whose steps run with the winged cone's passive callback (set by the task)."""

    session = None  # the adapter's session(model, data)

    def step(self, nstep: int = 1):
        with self.session(self.model.ptr, self.data.ptr):
            super().step(nstep)


class AlphaHoldTask(VehicleTask):
    adapter_cls = WingedConeAdapter

    def adapter(self, physics):
        fresh = self._adapter is None or self._adapter.model is not physics.model.ptr
        a = super().adapter(physics)
        if fresh:
            a.configure({**{k: v[1] for k, v in PLANT.items()}, "alpha_scale": aero.PLATFORM_ALPHA_SCALE})
            physics.session = a.session
        return a

    def actuators(self, physics):
        return self.adapter(physics).surface_act

    def initialize_episode(self, physics):
        a = self.adapter(physics)
        initial = {k: v[1] for k, v in a.INITIAL.items()}
        initial["attitude"] = [ALPHA_TARGET + self.random.uniform(-0.02, 0.02), *self.random.uniform(-0.01, 0.01, 2)]
        a.set_initial(physics.data.ptr, initial)
        super().initialize_episode(physics)

    def get_observation(self, physics):
        a = self.adapter(physics)
        qp, qv = physics.data.qpos, physics.data.qvel
        fs = flight_state(qp[a.qpos_quat], qv[a.qvel_vel], qv[a.qvel_omega])
        p, q, r = fs["pqr"]
        return {"attitude": np.array([fs["alpha"], fs["beta"], fs["mu"]]), "rates": np.array([q, r, p]),
                "flight": np.array([fs["V"], fs["gamma"], fs["chi"], qp[a.qpos_pos][2]]),
                "deflection": physics.data.act[a.act_adr].copy()}

    def get_reward(self, physics):
        alpha = self.get_observation(physics)["attitude"][0]
        return float(np.exp(-abs(alpha - ALPHA_TARGET) / 0.02))


def make_env(seed=0, time_limit=None):
    return make_environment("winged_cone", AlphaHoldTask(random=np.random.RandomState(seed)),
                            10.0 if time_limit is None else time_limit, 0.01, physics_cls=_AeroPhysics)
