"""Satellite adapter: MjData ↔ typed state and body-torque commands for a wheeled spacecraft MJCF.

What a spacecraft model is (found by structure, not by names; docs/models.md): a free-jointed **bus**
body and N ≥ 1 **wheels** — hinge joints on bodies below the bus, each driven by an actuator that acts on
that joint (trntype joint, a torque motor: gaintype fixed, biastype none).  Every wheel axis is read in the
bus frame by composing the body frames from the wheel body up to the bus; the axes must span the three
bus axes.  Names are defaults, not requirements: a body ``bus`` is the bus if there is one (else the one
free body with wheels), every such actuator is a wheel; ``[plant] bus``, ``wheels`` and
``disturbance_actuators`` name the parts of an ambiguous model (and can leave wheels out: a warning names
any actuator nothing commands).

The one place for the satellite's conventions:

* **Torque sign and allocation.**  A controller designs the body torque T.  The wheel commands are
  ``u = −B⁺ T`` (:func:`wheel_command`, :mod:`mjatt.vehicles.satellite.allocation`), B the 3 × N torque
  map (axes × gear × gain); for the thesis's triad B = I and ``T_w = −T``: the motor pushes the rotor
  with T_w, the rotor pushes the bus with −T_w, and after the lag the bus feels T_c = −ḣ_w (thesis eq 6,
  9, 10).
* **Wheel momentum.**  ``h_i = I_s,i (ω·a_i + Ω_i)``, the absolute spin momentum of wheel i about its axis
  a_i, with Ω_i the hinge rate relative to the bus and I_s,i = a_iᵀ I_i a_i its inertia about the axis.  The
  state the laws read carries the bus-frame sum ``h_w = Σ a_i h_i`` (= the three wheel momenta for the
  triad), the h_w of thesis eq 11 when J excludes the wheels' spin inertia (see the model file header).
* **Applied torque.**  A lagged wheel's activation is its motor torque (``dyntype`` filter or filterexact);
  a plain motor (no dyntype) applies its command at once.  The bus feels ``T_c = −B f`` (f: activations or
  commands), for the triad ``−act``.
* **Disturbances** are body-frame torques on the actuators ``disturbance_x/y/z`` (site ``imu``, whose frame
  is the bus frame), so MuJoCo re-evaluates them in the body frame at every RK4 stage.  A model without
  them gets the torque as ``qfrc_applied`` on the free joint's rotational dofs, whose generalised force is
  the body-frame torque (MuJoCo's free-joint angular velocity is in the body frame): held constant in the
  body frame over the period exactly as the site actuator is, with no rotation into the world frame.
"""

from __future__ import annotations

import warnings

import mujoco
import numpy as np

from mjatt.errors import ModelError
from mjatt.rotations import attitude_error, error_angle
from mjatt.schema import suggest
from mjatt.vehicles.base import FreeBodyAdapter
from mjatt.vehicles.satellite.allocation import Allocation
from mjatt.vehicles.satellite.state import AttitudeState

__all__ = ["SatelliteAdapter", "SpacecraftWarning", "wheel_command", "WHEELS", "DISTURBANCES"]

#: the default names (docs/models.md): the shipped model's wheels and disturbance actuators
WHEELS = ("wheel_x", "wheel_y", "wheel_z")
DISTURBANCES = ("disturbance_x", "disturbance_y", "disturbance_z")
_LAGS = {int(mujoco.mjtDyn.mjDYN_FILTER), int(mujoco.mjtDyn.mjDYN_FILTEREXACT)}


class _AmbiguousBus(ModelError):
    """More than one free body carries wheels: only a name map can say which is the bus."""


class SpacecraftWarning(UserWarning):
    """Something in a spacecraft model the laws do not account for (the run goes on)."""


def wheel_command(body_torque: np.ndarray, allocation: Allocation | None = None) -> np.ndarray:
    """Wheel motor commands for a desired body torque: ``T_w = −T`` (thesis eq 10) for the triad, ``−B⁺ T``
    for the wheel array ``allocation``."""
    if allocation is None:
        return -np.asarray(body_torque, dtype=float)
    return allocation.command(body_torque)


