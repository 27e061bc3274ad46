"""Winged-cone adapter (paper 004): MjData ↔ :class:`controllers.hypersonic.HypersonicState` and surface
deflection commands for ``models_xml/winged_cone.xml``.

Frames and signs are those of :mod:`mjatt.hypersonic.aero` (FRD aerospace axes = diag(1, −1, −1) of
MuJoCo's FLU body frame; world x north, y west, z up = altitude).

* **Command** = the three commanded deflections U = (δe, δa, δr) [rad] (ctrl of ``elevon_left``,
  ``elevon_right``, ``rudder``); the activations are the actual deflections.  :meth:`limit` (when the
  scenario enforces saturation) clips to ±20° *and* to act ± 10 rad/s · τ_a (the rate limit, see the
  model file); ``deflection_demand`` vs ``deflection_cmd`` in the recording show both clips.
* **State**: θ = (α, β, μ), ω = (q, r, p) (the paper's order), V, γ, χ, H, the actual deflections.
* **Aerodynamics and gravity** are applied by :class:`mjatt.hypersonic.callback.WingedConeAero`,
  installed for the run by :meth:`session` and always removed.
* **Disturbances** ([[disturbances]] of the scenario) are body moments (l, m, n) [N m] about the FRD
  roll, pitch and yaw axes, added in the callback at every stage.

Configuration.  The scenario loader's [plant] table has a fixed (satellite) schema, so the winged-cone's
configuration travels in its **[initial]** table (:attr:`WingedConeAdapter.INITIAL`): besides the
initial attitude, rates, flight condition and deflections, ``flight_mode`` ("free" 6-DOF, or
"frozen" flight path), ``alpha_scale`` (57.2958 physical degrees, 5 the authors' platform),
``transfer`` ("site", "eq1", "none") and the plant ``uncertainty`` case ("none", "small", "large";
:mod:`mjatt.hypersonic.aero`, our reconstruction of the lost Table 4) with its window and gain.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from controllers.hypersonic import HypersonicState
from mjatt.hypersonic import aero
from mjatt.hypersonic.callback import FLIGHT_MODES, WingedConeAero, installed
from mjatt.vehicles.satellite import ModelError, _id, free_joint_of

__all__ = ["WingedConeAdapter", "SURFACES", "hypersonic_metrics", "HYPERSONIC_METRIC_DOCS", "pose_from_flight",
           "flight_state"]

SURFACES = ("elevon_left", "elevon_right", "rudder")
CHANNELS = ("alpha", "beta", "mu")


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


def _rms(x) -> float:
    return float(np.sqrt(np.mean(np.square(x)))) if np.size(x) else float("nan")


#: metric → (definition, unit)
HYPERSONIC_METRIC_DOCS = {
    **{f"rms_{c}": (f"RMS of the {c} tracking error over the run", "rad") for c in CHANNELS},
    **{f"max_{c}": (f"max |{c} error| over the run", "rad") for c in CHANNELS},
    **{f"max_{c}_window": (f"max |{c} error| inside the uncertainty window", "rad") for c in CHANNELS},
    "rms_alpha_window": ("RMS of the α error inside the uncertainty window", "rad"),
    "overshoot_alpha": ("initial transient (t < ramp start or window start): max excursion of e_α past 0, "
                        "against the sign of e_α(0)", "rad"),
    "overshoot_alpha_pct": ("overshoot_alpha / |e_α(0)|", "%"),
    "settling_alpha": ("initial transient: last time |e_α| > band · |e_α(0)| (band = settling_band)", "s"),
    "max_alpha_ramp": ("max |e_α| while the command ramps (and 2 s after), before the window", "rad"),
    "max_alpha_pre_window": ("max |e_α| from 5 s to the window start (can the law hold the command at all?)", "rad"),
    **{f"tv_{s}": (f"total variation Σ|Δδ| of the actual {s} deflection", "rad") for s in ("de", "da", "dr")},
    **{f"chatter_{s}": (f"sign reversals of Δδ per second of the actual {s} deflection (|Δδ| > 1e-7 rad)", "1/s")
       for s in ("de", "da", "dr")},
    "time_saturated": ("time with any surface at its ±20° limit in the law's command", "s"),
    "time_rate_limited": ("time with the adapter's rate clip active", "s"),
    "ppf_violations": ("samples with the error outside the PPF (any channel) after the law's update", "-"),
    "ppf_worst_margin": ("min over samples and channels of (bound − |e|)/bound (< 0: violated)", "-"),
    "scaling_expansions": ("number of PPF expansions (all channels)", "-"),
    "end_time": ("last sample time", "s"),
}


def hypersonic_metrics(t: np.ndarray, signals: dict, window=(20.0, 30.0), band: float = 0.02) -> dict[str, float]:
    """The indices of :data:`HYPERSONIC_METRIC_DOCS` from a run's signals (rad, s)."""
    e = signals["attitude_error"]
    nan = float("nan")
    out: dict[str, float] = {"end_time": float(t[-1])}
    w0, w1 = window
    inwin = (t >= w0) & (t <= w1)
    for i, c in enumerate(CHANNELS):
        out[f"rms_{c}"] = _rms(e[:, i])
        out[f"max_{c}"] = float(np.max(np.abs(e[:, i])))
        out[f"max_{c}_window"] = float(np.max(np.abs(e[inwin, i]))) if inwin.any() else nan
    out["rms_alpha_window"] = _rms(e[inwin, 0]) if inwin.any() else nan
    rate = signals["ref_attitude_rate"][:, 0]
    moving = np.nonzero(rate != 0.0)[0]
    t_ramp0 = float(t[moving[0]]) if moving.size else np.inf
    t_ramp1 = float(t[moving[-1]]) if moving.size else np.inf
    transient = t < min(t_ramp0, w0)
    e0 = float(e[0, 0])
    if e0 != 0.0 and transient.sum() > 1:
        ea = e[transient, 0]
        out["overshoot_alpha"] = max(float(np.max(-math.copysign(1.0, e0) * ea)), 0.0)
        out["overshoot_alpha_pct"] = 100.0 * out["overshoot_alpha"] / abs(e0)
        idx = np.nonzero(np.abs(ea) > band * abs(e0))[0]
        out["settling_alpha"] = float(t[transient][idx[-1]]) if idx.size else 0.0
        if idx.size and idx[-1] == len(ea) - 1:
            out["settling_alpha"] = nan  # not settled before the transient window ends
    else:
        out["overshoot_alpha"] = out["overshoot_alpha_pct"] = out["settling_alpha"] = nan
    ramp = (t >= t_ramp0) & (t <= t_ramp1 + 2.0) & (t < w0)
    out["max_alpha_ramp"] = float(np.max(np.abs(e[ramp, 0]))) if ramp.any() else nan
    pre = (t >= 5.0) & (t < w0)
    out["max_alpha_pre_window"] = float(np.max(np.abs(e[pre, 0]))) if pre.any() else nan
    d = np.diff(signals["deflection"], axis=0)
    dur = float(t[-1] - t[0]) if len(t) > 1 else nan
    for i, s in enumerate(("de", "da", "dr")):
        out[f"tv_{s}"] = float(np.sum(np.abs(d[:, i])))
        nz = d[:, i][np.abs(d[:, i]) > 1e-7]
        out[f"chatter_{s}"] = float(np.sum(np.diff(np.sign(nz)) != 0) / dur) if nz.size > 1 else 0.0
    dt = np.diff(t)
    sat = signals.get("sat_range")
    if sat is not None:
        active = np.any(np.nan_to_num(sat) != 0, axis=1)[:-1]
        out["time_saturated"] = float(np.sum(dt[active]))
    dem, cmd = signals.get("deflection_demand"), signals.get("deflection_cmd")
    if dem is not None and cmd is not None:
        clipped = np.clip(dem, -aero.DELTA_MAX, aero.DELTA_MAX)
        active = np.any(np.abs(cmd - clipped) > 1e-12, axis=1)[:-1]
        out["time_rate_limited"] = float(np.sum(dt[active]))
    up, lo = signals.get("ppf_upper"), signals.get("ppf_lower")
    if up is not None and np.all(np.isfinite(up[:-1])):
        viol = signals.get("ppf_violation")
        out["ppf_violations"] = float(np.sum(np.any(np.nan_to_num(viol) != 0, axis=1))) if viol is not None else 0.0
        bound = np.where(e >= 0, up, -lo)
        margin = (bound - np.abs(e)) / bound
        out["ppf_worst_margin"] = float(np.nanmin(margin))
        ev = signals.get("scaling_event")
        out["scaling_expansions"] = float(np.sum(np.nan_to_num(ev) > 0)) if ev is not None else 0.0
    return out


