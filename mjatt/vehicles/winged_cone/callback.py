"""Per-run MuJoCo passive callback for the winged-cone aerodynamics (and altitude-dependent gravity).

MuJoCo's ``mjcb_passive`` is process-global and called once per RK4 stage (4× per step); forces added
to ``qfrc_passive`` there are re-evaluated at every stage, so the aerodynamics are integrated to RK4's
order (``xfrc_applied`` set once per step would be held over the stages: first order).

* :func:`installed` (a context manager) registers a handler for **one model** and removes it on exit,
  also when the body raises.  Handlers live in a dict keyed by the model's pointer
  (``MjModel._address``; a list per model, so two vehicles of one scene can each have theirs), so
  several models (runs) can coexist in one process; one dispatcher is
  installed while the dict is non-empty and the callback that was there before is restored when it
  empties (and called for models we do not know).
* :class:`WingedConeAero` is the handler (the reference; :mod:`mjatt.vehicles.winged_cone.compiled` is the
  same force compiled, the default backend): from the body's own MuJoCo state (free-joint velocity,
  orientation, altitude = world z of the CoM, surface deflections = ``data.act``) it computes α, β, V,
  Mach, q̄ and the polynomial wrench (:mod:`mjatt.vehicles.winged_cone.aero`) and adds it with ``mj_applyFT``:
  the force at the site ``aero_centre`` (transfer = "site": the transfer moment arises from r × F), or
  at the CoM with the moments about the CoM ("eq1", "none").

Flight modes:

* ``"free"`` (default, the paper's 6-DOF simulation): force, moments and m g(H) along −z_world at the
  CoM; V, γ, χ and H evolve.
* ``"frozen"``: the flight path is held (V, γ, χ constant, as in the derivation of eq 1's attitude
  equations).  Realised by applying **only the moment about the CoM** (transfer included) and no force
  and no gravity: the CoM (the free joint's origin) then moves with exactly its initial velocity (a
  straight line at constant speed — also under RK4, exactly), and the rotation obeys Euler's equations
  with the aerodynamic moment.  This equals applying the exact force −(F_aero + m g) that holds V and γ.
  The airspeed seen by the aerodynamics is the body's actual velocity (constant), the altitude its
  actual z (constant for γ = 0).

Plant uncertainty (:class:`mjatt.vehicles.winged_cone.aero.Uncertainty`, evaluated at each stage's time): the
coefficient and density factors go into the wrench; a factor s on the inertia (J' = s J, all axes) is
realised exactly by scaling the total moment about the CoM by 1/s: J' ω̇ + ω × J' ω = M is
J ω̇ + ω × J ω = M / s.  The external disturbance moment (:meth:`WingedConeAero.set_moment`, FRD body
axes, held by the runner over a control period) is added to the moments (and scaled by 1/s likewise).
"""

from __future__ import annotations

import contextlib
from typing import Callable

import mujoco
import numpy as np

from mjatt.errors import CallbackError, ModelError
from mjatt.vehicles.winged_cone import aero

__all__ = ["installed", "install", "remove", "install_many", "remove_many", "installed_callback", "active_models",
           "WingedConeAero", "FLIGHT_MODES", "CallbackError"]

FLIGHT_MODES = ("free", "frozen")

_handlers: dict[int, list[Callable]] = {}
_previous: list = []  # [callback installed before ours] while ours is installed




def _dispatch(m, d) -> None:
    handlers = _handlers.get(m._address)
    if handlers is not None:
        for h in handlers:
            h(m, d)
    elif _previous and _previous[0] is not None:
        _previous[0](m, d)


def _callback():
    """The global callback for the installed handlers: the compiled C function itself when every handler
    has one (``c_callback``: :mod:`mjatt.vehicles.winged_cone.compiled`, which applies only rows bound to
    the stepped model and data) and there is no earlier callback to chain to; else the Python dispatcher
    (a compiled handler called from it applies its own row)."""
    hs = [h for lst in _handlers.values() for h in lst]
    if hs and not (_previous and _previous[0] is not None):
        c = [getattr(h, "c_callback", None) for h in hs]
        if all(x is not None and x is c[0] for x in c):
            return c[0]
    return _dispatch


