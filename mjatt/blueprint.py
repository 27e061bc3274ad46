"""The default Rerun blueprint of a recording: time-series panels that mirror the papers' figures
beside a 3-D view (one vehicle), or a 3-D view of all vehicles and one tab per vehicle (a scene).

The panels come from each adapter's ``PANELS`` and ``SIDE_PANELS``: ``(origin, title, contents)``
below ``/<vehicle>``.
"""

from __future__ import annotations

import rerun.blueprint as rrb

SCENARIO_ENTITY = "/scenario"

__all__ = ["SCENARIO_ENTITY", "blueprint"]


def blueprint(adapters: list, telemetry: list[list[str]]) -> rrb.Blueprint:
    """One vehicle: its PANELS (time series, left) and SIDE_PANELS (right, under the 3-D view).
    Several (a scene): the 3-D view of all of them, and one tab of PANELS per vehicle."""
    if len(adapters) > 1:
        tabs = [rrb.Vertical(*_views(a, tel, a.PANELS), name=a.name) for a, tel in zip(adapters, telemetry)]
        return rrb.Blueprint(rrb.Horizontal(rrb.Tabs(*tabs), rrb.Vertical(
            rrb.Spatial3DView(origin="/world", name="3-D"),
            rrb.TextDocumentView(origin=SCENARIO_ENTITY, name="scene")), column_shares=[1, 1]),
            collapse_panels=True)
    adapter, telemetry = adapters[0], telemetry[0]
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(*_views(adapter, telemetry, adapter.PANELS)),
            rrb.Vertical(
                rrb.Spatial3DView(origin="/world", name="3-D"),
                *_views(adapter, telemetry, adapter.SIDE_PANELS),
                rrb.TextDocumentView(origin=SCENARIO_ENTITY, name="scenario"),
            ),
            column_shares=[2, 1],
        ),
        collapse_panels=True,
    )


def _views(adapter, telemetry, panels) -> list:
    """Time-series views for ``panels`` ((origin, title, contents) below /<vehicle>); a panel whose
    contents is "telemetry:NAME" appears only when the law logs NAME."""
    v = f"/{adapter.name}"
    out = []
    for origin, title, contents in panels:
        if isinstance(contents, str) and contents.startswith("telemetry:"):
            if contents.split(":", 1)[1] not in telemetry:
                continue
            contents = None
        kw = {"contents": [f"{v}/{c}" for c in contents]} if contents else {}
        out.append(rrb.TimeSeriesView(origin=f"{v}/{origin}", name=title, **kw))
    return out
