"""Multirotor adapter: MjData ↔ :class:`mjatt.multirotor.QuadrotorState` and actuator commands for any
multirotor MJCF — ``models_xml/crazyflie.xml`` (paper 001) or a model of your own (docs/models.md, "Bring
your own model").  What the vehicle is comes from the compiled model (:mod:`mjatt.vehicles.crazyflie.geometry`).

Conventions, in one place:

* **Command** = the N actuator controls (ctrl): for the shipped model the four commanded rotor thrusts
  f_d [N], whose activation is the actual (lagged) thrust.  :meth:`limit` clips to the ctrlranges (only
  under ``saturation = true``; :meth:`command` sees every command).
* **State** (of the centre of mass, wherever it is in the body): position and velocity in the world frame
  (free joint qpos[0:3], qvel[0:3] moved from the body origin to the CoM), attitude w-first body → world,
  body rate (qvel[3:6]).
* **Wrench**: ``mixer`` = the 4×N allocation B from the actuators' sites and gears about the CoM:
  [U1 (total thrust), U2, U3, U4 (body moments)] = B u — eq 4 of the paper on the shipped model, bit for bit.
* **Disturbances** are body-frame moments on ``disturbance_x/y/z`` when the model has them (site ``imu``),
  else a world-frame torque in ``xfrc_applied`` of the body, held over the control period.
* **Envelope**: :meth:`envelope` ends a run whose vehicle leaves the scenario's ``[limits]``.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from mjatt.controllers.quadrotor import quat_to_euler_zyx
from mjatt.errors import ModelError
from mjatt.multirotor import QuadrotorState, hover_controls
from mjatt.vehicles.base import FreeBodyAdapter
from mjatt.vehicles.crazyflie.envelope import envelope_measures, outside_envelope
from mjatt.vehicles.crazyflie.geometry import law_model, multirotor_from_model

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
    #: signal → unit of each component (SI; "—" for a dimensionless value): docs/recordings.md
    UNITS = {
        "pos": "m (world)", "ref_pos": "m", "pos_error": "m", "vel": "m/s (world)", "ref_vel": "m/s",
        "ref_acc": "m/s²", "ref_yaw": "rad", "ref_yaw_rate": "rad/s", "ref_yaw_acc": "rad/s²",
        "quat": "— (unit quaternion, body → world)", "euler": "rad", "tilt": "rad", "yaw_error": "rad",
        "omega": "rad/s (body frame)", "thrust_demand": "N", "thrust_cmd": "N (after the limit, held)",
        "thrust_applied": "N (lagged thrust)", "wrench_cmd": "N, N m, N m, N m", "disturbance": "N m (body frame)",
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

    def __init__(self, model: mujoco.MjModel, prefix: str = "", name: str | None = None, parts: dict | None = None):
        """``prefix``: the name prefix of a vehicle attached into a scene; ``name``: its name in recordings;
        ``parts``: the scenario's explicit name map (``body``, ``actuators``) for a model whose structure is
        ambiguous (default: found by structure, see :mod:`mjatt.vehicles.crazyflie.geometry`)."""
        parts = parts or {}
        self.BODY = parts.get("body") or self._find_body(model, prefix)
        super().__init__(model, prefix, name)
        try:
            rotor = self.rotor = multirotor_from_model(model, self.body, prefix, self.vehicle, parts.get("actuators"))
        except ModelError as e:
            hint = self._other_vehicle() if "no actuator acts" in str(e) else ""
            raise ModelError(str(e) + hint) from None
        self.rotor_act = rotor.actuators
        self.act_adr = rotor.lag[rotor.lag >= 0]
        self.lagged = bool(np.all(rotor.lag >= 0))
        self.dist_act = rotor.disturbance
        self.thrust_range = rotor.ctrl_range.copy()
        self.mass = rotor.mass
        self.gravity = rotor.gravity
        self.mixer = rotor.allocation
        self.com = rotor.com
        #: the description the laws are designed for: the model as compiled, before any [plant] change
        self.law_model = law_model(rotor)
        self.published = self.law_model.published is not None
        self.notes = self._model_notes()
        n = rotor.n
        if n != 4 or rotor.names != ROTORS:  # the tables of a model that is not four rotors named rotor1..4
            self.SIGNALS = {**type(self).SIGNALS, "thrust_applied": n}
            self.COMMAND_WIDTH = n
            self.ENTITIES = dict(type(self).ENTITIES)
            for sig, what in (("thrust_demand", "demand"), ("thrust_cmd", "cmd"), ("thrust_applied", "applied")):
                self.ENTITIES[sig] = (self.ENTITIES[sig][0], [f"{a} {what}" for a in rotor.names])

    @staticmethod
    def _find_body(model, prefix: str) -> str:
        """The vehicle body: ``crazyflie`` if the model has it (the shipped name), else the one free-jointed
        body (below ``prefix``) that carries actuators."""
        if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, prefix + CrazyflieAdapter.BODY) >= 0:
            return CrazyflieAdapter.BODY
        free = sorted({int(model.jnt_bodyid[j]) for j in range(model.njnt)
                       if int(model.jnt_type[j]) == int(mujoco.mjtJoint.mjJNT_FREE)})
        names = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, b) or "" for b in free]
        found = [(b, n) for b, n in zip(free, names) if n.startswith(prefix)]
        acted = {int(model.site_bodyid[model.actuator_trnid[a, 0]]) for a in range(model.nu)
                 if int(model.actuator_trntype[a]) == int(mujoco.mjtTrn.mjTRN_SITE)}
        with_actuators = [(b, n) for b, n in found if b in acted]
        pick = with_actuators if with_actuators else found
        if len(pick) == 1 and pick[0][1]:
            return pick[0][1].removeprefix(prefix)
        if not pick:
            raise ModelError("crazyflie model: no free-jointed body (a multirotor is a body with a free joint and "
                             "actuators on its sites; see docs/models.md)")
        raise ModelError(f"crazyflie model: {len(pick)} free-jointed bodies could be the vehicle "
                         f"({', '.join(repr(n) for _, n in pick)}): name one with parts.body")

    def _model_notes(self) -> list[str]:
        """One line each for what a careful user would want to know before the run."""
        m, r, notes = self.model, self.rotor, []
        if np.any(self.com):
            notes.append(f"the centre of mass is {np.round(self.com, 4).tolist()} m from the origin of body "
                         f"{self.BODY!r}: positions and velocities are those of the CoM")
        if m.opt.density > 0 or m.opt.viscosity > 0:
            notes.append(f"the model has air (density {m.opt.density:g} kg/m³, viscosity {m.opt.viscosity:g} Pa s): "
                         "MuJoCo applies fluid forces the laws do not model")
        idle = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_ACTUATOR, a) or f"#{a}" for a in range(m.nu)
                if a not in set(r.actuators.tolist()) | set(r.disturbance.tolist())
                and (not self.prefix or (mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_ACTUATOR, a) or "").startswith(self.prefix))]
        if idle:
            notes.append(f"actuator(s) {', '.join(map(repr, idle))} act on nothing this vehicle commands: they stay at 0")
        if not self.published:
            notes.append(f"flying the model's own {r.n}-actuator allocation ({', '.join(r.names)}), mass "
                         f"{r.mass:.6g} kg, inertia and thrust range from the compiled MJCF")
        return notes

    def hover_range(self) -> tuple[float, float]:
        """The collective thrust [N] the actuators can give within their ranges (Σ of each one's extremes)."""
        b = self.mixer[0]
        ends = b[:, None] * self.thrust_range
        with np.errstate(invalid="ignore"):
            ends = np.where(b[:, None] == 0, 0.0, ends)
        return float(ends.min(axis=1).sum()), float(ends.max(axis=1).sum())

    # ---- model-level settings --------------------------------------------------------------
    def set_saturation(self, enabled: bool) -> None:
        """Enforce (or not) the actuators' ranges in MuJoCo (those the model gives a range).  With the ranges
        enforced, a vehicle whose hover thrust m g lies outside what its actuators can give is refused."""
        has_range = np.all(np.isfinite(self.thrust_range), axis=1)
        self.model.actuator_ctrllimited[self.rotor_act[has_range]] = 1 if enabled else 0
        lo, hi = self.hover_range()
        weight = self.mass * self.gravity
        if not lo <= weight <= hi:
            what = (f"hover needs m g = {weight:.6g} N of thrust, outside the {lo:.6g} to {hi:.6g} N its actuators "
                    f"({', '.join(self.rotor.names)}) can give together")
            if enabled:
                raise self.fail(what + " (saturation = true enforces their ranges)")
            self.notes.append("warning: " + what + "; saturation = false lets MuJoCo apply any control")

    def hover_thrust(self) -> np.ndarray:
        """Each actuator's control at hover: m g / 4 on the paper's vehicle, else the minimum-norm solution of
        B u = [m g, 0, 0, 0]."""
        if self.published:
            return np.full(4, self.mass * self.gravity / 4.0)
        return hover_controls(self.law_model)

    # ---- state -----------------------------------------------------------------------------------
    def set_initial(self, data, initial: dict) -> None:
        """Scenario [initial] (world-frame position of the CoM) → this vehicle's entries of ``data`` only."""
        q = np.asarray(initial["quat"], float)
        q = q / np.linalg.norm(q)
        data.qpos[self.qpos_quat] = q
        data.qvel[self.qvel_omega] = initial["omega"]
        if np.any(self.com):  # the free joint moves the body origin: CoM − R c, and v_CoM − R (ω × c)
            R = _rotation(q)
            data.qpos[self.qpos_pos] = np.asarray(initial["pos"], float) - R @ self.com
            data.qvel[self.qvel_vel] = np.asarray(initial["vel"], float) - R @ np.cross(initial["omega"], self.com)
        else:
            data.qpos[self.qpos_pos] = initial["pos"]
            data.qvel[self.qvel_vel] = initial["vel"]
        thrust = initial.get("thrust")
        u0 = self.hover_thrust() if thrust is None else np.asarray(thrust, float)
        if u0.shape != (self.rotor.n,):
            raise self.fail(f"initial.thrust has {u0.size} values; the model has {self.rotor.n} actuators")
        lagged = self.rotor.lag >= 0
        data.act[self.rotor.lag[lagged]] = u0[lagged] / self.rotor_gain[lagged]
        data.ctrl[self.dist_act] = 0.0
        data.ctrl[self.rotor_act] = u0
        mujoco.mj_forward(self.model, data)

    @property
    def rotor_gain(self) -> np.ndarray:
        return self.model.actuator_gainprm[self.rotor_act, 0]

    def bind(self, data, buffers: dict) -> None:
        """Views into ``data`` and the run's buffers, resolved once (see :meth:`FreeBodyAdapter.bind`)."""
        super().bind(data, buffers)
        self._fast = None
        if not self.lagged or np.any(self.com) or not np.all(self.rotor_gain == 1.0):
            return  # the general path of read()
        act, ctrl = self.view(data.act, self.act_adr), self.view(data.ctrl, self.rotor_act)
        dist = self.view(data.ctrl, self.dist_act)
        if act is not None and ctrl is not None and dist is not None:
            self._fast = (data.qpos[self.qpos_pos], data.qpos[self.qpos_quat], data.qvel[self.qvel_vel],
                          data.qvel[self.qvel_omega], act, ctrl, dist,
                          *(buffers[s] for s in ("pos", "vel", "quat", "omega", "thrust_applied")))

    def read(self, data, t: float, buffers: dict, k: int) -> QuadrotorState:
        """The state at sample ``k`` (of the CoM); writes row ``k`` of each :attr:`SIGNALS` buffer (the
        state's arrays are those rows)."""
        fast = self._fast if data is self._data and buffers is self._buffers else None
        if fast is None:
            pos, quat = data.qpos[self.qpos_pos].copy(), data.qpos[self.qpos_quat].copy()
            vel, omega = data.qvel[self.qvel_vel].copy(), data.qvel[self.qvel_omega].copy()
            if np.any(self.com):
                R = _rotation(quat)
                pos, vel = pos + R @ self.com, vel + R @ np.cross(omega, self.com)
            buffers["pos"][k], buffers["vel"][k], buffers["quat"][k], buffers["omega"][k] = pos, vel, quat, omega
            buffers["thrust_applied"][k] = self.applied(data)
            return QuadrotorState(t, pos, vel, quat, omega)
        p, q, v, w, act, _ctrl, _dist, bp, bv, bq, bw, ba = fast
        pos, vel, quat, omega = bp[k], bv[k], bq[k], bw[k]
        pos[:], vel[:], quat[:], omega[:] = p, v, q, w
        ba[k] = act
        return QuadrotorState(t, pos, vel, quat, omega)

    def applied(self, data) -> np.ndarray:
        """Each actuator's scalar output now: gain × the lag state, or gain × the (range-clipped) control."""
        lag, gain = self.rotor.lag, self.rotor_gain
        u = data.ctrl[self.rotor_act].copy()
        limited = self.model.actuator_ctrllimited[self.rotor_act].astype(bool)
        u[limited] = np.clip(u[limited], self.thrust_range[limited, 0], self.thrust_range[limited, 1])
        u[lag >= 0] = data.act[lag[lag >= 0]]
        return gain * u

    # ---- commands -----------------------------------------------------------------------------------
    def limit(self, thrust: np.ndarray) -> np.ndarray:
        """The actuators' ranges (called by the runner only when the scenario sets ``saturation = true``;
        the hook that sees every command is :meth:`command`)."""
        return np.minimum(np.maximum(thrust, self.thrust_range[:, 0]), self.thrust_range[:, 1])

    def command(self, data, thrust) -> None:
        """Every command the law gives, after :meth:`limit` (if any), held over the control period."""
        if self._fast is not None and data is self._data:
            self._fast[5][:] = thrust
        else:
            data.ctrl[self.rotor_act] = thrust

    def compiled_periods(self, run, m, d, steps: int, qpos, bad_warnings):
        """A run's control periods in one compiled loop (:mod:`mjatt.vehicles.crazyflie.compiled_loop`), or
        None where that does not cover the run (see :func:`mjatt.runner.compiled_periods`)."""
        from mjatt.vehicles.crazyflie.compiled_loop import periods

        return periods(run, m, d, steps, qpos, bad_warnings)

    def batch_io(self, adapters, arrays, buffers):
        """Read/limit/command/envelope of a batch of these vehicles at once (:mod:`mjatt.batch`), or None
        where the vehicle has no single-run fast path (the batch then reads and commands each case alone)."""
        from mjatt.vehicles.crazyflie.batch_io import RotorBatch

        return RotorBatch.of(adapters, arrays, buffers)

    def set_disturbance(self, data, moment_body) -> None:
        """Body-frame moment: on the disturbance actuators when the model has them, else as the world-frame
        torque R d in ``xfrc_applied`` of the vehicle body (held over the control period, so it does not turn
        with the body within the period as the actuators' does)."""
        if self._fast is not None and data is self._data:
            self._fast[6][:] = moment_body
        elif len(self.dist_act):
            data.ctrl[self.dist_act] = moment_body
        else:
            data.xfrc_applied[self.body, 3:] = _rotation(data.qpos[self.qpos_quat]) @ np.asarray(moment_body, float)

    # ---- the envelope ----------------------------------------------------------------------------------
    def envelope(self, limits: dict, refs: dict):
        """The check the runner makes after each control period ('' or why the vehicle left its envelope):
        the CoM's distance from the reference position (``limits.max_position_error``), its height
        (``limits.floor``, world z) and the tilt of body z from world z (``limits.max_tilt``)."""
        bound, floor, tilt = limits["max_position_error"], limits["floor"], limits["max_tilt"]
        min_cos = math.cos(tilt)
        ref = refs["ref_pos"]
        off_origin = bool(np.any(self.com))  # once: the check runs after every control period

        def check(data, k: int) -> str:
            x, y, z = data.qpos[self.qpos_pos].tolist()
            qw, qx, qy, qz = data.qpos[self.qpos_quat].tolist()
            if off_origin:
                x, y, z = (np.array([x, y, z]) + _rotation([qw, qx, qy, qz]) @ self.com).tolist()
            rx, ry, rz = ref[k].tolist()
            if not outside_envelope(x, y, z, qw, qx, qy, qz, rx, ry, rz, bound * bound, floor, min_cos):
                return ""
            e2, cos_tilt = envelope_measures(x, y, z, qw, qx, qy, qz, rx, ry, rz)
            if not e2 <= bound * bound:
                return (f"position error {math.sqrt(e2):.3g} m exceeds limits.max_position_error = {bound:g} m "
                        f"(CoM at z = {z:.3g} m)")
            if not z >= floor:
                return f"the CoM at z = {z:.3g} m is below limits.floor = {floor:g} m"
            return (f"tilt {math.degrees(math.acos(max(-1.0, min(1.0, cos_tilt)))):.3g} deg exceeds limits.max_tilt "
                    f"= {tilt:g} rad")

        return check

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


def _rotation(q) -> np.ndarray:
    """Body → world rotation of a w-first quaternion (normalised as MuJoCo does)."""
    R = np.empty(9)
    mujoco.mju_quat2Mat(R, np.asarray(q, float) / np.linalg.norm(q))
    return R.reshape(3, 3)

