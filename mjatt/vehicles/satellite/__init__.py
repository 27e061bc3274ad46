"""The satellite of paper 000 (Chakrabarti 2019 thesis; also papers 002 and 003): a rigid bus with three
hinge-jointed reaction wheels (``models_xml/satellite.xml``).

Its folder: ``adapter.py`` (MjData ↔ :class:`~mjatt.vehicles.satellite.state.AttitudeState`, the torque
sign T_w = −T), ``state.py`` (the typed state the laws read), ``metrics.py`` (the thesis's indices),
``references.py``, ``analytic.py`` (thesis eq 11 in scipy) and ``crosscheck.py``, ``env.py`` (dm_env).
"""

from mjatt.vehicles.base import Vehicle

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
    plant={
        "inertia": ("inertia", None, "plant J [kg m²]: 3 diagonal entries or a symmetric 3×3 (default: the model's)"),
        "inertia_scale": ("vec3pos", [1.0, 1.0, 1.0], "factor on each diagonal entry of the plant's J"),
        "wheel_tau": ("pos", None, "wheel lag time constant [s] (default: the model's)"),
        "torque_limit": ("pos", None, "wheel torque limit [N m] when saturation is on (default: the model's)"),
    },
    sample_state=f"{_P}.state:sample_state",
    crosscheck=f"{_P}.crosscheck:crosscheck_satellite",
    crosscheck_format=f"{_P}.crosscheck:format_crosscheck",
    env=f"{_P}.env:make_env",
)
