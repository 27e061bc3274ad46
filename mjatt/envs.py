"""dm_env environments of each vehicle's task, for learning-based controllers.

    env = mjatt.envs.load("satellite", seed=0)      # any vehicle with an environment (environments())
    spec = env.action_spec()                        # from the vehicle's actuator ctrlranges
    ts = env.reset()
    while not ts.last():
        ts = env.step(policy(ts.observation))

Each environment is a :class:`dm_control.rl.control.Environment` over a :class:`dm_control.mujoco.Physics`
of the vehicle's MJCF and a :class:`VehicleTask`; the vehicle's folder defines its task (``env.py``:
action, observation, episode start, reward, time limit and control timestep) and its descriptor points
at it (``Vehicle.env``).  The disturbance actuators of the models are never part of the action.
"""

from __future__ import annotations

import os

import numpy as np

__all__ = ["load", "environments", "VehicleTask", "make_environment"]

if not os.environ.get("DISPLAY"):  # nothing is rendered here; avoid dm_control's GLFW probe warning
    os.environ.setdefault("MUJOCO_GL", "disable")

from dm_control import mujoco as dm_mujoco  # noqa: E402
from dm_control.rl import control  # noqa: E402
from dm_control.suite import base  # noqa: E402
from dm_env import specs  # noqa: E402

from mjatt import vehicles  # noqa: E402
from mjatt.resources import model_path  # noqa: E402


class VehicleTask(base.Task):
    """Shared pieces of a vehicle's task: its adapter (``adapter_cls``), the actuators the action drives
    (:meth:`actuators`) and the action spec from their ctrlranges."""

    adapter_cls = None

    def __init__(self, random=None):
        super().__init__(random=random)
        self._adapter = None

    def adapter(self, physics):
        if self._adapter is None or self._adapter.model is not physics.model.ptr:
            self._adapter = self.adapter_cls(physics.model.ptr)
        return self._adapter

    def actuators(self, physics) -> np.ndarray:
        raise NotImplementedError

    def action_spec(self, physics):
        act = self.actuators(physics)
        lo, hi = physics.model.actuator_ctrlrange[act].T
        return specs.BoundedArray(shape=(len(act),), dtype=np.float64, minimum=lo, maximum=hi, name="ctrl")

    def before_step(self, action, physics):
        physics.data.ctrl[self.actuators(physics)] = action


def make_environment(model: str, task: VehicleTask, time_limit: float, control_timestep: float,
                     physics_cls=dm_mujoco.Physics) -> control.Environment:
    """The environment of ``task`` over the MJCF ``model`` (shipped name or path)."""
    physics = physics_cls.from_xml_path(str(model_path(model)))
    return control.Environment(physics, task, time_limit=time_limit, control_timestep=control_timestep)


def environments() -> list[str]:
    """The vehicles that have an environment."""
    return [name for name, v in vehicles.registry().items() if v.env is not None]


def load(name: str, seed: int | None = 0, time_limit: float | None = None) -> control.Environment:
    """The dm_env environment of vehicle ``name`` (see :func:`environments`), seeded."""
    found = vehicles.canonical(name)
    if found is None or vehicles.get(found).env is None:
        raise ValueError(f"unknown environment {name!r}; allowed: {', '.join(environments())}")
    return vehicles.get(found).get("env")(seed=seed, time_limit=time_limit)


def __getattr__(name):  # ENVIRONMENTS: the old name of environments()
    if name == "ENVIRONMENTS":
        return environments()
    raise AttributeError(name)
