"""Every module of the package imports on its own in a fresh interpreter (no import cycles, no order
dependence), and the laws with the vehicles' typed states and pure models never load the simulator."""

import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def _modules() -> list[str]:
    out = []
    for f in sorted((ROOT / "mjatt").rglob("*.py")):
        parts = f.relative_to(ROOT).with_suffix("").parts
        out.append(".".join(parts[:-1] if parts[-1] == "__init__" else parts))
    for f in sorted((ROOT / "controllers").glob("*.py")):
        out.append("mjatt.controllers" + ("" if f.stem == "__init__" else f".{f.stem}"))
    return out


def _import(module: str) -> tuple[str, int, str]:
    p = subprocess.run([sys.executable, "-c", f"import {module}"], capture_output=True, text=True, timeout=300,
                       env={"MUJOCO_GL": "disable", "PATH": "/usr/bin:/bin"})
    return module, p.returncode, p.stderr.strip().splitlines()[-1] if p.stderr.strip() else ""


def test_every_module_imports_standalone():
    mods = _modules()
    assert "mjatt.runner" in mods and "mjatt.controllers.pd" in mods and "mjatt.vehicles.satellite.adapter" in mods
    with ThreadPoolExecutor(4) as pool:
        failed = [(m, err) for m, rc, err in pool.map(_import, mods) if rc != 0]
    assert not failed, failed


PURE = ["mjatt.controllers", "mjatt.vehicles", "mjatt.multirotor", "mjatt.vehicles.crazyflie.paper",
        "mjatt.vehicles.satellite.state", "mjatt.vehicles.crazyflie.state",
        "mjatt.vehicles.winged_cone.state", "mjatt.vehicles.winged_cone.aero", "mjatt.rotations", "mjatt.euler",
        "mjatt.errors", "mjatt.disturbances", "mjatt.metrics"]


@pytest.mark.parametrize("module", PURE)
def test_pure_modules_load_no_simulator(module):
    code = (f"import sys, {module}; bad = [m for m in ('mujoco', 'rerun', 'dm_control') if m in sys.modules]; "
            "assert not bad, bad")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr


def test_no_bare_controllers_package_installed():
    """The laws ship as mjatt.controllers: outside the checkout there is no top-level 'controllers'."""
    code = "import importlib.util, sys; sys.exit(0 if importlib.util.find_spec('controllers') is None else 1)"
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd="/", timeout=60)
    assert p.returncode == 0, "a top-level 'controllers' package is importable"
