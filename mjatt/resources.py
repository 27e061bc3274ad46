"""Where the shipped MJCF models and scenario files are, in a checkout and in an installed wheel.

The MJCF files live in the repository's top-level ``models_xml/``; the build maps that folder to the
package folder ``mjatt/models_xml`` (see pyproject.toml); a checkout's own folder wins.
"""

from __future__ import annotations

import difflib
from pathlib import Path

__all__ = ["ResourceError", "model_names", "model_path", "scenario_names", "scenario_path"]


class ResourceError(ValueError):
    """A model or scenario that does not exist; the message names it and what is available."""


_HERE = Path(__file__).resolve().parent


def models_dir() -> Path:
    """``models_xml/`` of the checkout this package runs from, else the copy inside the wheel."""
    checkout = _HERE.parent / "models_xml"
    if (checkout / "satellite.xml").is_file():
        return checkout
    return _HERE / "models_xml"


def scenarios_dir() -> Path:
    return _HERE / "scenarios"


def scenes_dir() -> Path:
    return _HERE / "scenes"


def model_names() -> list[str]:
    return sorted(p.stem for p in models_dir().glob("*.xml"))


def scenario_names() -> list[str]:
    return sorted(p.stem for p in scenarios_dir().glob("*.toml"))


def _suggest(name: str, names: list[str]) -> str:
    close = difflib.get_close_matches(name, names, n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


def _resolve(name_or_path: str | Path, kind: str, folder: Path, suffix: str) -> Path:
    """An existing file path as given, else the shipped ``folder/<name><suffix>``.

    A bare file name with the suffix (``satellite.xml``) also finds the shipped file.
    """
    p = Path(name_or_path)
    if p.is_file():
        return p
    names = sorted(f.stem for f in folder.glob(f"*{suffix}"))
    shipped = folder / (p.name if p.suffix == suffix else f"{p.name}{suffix}")
    if p.parent == Path(".") and shipped.is_file():
        return shipped
    if p.suffix == suffix or p.parent != Path("."):
        raise ResourceError(f"{kind} file {str(p)!r} does not exist; shipped {kind}s: {', '.join(names)}")
    raise ResourceError(f"unknown {kind} {str(p)!r}{_suggest(str(p), names)}; shipped {kind}s: "
                        f"{', '.join(names)}, or give a path to a {suffix} file")


def model_path(name_or_path: str | Path) -> Path:
    """A shipped model's file by name (``"satellite"``), or an existing MJCF path."""
    return _resolve(name_or_path, "model", models_dir(), ".xml")


def scenario_path(name_or_path: str | Path) -> Path:
    """A shipped scenario by name (``"satellite-pd"``), or an existing TOML path."""
    return _resolve(name_or_path, "scenario", scenarios_dir(), ".toml")
