"""skyroute's planner: A* with a potential-field cost and APF local detours over city maps.

The facade::

    city = build_map(obstacles, bounds=(min_x, min_y, max_x, max_y), resolution=1.0)
    result = plan(city, start, goal, algorithm="astar_apf")
    result.path.points, result.path.times_s  # a TimedPath: waypoints and their times

It exports exactly what the service and the clients import; everything else (``astar_grid``
and the tuning types among them) is imported from its module. Pure numpy, scipy, shapely and
numba: no web, no I/O, no printing.
"""

from planner.city.citymap import CityMap, build_city
from planner.city.config import CityConfig
from planner.city.plan import plan_city, window_for
from planner.city.tiles import SubmapCache
from planner.core.config import (
    Algorithm,
    AltitudeConfig,
    APFConfig,
    LevelConfig,
    PlannerConfig,
    UAVConfig,
)
from planner.core.deadline import Deadline
from planner.core.errors import (
    GoalUnreachableError,
    InvalidMapError,
    InvalidPointError,
    InvalidTrackError,
    MapSideTooLongError,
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
from planner.core.types import (
    Bounds,
    FlightLevel,
    Obstacle,
    ObstacleKind,
    PlanResult,
    PlanStatus,
    Separation,
    TimedPath,
)
from planner.core.zones import ActivePeriod, ZoneCircle, ZoneTerms
from planner.datasets.demo_city import DEMO_BOUNDS, DEMO_GOAL, DEMO_START, demo_city
from planner.fleet.airspace import Motion, conflict_between
from planner.fleet.missions import FleetConfig, FleetProblem, Mission, MissionPlan
from planner.fleet.prioritized import plan_fleet
from planner.geometry.geo import LocalFrame, obstacles_from_geojson
from planner.geometry.grid import Grid
from planner.geometry.heights import HeightRule
from planner.geometry.periods import read_instant, read_periods
from planner.geometry.world import as_bounds
from planner.moving.tracks import Track
from planner.planning import plan
from planner.problem.map_build import build_map
from planner.problem.maps import PlanningMap
from planner.problem.problem import PlanningProblem
from planner.problem.zone_times import ZoneClearance, zones_near_flight
from planner.problem.zones import map_for_flight
from planner.replan.events import (
    DoneEvent,
    PlanEvent,
    ProgressEvent,
    ReplanEvent,
    SimulationConfig,
)
from planner.replan.loop import simulate
from planner.replan.session import ReplanSession
from planner.warmup import WarmUpProgress, warm_up

__all__ = [
    "APFConfig",
    "ActivePeriod",
    "Algorithm",
    "AltitudeConfig",
    "Bounds",
    "CityConfig",
    "CityMap",
    "DEMO_BOUNDS",
    "DEMO_GOAL",
    "DEMO_START",
    "Deadline",
    "DoneEvent",
    "FleetConfig",
    "FleetProblem",
    "FlightLevel",
    "GoalUnreachableError",
    "Grid",
    "HeightRule",
    "InvalidMapError",
    "InvalidPointError",
    "InvalidTrackError",
    "LevelConfig",
    "LocalFrame",
    "MapSideTooLongError",
    "MapTooComplexError",
    "MapTooLargeError",
    "Mission",
    "MissionPlan",
    "Motion",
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
    "PlanningProblem",
    "PlanningTimeoutError",
    "PointInMarginError",
    "PointInObstacleError",
    "PointNotJoinedError",
    "PointOutOfBoundsError",
    "ProgressEvent",
    "ReplanEvent",
    "ReplanSession",
    "Separation",
    "SubmapCache",
    "SimulationConfig",
    "TimedPath",
    "Track",
    "UAVConfig",
    "WarmUpProgress",
    "ZoneCircle",
    "ZoneClearance",
    "ZoneTerms",
    "as_bounds",
    "build_city",
    "build_map",
    "conflict_between",
    "demo_city",
    "map_for_flight",
    "obstacles_from_geojson",
    "plan",
    "plan_city",
    "plan_fleet",
    "read_instant",
    "read_periods",
    "simulate",
    "warm_up",
    "window_for",
    "zones_near_flight",
]
