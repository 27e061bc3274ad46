"""A toy plug-in vehicle, defined entirely in this folder (tests/test_plugin_vehicle.py): a free disc with
one flywheel motor.  mjatt finds it through MJATT_VEHICLE_PATH or mjatt.vehicles.load_plugin."""

from mjatt.vehicles.base import Vehicle

_P = __name__

VEHICLE = Vehicle(
    name="toy",
    title="toy plug-in: a disc turned by one flywheel (tests)",
    adapter=f"{_P}.adapter:ToyAdapter",
    model="toy.xml",
    controller="toy_pd",
    reference="yaw_hold",
    references=f"{_P}.parts:REFERENCES",
    metrics=f"{_P}.parts:metrics",
    metric_docs=f"{_P}.parts:METRIC_DOCS",
    laws=f"{_P}.parts:LAWS",
    sample_state=f"{_P}.parts:sample_state",
    env=f"{_P}.parts:make_env",
)
