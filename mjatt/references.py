"""The signals a reference logs, whatever the vehicle (each vehicle declares its reference types in its
folder: ``Vehicle.references``)."""

from __future__ import annotations

__all__ = ["reference_signals"]


def reference_signals(reference, times) -> dict:
    """The reference's logged signals at ``times``: a trajectory's ``sample`` dict with each key
    prefixed ``ref_``, or an attitude reference's pair as ``ref_quat`` (N, 4), ``ref_omega`` (N, 3)."""
    out = reference.sample(times)
    if isinstance(out, dict):  # trajectories: pos, vel, acc, yaw, ...
        return {f"ref_{k}": v for k, v in out.items()}
    q, w = out
    return {"ref_quat": q, "ref_omega": w}
