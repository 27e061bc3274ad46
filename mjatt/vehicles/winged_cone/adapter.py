"""Winged-cone adapter (paper 004): MjData ↔ :class:`controllers.hypersonic.HypersonicState` and surface
deflection commands for ``models_xml/winged_cone.xml``.

Frames and signs are those of :mod:`mjatt.vehicles.winged_cone.aero` (FRD aerospace axes = diag(1, −1, −1) of
MuJoCo's FLU body frame; world x north, y west, z up = altitude).

* **Command** = the three commanded deflections U = (δe, δa, δr) [rad] (ctrl of ``elevon_left``,
  ``elevon_right``, ``rudder``); the activations are the actual deflections.  :meth:`limit` (when the
  scenario enforces saturation) clips to ±20° *and* to act ± 10 rad/s · τ_a (the rate limit, see the
  model file); ``deflection_demand`` vs ``deflection_cmd`` in the recording show both clips.
* **State**: θ = (α, β, μ), ω = (q, r, p) (the paper's order), V, γ, χ, H, the actual deflections.
* **Aerodynamics and gravity** are applied by :class:`mjatt.vehicles.winged_cone.callback.WingedConeAero`,
  installed for the run by :meth:`session` and always removed.
* **Disturbances** ([[disturbances]] of the scenario) are body moments (l, m, n) [N m] about the FRD
  roll, pitch and yaw axes, added in the callback at every stage.

Configuration.  The scenario's **[plant]** table (:data:`PLANT`) configures the airframe:
``flight_mode`` ("free" 6-DOF, or "frozen" flight path), ``alpha_scale`` (57.2958 physical degrees, 5 the
authors' platform), ``transfer`` ("site", "eq1", "none") and the plant ``uncertainty`` case ("none",
"small", "large"; :mod:`mjatt.vehicles.winged_cone.aero`, our reconstruction of the lost Table 4) with its
window and gain, the inertia, and ``aero``: the passive-force backend ("compiled", the default:
:mod:`mjatt.vehicles.winged_cone.compiled`; "python": the reference handler, the same force to rounding).  Its **[initial]** table (:attr:`WingedConeAdapter.INITIAL`) is the
initial attitude, rates, flight condition and deflections.  (Older scenario files set the configuration
keys in [initial]; they are still accepted there and moved to [plant].)
"""

from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np

from mjatt.errors import CallbackError, SimulationDiverged
from mjatt.vehicles.base import FreeBodyAdapter
from mjatt.vehicles.winged_cone import aero, compiled
from mjatt.vehicles.winged_cone.callback import FLIGHT_MODES, WingedConeAero, installed
from mjatt.vehicles.winged_cone.state import HypersonicState

__all__ = ["WingedConeAdapter", "SURFACES", "PLANT", "AERO_BACKENDS", "MOVED_KEYS", "pose_from_flight", "flight_state"]

SURFACES = ("elevon_left", "elevon_right", "rudder")
def pose_from_flight(alpha, beta, mu, gamma=0.0, chi=0.0) -> np.ndarray:
    """MuJoCo free-joint quaternion (w-first, FLU body → world) for the aerodynamic angles."""
    T = aero.T_FLU
    R = T @ aero.attitude_from_flight(alpha, beta, mu, gamma, chi) @ T
    q = np.empty(4)
    mujoco.mju_mat2Quat(q, R.flatten())
    return q


def flight_state(quat, v_world, omega_flu) -> dict:
    """α, β, μ, V, γ, χ and (p, q, r) from MuJoCo's free-joint state (quat, world velocity, FLU rate)."""
    T = aero.T_FLU
    R = np.empty(9)
    mujoco.mju_quat2Mat(R, np.asarray(quat, float) / np.linalg.norm(quat))
    R_nb = T @ R.reshape(3, 3) @ T
    out = aero.flight_from_attitude(R_nb, T @ np.asarray(v_world, float))
    w = np.asarray(omega_flu, float)
    out["pqr"] = np.array([w[0], -w[1], -w[2]])
    return out


