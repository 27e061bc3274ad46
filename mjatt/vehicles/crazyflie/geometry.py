"""A multirotor read from its compiled MJCF: which actuators push on the vehicle, where and along what, and
the 4 × N allocation B from their controls to [collective thrust, moments about the centre of mass].

*Structure, not names.*  The vehicle is a free-jointed body; its actuators are every actuator whose
transmission is a site on that body (or on a body welded to it, i.e. with no joint in between): a
thruster at a site (MJCF ``gear`` = force along the site axes plus an optional moment, e.g. a rotor's
reaction yaw ``gear="0 0 1 0 0 ±κ"``) or a body-wrench motor (pure force or pure moment on a site, as in a
model with one thrust motor and three moment motors).  Actuators named ``disturbance_x/y/z`` are the
scenario's disturbance inputs, not controls.  Every position and axis is taken in the root body's frame by
composing the frames of the welded bodies and of the site, relative to the CoM of the whole welded set.

*The allocation* follows MuJoCo's own transmission for a site (no ``refsite``): with the site's rotation R
and position r (body frame, relative to the CoM), an actuator of scalar force F = gain · u applies
the force R gear[0:3] F at the site and the moment R gear[3:6] F, so its column of B is
gain · [ (R g_f)_z,  r × (R g_f) + R g_m ].  Only the body-z component of the force enters the collective
thrust; a force with lateral components is refused (the laws model thrust along body z only).

Nothing here decides what the laws do; :func:`published_constants` only says whether the compiled model is
paper 001's vehicle (then the laws use that paper's printed constants, which the model equals).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from mjatt.errors import ModelError
from mjatt.multirotor import MultirotorModel, uncontrollable_axis
from mjatt.vehicles.crazyflie import paper

__all__ = ["Multirotor", "multirotor_from_model", "published_constants", "DISTURBANCE_NAMES"]

#: the default names of the disturbance actuators (body moments about x, y, z)
DISTURBANCE_NAMES = ("disturbance_x", "disturbance_y", "disturbance_z")

_FILTERS = (int(mujoco.mjtDyn.mjDYN_FILTER), int(mujoco.mjtDyn.mjDYN_FILTEREXACT))


@dataclass
class Multirotor:
    """What :func:`multirotor_from_model` found (ids are the model's; frames are the root body's)."""

    body: int                    # the free-jointed root body
    actuators: np.ndarray        # (N,) control actuators, in model order
    names: tuple[str, ...]       # their names (prefix removed)
    allocation: np.ndarray       # (4, N) B
    ctrl_range: np.ndarray       # (N, 2) ctrlrange (±inf where the actuator has none)
    lag: np.ndarray              # (N,) activation address, −1 for an actuator without a lag
    disturbance: np.ndarray      # disturbance actuators (x, y, z) or an empty array
    mass: float
    com: np.ndarray              # (3,) CoM in the root body's frame [m]
    inertia: np.ndarray          # (3, 3) about the CoM, root body axes [kg m²]
    gravity: float

    @property
    def n(self) -> int:
        return len(self.actuators)


def _quat_mat(q) -> np.ndarray:
    R = np.empty(9)
    mujoco.mju_quat2Mat(R, np.asarray(q, float))
    return R.reshape(3, 3)


def _welded(model, root: int) -> list[int]:
    """The root body and every descendant reached without crossing a joint (one rigid piece)."""
    out = [root]
    for b in range(root + 1, model.nbody):
        if model.body_parentid[b] in out and model.body_jntnum[b] == 0:
            out.append(b)
    return out


def _frames(model, bodies: list[int]) -> dict[int, tuple[np.ndarray, np.ndarray]]:
    """(R, p) of each body's frame in the root body's frame (model constants, composed down the tree).  The
    root itself is exactly (I, 0), so a model whose parts sit on the root body keeps its MJCF numbers."""
    out = {bodies[0]: (np.eye(3), np.zeros(3))}
    for b in bodies[1:]:
        Rp, pp = out[int(model.body_parentid[b])]
        out[b] = (Rp @ _quat_mat(model.body_quat[b]), pp + Rp @ model.body_pos[b])
    return out


def _mass_properties(model, bodies, frames) -> tuple[float, np.ndarray, np.ndarray]:
    """Total mass, CoM and the inertia tensor about it (root frame) of the welded bodies."""
    masses = np.array([model.body_mass[b] for b in bodies])
    mass = float(masses.sum())
    if len(bodies) == 1:  # the usual case: the body's own numbers, no arithmetic on them
        b = bodies[0]
        R = _quat_mat(model.body_iquat[b])
        return mass, model.body_ipos[b].copy(), R @ np.diag(model.body_inertia[b]) @ R.T
    centres = [frames[b][1] + frames[b][0] @ model.body_ipos[b] for b in bodies]
    com = sum(m * c for m, c in zip(masses, centres)) / mass
    inertia = np.zeros((3, 3))
    for b, m, c in zip(bodies, masses, centres):
        R = frames[b][0] @ _quat_mat(model.body_iquat[b])
        d = c - com
        inertia += R @ np.diag(model.body_inertia[b]) @ R.T + m * (d @ d * np.eye(3) - np.outer(d, d))
    return mass, com, inertia


def multirotor_from_model(model, body: int, prefix: str = "", vehicle: str = "crazyflie",
                          actuator_names=None) -> Multirotor:
    """The multirotor whose free-jointed root body is ``body``; ModelError (one line) when its actuators
    cannot fly it.  ``actuator_names``: an explicit list of the control actuators (without ``prefix``)
    instead of every actuator found on the body."""
    def fail(what):
        return ModelError(f"{vehicle} model: {what}")

    name = lambda obj, i: mujoco.mj_id2name(model, obj, int(i)) or f"#{int(i)}"  # noqa: E731
    bodies = _welded(model, body)
    frames = _frames(model, bodies)
    mass, com, inertia = _mass_properties(model, bodies, frames)
    if not mass > 0:
        raise fail(f"body {name(mujoco.mjtObj.mjOBJ_BODY, body)!r} has no mass")

    on_body, disturbance = [], {}
    for a in range(model.nu):
        if int(model.actuator_trntype[a]) != int(mujoco.mjtTrn.mjTRN_SITE):
            continue
        site = int(model.actuator_trnid[a, 0])
        if int(model.site_bodyid[site]) not in frames:
            continue
        label = name(mujoco.mjtObj.mjOBJ_ACTUATOR, a).removeprefix(prefix)
        if label in DISTURBANCE_NAMES:
            disturbance[label] = a
        else:
            on_body.append((a, label))
    if actuator_names is not None:
        found = {label: a for a, label in on_body}
        from mjatt.schema import suggest

        for n in actuator_names:
            if n not in found:
                raise fail(f"actuator {prefix + n!r} (parts.actuators) is not an actuator on a site of the vehicle "
                           f"body{suggest(n, list(found))}; found: {', '.join(found) or 'none'}")
        on_body = [(found[n], n) for n in actuator_names]
    if not on_body:
        raise fail(f"no actuator acts on body {name(mujoco.mjtObj.mjOBJ_BODY, body)!r} (a multirotor needs "
                   "thrusters or body-wrench motors on sites of its body; see docs/models.md)")

    ids = np.array([a for a, _ in on_body])
    labels = tuple(label for _, label in on_body)
    B = np.zeros((4, len(ids)))
    for j, (a, label) in enumerate(on_body):
        if (int(model.actuator_gaintype[a]) != int(mujoco.mjtGain.mjGAIN_FIXED)
                or int(model.actuator_biastype[a]) != int(mujoco.mjtBias.mjBIAS_NONE)):
            raise fail(f"actuator {label!r}: the allocation needs force = gain × control (gaintype fixed, "
                       "biastype none)")
        if model.actuator_trnid[a, 1] >= 0:
            raise fail(f"actuator {label!r}: a site transmission with a refsite is not a thruster")
        site = int(model.actuator_trnid[a, 0])
        Rb, pb = frames[int(model.site_bodyid[site])]
        R = Rb @ _quat_mat(model.site_quat[site])
        r = pb + Rb @ model.site_pos[site] - com
        gear = model.actuator_gear[a]
        force, moment = R @ gear[:3], R @ gear[3:]
        if abs(force[0]) > 1e-12 * max(1.0, abs(force[2])) or abs(force[1]) > 1e-12 * max(1.0, abs(force[2])):
            raise fail(f"actuator {label!r} pushes along body {np.round(force, 6).tolist()}: the laws model thrust "
                       "along body z only")
        gain = model.actuator_gainprm[a, 0]
        B[:, j] = [gain * force[2], *(gain * (np.cross(r, force) + moment))]
    why = uncontrollable_axis(B)
    if why:
        raise fail(f"its actuators ({', '.join(labels)}) cannot command all four axes: {why} — the allocation "
                   f"has rank {np.linalg.matrix_rank(B)} < 4 (check the yaw moment signs of the rotors' gear)")

    limited = model.actuator_ctrllimited[ids].astype(bool)
    rng = np.where(limited[:, None], model.actuator_ctrlrange[ids], [-np.inf, np.inf])
    lag = np.array([model.actuator_actadr[a] if int(model.actuator_dyntype[a]) in _FILTERS else -1 for a in ids])
    other_dyn = [label for a, label in on_body
                 if model.actuator_actadr[a] >= 0 and int(model.actuator_dyntype[a]) not in _FILTERS]
    if other_dyn:
        raise fail(f"actuator(s) {', '.join(map(repr, other_dyn))} have activation dynamics other than a "
                   "first-order lag (dyntype filter or filterexact)")
    dist = np.array([disturbance[n] for n in DISTURBANCE_NAMES]) if len(disturbance) == 3 else np.array([], int)
    return Multirotor(body, ids, labels, B, rng, lag, dist, mass, com, inertia, float(-model.opt.gravity[2]))


def published_constants(rotor: Multirotor) -> dict | None:
    """Paper 001's law constants (and its K) when the compiled model is paper 001's vehicle — mass, inertia
    (diagonal, principal axes = body axes), CoM at the body origin, the eq 4 allocation with the printed arm and
    κ, each rotor's range [0, K_F Ω_max²] as the MJCF rounds it and g — compared exactly; else None."""
    from mjatt.controllers.quadrotor import mixer_matrix

    same = (rotor.n == 4 and rotor.mass == paper.MASS and rotor.gravity == paper.GRAVITY
            and np.array_equal(rotor.inertia, np.diag(paper.INERTIA)) and not np.any(rotor.com)
            and np.array_equal(rotor.allocation, mixer_matrix(paper.ARM, paper.KAPPA))
            and np.array_equal(rotor.ctrl_range, [[paper.OMEGA_MIN, round(paper.THRUST_MAX, 5)]] * 4))
    return {"constants": dict(paper.LAW_CONSTANTS), "K": paper.PUBLISHED_K} if same else None


def law_model(rotor: Multirotor) -> MultirotorModel:
    """The description a law is designed for (the nominal model, before any [plant] change)."""
    return MultirotorModel(mass=rotor.mass, inertia=rotor.inertia.copy(), allocation=rotor.allocation.copy(),
                           ctrl_range=rotor.ctrl_range.copy(), gravity=rotor.gravity, names=rotor.names,
                           published=published_constants(rotor))
