"""Toy vehicle adapter: yaw of a free disc turned by one flywheel motor."""

import mujoco
import numpy as np

from mjatt.vehicles.base import FreeBodyAdapter


class ToyState:
    __slots__ = ("t", "yaw", "rate")

    def __init__(self, t, yaw, rate):
        self.t, self.yaw, self.rate = t, yaw, rate


class ToyAdapter(FreeBodyAdapter):
    name = "toy"
    BODY = "toy"
    SIGNALS = {"yaw": 1, "rate": 1, "wheel_speed": 1}
    COMMAND, COMMAND_WIDTH = "torque", 1
    DERIVED = {"yaw_error": 1}
    INITIAL = {"yaw": ("float", 0.5, "yaw [rad]")}
    ENTITIES = {"yaw": ("attitude/yaw", ["ψ"]), "ref_yaw": ("attitude/ref", ["ψ_d"]),
                "yaw_error": ("attitude/error", ["e"]), "rate": ("rate/r", ["r"]),
                "wheel_speed": ("wheel/speed", ["Ω"]), "torque_demand": ("control/demand", ["τ"]),
                "torque_cmd": ("control/cmd", ["τ"]), "disturbance": ("disturbance", ["x", "y", "z"])}
    PANELS = [("attitude", "yaw [rad]", ["attitude/yaw", "attitude/ref"])]
    SIDE_PANELS = []

    def __init__(self, model, prefix="", name=None):
        super().__init__(model, prefix, name)
        self.motor = self.actuators(["motor"])
        self.spin = model.jnt_dofadr[self.element(mujoco.mjtObj.mjOBJ_JOINT, "spin")]

    def set_saturation(self, enabled):
        self.model.actuator_ctrllimited[self.motor] = 1 if enabled else 0

    def set_initial(self, data, initial):
        half = 0.5 * initial["yaw"]
        data.qpos[self.qpos_quat] = [np.cos(half), 0.0, 0.0, np.sin(half)]
        data.qvel[self.qvel_omega] = 0.0
        mujoco.mj_forward(self.model, data)

    def read(self, data, t, buffers, k):
        w, x, y, z = data.qpos[self.qpos_quat]
        yaw = 2.0 * np.arctan2(z, w)
        rate = data.qvel[self.qvel_omega][2]
        buffers["yaw"][k] = yaw
        buffers["rate"][k] = rate
        buffers["wheel_speed"][k] = data.qvel[self.spin]
        return ToyState(t, yaw, rate)

    def limit(self, u):
        return np.clip(u, -1.0, 1.0)

    def command(self, data, u):
        data.ctrl[self.motor] = -np.asarray(u)  # body torque τ needs motor torque −τ

    def set_disturbance(self, data, value):
        data.xfrc_applied[self.body, 3:] = value  # world frame; the toy only turns about world z

    def derived(self, sig, refs, s):
        return {"yaw_error": sig["yaw"][s, 0] - refs["ref_yaw"][s]}