#: the winged cone's scenario [plant] table: key → (kind, default, doc) (applied by ``apply_plant``)
PLANT = {
    "inertia": ("inertia", None, "plant inertia [kg m²], diagonal (default: the model's)"),
    "inertia_scale": ("vec3pos", [1.0, 1.0, 1.0], "factor on each diagonal entry of the plant's inertia"),
    "flight_mode": ("str", "free", "'free' (6-DOF) or 'frozen' (V, γ, χ held)"),
    "alpha_scale": ("pos", aero.PHYSICAL_ALPHA_SCALE, "polynomial α argument per rad (57.2958 or 5)"),
    "transfer": ("str", "site", "'site' (force at x_cg ahead of the CoM), 'eq1' or 'none'"),
    "uncertainty": ("str", "none", "'none', 'small' or 'large' (reconstructed Table 4)"),
    "uncertainty_start": ("nonneg", 20.0, "start of the uncertainty window [s]"),
    "uncertainty_stop": ("pos", 30.0, "end of the uncertainty window [s]"),
    "uncertainty_gain": ("nonneg", 1.0, "factor on the case's biases and amplitudes"),
    "aero": ("str", "compiled", "passive-force backend: 'compiled' (numba, default) or 'python' (the reference)"),
    "aero_offsets": ("vec6", [0.0] * 6, "added to the plant's (C_L, C_D, C_Y, C_l, C_m, C_n): a deliberate "
                     "modelling error (cross-check tests); the laws never see it"),
}
#: the values of plant.aero
AERO_BACKENDS = ("compiled", "python")
#: configuration keys older scenario files set in [initial]
MOVED_KEYS = {f"initial.{k}": f"plant.{k}" for k in PLANT if k not in ("inertia", "inertia_scale", "aero", "aero_offsets")}


