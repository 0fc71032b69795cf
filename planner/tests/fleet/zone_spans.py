"""When a plan's path is inside a box: the test oracle of the fleet's zone checks."""

from __future__ import annotations

import shapely

from planner import PlanResult


def inside_span(result: PlanResult, box: shapely.Polygon) -> tuple[float, float] | None:
    """When the plan's path is inside ``box`` (first and last instant), or None."""
    points, times = result.path.points, result.path.times_s
    inside = []
    for i in range(len(points) - 1):
        segment = shapely.LineString([points[i], points[i + 1]])
        part = segment.intersection(box)
        if part.is_empty or segment.length == 0:
            continue
        for xy in shapely.get_coordinates(part):
            share = segment.project(shapely.Point(xy)) / segment.length
            inside.append(float(times[i] + share * (times[i + 1] - times[i])))
    return (min(inside), max(inside)) if inside else None
