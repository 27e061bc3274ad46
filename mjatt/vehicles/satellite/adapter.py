"""Satellite adapter: MjData ↔ typed state and body-torque commands for ``models_xml/satellite.xml``.

The one place for the satellite's conventions:

* **Torque sign.**  A controller designs the body torque T.  The wheel motor torque command is
  ``T_w = −T`` (:func:`wheel_command`): the motor pushes the rotor with T_w, the rotor pushes the bus
  with −T_w, and after the lag the bus feels T_c = −ḣ_w (thesis eq 6, 9, 10).
* **Wheel momentum.**  ``h_w,i = I_s (ω·a_i + Ω_i)``, the absolute spin momentum of wheel i about its
  axis a_i (bus x, y, z), with Ω_i the hinge rate relative to the bus.  This is the h_w of thesis
  eq 11 when J excludes the wheels' spin inertia (see the model file header).
* **Applied torque.**  The lag state is ``act = ḣ_w`` (N m); the bus feels ``T_c = −act``.
* **Disturbances** are body-frame torques on the actuators ``disturbance_x/y/z`` (site ``imu``,
  whose frame is the bus frame), so MuJoCo re-evaluates them in the body frame at every RK4 stage.
"""

from __future__ import annotations

import mujoco
import numpy as np

from mjatt.rotations import attitude_error, error_angle
from mjatt.vehicles.base import FreeBodyAdapter
from mjatt.vehicles.satellite.state import AttitudeState

__all__ = ["SatelliteAdapter", "wheel_command", "WHEELS", "DISTURBANCES"]

WHEELS = ("wheel_x", "wheel_y", "wheel_z")
DISTURBANCES = ("disturbance_x", "disturbance_y", "disturbance_z")


def wheel_command(body_torque: np.ndarray) -> np.ndarray:
    """Wheel motor torque command for a desired body torque: ``T_w = −T`` (thesis eq 10)."""
    return -np.asarray(body_torque, dtype=float)




def _mat(quat) -> np.ndarray:
    R = np.empty(9)
    mujoco.mju_quat2Mat(R, np.asarray(quat, float))
    return R.reshape(3, 3)


