"""The satellite of paper 000 (Chakrabarti 2019 thesis; also papers 002 and 003): a rigid bus with three
hinge-jointed reaction wheels (``models_xml/satellite.xml``) — and any wheeled spacecraft MJCF with the same
structure (a free bus, N ≥ 1 actuated wheels below it: :mod:`mjatt.vehicles.satellite.adapter`).

Its folder: ``adapter.py`` (MjData ↔ :class:`~mjatt.vehicles.satellite.state.AttitudeState`, the torque
sign T_w = −T), ``state.py`` (the typed state the laws read), ``metrics.py`` (the thesis's indices),
``allocation.py`` (body torque → N wheel commands), ``references.py``, ``analytic.py`` (thesis eq 11 in scipy) and ``crosscheck.py``, ``env.py`` (dm_env).
"""

from mjatt.schema import Field
from mjatt.vehicles.base import Vehicle
from mjatt.vehicles.satellite.allocation import SATURATION_RULES

_P = __name__

VEHICLE = Vehicle(
    name="satellite",
    title="satellite bus with three reaction wheels (paper 000; papers 002, 003)",
    adapter=f"{_P}.adapter:SatelliteAdapter",
    model="satellite",
    controller="pd",
    reference="constant",
    references=f"{_P}.references:REFERENCES",
    metrics=f"{_P}.metrics:satellite_metrics",
    metric_docs=f"{_P}.metrics:METRIC_DOCS",
    metric_stream=f"{_P}.metrics:SatelliteMetrics",
    plant={
        "inertia": ("inertia", None, "plant J [kg m²]: 3 diagonal entries or a symmetric 3×3 (default: the model's)"),
        "inertia_scale": ("vec3pos", [1.0, 1.0, 1.0], "factor on each diagonal entry of the plant's J"),
        "wheel_tau": ("pos", None, "wheel lag time constant [s] (default: the model's)"),
        "torque_limit": ("pos", None, "wheel torque limit [N m] when saturation is on (default: the model's)"),
        # the name map of an ambiguous model (default: found by structure; docs/models.md)
        "bus": ("str", None, "the bus body (default: body 'bus', else the one free body with wheels)"),
        "wheels": ("strlist", None, "the wheel actuators the allocation uses (default: every actuator on a hinge "
                   "joint below the bus)"),
        "disturbance_actuators": ("strlist", None, "3 actuators for the disturbance torque about the bus x, y, z, or "
                                  "[] (default: disturbance_x/y/z if present, else a generalised force on the bus)"),
        "wheel_saturation": Field("str", "auto", "under saturation: 'clip' each wheel, 'scale' the whole command "
                                  "(keeps the torque's direction), 'auto': clip for wheels along the bus axes, "
                                  "else scale", choices=SATURATION_RULES),
    },
    sample_state=f"{_P}.state:sample_state",
    crosscheck=f"{_P}.crosscheck:crosscheck_satellite",
    crosscheck_format=f"{_P}.crosscheck:format_crosscheck",
    env=f"{_P}.env:make_env",
    law_defaults=f"{_P}.nominal:law_defaults",
)