def _mat(quat) -> np.ndarray:
    R = np.empty(9)
    mujoco.mju_quat2Mat(R, np.asarray(quat, float))
    return R.reshape(3, 3)


class SatelliteAdapter(FreeBodyAdapter):
    """Reads and writes a spacecraft model's MjData (the structure: the module docstring, docs/models.md).

    Args:
        model: a compiled ``MjModel``.
        prefix: the name prefix of a vehicle attached into a scene (e.g. ``"sat3/"``).
        name: the vehicle's name in recordings (default ``"satellite"``).
        parts: a name map ``{"bus": body, "wheels": [actuators], "disturbance_actuators": [3 actuators or
            none]}`` for models whose structure is ambiguous (the scenario's ``[plant]`` keys).
    """

    name = "satellite"
    BODY = "bus"
    PART_KEYS = ("bus", "wheels", "disturbance_actuators")

    def __init__(self, model: mujoco.MjModel, prefix: str = "", name: str | None = None, parts: dict | None = None):
        self._init_args = (model, prefix, name)
        self.parts = {k: v for k, v in (parts or {}).items() if k in self.PART_KEYS and v is not None}
        self.wheel_saturation = getattr(self, "wheel_saturation", "auto")
        self._saturation = getattr(self, "_saturation", None)
        self.model, self.prefix = model, prefix
        self.vehicle = type(self).name
        self._unresolved = None
        try:
            self.BODY = self._find_bus()
        except _AmbiguousBus as e:
            if self.parts:
                raise
            self._unresolved = e  # the scenario's [plant] bus may resolve it (apply_plant); else raised on use
            return
        self._build(name)

    def _build(self, name) -> None:
        m = self.model
        super().__init__(m, self.prefix, name)
        bus = self.bus = self.body
        self.wheel_act = self._find_wheels()
        self.wheel_names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_ACTUATOR, a) or f"#{a}" for a in self.wheel_act]
        joints = [int(m.actuator_trnid[a, 0]) for a in self.wheel_act]
        self.wheel_joints = joints
        self.wheel_bodies = [int(m.jnt_bodyid[j]) for j in joints]
        self.wheel_qpos = np.array([m.jnt_qposadr[j] for j in joints])
        self.wheel_qvel = np.array([m.jnt_dofadr[j] for j in joints])
        frames = [self._frame_in_bus(b) for b in self.wheel_bodies]
        #: wheel spin axes a_i in the bus frame, 3 × N (composed through every body frame up to the bus)
        self.axes = np.array([R @ m.jnt_axis[j] for (R, _), j in zip(frames, joints)]).T
        #: wheel spin inertia I_s,i = a_iᵀ I_i a_i about each wheel's axis [kg m²]
        self.spin_inertia = np.array([self._spin_inertia(b, m.jnt_axis[j]) for b, j in zip(self.wheel_bodies, joints)])
        for a, label in zip(self.wheel_act, self.wheel_names):
            if int(m.actuator_gaintype[a]) != int(mujoco.mjtGain.mjGAIN_FIXED) or \
                    int(m.actuator_biastype[a]) != int(mujoco.mjtBias.mjBIAS_NONE):
                raise self.fail(f"actuator {label!r} drives a wheel but is not a torque motor: a wheel actuator needs "
                                "gaintype='fixed' and biastype='none' (<motor> or <general> with those)")
            dyn = int(m.actuator_dyntype[a])
            if dyn != int(mujoco.mjtDyn.mjDYN_NONE) and dyn not in _LAGS:
                name_ = mujoco.mjtDyn(dyn).name.removeprefix("mjDYN_").lower()
                raise self.fail(f"actuator {label!r} has dyntype={name_!r}; a wheel actuator is a plain motor (no "
                                "dyntype: no lag) or has a first-order lag: dyntype='filter' (exact to RK4 order under "
                                "integrator='RK4') or 'filterexact' (exact under Euler/implicit), dynprm = tau_w [s]")
        #: per wheel: True if its actuator has a first-order lag (its activation is the motor torque)
        self.lagged = np.array([int(m.actuator_dyntype[a]) in _LAGS for a in self.wheel_act])
        self.act_adr = np.array([m.actuator_actadr[a] for a in self.wheel_act])
        scale = np.array([m.actuator_gear[a, 0] * m.actuator_gainprm[a, 0] for a in self.wheel_act])
        try:
            self.allocation = Allocation(self.axes * scale, self.wheel_names)
        except ValueError as e:
            raise self.fail(str(e)) from None
        #: the thesis's triad: wheels along the bus x, y, z in that order, unit gear and gain, all lagged
        self.triad = self.allocation.identity and bool(self.lagged.all())
        self.dist_act = self._find_disturbances()
        self.wheel_tau = np.where(self.lagged, m.actuator_dynprm[self.wheel_act, 0], 0.0)
        self.torque_limit = m.actuator_ctrlrange[self.wheel_act].copy()
        self._tables()
        self._warn_unmodelled(bus)
        if self._saturation is not None:
            self.set_saturation(self._saturation)

    # ---- structure ----------------------------------------------------------------------------
    def _names(self, kind) -> list[str]:
        n = {mujoco.mjtObj.mjOBJ_BODY: self.model.nbody, mujoco.mjtObj.mjOBJ_ACTUATOR: self.model.nu}[kind]
        out = [mujoco.mj_id2name(self.model, kind, i) or "" for i in range(n)]
        return [s.removeprefix(self.prefix) for s in out if s.startswith(self.prefix)]

    def _find_bus(self) -> str:
        """The bus's name (without prefix): the map's, else a body 'bus', else the one free body with wheels."""
        m = self.model
        if "bus" in self.parts:
            want = self.parts["bus"]
            if mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, self.prefix + want) < 0:
                raise self.fail(f"[plant] bus = {want!r}: no body of that name"
                                f"{suggest(want, self._names(mujoco.mjtObj.mjOBJ_BODY))}")
            return want
        if mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, self.prefix + self.BODY) >= 0:
            return type(self).BODY
        free = [b for b in range(1, m.nbody) if any(m.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE for j in
                                                    range(m.body_jntadr[b], m.body_jntadr[b] + m.body_jntnum[b]))]
        with_wheels = [b for b in free if self._wheel_actuators(b)]
        labels = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, b) or f"#{b}" for b in with_wheels]
        labels = [s for s in labels if s.startswith(self.prefix)]
        if len(labels) == 1:
            return labels[0].removeprefix(self.prefix)
        if not labels:
            raise self.fail(f"no body named {self.prefix + self.BODY!r} and no free-jointed body with hinge-jointed, "
                            "actuated wheels below it (a spacecraft needs one; see docs/models.md)" + self._other_vehicle())
        raise _AmbiguousBus(f"{self.vehicle} model: cannot tell which body is the bus (free bodies with wheels: "
                            f"{', '.join(map(repr, labels))}); name it: [plant] bus = 'NAME' (or call it 'bus')")

    def _descends(self, b: int, ancestor: int) -> bool:
        while b > 0:
            b = int(self.model.body_parentid[b])
            if b == ancestor:
                return True
        return False

    def _wheel_actuators(self, bus: int) -> list[int]:
        """Actuators that drive a hinge joint on a body below ``bus`` (in actuator order)."""
        m = self.model
        return [a for a in range(m.nu) if int(m.actuator_trntype[a]) == int(mujoco.mjtTrn.mjTRN_JOINT)
                and m.jnt_type[m.actuator_trnid[a, 0]] == mujoco.mjtJoint.mjJNT_HINGE
                and self._descends(int(m.jnt_bodyid[m.actuator_trnid[a, 0]]), bus)]

    def _find_wheels(self) -> np.ndarray:
        found = self._wheel_actuators(self.body)
        if "wheels" not in self.parts:
            if not found:
                raise self.fail(f"body {self.prefix + self.BODY!r} has no wheels: a spacecraft needs hinge joints on "
                                "bodies below the bus, each driven by an actuator on that joint (docs/models.md)")
            return np.array(found)
        names = {mujoco.mj_id2name(self.model, mujoco.mjtObj.mjOBJ_ACTUATOR, a): a for a in found}
        out = []
        for w in self.parts["wheels"]:
            if self.prefix + w not in names:
                wheels = [n.removeprefix(self.prefix) for n in names]
                raise self.fail(f"[plant] wheels: {w!r} is not a wheel actuator{suggest(w, wheels)}; the wheels "
                                f"(actuators on hinge joints below {self.prefix + self.BODY!r}): {', '.join(wheels) or 'none'}")
            out.append(names[self.prefix + w])
        if not out:
            raise self.fail("[plant] wheels = []: a spacecraft needs at least one wheel")
        return np.array(out)

    def _find_disturbances(self) -> np.ndarray | None:
        """The three disturbance actuators (x, y, z about the bus axes), or None: qfrc_applied instead."""
        names = self.parts.get("disturbance_actuators")
        if names is None:
            have = [mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_ACTUATOR, self.prefix + n) >= 0
                    for n in DISTURBANCES]
            if not any(have):
                return None
            names = DISTURBANCES
        if len(names) == 0:
            return None
        if len(names) != 3:
            raise self.fail(f"[plant] disturbance_actuators = {list(names)!r}: expected 3 actuators (torque about "
                            "the bus x, y, z) or [] (apply disturbances as forces on the bus)")
        return self.actuators(names)

    def _frame_in_bus(self, b: int) -> tuple[np.ndarray, np.ndarray]:
        """(rotation, origin) of body ``b``'s frame in the bus frame, composed through its ancestors."""
        m = self.model
        chain = []
        while b != self.bus:
            chain.append(b)
            b = int(m.body_parentid[b])
        R, p = np.eye(3), np.zeros(3)
        for c in reversed(chain):
            p = p + R @ m.body_pos[c]
            R = R @ _mat(m.body_quat[c])
        return R, p

    def _body_inertia(self, b: int) -> np.ndarray:
        """Body ``b``'s inertia tensor in its own body frame [kg m²]."""
        R = _mat(self.model.body_iquat[b])
        return R @ np.diag(self.model.body_inertia[b]) @ R.T

    def _spin_inertia(self, b: int, axis) -> float:
        a = np.asarray(axis, float)
        return float(a @ self._body_inertia(b) @ a)

    def _subtree(self) -> list[int]:
        return [self.bus] + [b for b in range(self.model.nbody) if self._descends(b, self.bus)]

    def _tables(self) -> None:
        """Logged signals and their series for this wheel array (the class tables for the thesis's triad)."""
        n = len(self.wheel_act)
        self.SIGNALS, self.ENTITIES = type(self).SIGNALS, type(self).ENTITIES
        if self.triad and self.wheel_names == [self.prefix + w for w in WHEELS]:
            return
        labels = [w.removeprefix(self.prefix) for w in self.wheel_names]
        self.SIGNALS = dict(type(self).SIGNALS, wheel_speed=n)
        self.ENTITIES = dict(type(self).ENTITIES, wheel_speed=("wheels/speed", [f"Ω {w}" for w in labels]))

    def _warn_unmodelled(self, bus: int) -> None:
        """Warnings about what the laws do not model: idle actuators, a centre of mass off the bus origin, air."""
        m = self.model
        used = set(self.wheel_act.tolist()) | (set(self.dist_act.tolist()) if self.dist_act is not None else set())
        idle = [(mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_ACTUATOR, a) or f"#{a}") for a in range(m.nu) if a not in used]
        idle = [s for s in idle if s.startswith(self.prefix)]
        if idle:
            warnings.warn(f"{self.vehicle} model: nothing commands actuator(s) {', '.join(map(repr, idle))} (not in "
                          "the wheel set the allocation uses, nor disturbance actuators): they stay at zero",
                          SpacecraftWarning, stacklevel=3)
        c = self.centre_of_mass()
        if np.linalg.norm(c) > 1e-9:
            warnings.warn(f"{self.vehicle} model: the centre of mass is ({', '.join(f'{x:.4g}' for x in c)}) m from the "
                          f"bus origin: the state is reported at the bus origin (attitude and body rates are the bus "
                          "frame's, the same at every point of the bus); J is taken about the centre of mass",
                          SpacecraftWarning, stacklevel=3)
        if m.opt.density != 0 or m.opt.viscosity != 0:
            warnings.warn(f"{self.vehicle} model: opt.density = {m.opt.density:g}, opt.viscosity = {m.opt.viscosity:g}: "
                          "MuJoCo applies drag the laws do not model", SpacecraftWarning, stacklevel=3)

    def _resolved(self) -> None:
        if self._unresolved is not None:
            raise self._unresolved

    # ---- model-level settings -------------------------------------------------------------
    def centre_of_mass(self) -> np.ndarray:
        """The spacecraft's centre of mass in the bus frame [m] (bus and everything below it)."""
        m = self.model
        total, moment = 0.0, np.zeros(3)
        for b in self._subtree():
            R, p = self._frame_in_bus(b)
            total += m.body_mass[b]
            moment += m.body_mass[b] * (p + R @ m.body_ipos[b])
        return moment / total

    def inertia(self) -> np.ndarray:
        """J of thesis eq 11 about the spacecraft's centre of mass, bus frame, 3×3 [kg m²].

        Bus, wheels and every other body below the bus, without the wheels' spin-axis inertia I_s a aᵀ
        (that part is carried by h_w).  Computed from the compiled model, so it follows any change a
        scenario makes to masses and inertias.  The shipped model puts every centre of mass at the bus
        origin, so J is about the origin there.
        """
        m = self.model
        J = np.zeros((3, 3))
        com = self.centre_of_mass()
        spin = {b: (self.spin_inertia[k], self.axes[:, k]) for k, b in enumerate(self.wheel_bodies)}
        for b in self._subtree():
            frame, origin = self._frame_in_bus(b)
            R = frame @ _mat(m.body_iquat[b])  # inertia frame → bus frame
            inertia = R @ np.diag(m.body_inertia[b]) @ R.T
            if b in spin:  # the wheel's spin inertia belongs to h_w, not to J
                I_s, a = spin[b]
                inertia -= I_s * np.outer(a, a)
            c = origin + frame @ m.body_ipos[b] - com  # centre of mass relative to the spacecraft's
            J += inertia + m.body_mass[b] * (c @ c * np.eye(3) - np.outer(c, c))
        return J

    def _wheel_joints(self):
        return self.wheel_joints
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
        """Wheel lag time constant τ_w [s] for every lagged wheel."""
        lagged = self.wheel_act[self.lagged]
        self.model.actuator_dynprm[lagged, 0] = tau
        self.wheel_tau = np.where(self.lagged, self.model.actuator_dynprm[self.wheel_act, 0], 0.0)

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
        """The scenario's [plant] table (the descriptor's ``plant`` keys): the name map (bus, wheels,
        disturbance actuators), the saturation rule, J, its per-axis scale, wheel lag, torque limit."""
        parts = {k: plant[k] for k in self.PART_KEYS if plant.get(k) is not None}
        self.wheel_saturation = plant.get("wheel_saturation", "auto")
        if parts:
            model, prefix, name = self._init_args
            self.__init__(model, prefix, name, parts=parts)
        self._resolved()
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
        self._saturation = enabled
        if self._unresolved is None:
            self.model.actuator_ctrllimited[self.wheel_act] = 1 if enabled else 0

    # ---- state ------------------------------------------------------------------------------
    def set_state(self, data, quat, omega, h_w=(0.0, 0.0, 0.0), hdot_w=None) -> None:
        """Place the bus at its model position (the origin, or its place in a scene) at rest, with
        attitude ``quat`` (w-first), body rate ``omega``, absolute wheel momentum ``h_w`` [N m s] (bus frame,
        shared among the wheels by the minimum-norm split A⁺ h_w) and lag states ``ḣ_w`` [N m] (one per
        wheel; default zero); wheel angles zero.  Touches only this vehicle's entries of ``data``."""
        self._resolved()
        quat = np.asarray(quat, float)
        pos = slice(self.qpos_quat.start - 3, self.qpos_quat.start)
        data.qpos[pos] = self.model.qpos0[pos]
        data.qpos[self.wheel_qpos] = 0.0
        data.qvel[self.qvel_omega.start - 3:self.qvel_omega.start] = 0.0
        data.qpos[self.qpos_quat] = quat / np.linalg.norm(quat)
        omega = np.asarray(omega, float)
        data.qvel[self.qvel_omega] = omega
        if self.triad:
            data.qvel[self.wheel_qvel] = np.asarray(h_w, float) / self.spin_inertia - omega
        else:
            h = np.linalg.pinv(self.axes) @ np.asarray(h_w, float)
            data.qvel[self.wheel_qvel] = h / self.spin_inertia - omega @ self.axes
        lag = self.act_adr[self.lagged]
        data.act[lag] = 0.0 if hdot_w is None else np.asarray(hdot_w, float)[self.lagged]
        data.ctrl[self.wheel_act] = 0.0
        if self.dist_act is not None:
            data.ctrl[self.dist_act] = 0.0
        else:
            data.qfrc_applied[self.qvel_omega] = 0.0
        mujoco.mj_forward(self.model, data)

    def quat(self, data) -> np.ndarray:
        return data.qpos[self.qpos_quat].copy()

    def omega(self, data) -> np.ndarray:
        return data.qvel[self.qvel_omega].copy()

    def wheel_speed(self, data) -> np.ndarray:
        """Hinge rates Ω_i relative to the bus [rad/s] (what a wheel tachometer reads)."""
        return data.qvel[self.wheel_qvel]

    def wheel_momenta(self, data) -> np.ndarray:
        """Absolute spin momentum of each wheel about its axis, h_i = I_s,i (ω·a_i + Ω_i) [N m s], (N,)."""
        omega = data.qvel[self.qvel_omega]
        along = omega if self.triad else omega @ self.axes
        return self.spin_inertia * (along + data.qvel[self.wheel_qvel])

    def wheel_momentum(self, data) -> np.ndarray:
        """Absolute wheel spin momentum h_w = Σ a_i h_i [N m s], bus frame (3,)."""
        h = self.wheel_momenta(data)
        return h if self.triad else self.axes @ h

    def wheel_forces(self, data) -> np.ndarray:
        """What each wheel actuator applies now (before gear and gain): its activation, or for a wheel
        without lag its command (clamped to ctrlrange when that is enforced)."""
        m = self.model
        u = data.ctrl[self.wheel_act].copy()
        limited = m.actuator_ctrllimited[self.wheel_act].astype(bool)
        u[limited] = np.clip(u[limited], self.torque_limit[limited, 0], self.torque_limit[limited, 1])
        u[self.lagged] = data.act[self.act_adr[self.lagged]]
        return u

    def applied_torque(self, data) -> np.ndarray:
        """Torque the wheels put on the bus now, T_c = −B f (= −ḣ_w = −act for the thesis's triad) [N m]."""
        if self.triad:
            return -data.act[self.act_adr]
        return self.allocation.body_torque(self.wheel_forces(data))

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
    #: signal → unit of each component (SI; "—" for a dimensionless value): docs/recordings.md
    UNITS = {
        "quat": "— (unit quaternion, body → world)", "error_angle": "rad", "q_e": "—",
        "omega": "rad/s (body frame)", "omega_error": "rad/s", "ref_quat": "—", "ref_omega": "rad/s",
        "wheel_speed": "rad/s (hinge rate Ω relative to the bus)", "h_w": "N m s (bus frame)",
        "torque_demand": "N m (body torque T the law asks for)", "torque_cmd": "N m (T after the limit, held)",
        "torque_applied": "N m (T_c = −ḣ_w on the bus)", "disturbance": "N m (body frame)",
    }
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
        """The body torque within the wheels' limits (when the scenario enforces saturation), under the
        scenario's ``wheel_saturation`` rule (:mod:`mjatt.vehicles.satellite.allocation`): for the thesis's
        triad each axis clipped to its wheel's range; for other arrays the whole torque scaled so that the
        wheel nearest its limit sits on it (its direction kept)."""
        rule = self.allocation.rule(self.wheel_saturation)
        return self.allocation.limit(torque, self.torque_limit[:, 0], self.torque_limit[:, 1], rule)

    def derived(self, sig: dict, refs: dict, s: slice) -> dict[str, np.ndarray]:
        """Errors of thesis eq 16 for rows ``s``: q_e (vector part of the short-way q_er), the error
        angle [rad] and ω_e = ω_r − ω_s."""
        q_er = attitude_error(sig["quat"][s], refs["ref_quat"][s])
        return {"q_e": q_er[:, 1:], "error_angle": error_angle(q_er),
                "omega_error": refs["ref_omega"][s] - sig["omega"][s]}

    def bind(self, data, buffers: dict) -> None:
        """Views into ``data`` (attitude, rates, wheel speeds, lag states, controls) and the rows of the
        run's buffers, resolved once (see :meth:`FreeBodyAdapter.bind`).  The fast path is the thesis's
        triad with disturbance actuators; any other array reads and writes through index arrays."""
        self._resolved()
        super().bind(data, buffers)
        v = self.view
        self._fast = None
        if not self.triad or self.dist_act is None:
            return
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
        buffers["torque_applied"][k] = self.applied_torque(data)
        return AttitudeState(t, quat, omega, h_w)

    # ---- commands ---------------------------------------------------------------------------
    def command(self, data, body_torque) -> None:
        """Send a desired body torque T [N m]: wheel ctrl u = −B⁺ T (:func:`wheel_command`; −T for the triad)."""
        fast = self._fast if data is self._data else None
        if fast is None:
            data.ctrl[self.wheel_act] = wheel_command(body_torque, None if self.triad else self.allocation)
        else:
            np.negative(body_torque, out=fast[4])  # = wheel_command(T), written in place

    def compiled_periods(self, run, m, d, steps: int, qpos, bad_warnings):
        """A run's control periods in one compiled loop (:mod:`mjatt.vehicles.satellite.compiled_loop`), or
        None where that does not cover the run (see :func:`mjatt.runner.compiled_periods`)."""
        from mjatt.vehicles.satellite.compiled_loop import periods

        return periods(run, m, d, steps, qpos, bad_warnings)

    def batch_io(self, adapters, arrays, buffers):
        """Read/limit/command of a batch of these spacecraft at once (:mod:`mjatt.batch`), or None where
        this wheel array has no such path (the batch then reads and commands each case alone)."""
        from mjatt.vehicles.satellite.batch_io import TriadBatch

        return TriadBatch.of(adapters, arrays, buffers)

    def set_disturbance(self, data, torque_body) -> None:
        """External torque on the bus [N m], body frame: the disturbance actuators, or without them the
        generalised force on the free joint's rotational dofs (body frame, see the module docstring)."""
        fast = self._fast if data is self._data else None
        if fast is not None:
            fast[5][:] = torque_body
        elif self.dist_act is not None:
            data.ctrl[self.dist_act] = torque_body
        else:
            data.qfrc_applied[self.qvel_omega] = torque_body
