"""The default Rerun blueprint of a recording: time-series panels that mirror the papers' figures
beside 3-D views (one vehicle), or the 3-D views of a scene and one tab per vehicle (a scene), and
the look of each series (:func:`series_lines`).

A scene's vehicles share one 3-D view of the world when their drawings are of a similar size; where
they differ by more than :data:`SCALE_FACTOR` (a Crazyflie of 9 cm beside a satellite of 2.3 m and a
36 m winged cone), each group of similar size gets a 3-D view of its own, showing only its vehicles and
framed on them (:func:`scale_groups`).

The panels come from each adapter's ``PANELS`` and ``SIDE_PANELS``: ``(origin, title, contents)`` below
``/<vehicle>``; ``contents`` is None (everything below ``origin``) or a list of entries, each a path
below ``/<vehicle>``, ``"telemetry:NAME"`` (the law's telemetry ``NAME``, logged at ``control/NAME``) or
either with ``[i,j]`` appended: only those components of a multi-component series (one unit per panel
where a signal mixes units, e.g. the winged cone's V, γ, χ, H).  A panel shows only what the run logged
and is left out when it logged none of it (no flat-zero disturbance panel in an undisturbed run).
The 3-D views come from the adapter's ``VIEW_3D`` (see :class:`mjatt.vehicles.base.VehicleAdapter`).

Every time-series panel shows the whole run (0 … duration), with its legend in the top-right corner.
"""

from __future__ import annotations

import re

import rerun as rr
import rerun.blueprint as rrb

from mjatt.visuals import rest_extent, subtree

SCENARIO_ENTITY = "/scenario"

__all__ = ["SCENARIO_ENTITY", "SCALE_FACTOR", "blueprint", "entity_of", "series_lines", "panel_entities", "scale_groups"]


def entity_of(vehicle: str, entities: dict, signal: str) -> str:
    """Entity path of a logged signal (the vehicle's ``ENTITIES`` table); controller telemetry and
    anything else unlisted goes under ``control/``."""
    sub = entities[signal][0] if signal in entities else f"control/{signal}"
    return f"/{vehicle}/{sub}"

# component colours: x/1 red, y/2 green, z/3 blue, 4th orange (the triads' axis colours); w grey
_PALETTE = [(230, 75, 75), (60, 185, 90), (75, 135, 245), (240, 165, 40), (180, 110, 230)]
_W = (200, 200, 200)
_SECONDARY = ("_cmd", "_demand", "ref_", "ppf_")  # commands, references, bounds: drawn lighter and wider


def series_lines(signal: str, names: list[str]) -> rr.SeriesLines:
    """Names, colours and widths of one signal's series: component i keeps its colour in every panel;
    a command, demand, reference or bound is a lighter, wider, translucent line under the thin
    full-colour measured one, so that ``f1 cmd`` and ``f1`` read as a pair and never collide."""
    base = [_W, *_PALETTE] if len(names) == 4 and names[0].startswith("w") else _PALETTE
    colors = [base[i % len(base)] for i in range(len(names))]
    if any(signal.endswith(s) or signal.startswith(s) for s in _SECONDARY):
        fade = 0.35 if signal.endswith("_demand") else 0.5  # demand (before the limit) lightest
        colors = [tuple(int(c + (255 - c) * fade) for c in col) + (170,) for col in colors]
        widths = [3.0] * len(names)
    else:
        widths = [1.5] * len(names)
    return rr.SeriesLines(names=names, colors=colors, widths=widths)