def install(model: mujoco.MjModel, handler: Callable) -> None:
    """Register ``handler(m, d)`` for ``model`` (several per model: e.g. two vehicles of one scene);
    installs the dispatcher if it is the first."""
    install_many([(model, handler)])


def install_many(pairs) -> None:
    """Register many ``(model, handler)`` pairs (a batch's cases: thousands), choosing the global callback
    once; all or none are registered."""
    done = []
    try:
        for model, handler in pairs:
            handlers = _handlers.setdefault(model._address, [])
            if any(h is handler for h in handlers):
                del_if_empty(model)
                raise CallbackError("this handler is already installed for this model")
            if len(_handlers) == 1 and not handlers:
                _previous[:] = [mujoco.get_mjcb_passive()]
            handlers.append(handler)
            done.append((model, handler))
    except BaseException:
        remove_many(done)
        raise
    mujoco.set_mjcb_passive(_callback())


def remove_many(pairs) -> None:
    """Unregister many ``(model, handler)`` pairs, choosing the global callback once."""
    for model, handler in pairs:
        handlers = _handlers.get(model._address)
        if handlers is not None:
            handlers[:] = [h for h in handlers if h is not handler]
            del_if_empty(model)
    if not _handlers and _previous:
        mujoco.set_mjcb_passive(_previous[0])
        _previous.clear()
    elif _handlers:
        mujoco.set_mjcb_passive(_callback())


def installed_callback():
    """The global callback :func:`install` chose for the installed handlers (None when none are)."""
    return _callback() if _handlers else None


def del_if_empty(model: mujoco.MjModel) -> None:
    if not _handlers.get(model._address, True):
        del _handlers[model._address]


def remove(model: mujoco.MjModel, handler: Callable | None = None) -> None:
    """Unregister ``handler`` (default: all of ``model``'s); restores the previous global callback
    when no model has one left."""
    mine = list(_handlers.get(model._address, ())) if handler is None else [handler]
    remove_many([(model, h) for h in mine])


def active_models() -> int:
    """How many models have a handler installed now."""
    return len(_handlers)


@contextlib.contextmanager
def installed(model: mujoco.MjModel, handler: Callable):
    """``with installed(model, handler): mj_step(...)`` — the handler is removed on exit, always."""
    install(model, handler)
    try:
        yield handler
    finally:
        remove(model, handler)


