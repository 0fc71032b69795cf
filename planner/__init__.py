"""skyroute's planner: A* with a potential-field cost and APF local detours over city maps.

The facade::

    city = build_map(obstacles, bounds=(min_x, min_y, max_x, max_y), resolution=1.0)
    result = plan(city, start, goal, algorithm="astar_apf")
    cells, length = astar_grid(blocked, (row, col), (row, col))

Pure numpy, scipy, shapely and numba: no web, no I/O, no printing.
"""

from planner.config import (
    Algorithm,
    APFConfig,
    CorridorConfig,
    GridSearch,
    PlannerConfig,
    ShortcutKeep,
    TautConfig,
    UAVConfig,
)
from planner.deadline import Deadline
from planner.errors import (
    GoalUnreachableError,
    InvalidMapError,
    InvalidPointError,
    InvalidTrackError,
    MapTooComplexError,
    MapTooLargeError,
    NoSafePlanError,
    PlanningCancelledError,
    PlanningError,
    PlanningTimeoutError,
    PointInMarginError,
    PointInObstacleError,
    PointNotJoinedError,
    PointOutOfBoundsError,
)
from planner.flight_events import (
    DoneEvent,
    FlightMetrics,
    PlanEvent,
    ProgressEvent,
    ReplanEvent,
    SimulationConfig,
)
from planner.maps import PlanningMap, build_map
from planner.planning import astar_grid, plan, warm_up
from planner.replan_session import ReplanSession
from planner.replan_step import ReplanReason
from planner.replanning import simulate
from planner.tracks import Track
from planner.types import (
    Bounds,
    LengthRule,
    Metrics,
    Obstacle,
    ObstacleKind,
    PlanResult,
    PlanStatus,
    Separation,
)

__all__ = [
    "APFConfig",
    "Algorithm",
    "Bounds",
    "CorridorConfig",
    "Deadline",
    "DoneEvent",
    "FlightMetrics",
    "GoalUnreachableError",
    "GridSearch",
    "LengthRule",
    "InvalidMapError",
    "InvalidPointError",
    "InvalidTrackError",
    "MapTooComplexError",
    "MapTooLargeError",
    "Metrics",
    "NoSafePlanError",
    "Obstacle",
    "ObstacleKind",
    "PlanEvent",
    "PlanResult",
    "PlanStatus",
    "PlannerConfig",
    "PlanningCancelledError",
    "PlanningError",
    "PlanningMap",
    "PlanningTimeoutError",
    "PointInMarginError",
    "PointNotJoinedError",
    "PointInObstacleError",
    "PointOutOfBoundsError",
    "ProgressEvent",
    "ReplanEvent",
    "ReplanReason",
    "ReplanSession",
    "Separation",
    "SimulationConfig",
    "ShortcutKeep",
    "TautConfig",
    "Track",
    "UAVConfig",
    "astar_grid",
    "build_map",
    "plan",
    "simulate",
    "warm_up",
]