def blueprint(adapters: list, logged: list[dict[str, int]], duration: float, scene: bool = False) -> rrb.Blueprint:
    """One vehicle: its PANELS (time series, left), its 3-D views and SIDE_PANELS (right).
    A scene: the 3-D view of all of them, and one tab of PANELS per vehicle.

    ``logged``: per vehicle, entity path → number of components of what the recording holds;
    ``duration``: the run's length [s], the time axis of every panel."""
    span = _full_run(duration)
    if scene or len(adapters) > 1:
        tabs = [_grid(_views(a, log, a.PANELS + a.SIDE_PANELS, span), name=a.name, cols=2)
                for a, log in zip(adapters, logged)]
        groups = scale_groups(adapters)
        if len(groups) == 1:  # one scale: one view of the world, framed by the viewer on all of it
            world = [rrb.Spatial3DView(origin="/world", name="3-D: all vehicles", line_grid=_line_grid(adapters),
                                       overrides=_trails(adapters))]
        else:
            label = len(adapters) > 1  # the recorder labels the vehicles of a scene (mjatt.visuals.Overlays)
            log_of = {a.name: log for a, log in zip(adapters, logged)}
            world = [v for group in groups for v in _group_views(group, log_of, duration, label)]
        spatial = world[0] if len(world) == 1 else rrb.Grid(*world, grid_columns=2)
        return rrb.Blueprint(rrb.Horizontal(rrb.Tabs(*tabs), rrb.Vertical(
            spatial, rrb.TextDocumentView(origin=SCENARIO_ENTITY, name="scene"), row_shares=[3, 1]),
            column_shares=[1, 1]), _time_panel(), collapse_panels=True)
    adapter, logged = adapters[0], logged[0]
    panels = _views(adapter, logged, adapter.PANELS, span)
    side = _views(adapter, logged, adapter.SIDE_PANELS, span)
    spatial = _spatial_views(adapter, duration)
    top = spatial[0] if len(spatial) == 1 else rrb.Horizontal(*spatial)
    return rrb.Blueprint(
        rrb.Horizontal(
            _grid(panels),
            rrb.Vertical(top, *side, rrb.TextDocumentView(origin=SCENARIO_ENTITY, name="scenario"),
                         row_shares=[2.5] + [1] * len(side) + [0.8]),
            column_shares=[1.6, 1],
        ),
        _time_panel(),
        collapse_panels=True,
    )


#: vehicles share a 3-D view while the largest drawing of the group is at most this many times the
#: smallest (sizes: radius of the drawing about the root body, :func:`mjatt.visuals.rest_extent`): in a
#: view framed on the largest, the smallest then still spans a tenth of the frame.  Shipped vehicles:
#: Crazyflie 0.088 m, satellite 2.28 m, winged cone 36 m — three views for the mixed fleet, one for
#: eight satellites or four Crazyflies.
SCALE_FACTOR = 10.0


def _spec(adapter) -> dict:
    return getattr(adapter, "VIEW_3D", {})


def _rest(adapter):
    """(world position at the rest pose, size [m]) of the adapter's vehicle."""
    m = adapter.model
    return rest_extent(m, subtree(m, adapter.root_body))


def scale_groups(adapters) -> list[list]:
    """The vehicles of a scene in groups that share a 3-D view, in scene order: sorted by the size of their
    drawing, a new group starts at a vehicle more than :data:`SCALE_FACTOR` times the smallest of the group
    before it.  A vehicle whose views are centred on it (``VIEW_3D["centred"]``: it travels kilometres,
    its attitude view follows it) is a group of its own."""
    size = {a.name: _rest(a)[1] for a in adapters}
    groups: list[list] = []
    for a in sorted(adapters, key=lambda a: size[a.name]):  # stable: scene order within one size
        alone = _spec(a).get("centred")
        if alone or not groups or _spec(groups[-1][0]).get("centred") or size[a.name] > SCALE_FACTOR * size[groups[-1][0].name]:
            groups.append([a])
        else:
            groups[-1].append(a)
    order = {a.name: i for i, a in enumerate(adapters)}
    return sorted(([a for a in adapters if a in g] for g in groups), key=lambda g: order[g[0].name])


