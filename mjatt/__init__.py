"""mjatt — MuJoCo multi-vehicle attitude-control simulator.

The public API is imported lazily so that ``import mjatt.rotations`` (which the mujoco-free
controllers use) does not pull in mujoco or rerun::

    from mjatt import load_scenario, simulate
    result = simulate(load_scenario("satellite-pd"), out="run.rrd")
    print(result.metrics)
"""

__version__ = "0.1.0"

_LAZY = {
    "load_scenario": ("mjatt.scenario", "load_scenario"),
    "scenario_from_dict": ("mjatt.scenario", "scenario_from_dict"),
    "Scenario": ("mjatt.scenario", "Scenario"),
    "ScenarioError": ("mjatt.scenario", "ScenarioError"),
    "simulate": ("mjatt.runner", "simulate"),
    "RunResult": ("mjatt.runner", "RunResult"),
    "SimulationDiverged": ("mjatt.runner", "SimulationDiverged"),
    "load_model": ("mjatt.models", "load_model"),
    "read_recording": ("mjatt.inspect", "read_recording"),
    "crosscheck": ("mjatt.vehicles.satellite.crosscheck", "crosscheck_satellite"),
}

__all__ = sorted(_LAZY) + ["__version__"]


def __getattr__(name):
    if name in _LAZY:
        import importlib

        module, attr = _LAZY[name]
        return getattr(importlib.import_module(module), attr)
    raise AttributeError(f"module 'mjatt' has no attribute {name!r}")
