"""Endpoints the grid used to refuse: valid points the old cell rule turned away, and now.

A row of the completeness suite (:mod:`bench.suites.completeness`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from planner import PlannerConfig, PlanningError, PlanningMap
from planner.problem.endpoints import check_endpoint, join_cell

__all__ = ["EndpointRow", "endpoint_row"]

Point = tuple[float, float]


@dataclass(frozen=True)
class EndpointRow:
    """Of the sampled points (all valid: exact clearance), how many the grid refused, then and now.

    ``refused_before``: the point's own cell is not free on the whole-square grid (the rule
    that answered ``point_in_margin`` before endpoints joined the grid by checked legs);
    ``refused_now``: the planner refuses it (no clear leg joins it: ``point_not_joined``).
    """

    dataset: str
    points: int
    refused_before: int
    refused_now: int


def endpoint_row(dataset: str, city: PlanningMap, points: Sequence[Point], required_m: float):
    """Count the valid points the old cell rule refused and the points the planner refuses now."""
    free, nodes = city.free_mask(required_m), city.node_mask(required_m)
    radius = PlannerConfig().join_radius_cells
    before = now = 0
    for point in points:
        before += not free[city.grid.cell_of(*point)]
        try:
            join_cell(
                city,
                check_endpoint(city, point, "start", required_m),
                "start",
                nodes,
                required_m,
                radius,
            )
        except PlanningError:
            now += 1
    return EndpointRow(dataset, len(points), before, now)
