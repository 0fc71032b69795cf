"""What a picture of a plan shows, in pixels: one scene that the SVG and PNG writers both draw.

A scene holds the map's obstacles, the path, the compared baselines, the start, the goal, the
point of smallest clearance, a scale bar and a legend, already placed on the canvas (y down).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from clients.picture.geometry import XY, MapShapes, closest_approach
from clients.results import Plan

__all__ = [
    "BACKGROUND",
    "PATH_COLOURS",
    "Label",
    "Line",
    "Marker",
    "Scene",
    "Shape",
    "nice_length_m",
    "plan_scene",
]

BACKGROUND = "#f7f7f4"
BUILDING = "#b9b4aa"
BUILDING_EDGE = "#8c867b"
NO_FLY = "#e06666"
TEXT = "#202124"
PATH_COLOURS: Mapping[str, str] = {
    "astar_apf": "#1a5fd0",
    "astar": "#e8710a",
    "apf": "#9334e6",
    "astar_smooth": "#188038",
}
_LEGEND_WIDTH_PX = 330


@dataclass(frozen=True)
class Shape:
    """A filled polygon with holes (pixels): fill colour, edge colour, opacity."""

    rings: tuple[tuple[XY, ...], ...]
    fill: str
    edge: str
    opacity: float = 1.0


@dataclass(frozen=True)
class Line:
    """A polyline (pixels) of one colour and width, dashed if ``dash`` is set."""

    points: tuple[XY, ...]
    colour: str
    width_px: float
    dash: tuple[float, float] | None = None


@dataclass(frozen=True)
class Marker:
    """A circle (pixels) with an optional ring around it (``ring_px``) and an outline."""

    centre: XY
    radius_px: float
    colour: str
    ring_px: float = 0.0


@dataclass(frozen=True)
class Label:
    """A line of text at ``at`` (pixels, left baseline), ``size_px`` high."""

    at: XY
    text: str
    size_px: float = 13.0
    colour: str = TEXT
    bold: bool = False


@dataclass(frozen=True)
class Scene:
    """Everything to draw, in drawing order, on a ``width_px`` x ``height_px`` canvas."""

    width_px: int
    height_px: int
    map_area: tuple[float, float, float, float]  # x, y, width, height of the map's bounds
    shapes: tuple[Shape, ...]
    lines: tuple[Line, ...]
    markers: tuple[Marker, ...]
    panels: tuple[tuple[float, float, float, float], ...]  # white boxes behind legend and bar
    overlay_lines: tuple[Line, ...]
    overlay_markers: tuple[Marker, ...]
    labels: tuple[Label, ...]


def nice_length_m(at_most_m: float) -> float:
    """The largest 1, 2 or 5 times a power of ten not above ``at_most_m``.

    >>> nice_length_m(87.0), nice_length_m(260.0), nice_length_m(9.9)
    (50.0, 200.0, 5.0)
    """
    power = 10 ** math.floor(math.log10(at_most_m))
    return float(max(step * power for step in (1, 2, 5) if step * power <= at_most_m))


class _Canvas:
    """Metres to pixels: the map's bounds fit into ``width_px`` x ``height_px`` below a title."""

    def __init__(self, bounds_m: tuple[float, float, float, float], map_px: int, top_px: int):
        min_x, min_y, max_x, max_y = bounds_m
        self.scale = map_px / max(max_x - min_x, max_y - min_y)
        self.min_x, self.max_y, self.top = min_x, max_y, top_px
        self.map_w = (max_x - min_x) * self.scale
        self.map_h = (max_y - min_y) * self.scale

    def px(self, point: XY) -> XY:
        return (
            (point[0] - self.min_x) * self.scale,
            self.top + (self.max_y - point[1]) * self.scale,
        )


def _figures(plan: Plan) -> str:
    metrics = plan.metrics
    if not plan.reached:
        return f"stopped after {metrics.length_m:.0f} m ({plan.status})"
    clearance = "-" if metrics.min_clearance_m is None else f"{metrics.min_clearance_m:.2f} m"
    return f"{metrics.length_m:.0f} m, min clearance {clearance}"


def _legend(
    canvas: _Canvas, entries: Sequence[tuple[str, str, str]], width: int
) -> tuple[list[Line], list[Marker], list[Label], tuple[float, float, float, float]]:
    x0 = canvas.map_w + 16
    y = canvas.top + 8
    lines: list[Line] = []
    markers: list[Marker] = []
    labels = [Label((x0 + 10, y + 18), "Legend", 14, bold=True)]
    y += 30
    for kind, colour, text in entries:
        mid = y + 9
        if kind == "line":
            lines.append(Line(((x0 + 10, mid), (x0 + 40, mid)), colour, 4))
        elif kind == "dash":
            lines.append(Line(((x0 + 10, mid), (x0 + 40, mid)), colour, 2.5, (6, 4)))
        elif kind == "box":
            lines.append(Line(((x0 + 12, mid), (x0 + 38, mid)), colour, 12))
        else:
            markers.append(Marker((x0 + 25, mid), 5, colour, ring_px=9 if kind == "ring" else 0))
        labels.append(Label((x0 + 50, mid + 4.5), text, 12.5))
        y += 24
    panel = (x0, canvas.top + 8, width - x0 - 8, y - canvas.top)
    return lines, markers, labels, panel