class WingedConeAdapter(FreeBodyAdapter):
    """Reads and writes the winged-cone model's MjData (body ``winged_cone`` with a free joint, site
    ``aero_centre``, surface actuators ``elevon_left``, ``elevon_right``, ``rudder`` with a lag)."""

    name = "winged_cone"
    BODY = "winged_cone"
    #: |α| or |β| beyond this [rad] stops the run as diverged (the database is valid for 0–12°)
    ENVELOPE = math.radians(45.0)
    SIGNALS = {"attitude": 3, "rates": 3, "flight": 4, "pos": 3, "quat": 4, "deflection": 3, "aero_force": 3,
               "aero_moment": 3, "mach_qbar": 2}
    COMMAND, COMMAND_WIDTH = "deflection", 3
    DERIVED = {"attitude_error": 3}
    INITIAL = {
        "attitude": ("vec3", [0.14, 0.0, 0.0], "θ = (α, β, μ) [rad]"),
        "rates": ("vec3", [0.0, 0.0, 0.0], "ω = (q, r, p) [rad/s] (the paper's order)"),
        "speed": ("pos", aero.V0, "V [m/s]"),
        "altitude": ("pos", aero.H0, "H [m]"),
        "gamma": ("float", aero.GAMMA0, "flight-path angle γ [rad]"),
        "chi": ("float", 0.0, "heading χ [rad] (0: world +x)"),
        "deflection": ("vec3", [0.0, 0.0, 0.0], "(δe, δa, δr) [rad], actual and commanded at t = 0"),
    }
    #: signal → unit of each component (SI; "—" for a dimensionless value): docs/recordings.md
    UNITS = {
        "attitude": "rad", "ref_attitude": "rad", "ref_attitude_rate": "rad/s", "attitude_error": "rad",
        "rates": "rad/s (body frame)", "flight": "m/s, rad, rad, m", "pos": "m (world)",
        "quat": "— (unit quaternion, body → world)", "deflection": "rad (lagged)", "deflection_demand": "rad",
        "deflection_cmd": "rad (after the limits, held)", "aero_force": "N", "aero_moment": "N m",
        "mach_qbar": "—, Pa", "disturbance": "N m (body frame)",
    }
    ENTITIES = {
        "attitude": ("attitude/theta", ["α", "β", "μ"]),
        "ref_attitude": ("attitude/ref", ["α_d", "β_d", "μ_d"]),
        "ref_attitude_rate": ("reference/rate", ["α̇_d", "β̇_d", "μ̇_d"]),
        "attitude_error": ("attitude/error", ["e_α", "e_β", "e_μ"]),
        "rates": ("rate/omega", ["q", "r", "p"]),
        "flight": ("flight/state", ["V [m/s]", "γ [rad]", "χ [rad]", "H [m]"]),
        "pos": ("flight/pos", ["x", "y", "z"]),
        "quat": ("attitude/quat", ["w", "x", "y", "z"]),
        "deflection": ("surfaces/actual", ["δe actual", "δa actual", "δr actual"]),
        "deflection_demand": ("surfaces/demand", ["δe demand", "δa demand", "δr demand"]),
        "deflection_cmd": ("surfaces/cmd", ["δe cmd", "δa cmd", "δr cmd"]),
        "aero_force": ("aero/force", ["L [N]", "D [N]", "Y [N]"]),
        "aero_moment": ("aero/moment", ["l [N m]", "m [N m]", "n [N m]"]),
        "mach_qbar": ("aero/mach_qbar", ["Mach", "q̄ [Pa]"]),
        "disturbance": ("disturbance", ["d_l", "d_m", "d_n"]),
    }
    #: default blueprint (see mjatt.blueprint): (origin below /winged_cone, title, contents); one unit
    #: per panel (flight/state holds V [m/s], γ, χ [rad], H [m]: shown as three panels)
    PANELS = [
        ("attitude", "θ (α, β, μ), command light [rad]", ["attitude/theta", "attitude/ref"]),
        ("attitude/error", "error, PPF bounds light [rad]",
         ["attitude/error", "telemetry:ppf_upper", "telemetry:ppf_lower"]),
        ("rate/omega", "rates (q, r, p) [rad/s]", None),
        ("surfaces", "deflection: cmd light, actual [rad]", ["surfaces/cmd", "surfaces/actual"]),
        ("control/ndo_outer", "NDO estimate, outer [rad/s]", ["telemetry:ndo_outer"]),
        ("control/ndo_inner", "NDO estimate, inner [rad/s²]", ["telemetry:ndo_inner"]),
        ("control/ppf_k", "PPF scaling k", ["telemetry:ppf_k"]),
        ("disturbance", "moment disturbance [N m]", None),
    ]
    SIDE_PANELS = [("flight", "airspeed V [m/s]", ["flight/state[0]"]),
                   ("flight", "altitude H [m]", ["flight/state[3]"]),
                   ("flight", "flight-path angles γ, χ [rad]", ["flight/state[1,2]"])]
    #: 3-D views: the vehicle at the origin (body axes, velocity arrow: α and β are the angles between
    #: them) beside its trajectory in km; the camera ~1.5 lengths off the 58 m airframe, from the right
    #: rear; the trajectory view framed for ~4.6 km/s along +x (Mach 15 at 33 km, every shipped case)
    VIEW_3D = {"grid": False, "centred": True, "velocity": True, "eye": ((-45.0, -75.0, 30.0), (0.0, 0.0, 0.0)),
               "km_per_s": 4.6}

    def __init__(self, model: mujoco.MjModel, prefix: str = "", name: str | None = None):
        super().__init__(model, prefix, name)
        self.surface_act = self.actuators(SURFACES)
        self.act_adr = self.lag_states(self.surface_act, SURFACES, "dyntype='filter'")
        self.surface_tau = model.actuator_dynprm[self.surface_act, 0].copy()
        self.surface_range = model.actuator_ctrlrange[self.surface_act].copy()
        self.rate_limit = aero.RATE_LIMIT
        self.saturation = True
        # the defaults; without numba the Python backend, so that reading a model never needs it (a run
        # that asks for the compiled backend is refused in configure)
        self.configure({**{k: v[1] for k, v in PLANT.items()}, "aero": "compiled" if compiled.AVAILABLE else "python"})
        self._act = np.zeros(3)

    # ---- configuration ---------------------------------------------------------------------------------
    def configure(self, initial: dict) -> None:
        """Aero config, flight mode and uncertainty from the [plant] table; builds the callback."""
        mode = initial.get("flight_mode", "free")
        if mode not in FLIGHT_MODES:
            raise ValueError(f"plant.flight_mode = {mode!r} is not allowed: expected one of "
                             + ", ".join(repr(m) for m in FLIGHT_MODES))
        case = initial.get("uncertainty", "none")
        if case not in aero.UNCERTAINTY_CASES:
            raise ValueError(f"plant.uncertainty = {case!r} is not allowed: expected one of "
                             + ", ".join(repr(c) for c in aero.UNCERTAINTY_CASES))
        transfer = initial.get("transfer", "site")
        if transfer not in aero.TRANSFER_MODES:
            raise ValueError(f"plant.transfer = {transfer!r} is not allowed: expected one of "
                             + ", ".join(repr(c) for c in aero.TRANSFER_MODES))
        self.config = aero.AeroConfig(alpha_scale=float(initial.get("alpha_scale", aero.PHYSICAL_ALPHA_SCALE)),
                                      transfer=transfer, offsets=tuple(initial.get("aero_offsets", [0.0] * 6)))
        unc = aero.UNCERTAINTY_CASES[case].scaled(float(initial.get("uncertainty_gain", 1.0))).window(
            float(initial.get("uncertainty_start", 20.0)), float(initial.get("uncertainty_stop", 30.0)))
        if unc.stop <= unc.start:
            raise ValueError("plant.uncertainty_stop must be after uncertainty_start")
        backend = initial.get("aero", "compiled")
        if backend not in AERO_BACKENDS:
            raise ValueError(f"plant.aero = {backend!r} is not allowed: expected one of "
                             + ", ".join(repr(b) for b in AERO_BACKENDS))
        if backend == "compiled" and not compiled.AVAILABLE:
            # refused, not silently replaced: the two backends agree only to rounding, and a run's numbers
            # (and the golden pins) should not depend on what happens to be installed
            raise ValueError("plant.aero = 'compiled' needs numba (a dependency of mjatt: pip install numba); "
                             "or set plant.aero = 'python'")
        self.uncertainty = unc
        # what the laws see of the airframe: its configuration without the deliberate coefficient offsets
        self.airframe = dataclasses.replace(self.config, offsets=(0.0,) * 6) if any(self.config.offsets) else self.config
        self.flight_mode = mode
        self.aero_backend = backend
        cls = compiled.CompiledWingedConeAero if backend == "compiled" else WingedConeAero
        self.handler = cls(self.model, self.config, mode, unc, self.prefix)

    def session(self, model, data):
        """The per-run passive callback (aerodynamics, g(H), disturbance moment); removed on exit (the
        compiled one is bound to ``data`` for the run and unbound on exit)."""
        if isinstance(self.handler, compiled.CompiledWingedConeAero):
            return self.handler.session(model, data)
        return installed(model, self.handler)

    @property
    def batchable(self) -> bool:
        """Whether this case can step in a ``mujoco.batch.Batch`` (its passive force is the compiled C function;
        the Python reference handler cannot run on the batch's threads)."""
        return isinstance(self.handler, compiled.CompiledWingedConeAero)

    @staticmethod
    def batch_session(adapters):
        """The passive callback of a batch's cases, one adapter per case, each on its own model (as
        :func:`mjatt.runner.prepare_plant` builds them; the batch runs simulation i on ``adapters[i].model``
        with ``set_models``): every case's handler is bound by its model and the compiled callback installed
        for the ``with`` body; all unbound and removed on exit, also when it raises.  Meanwhile
        :meth:`set_disturbance`, :meth:`read` and the handler's ``calls`` address each case's own row, and
        ``read``/``state``/``command`` take any object with the case's ``qpos``, ``qvel``, ``act``, ``ctrl``
        rows (e.g. views of the batch's bound arrays)."""
        adapters = list(adapters)
        if not all(a.batchable for a in adapters):
            raise CallbackError("plant.aero = 'python' cannot step in a batch (mujoco.batch calls C callbacks only): "
                                "use plant.aero = 'compiled'")
        return compiled.batch_session([(a.model, a.handler) for a in adapters])

    # ---- model-level settings ----------------------------------------------------------------------------
    def apply_plant(self, plant: dict) -> None:
        """The scenario's [plant] table (:data:`PLANT`): inertia and the airframe configuration."""
        if plant.get("inertia") is not None:
            self.set_inertia(plant["inertia"])
        if plant.get("inertia_scale", [1.0, 1.0, 1.0]) != [1.0, 1.0, 1.0]:
            self.scale_inertia(plant["inertia_scale"])
        self.configure(plant)

    def inertia(self) -> np.ndarray:
        """The body's inertia about its CoM (FLU body frame = FRD for a diagonal tensor) [kg m²]."""
        return np.diag(self.model.body_inertia[self.body])

    def set_inertia(self, J) -> None:
        J = np.asarray(J, float)
        if J.shape == (3, 3):
            if not np.allclose(J, np.diag(np.diag(J))):
                raise ValueError("the winged cone takes a diagonal inertia only")
            J = np.diag(J)
        self.model.body_inertia[self.body] = J

    def scale_inertia(self, factors) -> None:
        self.model.body_inertia[self.body] *= np.asarray(factors, float)

    def set_saturation(self, enabled: bool) -> None:
        """Enforce (or not) the ±20° surface range in MuJoCo and the range/rate clips of :meth:`limit`."""
        self.saturation = bool(enabled)
        self.model.actuator_ctrllimited[self.surface_act] = 1 if enabled else 0

    # ---- state ---------------------------------------------------------------------------------------------
    def set_initial(self, data, initial: dict) -> None:
        """[initial] → this vehicle's entries of ``data`` (the configuration came with [plant])."""
        a, b, mu = initial["attitude"]
        V, H = float(initial["speed"]), float(initial["altitude"])
        gamma, chi = float(initial["gamma"]), float(initial["chi"])
        data.qpos[self.qpos_pos] = [0.0, 0.0, H]
        data.qpos[self.qpos_quat] = pose_from_flight(a, b, mu, gamma, chi)
        v_ned = V * np.array([math.cos(gamma) * math.cos(chi), math.cos(gamma) * math.sin(chi), -math.sin(gamma)])
        data.qvel[self.qvel_vel] = aero.T_FLU @ v_ned
        q, r, p = initial["rates"]
        data.qvel[self.qvel_omega] = [p, -q, -r]
        data.act[self.act_adr] = initial["deflection"]
        data.ctrl[self.surface_act] = initial["deflection"]
        self.handler.set_moment(np.zeros(3))
        mujoco.mj_forward(self.model, data)

    def state(self, data, t: float) -> HypersonicState:
        return self._state(data, t)[0]

    def _state(self, data, t):
        quat = data.qpos[self.qpos_quat].copy()
        if isinstance(self.handler, compiled.CompiledWingedConeAero):  # the same formulas, without numpy's overhead
            a, b, mu, V, gamma, chi, p, q, r = compiled.flight_state(quat, data.qvel[self.qvel_vel],
                                                                      data.qvel[self.qvel_omega])
            fs = {"V": V, "alpha": a, "beta": b, "gamma": gamma, "chi": chi, "mu": mu, "pqr": (p, q, r)}
        else:
            fs = flight_state(quat, data.qvel[self.qvel_vel], data.qvel[self.qvel_omega])
            p, q, r = fs["pqr"]
        H = float(data.qpos[self.qpos_pos][2])
        defl = data.act[self.act_adr].copy()
        st = HypersonicState(t, np.array([fs["alpha"], fs["beta"], fs["mu"]]), np.array([q, r, p]), fs["V"],
                             fs["gamma"], fs["chi"], H, defl, quat, self.airframe)
        return st, fs

    def read(self, data, t: float, buffers: dict, k: int) -> HypersonicState:
        st, fs = self._state(data, t)
        buffers["attitude"][k] = st.attitude
        buffers["rates"][k] = st.rates
        buffers["flight"][k] = (st.V, st.gamma, st.chi, st.H)
        buffers["pos"][k] = data.qpos[self.qpos_pos]
        buffers["quat"][k] = st.quat
        buffers["deflection"][k] = st.deflection
        if isinstance(self.handler, compiled.CompiledWingedConeAero):
            # the same arithmetic compiled (bit-identical to aero_wrench: tests/test_winged_cone_compiled.py)
            o = compiled.aero_outputs(self.handler, fs["alpha"], fs["beta"], st.V, st.H, fs["pqr"], st.deflection, t)
            buffers["aero_force"][k] = o[9:12]
            buffers["aero_moment"][k] = o[6:9]
            buffers["mach_qbar"][k] = (o[13], o[12])
        else:
            w = aero.aero_wrench(fs["alpha"], fs["beta"], st.V, st.H, fs["pqr"], st.deflection, self.config,
                                 self.uncertainty.factors(t))
            buffers["aero_force"][k] = (w.L, w.D, w.Y)
            buffers["aero_moment"][k] = w.moment_cg
            buffers["mach_qbar"][k] = (w.mach, w.qbar)
        self._act = st.deflection
        if not (abs(fs["alpha"]) <= self.ENVELOPE and abs(fs["beta"]) <= self.ENVELOPE):
            raise SimulationDiverged(t, self.envelope_text(fs["alpha"], fs["beta"]))
        return st

    def envelope_text(self, alpha: float, beta: float) -> str:
        """Why a run stops outside the flight envelope (|α|, |β| ≤ :attr:`ENVELOPE`)."""
        return (f"left the flight envelope: α = {math.degrees(alpha):.1f}°, β = {math.degrees(beta):.1f}° "
                f"(limit ±{math.degrees(self.ENVELOPE):g}°)")

    def compiled_periods(self, run, m, d, steps: int, qpos, bad_warnings):
        """A run's control periods in one compiled loop (:mod:`mjatt.vehicles.winged_cone.compiled_loop`), or
        None where that does not cover the run (see :func:`mjatt.runner.compiled_periods`)."""
        from mjatt.vehicles.winged_cone.compiled_loop import periods

        return periods(run, m, d, steps, qpos, bad_warnings)

    def batch_io(self, adapters, arrays, buffers):
        """Read/limit/command of a batch of winged cones at once (:mod:`mjatt.batch`), or None where some case
        cannot (the batch then reads and commands each case alone)."""
        from mjatt.vehicles.winged_cone.batch_io import WingedConeBatch

        return WingedConeBatch.of(adapters, arrays, buffers)

    # ---- commands ------------------------------------------------------------------------------------------
    def limit(self, u: np.ndarray) -> np.ndarray:
        """Clip to ±20° (ctrlrange) and to act ± rate_limit · τ_a (the actuator's 10 rad/s rate limit)."""
        lo, hi = self.surface_range[:, 0], self.surface_range[:, 1]
        win = self.rate_limit * self.surface_tau
        u = np.minimum(np.maximum(u, self._act - win), self._act + win)
        return np.minimum(np.maximum(u, lo), hi)

    def command(self, data, u) -> None:
        data.ctrl[self.surface_act] = u

    def set_disturbance(self, data, moment_frd) -> None:
        """External moment (l, m, n) [N m], FRD body axes, applied by the callback."""
        self.handler.set_moment(moment_frd)

    # ---- derived signals and metrics -------------------------------------------------------------------------
    @staticmethod
    def derived(sig: dict, refs: dict, s: slice) -> dict[str, np.ndarray]:
        """θ − θ_d."""
        return {"attitude_error": sig["attitude"][s] - refs["ref_attitude"][s]}
