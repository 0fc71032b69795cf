"""Typed planning failures, one hierarchy under :class:`PlanningError`.

::

    PlanningError
    ├── InvalidMapError          bounds, resolution or a polygon that cannot be repaired
    │   ├── MapTooLargeError     the grid would exceed the allowed number of cells
    │   └── MapTooComplexError   the polygons' edges would cross too many cells to rasterise
    ├── InvalidPointError        a start or goal that cannot be flown from or to
    │   ├── PointOutOfBoundsError
    │   ├── PointInObstacleError
    │   ├── PointInMarginError   outside the obstacle but closer than the required clearance
    │   └── PointNotJoinedError  valid, but no leg that keeps the clearance reaches the grid
    ├── InvalidTrackError        a moving obstacle's track that cannot be used
    ├── GoalUnreachableError     no collision-free path joins start and goal
    ├── NoSafePlanError          no plan within the horizon keeps the separation from a mover
    │   └── BeyondHorizonError   the direct route itself arrives after the horizon
    ├── PlanningTimeoutError     the deadline passed before a path was found
    └── PlanningCancelledError   the caller cancelled the work (went away, shutting down)

Outcomes that are not errors (an APF run that stops in a local minimum) are
:class:`planner.core.types.PlanStatus` values instead.
"""

from __future__ import annotations

__all__ = [
    "BeyondHorizonError",
    "GoalUnreachableError",
    "InvalidMapError",
    "InvalidPointError",
    "InvalidTrackError",
    "MapTooComplexError",
    "MapTooLargeError",
    "NoSafePlanError",
    "PlanningCancelledError",
    "PlanningError",
    "PlanningTimeoutError",
    "PointInMarginError",
    "PointInObstacleError",
    "PointNotJoinedError",
    "PointOutOfBoundsError",
]


class PlanningError(Exception):
    """Base of every error the planner raises on purpose."""

    code = "planning_error"


class InvalidMapError(PlanningError):
    """The map cannot be built: bad bounds or resolution, or a polygon beyond repair.

    ``obstacle_id`` names the offending obstacle when there is one.
    """

    code = "invalid_map"

    def __init__(self, message: str, *, obstacle_id: str | None = None) -> None:
        super().__init__(message)
        self.obstacle_id = obstacle_id


class MapTooLargeError(InvalidMapError):
    """The grid would hold more cells than allowed."""

    code = "map_too_large"

    def __init__(self, cells: int, max_cells: int) -> None:
        super().__init__(f"the map needs {cells} grid cells, more than the limit of {max_cells}")
        self.cells = cells
        self.max_cells = max_cells


class MapSideTooLongError(MapTooLargeError):
    """Too many cells for one grid, and too long a side for a city map."""

    def __init__(self, side_m: float, max_side_m: float, cells: int, max_cells: int) -> None:
        super().__init__(cells, max_cells)
        self.args = (
            f"the map is {side_m:g} m on its longest side: more than a city map's "
            f"{max_side_m:g} m (max_city_side_m), and its grid of {cells} cells is over "
            f"max_cells ({max_cells})",
        )
        self.side_m = side_m
        self.max_side_m = max_side_m


class MapTooComplexError(InvalidMapError):
    """The obstacles' edges (cut to the map) would cross more grid cells than allowed."""

    code = "map_too_complex"

    def __init__(self, edge_cells: int, max_edge_cells: int) -> None:
        super().__init__(
            f"the obstacles' edges cross {edge_cells} grid cells, more than the limit of "
            f"{max_edge_cells}: simplify the polygons or use a coarser resolution"
        )
        self.edge_cells = edge_cells
        self.max_edge_cells = max_edge_cells


class InvalidPointError(PlanningError):
    """A start or goal point that cannot be used; ``which`` is ``"start"`` or ``"goal"``."""

    code = "invalid_point"

    def __init__(self, message: str, *, which: str, point: tuple[float, float]) -> None:
        super().__init__(message)
        self.which = which
        self.point = point


class PointOutOfBoundsError(InvalidPointError):
    """The point lies outside the map bounds."""

    code = "point_out_of_bounds"


