"""Toy vehicle: its reference, law, metrics, typed state sample and dm_env task."""

from dataclasses import dataclass

import numpy as np

from mjatt.controllers.base import DeclaredParams, Param


@dataclass(frozen=True)
class YawHold:
    yaw: float = 0.0

    def sample(self, times):
        return {"yaw": np.full(len(times), self.yaw)}


REFERENCES = {"yaw_hold": (YawHold, {"yaw": ("float", 0.0)}, ())}


class ToyPD(DeclaredParams):
    """Yaw PD: τ = −kp (ψ − ψ_d) − kd r."""

    VEHICLE = "toy"
    PARAMS = {"kp": Param("float", 2.0, "yaw gain [N m/rad]", low=0.0),
              "kd": Param("float", 4.0, "rate gain [N m s/rad]", low=0.0)}

    def __init__(self, reference=None, **params):
        self._init_params(params)
        self.reference = reference or YawHold()
        self.telemetry = {}

    def reset(self):
        pass

    def compute(self, t, state):
        return np.array([-self.kp * (state.yaw - self.reference.yaw) - self.kd * state.rate])


LAWS = {"toy_pd": (ToyPD, "yaw PD of the toy plug-in vehicle")}

METRIC_DOCS = {"final_yaw_error": ("|ψ − ψ_d| at the end of the run", "rad"),
               "rms_yaw_error": ("RMS of ψ − ψ_d over the samples", "rad")}


def metrics(t, signals, scenario):
    e = signals["yaw_error"]
    return {"final_yaw_error": float(abs(e[-1])), "rms_yaw_error": float(np.sqrt(np.mean(e ** 2)))}


def sample_state():
    from .adapter import ToyState

    return ToyState(0.0, 0.3, 0.0)


def make_env(seed=0, time_limit=None):
    from pathlib import Path

    from mjatt.envs import VehicleTask, make_environment

    from .adapter import ToyAdapter

    class ToyTask(VehicleTask):
        adapter_cls = ToyAdapter

        def actuators(self, physics):
            return self.adapter(physics).motor

        def initialize_episode(self, physics):
            self.adapter(physics).set_initial(physics.data.ptr, {"yaw": self.random.uniform(-1, 1)})
            super().initialize_episode(physics)

        def get_observation(self, physics):
            w, x, y, z = physics.data.qpos[3:7]
            return {"yaw": np.array([2.0 * np.arctan2(z, w)])}

        def get_reward(self, physics):
            return float(np.exp(-abs(self.get_observation(physics)["yaw"][0])))

    model = str(Path(__file__).parent / "toy.xml")
    return make_environment(model, ToyTask(random=np.random.RandomState(seed)),
                            5.0 if time_limit is None else time_limit, 0.01)
