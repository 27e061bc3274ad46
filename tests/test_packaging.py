"""The built wheel ships the MJCF models and scenarios, and an installed copy finds them; README and CI
agree on the test command."""

import re
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


@pytest.mark.slow
def test_wheel_ships_models_and_finds_them_installed(tmp_path):
    subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "-w", str(tmp_path / "w"), str(ROOT)],
                   check=True, capture_output=True, timeout=600)
    wheel = next((tmp_path / "w").glob("mjatt-*.whl"))
    names = zipfile.ZipFile(wheel).namelist()
    assert "mjatt/models_xml/satellite.xml" in names and "mjatt/scenarios/satellite-pd.toml" in names
    target = tmp_path / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--target", str(target), str(wheel)],
                   check=True, capture_output=True, timeout=600)
    code = ("import mjatt.resources as r, mujoco; p = r.model_path('satellite'); "
            "assert str(p).startswith(%r), p; mujoco.MjModel.from_xml_path(str(p)); "
            "assert r.scenario_path('satellite-pd').is_file(); print(p)") % str(target)
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path,
                       env={"PYTHONPATH": str(target), "PATH": "/usr/bin:/bin"})
    assert p.returncode == 0, p.stderr


def test_readme_opens_with_two_commands_and_ci_runs_the_second():
    readme = (ROOT / "README.md").read_text()
    blocks = re.findall(r"```bash\n(.*?)\n```", readme, flags=re.S)
    first, second = blocks[0].strip(), blocks[1].strip()
    assert "mjatt run satellite-pd" in first and "pytest" in second
    assert readme.index(first) < readme.index("##")  # they open the README
    assert second in (ROOT / ".ci" / "run").read_text()


def test_constraints_pin_every_declared_dependency_inside_its_range():
    """``.ci/constraints.txt`` (the set the suite last passed with) pins each requirement of the package and
    of its test extra to one version that the declared range admits, so installing with it only narrows."""
    import tomllib

    from packaging.requirements import Requirement
    from packaging.utils import canonicalize_name

    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    pins = {}
    for line in (ROOT / ".ci" / "constraints.txt").read_text().splitlines():
        if line.strip() and not line.startswith("#"):
            name, _, version = line.partition("==")
            assert version, f"constraints.txt: {line!r} is not NAME==VERSION"
            pins[canonicalize_name(name)] = version.strip()
    for text in project["dependencies"] + project["optional-dependencies"]["test"]:
        req = Requirement(text)
        version = pins.get(canonicalize_name(req.name))
        assert version is not None, f"{req.name} is not pinned in .ci/constraints.txt"
        assert req.specifier.contains(version, prereleases=True), f"{req.name}=={version} is outside {req.specifier}"


def test_every_package_folder_is_listed_for_the_wheel():
    """pyproject lists the packages by hand: a folder of ``mjatt/`` with an ``__init__.py`` that is not
    listed is left out of the wheel (the editable install of the suite would still find it)."""
    import tomllib

    listed = set(tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])
    found = {".".join(f.parent.relative_to(ROOT).parts) for f in (ROOT / "mjatt").rglob("__init__.py")}
    assert found and not found - listed, sorted(found - listed)
