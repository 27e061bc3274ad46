"""README's layout table matches the tree: every path it names exists, and every module and folder of
the package's top level, every vehicle folder and every study folder is named in it."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _layout_paths() -> set[str]:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    table = text.split("## Layout", 1)[1].split("\n## ", 1)[0]
    out = set()
    for line in table.splitlines():
        if line.startswith("| `"):
            first = line.split("|")[1]
            out |= {p for p in re.findall(r"`([^`]+)`", first) if "/" in p or p.endswith((".py", ".xml"))}
    return out


def test_every_listed_path_exists():
    paths = _layout_paths()
    assert len(paths) > 20
    missing = [p for p in paths if not (ROOT / p).exists()]
    assert not missing, missing


def test_every_module_vehicle_and_study_is_listed():
    paths = {p.rstrip("/") for p in _layout_paths()}
    wanted = [f"mjatt/{f.name}" for f in (ROOT / "mjatt").iterdir()
              if (f.suffix == ".py" and f.name != "__init__.py") or (f.is_dir() and f.name != "__pycache__")]
    for group in ("vehicles", "studies"):
        wanted += [f"mjatt/{group}/{f.name}" for f in (ROOT / "mjatt" / group).iterdir()
                   if f.is_dir() and (f / "__init__.py").is_file()]
    wanted += [top for top in ("models_xml", "controllers", "docs", "tests", "benchmarks", "examples")
               if (ROOT / top).exists()]
    unlisted = sorted(w for w in wanted if w not in paths)
    assert not unlisted, unlisted