def _scale_bar(
    canvas: _Canvas, top_px: float, width_px: int
) -> tuple[list[Line], list[Label], tuple[float, float, float, float]]:
    """A round length (about a quarter of the map's width) below the legend."""
    x0 = canvas.map_w + 16
    length_m = nice_length_m(
        min(canvas.map_w / canvas.scale / 4, (width_px - x0 - 40) / canvas.scale)
    )
    length_px = length_m * canvas.scale
    left, y0 = x0 + 12, top_px + 40
    ticks = [Line(((x, y0 - 5), (x, y0 + 5)), TEXT, 1.5) for x in (left, left + length_px)]
    bar = Line(((left, y0), (left + length_px, y0)), TEXT, 3)
    labels = [
        Label((left, top_px + 20), "Scale", 14, bold=True),
        Label((left + length_px + 10, y0 + 4.5), f"{length_m:g} m", 12.5),
    ]
    return [bar, *ticks], labels, (x0, top_px, width_px - x0 - 8, 56)


def plan_scene(
    shapes: MapShapes,
    plan: Plan,
    baselines: Mapping[str, Plan] | None = None,
    *,
    title: str = "",
    map_px: int = 800,
) -> Scene:
    """The scene of ``plan`` on ``shapes``, with ``baselines`` (their own plans) beside it."""
    baselines = baselines or {}
    top = 44
    canvas = _Canvas(shapes.bounds_m, map_px, top)
    width = int(canvas.map_w + _LEGEND_WIDTH_PX)
    to_px = canvas.px

    def path_px(points: Sequence[tuple[float, float]]) -> tuple[XY, ...]:
        return tuple(to_px(shapes.to_metres(x, y)) for x, y in points)

    drawn = [
        Shape(
            tuple(tuple(to_px(p) for p in ring) for ring in obstacle.rings),
            NO_FLY if obstacle.kind == "no_fly" else BUILDING,
            NO_FLY if obstacle.kind == "no_fly" else BUILDING_EDGE,
            0.35 if obstacle.kind == "no_fly" else 1.0,
        )
        for obstacle in shapes.obstacles
    ]
    entries: list[tuple[str, str, str]] = [("box", BUILDING, "building")]
    if any(o.kind == "no_fly" for o in shapes.obstacles):
        entries.append(("box", "#f0b3b3", "no-fly zone"))
    lines: list[Line] = []
    for name, baseline in baselines.items():
        colour = PATH_COLOURS.get(name, "#5f6368")
        lines.append(Line(path_px(baseline.points), colour, 2.5, (7, 5)))
        entries.append(("dash", colour, f"{name}: {_figures(baseline)}"))
    main_colour = PATH_COLOURS.get(plan.algorithm, "#1a5fd0")
    lines.append(Line(path_px(plan.points), main_colour, 4.0))
    entries.insert(0, ("line", main_colour, f"{plan.algorithm}: {_figures(plan)}"))
    markers = [
        Marker(to_px(shapes.to_metres(*plan.points[0])), 7, "#188038"),
        Marker(to_px(shapes.to_metres(*plan.points[-1])), 7, "#c5221f"),
    ]
    entries += [("dot", "#188038", "start"), ("dot", "#c5221f", "goal")]
    approach = closest_approach(shapes, [shapes.to_metres(x, y) for x, y in plan.points])
    if approach is not None:
        lines.append(Line((to_px(approach.on_path), to_px(approach.on_obstacle)), "#c5221f", 2))
        markers.append(Marker(to_px(approach.on_path), 4, "#c5221f", ring_px=11))
        shown = plan.metrics.min_clearance_m
        figure = approach.distance_m if shown is None else shown
        entries.append(
            ("ring", "#c5221f", f"smallest clearance {figure:.2f} m ({approach.obstacle_id})")
        )
    legend_lines, legend_markers, legend_labels, legend_panel = _legend(canvas, entries, width)
    bar_top = legend_panel[1] + legend_panel[3] + 10
    bar_lines, bar_labels, bar_panel = _scale_bar(canvas, bar_top, width)
    status = "" if plan.reached else f" ({plan.status}: goal not reached)"
    heading = Label(
        (12, 28), (title or f"skyroute plan on {plan.map_id[:12]}") + status, 17, bold=True
    )
    return Scene(
        width_px=width,
        height_px=int(max(top + canvas.map_h, bar_panel[1] + bar_panel[3]) + 8),
        map_area=(0.0, float(top), canvas.map_w, canvas.map_h),
        shapes=tuple(drawn),
        lines=tuple(lines),
        markers=tuple(markers),
        panels=(legend_panel, bar_panel),
        overlay_lines=tuple(bar_lines + legend_lines),
        overlay_markers=tuple(legend_markers),
        labels=tuple([heading, *bar_labels, *legend_labels]),
    )