class WingedConeAero:
    """The winged-cone's passive force: aerodynamics, g(H), disturbance moment, uncertainty.

    Args:
        model: the compiled model (body ``winged_cone`` with a free joint, site ``aero_centre``,
            actuators ``elevon_left``, ``elevon_right``, ``rudder`` with activations).
        config: :class:`aero.AeroConfig` (α scale, transfer mode).
        flight_mode: ``"free"`` or ``"frozen"``.
        uncertainty: :class:`aero.Uncertainty` (default none).
    """

    def __init__(self, model: mujoco.MjModel, config: aero.AeroConfig = aero.PHYSICAL, flight_mode: str = "free",
                 uncertainty: aero.Uncertainty = aero.NO_UNCERTAINTY, prefix: str = ""):
        if flight_mode not in FLIGHT_MODES:
            raise ValueError(f"flight_mode = {flight_mode!r}: expected one of {', '.join(FLIGHT_MODES)}")
        self.config, self.flight_mode, self.uncertainty = config, flight_mode, uncertainty
        self.body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, prefix + "winged_cone")
        self.site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, prefix + "aero_centre")
        if self.body < 0 or self.site < 0:
            raise ModelError("winged_cone model: needs a body 'winged_cone' and a site 'aero_centre' (see docs/models.md)")
        root = self.body  # the free joint: on the body, or on a scene's attachment frame above it
        while root > 0 and model.body_jntnum[root] == 0:
            root = int(model.body_parentid[root])
        jnt = model.body_jntadr[root]
        if root <= 0 or model.jnt_type[jnt] != mujoco.mjtJoint.mjJNT_FREE:
            raise ModelError("winged_cone model: body 'winged_cone' needs a free joint")
        self.dof = int(model.jnt_dofadr[jnt])
        acts = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, prefix + n)
                for n in ("elevon_left", "elevon_right", "rudder")]
        if min(acts) < 0 or min(model.actuator_actadr[a] for a in acts) < 0:
            raise ModelError("winged_cone model: needs actuators elevon_left, elevon_right, rudder with activations")
        self.act_adr = np.array([model.actuator_actadr[a] for a in acts])
        self.mass = float(model.body_subtreemass[self.body])
        lever = model.site_pos[self.site]
        if not np.allclose(lever, [config.x_cg, 0.0, 0.0]) and config.transfer == "site":
            raise ModelError(f"winged_cone model: site 'aero_centre' at {lever.tolist()} but the aerodynamic reference "
                             f"point x_cg is ({config.x_cg}, 0, 0) (transfer = 'site')")
        if np.any(model.opt.gravity != 0) and model.body_gravcomp[self.body] != 1.0:
            raise ModelError("winged_cone model: opt.gravity must be 0 (or compensated by gravcomp = 1): the callback "
                             "applies g(H)")
        self.moment_frd = np.zeros(3)  # external disturbance moment (l, m, n) [N m], FRD
        self._zero = np.zeros(3)
        self.calls = 0

    def set_moment(self, moment_frd) -> None:
        """External disturbance moment (l, m, n) [N m] in FRD body axes, held until changed."""
        self.moment_frd = np.asarray(moment_frd, dtype=float).copy()

    # ---- state → aerodynamic inputs (also used by the adapter to log at the sample instants)
    def inputs(self, d) -> dict:
        """α, β, V, H, (p, q, r), deflections and the body rotation from ``d`` (after kinematics)."""
        R = d.xmat[self.body].reshape(3, 3)           # FLU body → world
        v_world = d.qvel[self.dof:self.dof + 3]       # CoM velocity (the free joint's origin is the CoM)
        w = d.qvel[self.dof + 3:self.dof + 6]         # FLU body rate
        v_flu = R.T @ v_world
        V, alpha, beta = aero.airspeed_angles((v_flu[0], -v_flu[1], -v_flu[2]))
        return {"R": R, "V": V, "alpha": alpha, "beta": beta, "H": float(d.xipos[self.body][2]),
                "pqr": (w[0], -w[1], -w[2]), "deflection": d.act[self.act_adr]}

    def wrench(self, d, inputs: dict | None = None) -> aero.Wrench:
        s = self.inputs(d) if inputs is None else inputs
        return aero.aero_wrench(s["alpha"], s["beta"], s["V"], s["H"], s["pqr"], s["deflection"], self.config,
                                self.uncertainty.factors(d.time))

    def __call__(self, m, d) -> None:
        self.calls += 1
        s = self.inputs(d)
        factors = self.uncertainty.factors(d.time)
        w = aero.aero_wrench(s["alpha"], s["beta"], s["V"], s["H"], s["pqr"], s["deflection"], self.config, factors)
        R = s["R"]
        j_scale = 1.0 if factors is None else factors["J"]
        frozen = self.flight_mode == "frozen"
        com = d.xipos[self.body]
        ext = self.moment_frd
        if self.config.transfer == "site" and j_scale == 1.0 and not frozen:
            # the force at the site: MuJoCo's r × F makes the transfer moment
            f = w.force
            mf = w.moment_ref + ext
            mujoco.mj_applyFT(m, d, R @ np.array([f[0], -f[1], -f[2]]), R @ np.array([mf[0], -mf[1], -mf[2]]),
                              d.site_xpos[self.site], self.body, d.qfrc_passive)
        else:
            mc = (w.moment_cg + ext) / j_scale
            force = self._zero if frozen else (lambda f: R @ np.array([f[0], -f[1], -f[2]]))(w.force)
            mujoco.mj_applyFT(m, d, force, R @ np.array([mc[0], -mc[1], -mc[2]]), com, self.body, d.qfrc_passive)
        if not frozen:
            mujoco.mj_applyFT(m, d, np.array([0.0, 0.0, -self.mass * aero.gravity(float(com[2]))]), self._zero, com,
                              self.body, d.qfrc_passive)
