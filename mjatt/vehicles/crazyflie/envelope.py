"""The Crazyflie's envelope as comparisons (``[limits]`` max_position_error, floor, max_tilt): the one
definition that the single run's check (:meth:`~mjatt.vehicles.crazyflie.adapter.CrazyflieAdapter.envelope`),
the batch's (:mod:`~mjatt.vehicles.crazyflie.batch_io`) and the compiled loop of periods
(:mod:`~mjatt.vehicles.crazyflie.compiled_loop`) call, compiled where they are (numba)."""

from __future__ import annotations

__all__ = ["envelope_measures", "outside_envelope"]


def outside_envelope(x, y, z, qw, qx, qy, qz, rx, ry, rz, bound2, floor, min_cos) -> bool:
    """Whether a vehicle with its CoM at (x, y, z) and attitude q = (qw, qx, qy, qz) has left its envelope
    (:meth:`CrazyflieAdapter.envelope`): farther than sqrt(bound2) from the reference (rx, ry, rz), below
    ``floor``, or tilted so that cos(tilt of body z) < min_cos; NaN counts as outside.  Scalar arithmetic:
    the single run's check, the batch's (:mod:`~mjatt.vehicles.crazyflie.batch_io`) and the compiled loop
    (:mod:`~mjatt.vehicles.crazyflie.compiled_loop`) all call this, compiled where they are."""
    e2, cos_tilt = envelope_measures(x, y, z, qw, qx, qy, qz, rx, ry, rz)
    return not (e2 <= bound2 and z >= floor and cos_tilt >= min_cos)


def envelope_measures(x, y, z, qw, qx, qy, qz, rx, ry, rz) -> tuple[float, float]:
    """(squared distance of the CoM (x, y, z) from the reference (rx, ry, rz), cos of the tilt of body z
    from world z for q = (qw, qx, qy, qz), normalised)."""
    dx, dy, dz = x - rx, y - ry, z - rz
    return dx * dx + dy * dy + dz * dz, 1.0 - 2.0 * (qx * qx + qy * qy) / (qw * qw + qx * qx + qy * qy + qz * qz)
