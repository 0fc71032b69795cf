"""skyroute's planner: A* with a potential-field cost and APF local detours over city maps.

The facade::

    city = build_map(obstacles, bounds=(min_x, min_y, max_x, max_y), resolution=1.0)
    result = plan(city, start, goal, algorithm="astar_apf")
    result.path.points, result.path.times_s  # a TimedPath: waypoints and their times

It exports what the service, the clients, the benchmarks and the tests outside ``planner/``
import: the map builder, problems and plans, every tuning type and error, the checks that prove
a plan (closest approach, conflicts), fleets, replanning and the Moving AI grid reader. The
stages inside (the search, the taut pass, the detours, SIPP) are not exported: only the
planner's own tests (``planner/tests/``) and the benchmarks' stage A/Bs (named in
pyproject.toml's import contracts) reach them. Pure numpy, scipy, shapely and numba: no web,
no I/O, no printing.
"""

from planner.city.citymap import CityMap, build_city
from planner.city.config import CityConfig
from planner.city.fleet_map import CityFleetMap
from planner.city.flights import CityReplanner, city_flight_problem
from planner.city.levels import plan_city_at_level
from planner.city.plan import plan_city, window_for
from planner.city.tiles import SubmapCache
from planner.core.config import (
    Algorithm,
    APFConfig,
    CorridorConfig,
    GridSearch,
    LevelConfig,
    PlannerConfig,
    ShortcutKeep,
    TautConfig,
    TimeAwareConfig,
)
from planner.core.deadline import Deadline
from planner.core.errors import (
    BeyondHorizonError,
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
from planner.core.heights import cruise_band
from planner.core.timed_path import TimedPath
from planner.core.types import (
    Bounds,
    FlightLevel,
    LengthRule,
    Metrics,
    Obstacle,
    ObstacleKind,
    PlanResult,
    PlanStatus,
    Separation,
)
from planner.core.vehicle import AltitudeConfig, UAVConfig
from planner.core.zones import ActivePeriod, ZoneCircle, ZoneTerms
from planner.datasets.demo_city import DEMO_BOUNDS, DEMO_GOAL, DEMO_START, demo_city
from planner.datasets.movingai import Scenario, parse_map, parse_scenarios
from planner.fleet.airspace import (
    FleetSeparation,
    Motion,
    conflict_between,
    conflicting_pairs,
    first_conflict,
    motion_of_plan,
)
from planner.fleet.maps import FleetMap
from planner.fleet.missions import FleetConfig, FleetProblem, Mission, MissionFailure, MissionPlan
from planner.fleet.prioritized import plan_fleet
from planner.geometry.geo import LocalFrame, obstacles_from_geojson
from planner.geometry.grid import Grid
from planner.geometry.heights import HeightRule
from planner.geometry.periods import read_instant, read_periods
from planner.geometry.world import as_bounds
from planner.moving.separation import closest_approach, separations
from planner.moving.tracks import Track
from planner.planning import astar_grid, level_flight, plan
from planner.problem.added_zones import ZoneMaps, map_with_zone
from planner.problem.levels import check_ground_ends
from planner.problem.map_build import build_map
from planner.problem.maps import PlanningMap
from planner.problem.problem import PlanningProblem
from planner.problem.route import potential_cost
from planner.problem.zone_times import ZoneClearance, zones_near_flight
from planner.problem.zones import map_for_flight
from planner.replan.events import (
    DoneEvent,
    PlanEvent,
    ProgressEvent,
    ReplanEvent,
    SimulationConfig,
)
from planner.replan.levels import LevelReplanner
from planner.replan.loop import simulate
from planner.replan.published import InsideZoneError, PublishedZone, ZoneFeed, ZoneRules
from planner.replan.replanner import Replanner
from planner.replan.session import ReplanSession
from planner.warmup import WarmUpProgress, warm_up

__all__ = [
    "APFConfig",
    "ActivePeriod",
    "Algorithm",
    "AltitudeConfig",
    "BeyondHorizonError",
    "Bounds",
    "CityConfig",
    "CityFleetMap",
    "CityMap",
    "CityReplanner",
    "CorridorConfig",
    "DEMO_BOUNDS",
    "DEMO_GOAL",
    "DEMO_START",
    "Deadline",
    "DoneEvent",
    "FleetConfig",
    "FleetMap",
    "FleetProblem",
    "FleetSeparation",
    "FlightLevel",
    "GoalUnreachableError",
    "Grid",
    "GridSearch",
    "HeightRule",
    "InsideZoneError",
    "InvalidMapError",
    "InvalidPointError",
    "InvalidTrackError",
    "LengthRule",
    "LevelConfig",
    "LevelReplanner",
    "LocalFrame",
    "MapSideTooLongError",
    "MapTooComplexError",
    "MapTooLargeError",
    "Metrics",
    "Mission",
    "MissionFailure",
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
    "PublishedZone",
    "ReplanEvent",
    "ReplanSession",
    "Replanner",
    "Scenario",
    "Separation",
    "ShortcutKeep",
    "SimulationConfig",
    "SubmapCache",
    "TautConfig",
    "TimeAwareConfig",
    "TimedPath",
    "Track",
    "UAVConfig",
    "WarmUpProgress",
    "ZoneCircle",
    "ZoneClearance",
    "ZoneFeed",
    "ZoneMaps",
    "ZoneRules",
    "ZoneTerms",
    "as_bounds",
    "astar_grid",
    "build_city",
    "city_flight_problem",
    "build_map",
    "check_ground_ends",
    "closest_approach",
    "conflict_between",
    "conflicting_pairs",
    "cruise_band",
    "demo_city",
    "first_conflict",
    "map_for_flight",
    "map_with_zone",
    "motion_of_plan",
    "obstacles_from_geojson",
    "parse_map",
    "parse_scenarios",
    "plan",
    "plan_city",
    "plan_city_at_level",
    "plan_fleet",
    "potential_cost",
    "read_instant",
    "read_periods",
    "separations",
    "level_flight",
    "simulate",
    "warm_up",
    "window_for",
    "zones_near_flight",
]
