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

__all__ = ["UNITS", "entity_tree", "render", "signal_table", "telemetry_table", "update_doc"]

#: vehicle → signal → unit of each component (SI; "—" for a dimensionless value such as a quaternion)
UNITS: dict[str, dict[str, str]] = {
    "satellite": {
        "quat": "— (unit quaternion, body → world)", "error_angle": "rad", "q_e": "—",
        "omega": "rad/s (body frame)", "omega_error": "rad/s", "ref_quat": "—", "ref_omega": "rad/s",
        "wheel_speed": "rad/s (hinge rate Ω relative to the bus)", "h_w": "N m s (bus frame)",
        "torque_demand": "N m (body torque T the law asks for)", "torque_cmd": "N m (T after the limit, held)",
        "torque_applied": "N m (T_c = −ḣ_w on the bus)", "disturbance": "N m (body frame)",
    },
    "crazyflie": {
        "pos": "m (world)", "ref_pos": "m", "pos_error": "m", "vel": "m/s (world)", "ref_vel": "m/s",
        "ref_acc": "m/s²", "ref_yaw": "rad", "ref_yaw_rate": "rad/s", "ref_yaw_acc": "rad/s²",
        "quat": "— (unit quaternion, body → world)", "euler": "rad", "tilt": "rad", "yaw_error": "rad",
        "omega": "rad/s (body frame)", "thrust_demand": "N", "thrust_cmd": "N (after the limit, held)",
        "thrust_applied": "N (lagged thrust)", "wrench_cmd": "N, N m, N m, N m", "disturbance": "N m (body frame)",
    },
    "winged_cone": {
        "attitude": "rad", "ref_attitude": "rad", "ref_attitude_rate": "rad/s", "attitude_error": "rad",
        "rates": "rad/s (body frame)", "flight": "m/s, rad, rad, m", "pos": "m (world)",
        "quat": "— (unit quaternion, body → world)", "deflection": "rad (lagged)", "deflection_demand": "rad",
        "deflection_cmd": "rad (after the limits, held)", "aero_force": "N", "aero_moment": "N m",
        "mach_qbar": "—, Pa", "disturbance": "N m (body frame)",
    },
}

def _adapter(vehicle: str):
    from mjatt import vehicles

    return vehicles.adapter(vehicle)


def signal_table(vehicle: str) -> str:
    """Markdown: signal | entity path | components | unit, in the adapter's ``ENTITIES`` order."""
    from mjatt.recording import entity_of

    adapter = _adapter(vehicle)
    rows = ["| signal | entity path | components | unit |", "|---|---|---|---|"]
    for signal, (_sub, names) in adapter.ENTITIES.items():
        unit = UNITS[vehicle][signal]
        rows.append(f"| `{signal}` | `{entity_of(adapter.name, adapter.ENTITIES, signal)}` | "
                    f"{', '.join(names)} | {unit} |")
    return "\n".join(rows)


def entity_tree(vehicle: str) -> str:
    """The vehicle's signal entities as an indented tree (sorted by path), each leaf with its unit."""
    adapter = _adapter(vehicle)
    leaves = sorted((sub.split("/"), UNITS[vehicle][signal]) for signal, (sub, _names) in adapter.ENTITIES.items())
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
    for vehicle in UNITS:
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
