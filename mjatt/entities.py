"""What a recording holds, as documentation generated from the code: per vehicle, each logged signal's
name (the key of ``RunResult.signals`` and of ``mjatt.inspect``'s ``signals``), its entity path (the
adapter's ``ENTITIES``, :func:`mjatt.recording.entity_of`), its components (the series names) and its unit.

``docs/recordings.md`` carries these tables between ``<!-- generated: ... -->`` markers;
``tests/test_recordings_doc.py`` checks that they equal :func:`render`, and
``python -m mjatt.entities --write`` rewrites them after a change.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

__all__ = ["units", "entity_tree", "render", "signal_table", "telemetry_table", "update_doc"]

def units(vehicle: str) -> dict[str, str]:
    """signal → unit of each component of ``vehicle``'s logged signals (its adapter's ``UNITS``; SI, "—"
    for a dimensionless value such as a quaternion)."""
    return dict(getattr(_adapter(vehicle), "UNITS", {}))


def _shipped() -> list[str]:
    """The registered vehicles whose adapters document their units (a plug-in may not)."""
    from mjatt import vehicles

    return [v for v in vehicles.names() if getattr(_adapter(v), "UNITS", None)]


def _adapter(vehicle: str):
    from mjatt import vehicles

    return vehicles.adapter(vehicle)


def signal_table(vehicle: str) -> str:
    """Markdown: signal | entity path | components | unit, in the adapter's ``ENTITIES`` order."""
    from mjatt.recording import entity_of

    adapter = _adapter(vehicle)
    rows = ["| signal | entity path | components | unit |", "|---|---|---|---|"]
    for signal, (_sub, names) in adapter.ENTITIES.items():
        unit = units(vehicle).get(signal, "—")
        rows.append(f"| `{signal}` | `{entity_of(adapter.name, adapter.ENTITIES, signal)}` | "
                    f"{', '.join(names)} | {unit} |")
    return "\n".join(rows)


def entity_tree(vehicle: str) -> str:
    """The vehicle's signal entities as an indented tree (sorted by path), each leaf with its unit."""
    adapter = _adapter(vehicle)
    table = units(vehicle)
    leaves = sorted((sub.split("/"), table.get(signal, "—")) for signal, (sub, _names) in adapter.ENTITIES.items())
    lines, seen = [f"/{adapter.name}"], set()
    width = max(2 * len(parts) + len(parts[-1]) for parts, _u in leaves)
    for parts, unit in leaves:
        for depth in range(1, len(parts)):
            if tuple(parts[:depth]) not in seen:
                seen.add(tuple(parts[:depth]))
                lines.append("  " * depth + parts[depth - 1] + "/")
        leaf = "  " * len(parts) + parts[-1]
        lines.append(f"{leaf:<{width + 2}}  {unit}")
    lines.append(f"{'  control/<telemetry>':<{width + 2}}  the law's own signals (table below)")
    return "\n".join(lines)


def telemetry_table(vehicle: str) -> str:
    """Markdown: law | its telemetry signals (entity ``/<vehicle>/control/<signal>``) with their widths."""
    from mjatt import controllers

    adapter = _adapter(vehicle)
    rows = [f"| law | telemetry signals, each at `/{adapter.name}/control/<signal>` (components) |", "|---|---|"]
    for name, (cls, _doc) in sorted(controllers.REGISTRY.items()):
        if controllers.vehicle_of(name) != vehicle:
            continue
        tele = getattr(cls, "TELEMETRY", {}) or {}
        rows.append(f"| `{name}` | {', '.join(f'`{s}` ({w})' for s, w in tele.items()) or 'none'} |")
    return "\n".join(rows)


def render() -> dict[str, str]:
    """marker → generated Markdown, for every registered shipped vehicle."""
    out = {}
    for vehicle in _shipped():
        out[f"tree {vehicle}"] = "```text\n" + entity_tree(vehicle) + "\n```"
        out[f"signals {vehicle}"] = signal_table(vehicle)
        out[f"telemetry {vehicle}"] = telemetry_table(vehicle)
    return out


def update_doc(text: str, blocks: dict[str, str]) -> str:
    """``text`` with the body between each ``<!-- generated: MARKER -->`` and ``<!-- end -->`` replaced."""
    for marker, body in blocks.items():
        pattern = re.compile(rf"(<!-- generated: {re.escape(marker)} -->\n)(?:.*?\n)??(<!-- end -->)", re.S)
        if not pattern.search(text):
            raise ValueError(f"no <!-- generated: {marker} --> ... <!-- end --> section")
        text = pattern.sub(lambda m: m.group(1) + body + "\n" + m.group(2), text)
    return text


if __name__ == "__main__":  # python -m mjatt.entities [--write]: print, or rewrite docs/recordings.md
    doc = Path(__file__).resolve().parent.parent / "docs" / "recordings.md"
    if "--write" in sys.argv[1:]:
        doc.write_text(update_doc(doc.read_text(encoding="utf-8"), render()), encoding="utf-8")
        print(f"wrote {doc}")
    else:
        for marker, body in render().items():
            print(f"<!-- generated: {marker} -->\n{body}\n<!-- end -->\n")
