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


PURE = ["mjatt.controllers", "mjatt.vehicles", "mjatt.multirotor", "mjatt.spacecraft", "mjatt.hypersonic",
        "mjatt.winged_cone_aero", "mjatt.rrd_frames", "mjatt.vehicles.crazyflie.paper",
        "mjatt.vehicles.satellite.state", "mjatt.vehicles.crazyflie.state",
        "mjatt.vehicles.winged_cone.state", "mjatt.vehicles.winged_cone.aero", "mjatt.rotations", "mjatt.euler",
        "mjatt.errors", "mjatt.disturbances", "mjatt.metrics"]


@pytest.mark.parametrize("module", PURE)
def test_pure_modules_load_no_simulator(module):
    code = (f"import sys, {module}; bad = [m for m in ('mujoco', 'rerun', 'dm_control') if m in sys.modules]; "
            "assert not bad, bad")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr


@pytest.mark.parametrize("scenario, absent", [
    ("satellite-pd", ("numba", "scipy.signal", "mjatt.controllers.hypersonic", "mjatt.controllers.quadrotor")),
    ("crazyflie-lqr-square", ("scipy.signal", "mjatt.controllers.hypersonic", "mjatt.controllers.pdbeta")),
])
def test_a_run_imports_the_laws_of_its_vehicle_only(scenario, absent):
    """Start-up: a run (each sweep worker too) imports its own law's module, not the others' (the winged
    cone's import numba, ~0.8 s; the fractional ones scipy.signal, ~1 s); the registry still lists every law."""
    code = (f"import sys; from mjatt import controllers, load_scenario, simulate; "
            f"r = simulate(load_scenario({scenario!r}, ['duration=0.1'])); assert r.status == 'completed'; "
            f"assert len(controllers.REGISTRY) >= 20 and 'ippdsc_ndo' in controllers.REGISTRY; "
            f"print([m for m in {absent!r} if m in sys.modules])")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0 and p.stdout.strip() == "[]", p.stdout + p.stderr[-2000:]


def test_no_bare_controllers_package_installed():
    """The laws ship as mjatt.controllers: outside the checkout there is no top-level 'controllers'."""
    code = "import importlib.util, sys; sys.exit(0 if importlib.util.find_spec('controllers') is None else 1)"
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd="/", timeout=60)
    assert p.returncode == 0, "a top-level 'controllers' package is importable"


# ---- the static import graph -----------------------------------------------------------------------------
# Every `import` / `from … import` of an mjatt module anywhere in a module (top level, functions, methods;
# not under `if TYPE_CHECKING:`, which never runs) is an edge.  Importing ``a.b.c`` also runs the packages
# ``a`` and ``a.b``: those are edges too — except the importer's own enclosing packages, which Python has
# always started before the importer runs (so a package ``__init__`` re-exporting its submodules, which in
# turn import siblings through the package, is no cycle).  Dynamic imports (``importlib.import_module`` of
# a string, the registries' lazy look-ups) are not edges: they are resolved by name at call time.

import ast  # noqa: E402


def _module_files() -> dict[str, Path]:
    files = {}
    for top, dotted in (("mjatt", "mjatt"), ("controllers", "mjatt.controllers")):
        for f in sorted((ROOT / top).rglob("*.py")):
            parts = f.relative_to(ROOT / top).with_suffix("").parts
            parts = parts[:-1] if parts[-1] == "__init__" else parts
            files[".".join((dotted, *parts))] = f
    return files


def _is_package(files: dict[str, Path], name: str) -> bool:
    return files[name].name == "__init__.py"


def _ancestors(name: str) -> list[str]:
    parts = name.split(".")
    return [".".join(parts[:i]) for i in range(1, len(parts))]


