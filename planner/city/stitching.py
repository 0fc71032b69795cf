"""Where one window's plan hands over to the next: its target, its cut, the joined plan.

A window's plan runs to the node nearest the target that the start's free region holds; its
path is cut at the widest-margin vertex near its own stretch's end; the cut stretches are
joined into one plan whose metrics are theirs, combined. A static leg that looks ahead is
measured only once it is cut (:class:`Unmeasured`): the part past the cut is never measured.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from planner.city.reach import LevelCut
from planner.core.config import PlannerConfig
from planner.core.deadline import Deadline
from planner.core.errors import GoalUnreachableError
from planner.core.timed_path import TimedPath
from planner.core.types import Bounds, Metrics, PlanResult, PlanStatus
from planner.core.vehicle import UAVConfig
from planner.geometry.metrics import SearchFacts, measure, turn_angles_deg
from planner.moving.tracks import Track
from planner.planning import measured
from planner.problem.maps import PlanningMap
from planner.problem.problem import PlanningProblem
from planner.problem.route import RawPlan

__all__ = [
    "Leg",
    "Request",
    "Unmeasured",
    "cut_index",
    "cut_near",
    "joined",
    "kept_metrics",
    "region_node_near",
]

_STITCH_SEARCH_M = 40.0  # how far from the coarse route a stitch point may move to be free
_CUT_REACH_M = 60.0  # how much farther than the nearest vertex a cut may be made


@dataclass(frozen=True)
class Request:
    """What every window's plan shares: vehicle, tuning, deadline, the zones left out, movers.

    ``tracks`` are the moving obstacles on the flight's clock (it departs at t = 0): with
    them each window's plan is time-aware (:mod:`planner.city.timed_legs`). ``level`` keeps
    only the obstacles that reach a flight level (None: all).
    """

    uav: UAVConfig
    config: PlannerConfig
    deadline: Deadline
    left_out: frozenset[int] = frozenset()
    tracks: tuple[Track, ...] = ()
    level: LevelCut | None = None


@dataclass(frozen=True)
class Leg:
    """One plan of a city plan: the coarse route it follows, its window, where it runs.

    ``depart_s`` is when the flight leaves ``start`` (seconds from its departure; a static
    plan's legs leave at 0).
    """

    route: np.ndarray
    bounds: Bounds
    start: tuple[float, float]
    target: np.ndarray
    final: bool
    depart_s: float = 0.0


@dataclass(frozen=True)
class Unmeasured:
    """A static leg's plan before its metrics: the polyline, its problem, when planning began.

    :meth:`whole` is what :func:`planner.planning.plan_problem` returns for the problem;
    :func:`cut_near` measures only the part it keeps, with the same function.
    """

    raw: RawPlan
    problem: PlanningProblem
    started: float

    @property
    def status(self) -> PlanStatus:
        """How the leg's plan ended (a plan that stops short is kept whole)."""
        return self.raw.status

    def whole(self) -> PlanResult:
        """The whole polyline, measured exactly."""
        return measured(self.problem, self.raw, self.started)


def region_node_near(
    submap: PlanningMap, leg: Leg, city: Bounds, request: Request
) -> tuple[float, float] | None:
    """The node nearest the leg's target (within ``_STITCH_SEARCH_M``) of the start's region.

    Regions are the move grid's nodes joined 8-connected (a little more than the search
    joins); None when the start's region has no node near the target. A region that meets
    none of the window's edges inside the city is all the start can reach: then no path.
    """
    regions = submap.node_regions(request.uav.required_clearance_m)
    own = _nearest_cell(submap, regions, None, np.asarray(leg.start))
    if own is None:
        return None
    label = int(regions[own])
    found = _nearest_cell(submap, regions, label, leg.target)
    if found is None:
        if not _meets_open_edge(regions, label, submap.world.bounds, city):
            raise GoalUnreachableError(
                f"the free region round ({leg.start[0]:g}, {leg.start[1]:g}) is closed: "
                "no path leaves it"
            )
        return None
    centre = submap.grid.center_of(*found)
    return (float(centre[0]), float(centre[1]))


def _meets_open_edge(regions: np.ndarray, label: int, window: Bounds, city: Bounds) -> bool:
    """Whether region ``label`` has a cell on an edge of the window that is not the city's edge.

    Only the edge rows and columns are compared (a whole-window mask would cost a pass over
    every cell for four lines of them).
    """
    edges = (
        (window.min_y > city.min_y, regions[0, :]),
        (window.max_y < city.max_y, regions[-1, :]),
        (window.min_x > city.min_x, regions[:, 0]),
        (window.max_x < city.max_x, regions[:, -1]),
    )
    return any(open_edge and bool((cells == label).any()) for open_edge, cells in edges)


def _nearest_cell(
    submap: PlanningMap,
    regions: np.ndarray,
    label: int | None,
    point: np.ndarray,
    within_m: float = _STITCH_SEARCH_M,
) -> tuple[int, int] | None:
    """The cell of region ``label`` (any region: None) nearest ``point`` (within ``within_m``).

    Only the cells within reach of ``point`` are compared with the label (the regions of a
    window are millions of cells; the reach holds a few thousand). None when none is there.
    """
    grid = submap.grid
    reach = min(within_m, 4 * max(grid.rows, grid.cols) * grid.resolution_m)
    rows, cols = grid.window((point[0], point[1], point[0], point[1]), reach)
    near = regions[rows, cols]
    mask = near > 0 if label is None else near == label
    cells = np.argwhere(mask) + (rows.start, cols.start)
    if len(cells) == 0:
        return None
    distance = np.hypot(*(grid.centers_of(cells) - point).T)
    row, col = cells[int(np.argmin(distance))]
    return (int(row), int(col))


def cut_index(
    points: np.ndarray, point: np.ndarray, submap: PlanningMap, next_window: Bounds
) -> int | None:
    """Where :func:`cut_near` cuts ``points``: the index of the vertex kept last, or None.

    The widest-margin interior vertex in the next window within ``_CUT_REACH_M`` of the
    nearest to ``point``; None without an interior vertex in the next window.
    """
    inner = np.arange(1, len(points) - 1)
    inner = inner[[next_window.contains(float(x), float(y)) for x, y in points[inner]]]
    if len(inner) == 0:
        return None
    distance = np.hypot(*(points[inner] - point).T)
    near = inner[distance <= distance.min() + _CUT_REACH_M]
    return int(near[int(np.argmax(submap.world.distances(points[near])))])


def cut_near(
    plan: Unmeasured, point: np.ndarray, submap: PlanningMap, next_window: Bounds
) -> PlanResult:
    """The plan up to an interior vertex near ``point`` in the next window: the widest margin.

    The candidates are the vertices within ``_CUT_REACH_M`` of the nearest; the next plan
    starts at the chosen one, so the wider its margin the freer that start. Without one in the
    next window the whole plan is kept (it ends there). Only the part kept is measured, as
    :func:`planner.planning.plan_problem` measures a polyline.
    """
    raw = plan.raw
    index = cut_index(raw.points, point, submap, next_window)
    if index is None:
        return plan.whole()
    kept = replace(raw, points=raw.points[: index + 1])
    return measured(plan.problem, kept, plan.started)


def kept_metrics(
    result: PlanResult, kept: np.ndarray, submap: PlanningMap, request: Request
) -> Metrics:
    """The exact static metrics of the part ``kept`` of a window's plan (its search's facts)."""
    done = result.metrics
    facts = SearchFacts(
        done.planning_ms,
        done.expanded_nodes,
        (done.detours_tried, done.detours_kept),
        done.length_rule,
    )
    return measure(
        submap.world,
        kept,
        request.uav.speed_mps,
        facts,
        danger_m=request.config.apf.danger_distance_m,
    )


def joined(results: list[PlanResult], uav: UAVConfig, planning_ms: float) -> PlanResult:
    """One plan from the windows' plans: the stretches end to end, their metrics combined."""
    points = np.vstack([results[0].path.points] + [r.path.points[1:] for r in results[1:]])
    lengths = np.array([r.metrics.length_m for r in results])
    total = float(lengths.sum())
    weights = lengths / total if total > 0 else np.full(len(results), 1 / len(results))
    parts = [r.metrics for r in results]
    turns = turn_angles_deg(points)
    metrics = replace(
        parts[0],
        length_m=total,
        min_clearance_m=min(m.min_clearance_m for m in parts),
        mean_clearance_m=float(
            sum(w * m.mean_clearance_m for w, m in zip(weights, parts, strict=True))
        ),
        danger_share=float(sum(w * m.danger_share for w, m in zip(weights, parts, strict=True))),
        waypoint_count=len(points),
        max_turn_deg=float(turns.max()) if len(turns) else 0.0,
        flight_time_s=total / uav.speed_mps,
        arrival_s=total / uav.speed_mps,
        planning_ms=planning_ms,
        expanded_nodes=sum(m.expanded_nodes for m in parts),
        detours_tried=sum(m.detours_tried for m in parts),
        detours_kept=sum(m.detours_kept for m in parts),
    )
    path = TimedPath.flown(points, uav.speed_mps)
    return PlanResult(path, metrics, results[-1].status, results[-1].algorithm)
