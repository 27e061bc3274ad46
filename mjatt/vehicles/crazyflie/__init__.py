"""The Crazyflie 2.0 quadrotor of paper 001: one rigid body with four rotor-thrust actuators and their
first-order lag (``models_xml/crazyflie.xml``).

Its folder: ``adapter.py`` (MjData ↔ :class:`~mjatt.vehicles.crazyflie.state.QuadrotorState`, the eq 4
mixer), ``state.py``, ``metrics.py`` (tracking indices), ``references.py`` (paper 001's trajectories),
``analytic.py`` (eq 1–6 in scipy) and ``crosscheck.py``, ``env.py`` (dm_env hover task).
"""

from mjatt.vehicles.base import Vehicle

_P = __name__

VEHICLE = Vehicle(
    name="crazyflie",
    title="Crazyflie 2.0 quadrotor, four rotor thrusts (paper 001)",
    adapter=f"{_P}.adapter:CrazyflieAdapter",
    model="crazyflie",
    controller="quad_pd",
    reference="hover",
    references=f"{_P}.references:REFERENCES",
    metrics=f"{_P}.metrics:crazyflie_metrics",
    metric_docs=f"{_P}.metrics:QUAD_METRIC_DOCS",
    metric_stream=f"{_P}.metrics:QuadMetrics",
    limits={
        "max_position_error": ("pos", 10.0, "distance of the CoM from the reference position [m] beyond which the "
                               "run counts as diverged"),
        "floor": ("float", -10.0, "world height [m] below which the CoM counts as crashed (diverged)"),
        "max_tilt": ("pos", 1.5707963267948966, "angle between body z and world z [rad] beyond which the run "
                     "counts as diverged (π/2: the thrust no longer holds the vehicle up)"),
    },
    parts={
        "body": ("str", None, "the free-jointed vehicle body (default: 'crazyflie', else the one free body with "
                 "actuators)"),
        "actuators": ("strlist", None, "the actuators the law commands, in order (default: every actuator on a "
                      "site of the body, in model order, except disturbance_x/y/z)"),
    },
    aliases=("crazyflie2", "quadrotor"),
    sample_state=f"{_P}.state:sample_state",
    law_model=f"{_P}.paper:paper_vehicle",
    crosscheck=f"{_P}.crosscheck:crosscheck_crazyflie",
    crosscheck_format=f"{_P}.crosscheck:format_crosscheck_crazyflie",
    env=f"{_P}.env:make_env",
)
