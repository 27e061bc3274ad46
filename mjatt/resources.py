"""Where the shipped MJCF models and scenario files are, in a checkout and in an installed wheel.

The MJCF files live in the repository's top-level ``models_xml/``; the build maps that folder to the
package folder ``mjatt/models_xml`` (see pyproject.toml); a checkout's own folder wins.  Plug-in
vehicles (:mod:`mjatt.vehicles`) add the model file and ``scenarios/`` of their own folder.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["ResourceError", "model_names", "model_path", "scenario_names", "scenario_path"]


from mjatt.errors import ResourceError
from mjatt.schema import suggest


_HERE = Path(__file__).resolve().parent


def models_dir() -> Path:
    """``models_xml/`` of the checkout this package runs from, else the copy inside the wheel."""
    checkout = _HERE.parent / "models_xml"
    if checkout.is_dir() and any(checkout.glob("*.xml")):
        return checkout
    return _HERE / "models_xml"


def scenarios_dir() -> Path:
    return _HERE / "scenarios"


def scenes_dir() -> Path:
    return _HERE / "scenes"


def _plugin_files(kind: str) -> dict[str, Path]:
    """name → file of the models (``kind="model"``) or scenarios plug-in vehicles bring in their folders."""
    from mjatt import vehicles

    out = {}
    for v in vehicles.registry().values():
        if v.folder is None:
            continue
        if kind == "model":
            f = Path(v.model) if Path(v.model).is_absolute() else v.folder / v.model
            if f.suffix == ".xml" and f.is_file():
                out[f.stem] = f
        elif v.scenarios_dir() is not None:
            out.update({f.stem: f for f in sorted(v.scenarios_dir().glob("*.toml"))})
    return out


def _files(kind: str) -> dict[str, Path]:
    folder, suffix = (models_dir(), ".xml") if kind == "model" else (scenarios_dir(), ".toml")
    shipped = {f.stem: f for f in sorted(folder.glob(f"*{suffix}"))}
    return {**_plugin_files(kind), **shipped}


def model_names() -> list[str]:
    return sorted(_files("model"))


def scenario_names() -> list[str]:
    return sorted(_files("scenario"))


def _resolve(name_or_path: str | Path, kind: str, suffix: str) -> Path:
    """An existing file path as given, else the shipped (or plug-in) ``<name><suffix>``.

    A bare file name with the suffix (``satellite.xml``) also finds the shipped file.
    """
    p = Path(name_or_path)
    if p.is_file():
        return p
    files = _files(kind)
    names = sorted(files)
    stem = p.stem if p.suffix == suffix else p.name
    if p.parent == Path(".") and stem in files:
        return files[stem]
    if p.suffix == suffix or p.parent != Path("."):
        raise ResourceError(f"{kind} file {str(p)!r} does not exist; shipped {kind}s: {', '.join(names)}")
    raise ResourceError(f"unknown {kind} {str(p)!r}{suggest(str(p), names)}; shipped {kind}s: "
                        f"{', '.join(names)}, or give a path to a {suffix} file")


def model_path(name_or_path: str | Path) -> Path:
    """A shipped model's file by name (``"satellite"``), or an existing MJCF path."""
    return _resolve(name_or_path, "model", ".xml")


def scenario_path(name_or_path: str | Path) -> Path:
    """A shipped scenario by name (``"satellite-pd"``), or an existing TOML path."""
    return _resolve(name_or_path, "scenario", ".toml")