class SatelliteAdapter(FreeBodyAdapter):
    """Reads and writes the satellite model's MjData.

    Args:
        model: a compiled ``MjModel`` with a free-jointed body ``bus``, hinge joints and actuators
            ``wheel_x/y/z`` along the bus axes, and actuators ``disturbance_x/y/z``
            (the full contract: docs/models.md).
    """

    name = "satellite"
    BODY = "bus"

    def __init__(self, model: mujoco.MjModel, prefix: str = "", name: str | None = None):
        """``prefix``: the name prefix of a vehicle attached into a scene (e.g. ``"sat3/"``);
        ``name``: the vehicle's name in recordings (default ``"satellite"``)."""
        super().__init__(model, prefix, name)
        bus = self.bus = self.body
        joints = self._wheel_joints()
        self.wheel_qpos = np.array([model.jnt_qposadr[j] for j in joints])
        self.wheel_qvel = np.array([model.jnt_dofadr[j] for j in joints])
        axes = np.array([model.jnt_axis[j] for j in joints])
        for name, axis, want in zip(WHEELS, axes, np.eye(3)):
            if not np.allclose(axis, want):
                raise self.fail(f"joint {self.prefix + name!r} has axis ({', '.join(f'{a:.6g}' for a in axis)}); "
                                f"expected the bus {name[-1]} axis, axis=\"{' '.join(f'{a:g}' for a in want)}\" "
                                "(in a wheel body that is not rotated relative to the bus)")
        wheel_bodies = [model.jnt_bodyid[j] for j in joints]
        for b in wheel_bodies:
            if model.body_parentid[b] != bus or not np.allclose(model.body_iquat[b], [1, 0, 0, 0]):
                raise self.fail("wheel bodies must be children of 'bus' with axis-aligned inertia")
        #: wheel spin inertia I_s per axis [kg m^2]
        self.spin_inertia = np.array([model.body_inertia[b][i] for i, b in enumerate(wheel_bodies)])
        self.wheel_act = self.actuators(WHEELS)
        lag_types = (mujoco.mjtDyn.mjDYN_FILTER, mujoco.mjtDyn.mjDYN_FILTEREXACT)
        for name, a in zip(WHEELS, self.wheel_act):
            if int(model.actuator_dyntype[a]) not in {int(t) for t in lag_types}:
                dyn = mujoco.mjtDyn(int(model.actuator_dyntype[a])).name.removeprefix("mjDYN_").lower()
                raise self.fail(f"actuator {self.prefix + name!r} has dyntype={dyn!r}; a wheel actuator needs a "
                                "first-order lag: dyntype='filter' (exact to RK4 order under integrator='RK4') or "
                                "'filterexact' (exact under Euler/implicit), dynprm = tau_w [s]")
        self.act_adr = np.array([model.actuator_actadr[a] for a in self.wheel_act])
        self.dist_act = self.actuators(DISTURBANCES)
        self.wheel_tau = model.actuator_dynprm[self.wheel_act, 0].copy()
        self.torque_limit = model.actuator_ctrlrange[self.wheel_act].copy()

    # ---- model-level settings -------------------------------------------------------------
    def inertia(self) -> np.ndarray:
        """J of thesis eq 11 about the bus origin, bus frame, 3×3 [kg m²].

        Bus plus wheels, without the wheels' spin-axis inertia I_s (that part is carried by h_w).
        Computed from the compiled model, so it follows any change a scenario makes to masses and
        inertias.  Eq 11 treats the bus origin as the system centre of mass; the shipped model puts
        every centre of mass there.
        """
        m = self.model
        J = np.zeros((3, 3))
        wheel_bodies = [int(m.jnt_bodyid[j]) for j in self._wheel_joints()]
        for k, b in enumerate([self.bus] + wheel_bodies):
            frame = np.array([1.0, 0, 0, 0]) if b == self.bus else m.body_quat[b]
            origin = np.zeros(3) if b == self.bus else m.body_pos[b]
            R = _mat(frame) @ _mat(m.body_iquat[b])  # inertia frame → bus frame
            inertia = R @ np.diag(m.body_inertia[b]) @ R.T
            if b != self.bus:  # the wheel's spin inertia belongs to h_w, not to J
                a = np.eye(3)[k - 1]
                inertia -= self.spin_inertia[k - 1] * np.outer(a, a)
            c = origin + _mat(frame) @ m.body_ipos[b]  # centre of mass in the bus frame
            J += inertia + m.body_mass[b] * (c @ c * np.eye(3) - np.outer(c, c))
        return J

    def _wheel_joints(self):
        return [self.element(mujoco.mjtObj.mjOBJ_JOINT, w) for w in WHEELS]

    def set_inertia(self, J) -> None:
        """Make the plant's J (:meth:`inertia`) equal to ``J`` (3×3 symmetric, or 3 diagonal entries)
        by setting the bus body's own inertia (principal values and frame); the wheels are unchanged."""
        J = np.asarray(J, float)
        J = np.diag(J) if J.shape == (3,) else J
        current = self.inertia()
        R_bus = _mat(self.model.body_iquat[self.bus])
        bus_own = R_bus @ np.diag(self.model.body_inertia[self.bus]) @ R_bus.T
        target = J - (current - bus_own)  # what the bus body itself must carry
        vals, vecs = np.linalg.eigh(target)
        if vals.min() <= 0:
            raise ValueError(f"inertia {J.tolist()} leaves the bus body a non-positive inertia")
        if np.linalg.det(vecs) < 0:
            vecs[:, 0] = -vecs[:, 0]
        quat = np.empty(4)
        mujoco.mju_mat2Quat(quat, vecs.flatten())
        self.model.body_inertia[self.bus] = vals
        self.model.body_iquat[self.bus] = quat
        if not np.allclose(quat, [1, 0, 0, 0]):
            # The compiler flagged the bus's inertial frame as the body frame and its mass matrix
            # block as diagonal; neither holds for a rotated inertia, and MuJoCo trusts both flags.
            self.model.body_sameframe[self.bus] = mujoco.mjtSameFrame.mjSAMEFRAME_NONE
            self.model.body_simple[self.bus] = 0
            dofs = range(self.model.body_dofadr[self.bus], self.model.body_dofadr[self.bus] + self.model.body_dofnum[self.bus])
            self.model.dof_simplenum[list(dofs)] = 0

    def set_wheel_tau(self, tau: float) -> None:
        """Wheel lag time constant τ_w [s] for all three wheels."""
        self.model.actuator_dynprm[self.wheel_act, 0] = tau
        self.wheel_tau = self.model.actuator_dynprm[self.wheel_act, 0].copy()

    def set_torque_limit(self, limit: float) -> None:
        """Wheel torque limit ±``limit`` [N m] (enforced when the scenario's saturation is on)."""
        self.model.actuator_ctrlrange[self.wheel_act] = [-limit, limit]
        self.torque_limit = self.model.actuator_ctrlrange[self.wheel_act].copy()

    def scale_inertia(self, factors) -> None:
        """Make the plant's J (:meth:`inertia`) diag(factors) · J by changing the bus body's own
        inertia (a perturbed plant; controllers keep their nominal J).  Needs a diagonal J."""
        J = self.inertia()
        if not np.allclose(J, np.diag(np.diag(J)), atol=1e-12 * np.abs(J).max()):
            raise ValueError("inertia_scale needs a diagonal J about the bus axes")
        if not np.allclose(self.model.body_iquat[self.bus], [1, 0, 0, 0]):
            raise ValueError("inertia_scale needs the bus inertia aligned with the bus axes")
        others = np.diag(J) - self.model.body_inertia[self.bus]  # the wheels' transverse share
        self.model.body_inertia[self.bus] = np.asarray(factors, float) * np.diag(J) - others

    def apply_plant(self, plant: dict) -> None:
        """The scenario's [plant] table (the descriptor's ``plant`` keys): J, its per-axis scale, wheel lag, torque limit."""
        if plant.get("inertia") is not None:
            self.set_inertia(plant["inertia"])
        if plant.get("inertia_scale", [1.0, 1.0, 1.0]) != [1.0, 1.0, 1.0]:
            self.scale_inertia(plant["inertia_scale"])
        if plant.get("wheel_tau") is not None:
            self.set_wheel_tau(plant["wheel_tau"])
        if plant.get("torque_limit") is not None:
            self.set_torque_limit(plant["torque_limit"])

    def set_saturation(self, enabled: bool) -> None:
        """Enforce (or not) the model's wheel ctrlrange, the ±1 N m limit of thesis Table 1."""
        self.model.actuator_ctrllimited[self.wheel_act] = 1 if enabled else 0

    # ---- state ------------------------------------------------------------------------------
    def set_state(self, data, quat, omega, h_w=(0.0, 0.0, 0.0), hdot_w=(0.0, 0.0, 0.0)) -> None:
        """Place the bus at its model position (the origin, or its place in a scene) at rest, with
        attitude ``quat`` (w-first), body rate ``omega``, absolute wheel momentum ``h_w`` [N m s] and lag
        state ``ḣ_w`` [N m]; wheel angles zero.  Touches only this vehicle's entries of ``data``."""
        quat = np.asarray(quat, float)
        pos = slice(self.qpos_quat.start - 3, self.qpos_quat.start)
        data.qpos[pos] = self.model.qpos0[pos]
        data.qpos[self.wheel_qpos] = 0.0
        data.qvel[self.qvel_omega.start - 3:self.qvel_omega.start] = 0.0
        data.qpos[self.qpos_quat] = quat / np.linalg.norm(quat)
        omega = np.asarray(omega, float)
        data.qvel[self.qvel_omega] = omega
        data.qvel[self.wheel_qvel] = np.asarray(h_w, float) / self.spin_inertia - omega
        data.act[self.act_adr] = np.asarray(hdot_w, float)
        data.ctrl[self.wheel_act] = 0.0
        data.ctrl[self.dist_act] = 0.0
        mujoco.mj_forward(self.model, data)

    def quat(self, data) -> np.ndarray:
        return data.qpos[self.qpos_quat].copy()

    def omega(self, data) -> np.ndarray:
        return data.qvel[self.qvel_omega].copy()

    def wheel_speed(self, data) -> np.ndarray:
        """Hinge rates Ω_i relative to the bus [rad/s] (what a wheel tachometer reads)."""
        return data.qvel[self.wheel_qvel]

    def wheel_momentum(self, data) -> np.ndarray:
        """Absolute wheel spin momentum h_w [N m s], bus frame."""
        return self.spin_inertia * (data.qvel[self.qvel_omega] + data.qvel[self.wheel_qvel])

    def applied_torque(self, data) -> np.ndarray:
        """Torque the wheels put on the bus now, T_c = −ḣ_w = −act [N m]."""
        return -data.act[self.act_adr]

    def state(self, data, t: float) -> AttitudeState:
        return AttitudeState(t, self.quat(data), self.omega(data), self.wheel_momentum(data))

    #: signals :meth:`read` logs at every control sample → number of components
    SIGNALS = {"quat": 4, "omega": 3, "h_w": 3, "wheel_speed": 3, "torque_applied": 3}
    #: the controller's output: the desired body torque T [N m]
    COMMAND, COMMAND_WIDTH = "torque", 3
    #: error signals computed from the logged samples and the reference (:meth:`derived`)
    DERIVED = {"q_e": 3, "error_angle": 1, "omega_error": 3}
    #: scenario [initial] keys → (kind, default, doc)
    INITIAL = {
        "quat": ("quat", [1.0, 0.0, 0.0, 0.0], "attitude, w-first"),
        "omega": ("vec3", [0.0, 0.0, 0.0], "body rate [rad/s]"),
        "h_w": ("vec3", [0.0, 0.0, 0.0], "absolute wheel momentum [N m s]"),
    }
    #: signal → (entity path below /satellite, series names) in recordings
    ENTITIES = {
        "quat": ("attitude/quat", ["w", "x", "y", "z"]),
        "error_angle": ("attitude/error_angle", ["error angle [rad]"]),
        "q_e": ("attitude/q_e", ["q_e,x", "q_e,y", "q_e,z"]),
        "omega": ("rate/omega", ["ω_x", "ω_y", "ω_z"]),
        "omega_error": ("rate/omega_error", ["ω_e,x", "ω_e,y", "ω_e,z"]),
        "ref_quat": ("reference/quat", ["w_r", "x_r", "y_r", "z_r"]),
        "ref_omega": ("reference/omega", ["ω_r,x", "ω_r,y", "ω_r,z"]),
        "wheel_speed": ("wheels/speed", ["Ω_x", "Ω_y", "Ω_z"]),
        "h_w": ("wheels/momentum", ["h_w,x", "h_w,y", "h_w,z"]),
        "torque_demand": ("control/torque_demand", ["T_x demand", "T_y demand", "T_z demand"]),
        "torque_cmd": ("control/torque_cmd", ["T_x cmd", "T_y cmd", "T_z cmd"]),
        "torque_applied": ("control/torque_applied", ["T_x applied", "T_y applied", "T_z applied"]),
        "disturbance": ("disturbance", ["T_d,x", "T_d,y", "T_d,z"]),
    }
    #: default blueprint (see mjatt.blueprint): (origin below /satellite, title, contents); the thesis
    #: figure set, one unit per panel
    PANELS = [
        ("rate/omega", "angular velocity ω [rad/s]", None),
        ("attitude/quat", "quaternion q (w, x, y, z)", None),
        ("control", "torque: cmd light, applied [N m]", ["control/torque_cmd", "control/torque_applied"]),
        ("control/sliding", "sliding variable S", ["telemetry:sliding"]),
        ("attitude/error_angle", "attitude error [rad]", None),
        ("disturbance", "disturbance torque T_d [N m]", None),
    ]
    SIDE_PANELS = [("wheels/speed", "wheel speed Ω [rad/s]", None),
                   ("wheels/momentum", "wheel momentum h_w [N m s]", None)]
    #: 3-D views: no ground grid in space; a camera 3-4 spans away (the panels span 4.4 m)
    VIEW_3D = {"grid": False, "eye": ((5.0, -6.2, 3.4), (0.0, 0.0, 0.0))}

    def set_initial(self, data, initial: dict) -> None:
        """Scenario [initial] table (:attr:`INITIAL` keys) → :meth:`set_state`."""
        self.set_state(data, initial["quat"], initial["omega"], initial["h_w"])

    def limit(self, torque: np.ndarray) -> np.ndarray:
        """The body torque clipped to the wheel torque limit (when the scenario enforces saturation)."""
        return np.minimum(np.maximum(torque, self.torque_limit[:, 0]), self.torque_limit[:, 1])

    def derived(self, sig: dict, refs: dict, s: slice) -> dict[str, np.ndarray]:
        """Errors of thesis eq 16 for rows ``s``: q_e (vector part of the short-way q_er), the error
        angle [rad] and ω_e = ω_r − ω_s."""
        q_er = attitude_error(sig["quat"][s], refs["ref_quat"][s])
        return {"q_e": q_er[:, 1:], "error_angle": error_angle(q_er),
                "omega_error": refs["ref_omega"][s] - sig["omega"][s]}

    def bind(self, data, buffers: dict) -> None:
        """Views into ``data`` (attitude, rates, wheel speeds, lag states, controls) and the rows of the
        run's buffers, resolved once (see :meth:`FreeBodyAdapter.bind`)."""
        super().bind(data, buffers)
        v = self.view
        self._fast = None
        wheel, act = v(data.qvel, self.wheel_qvel), v(data.act, self.act_adr)
        ctrl_w, ctrl_d = v(data.ctrl, self.wheel_act), v(data.ctrl, self.dist_act)
        if all(x is not None for x in (wheel, act, ctrl_w, ctrl_d)):
            self._fast = (data.qpos[self.qpos_quat], data.qvel[self.qvel_omega], wheel, act, ctrl_w, ctrl_d,
                          *(buffers[s] for s in ("quat", "omega", "h_w", "wheel_speed", "torque_applied")))

    def read(self, data, t: float, buffers: dict[str, np.ndarray], k: int) -> AttitudeState:
        """The state at sample ``k`` (time ``t``); also writes row ``k`` of each :attr:`SIGNALS` buffer.

        Called once per control period by the runner.  The state's arrays are the buffer rows just
        written (laws read them, never write them).
        """
        fast = self._fast if data is self._data and buffers is self._buffers else None
        if fast is None:
            return self._read_general(data, t, buffers, k)
        q, w, wheel, act, _cw, _cd, bq, bw, bh, bs, ba = fast
        quat, omega, h_w = bq[k], bw[k], bh[k]
        quat[:] = q
        omega[:] = w
        np.multiply(self.spin_inertia, w + wheel, out=h_w)  # h_w,i = I_s (ω·a_i + Ω_i)
        bs[k] = wheel
        np.negative(act, out=ba[k])                          # T_c = −ḣ_w
        return AttitudeState(t, quat, omega, h_w)

    def _read_general(self, data, t, buffers, k) -> AttitudeState:
        quat = data.qpos[self.qpos_quat].copy()
        omega = data.qvel[self.qvel_omega].copy()
        h_w = self.wheel_momentum(data)
        buffers["quat"][k] = quat
        buffers["omega"][k] = omega
        buffers["h_w"][k] = h_w
        buffers["wheel_speed"][k] = data.qvel[self.wheel_qvel]
        buffers["torque_applied"][k] = -data.act[self.act_adr]
        return AttitudeState(t, quat, omega, h_w)

    # ---- commands ---------------------------------------------------------------------------
    def command(self, data, body_torque) -> None:
        """Send a desired body torque T [N m]: wheel ctrl = T_w = −T (:func:`wheel_command`)."""
        fast = self._fast if data is self._data else None
        if fast is None:
            data.ctrl[self.wheel_act] = wheel_command(body_torque)
        else:
            np.negative(body_torque, out=fast[4])  # = wheel_command(T), written in place

    def set_disturbance(self, data, torque_body) -> None:
        """External torque on the bus [N m], body frame."""
        fast = self._fast if data is self._data else None
        if fast is None:
            data.ctrl[self.dist_act] = torque_body
        else:
            fast[5][:] = torque_body
