"""What a multirotor law and a multirotor adapter share: the typed state a law reads and the vehicle
description it is designed for.  Pure numpy: the laws (``mjatt.controllers``) and the vehicles
(``mjatt.vehicles``) both import this module, and neither imports the other for it.

:class:`MultirotorModel` is read from the compiled MJCF by the vehicle
(:func:`mjatt.vehicles.crazyflie.geometry.multirotor_from_model`); a law takes every physical value it does
not get as an explicit parameter from it.  ``allocation`` is the 4 × N map B from the N actuator controls
to the wrench [collective thrust along body z (N), moments about the centre of mass (N m), body frame]:
``wrench = B u``.  ``published`` holds a paper's printed law constants when the model *is* that paper's
vehicle (its compiled mass, inertia and layout equal the printed ones), else None.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["QuadrotorState", "MultirotorModel", "AXES", "uncontrollable_axis", "hover_controls"]

#: the wrench components, in the order of the allocation's rows
AXES = ("thrust", "roll", "pitch", "yaw")


@dataclass(slots=True)
class QuadrotorState:
    """What a multirotor law may read at a sample instant (MuJoCo free joint: qpos, qvel).

    Attributes:
        t: simulation time [s].
        pos: CoM position (3,) [m], world frame (for a model whose CoM is off the body origin the adapter
            moves the free joint's point to the CoM).
        vel: CoM velocity (3,) [m/s], world frame.
        quat: attitude (4,) w-first, body → world.
        omega: body rate (p, q, r) (3,) [rad/s], body frame.
    """

    t: float
    pos: np.ndarray
    vel: np.ndarray
    quat: np.ndarray
    omega: np.ndarray


@dataclass(frozen=True)
class MultirotorModel:
    """A multirotor as a law needs it (SI, body frame, about the centre of mass).

    Attributes:
        mass: total mass [kg].
        inertia: 3×3 inertia tensor about the CoM, body axes [kg m²] (products included).
        allocation: 4×N map B from actuator controls to [thrust, roll, pitch, yaw moment].
        ctrl_range: (N, 2) control range of each actuator (its ctrlrange; the bound the law respects).
        gravity: g [m/s²] (the model's −gravity_z).
        names: the N actuator names (recordings, messages).
        published: a paper's law constants when this is that paper's vehicle (see the module doc), else None.
    """

    mass: float
    inertia: np.ndarray
    allocation: np.ndarray
    ctrl_range: np.ndarray
    gravity: float
    names: tuple[str, ...] = ()
    published: dict | None = field(default=None, compare=False)

    @property
    def n(self) -> int:
        return int(self.allocation.shape[1])


def uncontrollable_axis(B: np.ndarray, tol: float = 1e-9) -> str:
    """'' when B (4×N) has rank 4; else which wrench axis it cannot command on its own, in words: an
    axis whose row is zero ("yaw has no actuator"), or the first axis whose row is a combination of the
    earlier rows ("yaw is coupled to roll")."""
    B = np.asarray(B, float)
    scale = np.abs(B).max(axis=1, keepdims=True)
    rows = B / np.where(scale > 0, scale, 1.0)  # each axis in its own units
    if np.linalg.matrix_rank(rows, tol) == 4:
        return ""
    for i, axis in enumerate(AXES):
        if scale[i, 0] == 0:
            return f"{axis} has no actuator (its row of the allocation is zero)"
    for i in range(1, 4):
        if np.linalg.matrix_rank(rows[: i + 1], tol) <= i:
            # the smallest set of earlier rows it depends on, for the words
            for j in range(i):
                if np.linalg.matrix_rank(rows[[j, i]], tol) == 1:
                    return f"{AXES[i]} is coupled to {AXES[j]} (their rows of the allocation are proportional)"
            return f"{AXES[i]} is a combination of {', '.join(AXES[:i])}"
    return "the allocation has rank < 4"


def hover_controls(model: MultirotorModel) -> np.ndarray:
    """The minimum-norm controls u with B u = [m g, 0, 0, 0] (pseudo-inverse; no range applied)."""
    target = np.array([model.mass * model.gravity, 0.0, 0.0, 0.0])
    return np.linalg.pinv(model.allocation) @ target
