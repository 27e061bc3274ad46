"""Attitude references: what the controller tracks and what the errors are measured against.

A reference is an object with ``__call__(t) -> (q_r, ω_r)`` (w-first quaternion, body-frame rate of the
reference frame [rad/s]) and ``sample(times) -> (Q_r (N, 4), W_r (N, 3))``.  Laws that track something
else as well (e.g. Euler angles) may read extra methods of their reference.

``REFERENCES`` maps a scenario's ``[reference] type`` to (class, parameter schema, required keys); the
schema kinds are those of :mod:`mjatt.scenario`.
"""

from __future__ import annotations

from mjatt.state import ConstantAttitude

__all__ = ["REFERENCES", "ConstantAttitude"]

#: type → (class, {key: (kind, default)}, required keys)
REFERENCES = {
    "constant": (ConstantAttitude, {"quat": ("quat", [1.0, 0.0, 0.0, 0.0]), "omega": ("vec3", [0.0, 0.0, 0.0])}, ()),
}
