"""Body torque → wheel torques for a wheel array of any geometry (pure numpy: the analytic model uses it too).

The wheels' torque map is the 3 × N matrix ``B`` whose column i is the torque wheel i's motor puts on its
rotor per unit command, in the bus frame (its spin axis a_i times the actuator's gear and gain).  The
rotor pushes the bus back, so N commands ``u`` give the bus ``−B u`` (after the lag).  A law designs a body
torque T; the commands are the minimum-norm solution of ``−B u = T``::

    u = −B⁺ T,   B⁺ = Bᵀ (B Bᵀ)⁻¹                                   (rank B = 3)

the least-squares solution Basilisk's ``rwMotorTorque`` computes over the controlled axes (all three here).
For the thesis's triad (B = I) this is T_w = −T (thesis eq 10): :class:`Allocation` then does exactly
that arithmetic, and for any signed permutation of unit columns (wheels on the bus axes in another
order or sense) B⁺ = Bᵀ exactly, so no rounding of a pseudo-inverse enters either.

Saturation (the wheels' ctrlrange, enforced when a scenario asks for it) has two rules:

* ``"clip"``: each wheel clipped to its own range, the thesis's model of three independent wheels, one
  per bus axis (Table 1: ±1 N m per wheel); its saturation studies are flown this way;
* ``"scale"``: the whole command vector scaled by one factor so the wheel nearest its limit sits on it;
  the torque keeps its direction (what a redundant array needs: clipping one wheel of a pyramid turns
  the torque and leaks into the others' axes).

``"auto"`` (the default) is ``clip`` for wheels along the bus axes (a signed permutation) and ``scale``
for every other geometry.
"""

from __future__ import annotations

import numpy as np

__all__ = ["Allocation", "SATURATION_RULES", "is_signed_permutation", "scale_into"]

#: the wheel-saturation rules a scenario may name ([plant] wheel_saturation)
SATURATION_RULES = ("auto", "clip", "scale")
#: columns closer than this to a signed unit vector count as one (a wheel body rotated by 90° reads
#: its axis as e.g. (2.2e-16, 1, 0): the same axis)
AXIS_TOLERANCE = 1e-9


def is_signed_permutation(B: np.ndarray, tol: float = AXIS_TOLERANCE) -> bool:
    """True if ``B`` (3 × 3) has exactly one ±1 per row and column and zeros elsewhere, to ``tol``."""
    B = np.asarray(B, float)
    if B.shape != (3, 3):
        return False
    snapped = np.round(B)
    return bool(np.all(np.abs(B - snapped) <= tol) and np.all(np.abs(snapped).sum(axis=0) == 1)
                and np.all(np.abs(snapped).sum(axis=1) == 1))


def scale_into(u: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> float:
    """The largest factor c ≤ 1 with ``lo ≤ c u ≤ hi`` component-wise (``lo < 0 < hi``)."""
    c = 1.0
    for ui, l, h in zip(u.tolist(), lo.tolist(), hi.tolist()):
        if ui > h:
            c = min(c, h / ui)
        elif ui < l:
            c = min(c, l / ui)
    return c


class Allocation:
    """The minimum-norm allocation of one wheel array.

    Args:
        torque_map: B, 3 × N (bus frame, N m per unit command).
        names: the wheels' names (for messages).
    Raises:
        ValueError: rank B < 3 (one line naming the wheels and their axes).
    """

    def __init__(self, torque_map, names):
        B = np.asarray(torque_map, float)
        self.names = tuple(names)
        rank = int(np.linalg.matrix_rank(B)) if B.size else 0
        if rank < 3:
            axes = "; ".join(f"{n} ({', '.join(f'{x:.4g}' for x in col / np.linalg.norm(col))})"
                             for n, col in zip(self.names, B.T))
            raise ValueError(f"the wheel axes span only {rank} of the 3 bus axes (rank {rank}): {axes}; a spacecraft "
                             "needs wheels whose axes span all three (add a wheel off their plane or line)")
        self.permutation = is_signed_permutation(B)
        #: B itself, snapped to exact ±1/0 when the wheels lie along the bus axes
        self.B = np.round(B) if self.permutation else B
        self.identity = self.permutation and bool(np.array_equal(self.B, np.eye(3)))
        #: B⁺ (N × 3): exact Bᵀ for a signed permutation
        self.pinv = self.B.T.copy() if self.permutation else np.linalg.pinv(self.B)

    def command(self, body_torque) -> np.ndarray:
        """Wheel commands for a desired body torque: u = −B⁺ T (T_w = −T for the thesis's triad)."""
        T = np.asarray(body_torque, float)
        return -T if self.identity else -(self.pinv @ T)

    def body_torque(self, u) -> np.ndarray:
        """The body torque commands ``u`` make once the lags have settled: −B u."""
        return -(self.B @ np.asarray(u, float))

    def rule(self, requested: str) -> str:
        """``requested`` ("auto", "clip", "scale") resolved for this array."""
        return ("clip" if self.permutation else "scale") if requested == "auto" else requested

    def limit(self, body_torque, lo: np.ndarray, hi: np.ndarray, rule: str) -> np.ndarray:
        """The body torque after the wheels' limits [lo, hi] (per wheel command) under ``rule``.

        For the thesis's triad with ``clip`` this is the component-wise clip of T itself, the arithmetic
        the shipped saturation scenarios were pinned with."""
        T = np.asarray(body_torque, float)
        if self.identity and rule == "clip":
            return np.minimum(np.maximum(T, -hi), -lo)  # T = −u: u ∈ [lo, hi] ⇔ T ∈ [−hi, −lo]
        u = self.command(T)
        if rule == "clip":
            return self.body_torque(np.minimum(np.maximum(u, lo), hi))
        return T * scale_into(u, lo, hi)