def _group_views(group: list, logged: dict, duration: float, label: bool) -> list:
    """The 3-D views of one scale group: a centred vehicle's own views (attitude, km trajectory), else
    one view of the world showing only the group's vehicles, framed by the viewer on them (a lone
    vehicle with a camera of its own: that camera, moved to where the vehicle sits)."""
    if len(group) == 1 and _spec(group[0]).get("centred"):
        return _spatial_views(group[0], duration, title=f"{group[0].name}: ")
    eye = None
    if len(group) == 1 and _spec(group[0]).get("eye"):
        (pos, target), at = _spec(group[0])["eye"], _rest(group[0])[0]
        eye = (tuple(at + pos), tuple(at + target))
    contents = [p for a in group for p in _world_contents(a, logged[a.name], label)]
    return [rrb.Spatial3DView(origin="/world", name="3-D: " + ", ".join(a.name for a in group), contents=contents,
                              line_grid=_line_grid(group), eye_controls=_eye(eye), overrides=_trails(group))]


def _world_contents(adapter, logged: dict, label: bool) -> list[str]:
    """What a vehicle has in /world: its bodies and the overlays :class:`mjatt.visuals.Overlays` draws for it
    (frame and label in a scene, path, target triad where the run logs a reference attitude) and the
    reference path the recorder draws where the run logs a position reference."""
    v, spec = adapter.name, _spec(adapter)
    out = [f"/world/{v}/**"]
    if label or spec.get("velocity"):
        out.append(f"/world/{v}_frame/**")
    if spec.get("path"):
        out.append(f"/world/{v}_path")
    for signal, entity in (("ref_quat", "target"), ("ref_pos", "reference")):
        if entity_of(v, adapter.ENTITIES, signal) in logged:
            out.append(f"/world/{v}_{entity}")
    return out


def _line_grid(adapters) -> rrb.LineGrid3D:
    """A ground grid unless every vehicle shown flies in space."""
    return rrb.LineGrid3D(visible=any(_spec(a).get("grid", True) for a in adapters))


def _time_panel() -> rrb.TimePanel:
    """Collapsed, the cursor at the end of the run: the whole path drawn, the final pose."""
    return rrb.TimePanel(state="collapsed", timeline="sim_time", play_state="following")


