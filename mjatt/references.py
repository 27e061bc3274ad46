"""References, vehicle-independent part: the registry of every vehicle's reference types and the
signals a reference logs.

Each vehicle declares its reference types in its folder (``Vehicle.references``:
``{type: (class, {key: (kind, default)}, required keys)}``, kinds of :mod:`mjatt.schema`).
"""

from __future__ import annotations

__all__ = ["references", "reference_vehicle", "reference_signals"]


def references() -> dict:
    """type → (class, schema, required keys) over every registered vehicle."""
    from mjatt import vehicles

    out = {}
    for v in vehicles.registry().values():
        out.update(v.get("references"))
    return out


def reference_vehicle() -> dict[str, str]:
    """reference type → the vehicle it is for."""
    from mjatt import vehicles

    return {kind: v.name for v in vehicles.registry().values() for kind in v.get("references")}


def reference_signals(reference, times) -> dict:
    """The reference's logged signals at ``times``: a trajectory's ``sample`` dict with each key
    prefixed ``ref_``, or an attitude reference's pair as ``ref_quat`` (N, 4), ``ref_omega`` (N, 3)."""
    out = reference.sample(times)
    if isinstance(out, dict):  # trajectories: pos, vel, acc, yaw, ...
        return {f"ref_{k}": v for k, v in out.items()}
    q, w = out
    return {"ref_quat": q, "ref_omega": w}
