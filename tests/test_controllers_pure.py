"""Controllers are plain numpy/scipy: importing and using them never loads mujoco."""

import ast
import subprocess
import sys
from pathlib import Path

import numpy as np

from mjatt.controllers import REGISTRY
from mjatt.controllers.pd import QuaternionPD
from mjatt.euler import EulerSingularityError
from mjatt.vehicles.satellite.state import AttitudeState

CONTROLLERS = Path(__file__).resolve().parent.parent / "controllers"


def test_no_mujoco_import_in_source():
    for f in CONTROLLERS.glob("*.py"):
        for node in ast.walk(ast.parse(f.read_text())):
            names = [a.name for a in node.names] if isinstance(node, (ast.Import, ast.ImportFrom)) else []
            mod = node.module if isinstance(node, ast.ImportFrom) else ""
            assert not any(n.startswith(("mujoco", "dm_control")) for n in names + [mod or ""]), f


def test_importing_and_computing_loads_no_simulator():
    code = ("import sys, numpy as np; from mjatt import controllers; from mjatt.vehicles.satellite.state import AttitudeState;"
            "c = controllers.make('pd'); c.compute(0.0, AttitudeState(0.0, np.array([1.,0,0,0]), np.zeros(3), np.zeros(3)));"
            "assert 'mujoco' not in sys.modules and 'rerun' not in sys.modules, sorted(sys.modules)")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr


def test_every_law_follows_the_protocol():
    """Every registered law: reset(), compute(t, state) → a finite command of its vehicle's width, on the
    typed state its vehicle declares (``Vehicle.sample_state``)."""
    from mjatt import controllers, vehicles

    for name, (cls, doc) in REGISTRY.items():
        vehicle = vehicles.get(controllers.vehicle_of(name))
        state = vehicle.get("sample_state")()
        built_for = {"vehicle": vehicle.get("law_model")()} if vehicle.law_model else {}
        c = controllers.make(name, sample_time=0.01, **built_for)
        c.reset()
        try:
            u = c.compute(0.0, state)
        except EulerSingularityError:  # Euler-angle laws (paper 002): the sample state is exactly ψ = 90°
            c.reset()
            u = c.compute(0.0, AttitudeState(0.0, np.array([0.9, 0.1, 0.3, 0.3]), state.omega, state.h_w))
        width = vehicle.adapter_cls.COMMAND_WIDTH
        assert np.shape(u) == (width,) and np.all(np.isfinite(u)) and isinstance(c.telemetry, dict), name
        assert doc and cls.__doc__


def test_pd_law_eq18():
    """T = 2 K_P q_e + K_D ω_e with q_er = q_s⁻¹ ⊗ q_r (eq 16): at the thesis state q_e = (−.5, −.5, −.5)."""
    kp, kd = np.array([1.0, 2.0, 3.0]), np.array([4.0, 5.0, 6.0])
    c = QuaternionPD(kp=kp, kd=kd)
    w = np.array([0.02, -0.07, 0.05])
    u = c.compute(0.0, AttitudeState(0.0, np.array([0.5, 0.5, 0.5, 0.5]), w, np.zeros(3)))
    assert np.allclose(u, 2 * kp * np.array([-0.5, -0.5, -0.5]) + kd * (-w), rtol=0, atol=1e-15)
    # short way: −q is the same attitude and gives the same torque
    u2 = c.compute(0.0, AttitudeState(0.0, -np.array([0.5, 0.5, 0.5, 0.5]), w, np.zeros(3)))
    assert np.allclose(u, u2, atol=1e-15)