def _type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or \
        (isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


def _imported(files: dict[str, Path], name: str) -> set[str]:
    """The mjatt modules that module ``name`` imports (see the rule above)."""
    package = name if _is_package(files, name) else name.rpartition(".")[0]
    targets: set[str] = set()

    def visit(node: ast.AST):
        if isinstance(node, ast.If) and _type_checking(node.test):
            for child in node.orelse:
                visit(child)
            return
        if isinstance(node, ast.Import):
            targets.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                base = ".".join(up + ([node.module] if node.module else []))
            for a in node.names:  # `from pkg import sub` imports the submodule; `from mod import obj`, mod
                targets.add(f"{base}.{a.name}" if f"{base}.{a.name}" in files else base)
        for child in ast.iter_child_nodes(node):
            visit(child)

    visit(ast.parse(files[name].read_text(), str(files[name])))
    edges = set()
    for t in targets:
        if t not in files:
            continue
        own = set(_ancestors(name)) | ({name} if _is_package(files, name) else set())
        edges.update(m for m in [*_ancestors(t), t] if m in files and m not in own and m != name)
    return edges


def _import_graph() -> dict[str, set[str]]:
    files = _module_files()
    return {name: _imported(files, name) for name in files}


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One import cycle of ``graph`` (a list of modules, the first repeated at the end), or None."""
    state: dict[str, int] = {}  # 1: on the current path, 2: done
    path: list[str] = []

    def dfs(node: str) -> list[str] | None:
        state[node] = 1
        path.append(node)
        for nxt in sorted(graph[node]):
            if state.get(nxt) == 1:
                return path[path.index(nxt):] + [nxt]
            if nxt not in state and (found := dfs(nxt)):
                return found
        path.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state and (found := dfs(node)):
            return found
    return None


def test_import_graph_sees_the_known_edges():
    """The graph is read correctly: edges that exist by construction, and the package rule."""
    graph = _import_graph()
    assert "mjatt.controllers.base" in graph["mjatt.controllers.pd"]          # from mjatt.controllers.base import …
    assert graph["mjatt.controllers"] == {"mjatt.controllers.base"}           # the laws: when their entry is read
    assert "mjatt.controllers" not in graph["mjatt.controllers.pd"]           # own package: no edge
    assert "mjatt.vehicles" in graph["mjatt.runner"]                          # from mjatt import vehicles
    assert "mjatt.recording" in graph["mjatt.runner"]                         # a function-level import
    assert "mjatt.controllers" in graph["mjatt.vehicles.winged_cone.references"]  # the target's package runs
    assert "mjatt.hypersonic" in graph["mjatt.vehicles.winged_cone.state"]
    assert "mjatt.vehicles.winged_cone" not in graph["mjatt.vehicles.winged_cone.adapter"]  # its own package
    assert "mjatt.winged_cone_aero" not in graph["mjatt.hypersonic"]          # under `if TYPE_CHECKING:` only
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": set()}) is None


def test_no_import_cycle_among_the_modules():
    assert _cycle(_import_graph()) is None, " → ".join(_cycle(_import_graph()))


def test_laws_import_nothing_of_the_vehicles():
    """The laws see typed states and pure models from neutral modules; vehicles may import laws' helpers."""
    graph = _import_graph()
    bad = {m: sorted(t for t in ts if t == "mjatt.vehicles" or t.startswith("mjatt.vehicles."))
           for m, ts in graph.items() if m == "mjatt.controllers" or m.startswith("mjatt.controllers.")}
    assert not {m: ts for m, ts in bad.items() if ts}, bad


def test_the_sweep_modules_stay_one_concern_each():
    """mjatt/sweeps/ was split from one 1 650-line module into one concern per module (the package docstring
    lists them); a module past ~400 lines is two concerns again and is to be split, not grown."""
    sizes = {f.name: len(f.read_text().splitlines()) for f in sorted((ROOT / "mjatt" / "sweeps").glob("*.py"))}
    assert "run.py" in sizes and "backends.py" in sizes, sizes
    assert not {name: n for name, n in sizes.items() if n > 400}, sizes
