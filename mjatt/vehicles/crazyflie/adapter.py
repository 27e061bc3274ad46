"""Crazyflie adapter: MjData ↔ :class:`controllers.quadrotor.QuadrotorState` and rotor-thrust commands for
``models_xml/crazyflie.xml`` (paper 001).

Conventions, in one place:

* **Command** = the four commanded rotor thrusts f_d [N] (ctrl of ``rotor1..4``); the activation is the
  actual (lagged) thrust.  :meth:`limit` clips to the model's ctrlrange [0, K_F Ω_max²].
* **State**: position and velocity of the CoM in the world frame (free joint qpos[0:3], qvel[0:3]),
  attitude w-first body → world, body rate (qvel[3:6]).
* **Wrench**: ``mixer`` (4×4, from the compiled model's rotor sites and gears) maps f to
  [U1 (total thrust), U2, U3, U4 (body moments)] — eq 4 of the paper (tests/test_crazyflie.py pins it).
* **Disturbances** are body-frame moments on ``disturbance_x/y/z`` (site ``imu``), as for the satellite.
"""

from __future__ import annotations

import mujoco
import numpy as np

from mjatt.controllers.quadrotor import quat_to_euler_zyx
from mjatt.vehicles.base import FreeBodyAdapter
from mjatt.vehicles.crazyflie.state import QuadrotorState
from mjatt.vehicles.satellite.adapter import DISTURBANCES

__all__ = ["CrazyflieAdapter", "ROTORS"]

ROTORS = ("rotor1", "rotor2", "rotor3", "rotor4")