class WingedConeAdapter:
    """Reads and writes the winged-cone model's MjData (body ``winged_cone`` with a free joint, site
    ``aero_centre``, surface actuators ``elevon_left``, ``elevon_right``, ``rudder`` with a lag)."""

    name = "winged_cone"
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
        "flight_mode": ("str", "free", "'free' (6-DOF) or 'frozen' (V, γ, χ held)"),
        "alpha_scale": ("pos", aero.PHYSICAL_ALPHA_SCALE, "polynomial α argument per rad (57.2958 or 5)"),
        "transfer": ("str", "site", "'site' (force at x_cg ahead of the CoM), 'eq1' or 'none'"),
        "uncertainty": ("str", "none", "'none', 'small' or 'large' (reconstructed Table 4)"),
        "uncertainty_start": ("nonneg", 20.0, "start of the uncertainty window [s]"),
        "uncertainty_stop": ("pos", 30.0, "end of the uncertainty window [s]"),
        "uncertainty_gain": ("nonneg", 1.0, "factor on the case's biases and amplitudes"),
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
        "deflection": ("surfaces/actual", ["δe", "δa", "δr"]),
        "deflection_demand": ("surfaces/demand", ["δe", "δa", "δr"]),
        "deflection_cmd": ("surfaces/cmd", ["δe", "δa", "δr"]),
        "aero_force": ("aero/force", ["L [N]", "D [N]", "Y [N]"]),
        "aero_moment": ("aero/moment", ["l [N m]", "m [N m]", "n [N m]"]),
        "mach_qbar": ("aero/mach_qbar", ["Mach", "q̄ [Pa]"]),
        "disturbance": ("disturbance", ["d_l", "d_m", "d_n"]),
    }
    PANELS = [
        ("attitude", "attitude θ and command [rad]", ["attitude/theta", "attitude/ref"]),
        ("attitude/error", "tracking error and PPF bounds [rad]",
         ["attitude/error", "telemetry:ppf_upper", "telemetry:ppf_lower"]),
        ("surfaces", "surface deflections [rad]", ["surfaces/cmd", "surfaces/actual"]),
        ("control/ndo", "NDO estimates", ["telemetry:ndo_outer", "telemetry:ndo_inner"]),
        ("control/ppf_k", "PPF scaling k", "telemetry:ppf_k"),
    ]
    SIDE_PANELS = [("rate/omega", "rates (q, r, p) [rad/s]", None), ("flight/state", "V, γ, χ, H", None)]

    def __init__(self, model: mujoco.MjModel, prefix: str = "", name: str | None = None):
        self.model = model
        self.prefix = prefix
        if name is not None:
            self.name = name
        body = _id(model, mujoco.mjtObj.mjOBJ_BODY, prefix + "winged_cone")
        free, root = free_joint_of(model, body)
        if root != body:
            raise ModelError("the winged cone's free joint must be on body 'winged_cone'")
        self.root_body = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, root)
        self.body = body
        q0, v0 = model.jnt_qposadr[free], model.jnt_dofadr[free]
        self.qpos_pos, self.qpos_quat = slice(q0, q0 + 3), slice(q0 + 3, q0 + 7)
        self.qvel_vel, self.qvel_omega = slice(v0, v0 + 3), slice(v0 + 3, v0 + 6)
        self.surface_act = np.array([_id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, prefix + s) for s in SURFACES])
        self.act_adr = np.array([model.actuator_actadr[a] for a in self.surface_act])
        if np.any(self.act_adr < 0):
            raise ModelError("surface actuators need a first-order lag (dyntype='filter')")
        self.surface_tau = model.actuator_dynprm[self.surface_act, 0].copy()
        self.surface_range = model.actuator_ctrlrange[self.surface_act].copy()
        self.rate_limit = aero.RATE_LIMIT
        self.saturation = True
        self.configure({k: v[1] for k, v in self.INITIAL.items()})
        self._act = np.zeros(3)

    # ---- configuration ---------------------------------------------------------------------------------
    def configure(self, initial: dict) -> None:
        """Aero config, flight mode and uncertainty from the [initial] table; builds the callback."""
        mode = initial.get("flight_mode", "free")
        if mode not in FLIGHT_MODES:
            raise ValueError(f"initial.flight_mode = {mode!r} is not allowed: expected one of "
                             + ", ".join(repr(m) for m in FLIGHT_MODES))
        case = initial.get("uncertainty", "none")
        if case not in aero.UNCERTAINTY_CASES:
            raise ValueError(f"initial.uncertainty = {case!r} is not allowed: expected one of "
                             + ", ".join(repr(c) for c in aero.UNCERTAINTY_CASES))
        transfer = initial.get("transfer", "site")
        if transfer not in aero.TRANSFER_MODES:
            raise ValueError(f"initial.transfer = {transfer!r} is not allowed: expected one of "
                             + ", ".join(repr(c) for c in aero.TRANSFER_MODES))
        self.config = aero.AeroConfig(alpha_scale=float(initial.get("alpha_scale", aero.PHYSICAL_ALPHA_SCALE)),
                                      transfer=transfer)
        unc = aero.UNCERTAINTY_CASES[case].scaled(float(initial.get("uncertainty_gain", 1.0))).window(
            float(initial.get("uncertainty_start", 20.0)), float(initial.get("uncertainty_stop", 30.0)))
        if unc.stop <= unc.start:
            raise ValueError("initial.uncertainty_stop must be after uncertainty_start")
        self.uncertainty = unc
        self.flight_mode = mode
        self.handler = WingedConeAero(self.model, self.config, mode, unc, self.prefix)

    def session(self, model, data):
        """The per-run passive callback (aerodynamics, g(H), disturbance moment); removed on exit."""
        return installed(model, self.handler)

    # ---- model-level settings ----------------------------------------------------------------------------
    def bus_inertia(self) -> np.ndarray:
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

    def set_wheel_tau(self, tau: float) -> None:
        raise ValueError("wheel_tau does not apply to the winged cone (it has no wheels)")

    def set_torque_limit(self, limit: float) -> None:
        raise ValueError("torque_limit does not apply to the winged cone (surfaces are limited to ±20°)")

    def set_saturation(self, enabled: bool) -> None:
        """Enforce (or not) the ±20° surface range in MuJoCo and the range/rate clips of :meth:`limit`."""
        self.saturation = bool(enabled)
        self.model.actuator_ctrllimited[self.surface_act] = 1 if enabled else 0

    # ---- state ---------------------------------------------------------------------------------------------
    def set_initial(self, data, initial: dict) -> None:
        """[initial] → configuration (see :meth:`configure`) and this vehicle's entries of ``data``."""
        self.configure(initial)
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
        fs = flight_state(quat, data.qvel[self.qvel_vel], data.qvel[self.qvel_omega])
        p, q, r = fs["pqr"]
        H = float(data.qpos[self.qpos_pos][2])
        defl = data.act[self.act_adr].copy()
        st = HypersonicState(t, np.array([fs["alpha"], fs["beta"], fs["mu"]]), np.array([q, r, p]), fs["V"],
                             fs["gamma"], fs["chi"], H, defl, quat, self.config)
        return st, fs

    def read(self, data, t: float, buffers: dict, k: int) -> HypersonicState:
        st, fs = self._state(data, t)
        buffers["attitude"][k] = st.attitude
        buffers["rates"][k] = st.rates
        buffers["flight"][k] = (st.V, st.gamma, st.chi, st.H)
        buffers["pos"][k] = data.qpos[self.qpos_pos]
        buffers["quat"][k] = st.quat
        buffers["deflection"][k] = st.deflection
        w = aero.aero_wrench(fs["alpha"], fs["beta"], st.V, st.H, fs["pqr"], st.deflection, self.config,
                             self.uncertainty.factors(t))
        buffers["aero_force"][k] = (w.L, w.D, w.Y)
        buffers["aero_moment"][k] = w.moment_cg
        buffers["mach_qbar"][k] = (w.mach, w.qbar)
        self._act = st.deflection
        if not (abs(fs["alpha"]) <= self.ENVELOPE and abs(fs["beta"]) <= self.ENVELOPE):
            from mjatt.runner import SimulationDiverged

            raise SimulationDiverged(t, f"left the flight envelope: α = {math.degrees(fs['alpha']):.1f}°, "
                                        f"β = {math.degrees(fs['beta']):.1f}° (limit ±{math.degrees(self.ENVELOPE):g}°)")
        return st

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

    def metrics(self, t: np.ndarray, signals: dict, config: dict) -> dict[str, float]:
        """:func:`hypersonic_metrics` with the uncertainty window and ``settling_band``."""
        return hypersonic_metrics(t, signals, (self.uncertainty.start, self.uncertainty.stop),
                                  config.get("settling_band", 0.02))