class PointInObstacleError(InvalidPointError):
    """The point lies inside an obstacle; ``obstacle_id`` names it."""

    code = "point_in_obstacle"

    def __init__(
        self, message: str, *, which: str, point: tuple[float, float], obstacle_id: str
    ) -> None:
        super().__init__(message, which=which, point=point)
        self.obstacle_id = obstacle_id


class PointInMarginError(InvalidPointError):
    """The point is closer to an obstacle than the UAV radius plus the safety distance."""

    code = "point_in_margin"

    def __init__(
        self,
        message: str,
        *,
        which: str,
        point: tuple[float, float],
        clearance_m: float,
        required_m: float,
    ) -> None:
        super().__init__(message, which=which, point=point)
        self.clearance_m = clearance_m
        self.required_m = required_m


class PointNotJoinedError(InvalidPointError):
    """The point keeps the required clearance, but no leg that keeps it reaches a grid node.

    The point is valid; the grid is too coarse around it: no straight leg from it to a cell
    centre within ``radius_m`` keeps ``required_m`` (exact distances), so a finer
    ``resolution_m`` would join it. ``clearance_m`` is the point's own exact clearance.
    """

    code = "point_not_joined"

    def __init__(
        self,
        message: str,
        *,
        which: str,
        point: tuple[float, float],
        clearance_m: float,
        required_m: float,
        radius_m: float,
        resolution_m: float,
    ) -> None:
        super().__init__(message, which=which, point=point)
        self.clearance_m = clearance_m
        self.required_m = required_m
        self.radius_m = radius_m
        self.resolution_m = resolution_m


class InvalidTrackError(PlanningError):
    """A moving obstacle's track is unusable; ``obstacle_id`` names it, ``reason`` says why.

    ``reason`` is one of ``"empty"``, ``"times_not_increasing"``, ``"not_finite"``,
    ``"radius_not_positive"`` and ``"bad_shape"``.
    """

    code = "invalid_track"

    def __init__(self, message: str, *, obstacle_id: str, reason: str) -> None:
        super().__init__(message)
        self.obstacle_id = obstacle_id
        self.reason = reason


class NoSafePlanError(PlanningError):
    """No plan within the horizon keeps the separation from the moving obstacles.

    ``obstacle_id`` and ``time_s`` (seconds from departure) name the conflict that could not be
    avoided: the mover that blocked the best partial plan and when.
    """

    code = "no_safe_plan"

    def __init__(self, message: str, *, obstacle_id: str | None, time_s: float | None) -> None:
        super().__init__(message)
        self.obstacle_id = obstacle_id
        self.time_s = time_s


class BeyondHorizonError(NoSafePlanError):
    """The direct route, flown at cruise speed, arrives after the time-aware horizon.

    No mover is the cause (``obstacle_id`` is None): the goal is too far in time for the
    time-aware search at this speed, and waiting cannot mend it (a later departure arrives
    later still). ``arrival_s`` is the direct route's arrival, ``horizon_s`` the horizon.
    """

    def __init__(self, arrival_s: float, horizon_s: float, speed_mps: float) -> None:
        super().__init__(
            f"the direct route takes {arrival_s:.0f} s at {speed_mps:g} m/s, longer than the "
            f"time-aware planner's horizon of {horizon_s:g} s: no plan around the moving "
            "obstacles arrives within it",
            obstacle_id=None,
            time_s=None,
        )
        self.arrival_s = arrival_s
        self.horizon_s = horizon_s


class GoalUnreachableError(PlanningError):
    """No collision-free path joins the start and the goal at the required clearance."""

    code = "goal_unreachable"


class PlanningTimeoutError(PlanningError):
    """The planning deadline passed; ``deadline_s`` is the budget, ``stage`` where it stopped."""

    code = "planning_timeout"

    def __init__(self, deadline_s: float, *, stage: str | None = None) -> None:
        where = f" (during {stage})" if stage else ""
        super().__init__(f"planning took longer than the deadline of {deadline_s:g} s{where}")
        self.deadline_s = deadline_s
        self.stage = stage


class PlanningCancelledError(PlanningError):
    """The work was cancelled by its caller; ``stage`` says where it stopped."""

    code = "cancelled"

    def __init__(self, stage: str | None = None) -> None:
        where = f" (during {stage})" if stage else ""
        super().__init__(f"planning was cancelled{where}")
        self.stage = stage