class CrazyflieAdapter(FreeBodyAdapter):
    """Reads and writes the Crazyflie model's MjData (body ``crazyflie`` with a free joint, rotor
    actuators ``rotor1..4`` with a first-order thrust lag, disturbance actuators ``disturbance_x/y/z``)."""

    name = "crazyflie"
    BODY = "crazyflie"
    SIGNALS = {"pos": 3, "vel": 3, "quat": 4, "omega": 3, "thrust_applied": 4}
    COMMAND, COMMAND_WIDTH = "thrust", 4
    DERIVED = {"pos_error": 3, "euler": 3, "tilt": 1, "yaw_error": 1, "wrench_cmd": 4}
    INITIAL = {
        "pos": ("vec3", [0.0, 0.0, 1.0], "CoM position [m], world frame"),
        "vel": ("vec3", [0.0, 0.0, 0.0], "CoM velocity [m/s], world frame"),
        "quat": ("quat", [1.0, 0.0, 0.0, 0.0], "attitude, w-first"),
        "omega": ("vec3", [0.0, 0.0, 0.0], "body rate [rad/s]"),
        "thrust": ("vec4nonneg", None, "actual rotor thrusts (lag state) [N]; default hover m g / 4 each"),
    }
    ENTITIES = {
        "pos": ("position/pos", ["x", "y", "z"]),
        "ref_pos": ("position/ref", ["x_d", "y_d", "z_d"]),
        "pos_error": ("position/error", ["e_x", "e_y", "e_z"]),
        "vel": ("velocity/vel", ["v_x", "v_y", "v_z"]),
        "ref_vel": ("velocity/ref", ["v_x,d", "v_y,d", "v_z,d"]),
        "ref_acc": ("reference/acc", ["a_x,d", "a_y,d", "a_z,d"]),
        "ref_yaw": ("attitude/ref_yaw", ["ψ_d"]),
        "ref_yaw_rate": ("reference/yaw_rate", ["ψ̇_d"]),
        "ref_yaw_acc": ("reference/yaw_acc", ["ψ̈_d"]),
        "quat": ("attitude/quat", ["w", "x", "y", "z"]),
        "euler": ("attitude/euler", ["φ", "θ", "ψ"]),
        "tilt": ("attitude/tilt", ["tilt [rad]"]),
        "yaw_error": ("attitude/yaw_error", ["ψ − ψ_d [rad]"]),
        "omega": ("rate/omega", ["p", "q", "r"]),
        "thrust_demand": ("rotors/thrust_demand", ["f1 demand", "f2 demand", "f3 demand", "f4 demand"]),
        "thrust_cmd": ("rotors/thrust_cmd", ["f1 cmd", "f2 cmd", "f3 cmd", "f4 cmd"]),
        "thrust_applied": ("rotors/thrust_applied", ["f1 applied", "f2 applied", "f3 applied", "f4 applied"]),
        "wrench_cmd": ("rotors/wrench_cmd", ["U1 [N]", "U2 [N m]", "U3 [N m]", "U4 [N m]"]),
        "disturbance": ("disturbance", ["d_φ", "d_θ", "d_ψ"]),
    }
    #: default blueprint (see mjatt.blueprint): (origin below /crazyflie, title, contents)
    PANELS = [
        ("position", "position, x_d light [m]", ["position/pos", "position/ref"]),
        ("position/error", "position error [m]", None),
        ("attitude", "Euler angles, ψ_d light [rad]", ["attitude/euler", "attitude/ref_yaw"]),
        ("rotors", "rotor thrust: cmd light [N]", ["rotors/thrust_cmd", "rotors/thrust_applied"]),
        ("disturbance", "moment disturbance [N m]", None),
    ]
    SIDE_PANELS = [("rate/omega", "body rate (p, q, r) [rad/s]", None)]
    #: 3-D views: the ground grid, the flown path (the reference is drawn too); the viewer frames both
    VIEW_3D = {"grid": True, "path": True}

    def __init__(self, model: mujoco.MjModel, prefix: str = "", name: str | None = None):
        """``prefix``: the name prefix of a vehicle attached into a scene; ``name``: its name in recordings."""
        super().__init__(model, prefix, name)
        body = self.body
        self.rotor_act = self.actuators(ROTORS)
        self.act_adr = self.lag_states(self.rotor_act, ROTORS, "dyntype='filter'")
        self.dist_act = self.actuators(DISTURBANCES)
        self.thrust_range = model.actuator_ctrlrange[self.rotor_act].copy()
        self.mass = float(model.body_subtreemass[body])
        self.gravity = float(-model.opt.gravity[2])
        self.mixer = self._mixer()

    def _mixer(self) -> np.ndarray:
        """[U1 U2 U3 U4] = M f from the rotor sites (body frame) and the actuator gears."""
        m = self.model
        M = np.zeros((4, 4))
        for j, a in enumerate(self.rotor_act):
            site = m.actuator_trnid[a, 0]
            x, y, _ = m.site_pos[site]
            gear = m.actuator_gear[a]
            M[:, j] = [gear[2], y * gear[2], -x * gear[2], gear[5]]
        return M

    # ---- model-level settings --------------------------------------------------------------
    def set_saturation(self, enabled: bool) -> None:
        """Enforce (or not) the rotor thrust range [0, K_F Ω_max²] in MuJoCo."""
        self.model.actuator_ctrllimited[self.rotor_act] = 1 if enabled else 0

    def hover_thrust(self) -> np.ndarray:
        return np.full(4, self.mass * self.gravity / 4.0)

    # ---- state -----------------------------------------------------------------------------------
    def set_initial(self, data, initial: dict) -> None:
        """Scenario [initial] (world-frame position) → this vehicle's entries of ``data`` only."""
        data.qpos[self.qpos_pos] = initial["pos"]
        q = np.asarray(initial["quat"], float)
        data.qpos[self.qpos_quat] = q / np.linalg.norm(q)
        data.qvel[self.qvel_vel] = initial["vel"]
        data.qvel[self.qvel_omega] = initial["omega"]
        thrust = initial.get("thrust")
        data.act[self.act_adr] = self.hover_thrust() if thrust is None else thrust
        data.ctrl[self.dist_act] = 0.0
        data.ctrl[self.rotor_act] = data.act[self.act_adr]
        mujoco.mj_forward(self.model, data)

    def bind(self, data, buffers: dict) -> None:
        """Views into ``data`` and the run's buffers, resolved once (see :meth:`FreeBodyAdapter.bind`)."""
        super().bind(data, buffers)
        act, ctrl = self.view(data.act, self.act_adr), self.view(data.ctrl, self.rotor_act)
        dist = self.view(data.ctrl, self.dist_act)
        self._fast = None
        if act is not None and ctrl is not None and dist is not None:
            self._fast = (data.qpos[self.qpos_pos], data.qpos[self.qpos_quat], data.qvel[self.qvel_vel],
                          data.qvel[self.qvel_omega], act, ctrl, dist,
                          *(buffers[s] for s in ("pos", "vel", "quat", "omega", "thrust_applied")))

    def read(self, data, t: float, buffers: dict, k: int) -> QuadrotorState:
        """The state at sample ``k``; writes row ``k`` of each :attr:`SIGNALS` buffer (the state's arrays
        are those rows)."""
        fast = self._fast if data is self._data and buffers is self._buffers else None
        if fast is None:
            pos, quat = data.qpos[self.qpos_pos].copy(), data.qpos[self.qpos_quat].copy()
            vel, omega = data.qvel[self.qvel_vel].copy(), data.qvel[self.qvel_omega].copy()
            buffers["pos"][k], buffers["vel"][k], buffers["quat"][k], buffers["omega"][k] = pos, vel, quat, omega
            buffers["thrust_applied"][k] = data.act[self.act_adr]
            return QuadrotorState(t, pos, vel, quat, omega)
        p, q, v, w, act, _ctrl, _dist, bp, bv, bq, bw, ba = fast
        pos, vel, quat, omega = bp[k], bv[k], bq[k], bw[k]
        pos[:], vel[:], quat[:], omega[:] = p, v, q, w
        ba[k] = act
        return QuadrotorState(t, pos, vel, quat, omega)

    # ---- commands -----------------------------------------------------------------------------------
    def limit(self, thrust: np.ndarray) -> np.ndarray:
        return np.minimum(np.maximum(thrust, self.thrust_range[:, 0]), self.thrust_range[:, 1])

    def command(self, data, thrust) -> None:
        if self._fast is not None and data is self._data:
            self._fast[5][:] = thrust
        else:
            data.ctrl[self.rotor_act] = thrust

    def set_disturbance(self, data, moment_body) -> None:
        if self._fast is not None and data is self._data:
            self._fast[6][:] = moment_body
        else:
            data.ctrl[self.dist_act] = moment_body

    # ---- derived signals and metrics -----------------------------------------------------------------
    def derived(self, sig: dict, refs: dict, s: slice) -> dict[str, np.ndarray]:
        """Position error p − p_d, ZYX Euler angles, tilt (body z from world z), yaw error, and the
        wrench [U1..U4] = M f the held thrust command asks for (eq 4)."""
        quat = sig["quat"][s]
        euler = quat_to_euler_zyx(quat).reshape(-1, 3)  # the same bits as the law's per-sample angles
        w, x, y, z = quat.T
        cos_tilt = 1.0 - 2.0 * (x * x + y * y)  # (R e_z) · e_z
        yaw_err = np.angle(np.exp(1j * (euler[:, 2] - refs["ref_yaw"][s])))
        return {"pos_error": sig["pos"][s] - refs["ref_pos"][s], "euler": euler,
                "tilt": np.arccos(np.clip(cos_tilt, -1.0, 1.0)), "yaw_error": yaw_err,
                "wrench_cmd": sig["thrust_cmd"][s] @ self.mixer.T}

