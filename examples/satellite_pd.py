"""Fly the thesis PD law (paper 000, eq 18) on the satellite through the Python API — no CLI.

    python examples/satellite_pd.py [OUT.rrd]

Loads the MJCF, builds a scenario and a controller in code, runs 100 s, prints the metrics and
writes a Rerun recording (open it with ``rerun OUT.rrd``).
"""

import sys

from mjatt import controllers
from mjatt.models import load_model
from mjatt.runner import simulate
from mjatt.scenario import scenario_from_dict
from mjatt.vehicles.satellite.state import ConstantAttitude


def main(out: str = "mjatt-runs/example-satellite-pd.rrd") -> dict:
    model = load_model("satellite")  # models_xml/satellite.xml, from a checkout or the installed wheel
    scenario = scenario_from_dict({
        "name": "example-satellite-pd",
        "description": "thesis PD law, Table 1 initial state, 100 s",
        "duration": 100.0,
        "control_rate": 100.0,
        "initial": {"quat": [0.5, 0.5, 0.5, 0.5], "omega": [0.02, -0.07, 0.05]},
        "controller": {"name": "pd"},  # recorded in the file; the object below is what flies
    })
    # The controller is a plain numpy object: reset() / compute(t, state) -> body torque [N m].
    pd = controllers.QuaternionPD(reference=ConstantAttitude(), kp=controllers.pd.THESIS_KP,
                                  kd=controllers.pd.THESIS_KD)
    result = simulate(scenario, controller=pd, out=out, model=model)
    print(f"{result.status}: {result.times[-1]:g} s simulated")
    for name, value in result.metrics.items():
        print(f"  {name:<18} {value:.6g}")
    print(f"recording: {result.recording}  (open with: rerun {result.recording})")
    return result.metrics


if __name__ == "__main__":
    main(*sys.argv[1:2])