def _grid(views: list, name: str | None = None, cols: int | None = None) -> rrb.Grid:
    """Panels in 2 or 3 columns (tall enough for their legends); a lone panel in the last row gets
    less height."""
    cols = cols or (2 if len(views) <= 4 else 3)
    rows = -(-len(views) // cols)
    shares = [1.0] * rows
    if rows > 2 and len(views) % cols == 1:
        shares[-1] = 0.6
    return rrb.Grid(*views, grid_columns=cols, row_shares=shares, name=name)


def _full_run(duration: float) -> dict:
    """Time-series options showing 0 … duration on the sim_time axis (the viewer's default is a window
    around the cursor), legend top-right (the t ≈ 0 transient sits at the left)."""
    start = rrb.TimeRangeBoundary.absolute(seconds=0.0)
    end = rrb.TimeRangeBoundary.absolute(seconds=float(duration))
    return {"time_ranges": [rrb.VisibleTimeRange("sim_time", start=start, end=end)],  # the data drawn
            "axis_x": rrb.TimeAxis(view_range=rrb.TimeRange(start=start, end=end)),  # the axis shown
            "plot_legend": rrb.PlotLegend(corner=rrb.Corner2D.RightTop, visible=True)}


_COMPONENTS = re.compile(r"^(.*)\[([\d,\s]+)\]$")


def panel_entities(vehicle: str, panel, logged: dict[str, int]) -> tuple[list[str], dict[str, list[int]]]:
    """The entity paths a panel ``(origin, title, contents)`` of ``/vehicle`` shows that the run logged,
    and per path the components it shows (where a panel shows only some)."""
    origin, _, contents = panel
    v = f"/{vehicle}"
    if contents is None:
        root = f"{v}/{origin}"
        return [p for p in logged if p == root or p.startswith(root + "/")], {}
    paths, parts = [], {}
    for entry in contents:
        sel = None
        if m := _COMPONENTS.match(entry):
            entry, sel = m.group(1), [int(i) for i in m.group(2).split(",")]
        if entry.startswith("telemetry:"):
            entry = "control/" + entry.split(":", 1)[1]
        path = f"{v}/{entry}"
        if path in logged:
            paths.append(path)
            if sel is not None:
                parts[path] = sel
    return paths, parts


def _views(adapter, logged: dict[str, int], panels, span: dict) -> list:
    """Time-series views for ``panels``; a panel with nothing logged is left out."""
    out = []
    for panel in panels:
        paths, parts = panel_entities(adapter.name, panel, logged)
        if not paths:
            continue
        origin, title = f"/{adapter.name}/{panel[0]}", panel[1]
        overrides = {p: rr.SeriesLines.from_fields(visible_series=[i in sel for i in range(logged[p])])
                     for p, sel in parts.items()}
        kw = {"contents": paths} if panel[2] is not None else {}
        out.append(rrb.TimeSeriesView(origin=origin, name=title, overrides=overrides or None, **kw, **span))
    return out


def _spatial_views(adapter, duration: float, title: str = "") -> list:
    """The vehicle's 3-D views: the world around it (no ground grid in space, a camera that frames the
    vehicle) and, where declared, a vehicle-centred attitude view and a trajectory view in km
    (``title`` goes before their names)."""
    spec, v = _spec(adapter), adapter.name
    grid = _line_grid([adapter])
    views = []
    if spec.get("centred"):  # the vehicle at the origin: its attitude, body axes and velocity
        frame = f"/world/{v}_frame"
        views.append(rrb.Spatial3DView(origin=frame, name=f"{title}attitude (vehicle at origin)",
                                       contents=[f"/world/{v}/**", f"{frame}/**"], line_grid=grid,
                                       eye_controls=_eye(spec.get("eye"))))
        views.append(rrb.Spatial3DView(origin=f"/trajectory_km/{v}", name=f"{title}trajectory [km from start]",
                                       line_grid=rrb.LineGrid3D(visible=True, spacing=10.0),
                                       eye_controls=_eye(_km_framing(spec.get("km_per_s"), duration)),
                                       overrides={f"/trajectory_km/{v}/path": _up_to_cursor()}))
    else:
        views.append(rrb.Spatial3DView(origin="/world", name="3-D", line_grid=grid, eye_controls=_eye(spec.get("eye")),
                                       overrides=_trails([adapter])))
    return views


def _km_framing(km_per_s, duration: float):
    """A side view of a path flown along +x at ``km_per_s`` for ``duration`` (None: the viewer's)."""
    if not km_per_s:
        return None
    length = km_per_s * duration
    return (0.5 * length, -1.3 * length, 0.4 * length), (0.5 * length, 0.0, 0.0)


def _up_to_cursor() -> rrb.VisibleTimeRanges:
    """0 … time cursor: a path logged one segment per row is drawn up to now."""
    return rrb.VisibleTimeRanges(timeline="sim_time", start=rrb.TimeRangeBoundary.absolute(seconds=0.0),
                                 end=rrb.TimeRangeBoundary.cursor_relative(seconds=0.0))


def _trails(adapters) -> dict | None:
    """The flown paths (see :class:`mjatt.visuals.Overlays`) drawn up to the time cursor."""
    out = {f"/world/{a.name}_path": _up_to_cursor() for a in adapters if getattr(a, "VIEW_3D", {}).get("path")}
    return out or None


def _eye(eye):
    """``eye = (position, look_target)`` [m] in the view's frame, z up; None: the viewer's framing."""
    if eye is None:
        return None
    return rrb.EyeControls3D(kind=rrb.Eye3DKind.Orbital, position=eye[0], look_target=eye[1], eye_up=(0, 0, 1))
