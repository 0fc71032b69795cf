"""Domain value types: bounds, obstacles, plan status, metrics and results (m, s).

A path with its times is :class:`planner.core.timed_path.TimedPath`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np
import shapely

from planner.core.timed_path import TimedPath
from planner.core.zones import ActivePeriod, ZoneCircle

__all__ = [
    "Bounds",
    "FlightLevel",
    "LengthRule",
    "Metrics",
    "Obstacle",
    "ObstacleKind",
    "PlanResult",
    "PlanStatus",
    "Separation",
]


@dataclass(frozen=True)
class Bounds:
    """Axis-aligned map extent in metres (x east, y north).

    >>> Bounds(0, 0, 20, 10).width_m
    20.0
    """

    min_x: float
    min_y: float
    max_x: float
    max_y: float

    @property
    def width_m(self) -> float:
        """Extent along x."""
        return float(self.max_x - self.min_x)

    @property
    def height_m(self) -> float:
        """Extent along y."""
        return float(self.max_y - self.min_y)

    def contains(self, x: float, y: float) -> bool:
        """Whether the point lies inside or on the edge of the bounds."""
        return self.min_x <= x <= self.max_x and self.min_y <= y <= self.max_y


class ObstacleKind(StrEnum):
    """What an obstacle is: buildings and no-fly zones are equally impassable.

    A ``soft`` zone is no obstacle: it may be flown through, each metre inside it costing its
    ``weight`` besides the metre itself (:attr:`Obstacle.weight`); clearance ignores it.
    """

    BUILDING = "building"
    NO_FLY = "no_fly"
    SOFT = "soft"


@dataclass(frozen=True)
class Obstacle:
    """A named polygonal obstacle (Polygon or MultiPolygon, holes respected), with heights.

    ``base_m`` and ``top_m`` are metres above ground: a building's underside and roof, a
    zone's floor and ceiling. By default an obstacle holds from the ground up without end (a
    wall at every height, as on a flat map) and at every time. A zone may hold only in its
    ``active`` periods, or only for flights without its ``authorization``
    (:mod:`planner.core.zones`). ``circle`` is the circle a zone was published as, if it was
    one (its geometry then contains it). ``weight`` is what a metre flown inside a soft zone
    costs besides the metre itself (>= 0; only a ``soft`` zone's counts).
    """

    id: str
    geometry: shapely.Geometry
    kind: ObstacleKind = ObstacleKind.BUILDING
    base_m: float = 0.0
    top_m: float = math.inf
    active: tuple[ActivePeriod, ...] = ()
    authorization: str | None = None
    circle: ZoneCircle | None = None
    weight: float = 0.0

    @property
    def is_soft(self) -> bool:
        """Whether it is a soft zone: a cost inside, no obstacle."""
        return self.kind is ObstacleKind.SOFT

    @property
    def has_height(self) -> bool:
        """Whether it ends anywhere: a finite top or an underside above the ground."""
        return self.base_m > 0 or math.isfinite(self.top_m)


class PlanStatus(StrEnum):
    """How a planner run ended; only ``REACHED`` means the goal was reached."""

    REACHED = "reached"
    LOCAL_MINIMUM = "local_minimum"
    OSCILLATION = "oscillation"
    ITERATION_LIMIT = "iteration_limit"
    COLLISION = "collision"


class LengthRule(StrEnum):
    """What ``PlannerConfig.max_length_ratio`` did to an ``astar_apf`` plan.

    ``off``: no rule configured (or another algorithm); ``not fired``: the full hybrid was
    within the budget; else the first fallback that was: the APF detours left out, the
    potential weakened to 1/4 or 1/16 of its weight (without detours), or at last the
    ``astar_smooth`` baseline itself.
    """

    OFF = "off"
    NOT_FIRED = "not fired"
    DETOURS_DROPPED = "detours dropped"
    POTENTIAL_QUARTER = "potential weakened to 1/4"
    POTENTIAL_SIXTEENTH = "potential weakened to 1/16"
    BASELINE = "baseline taken"


@dataclass(frozen=True)
class Separation:
    """The closest a path comes to one moving obstacle: centre-to-centre metres, and when.

    ``time_s`` is seconds from departure. The required separation is the UAV's radius plus the
    obstacle's radius plus the safety distance.
    """

    obstacle_id: str
    distance_m: float
    time_s: float


@dataclass(frozen=True)
class Metrics:
    """Figures of a path, measured exactly on the final polyline against the polygons.

    Clearances are distances from the UAV's centre to the nearest obstacle, in metres;
    ``danger_share`` is the share of the length closer than the danger distance. On a plan at
    a level (``PlanResult.level``) the three are in 3D, over the flown path with its vertical
    legs, to the obstacles extruded from underside to top (:class:`FlightLevel`). With
    moving obstacles, ``separations`` holds the closest approach to each (centre to centre) and
    ``min_separation_m`` the smallest of them (``inf`` without movers); ``wait_s`` is the time
    spent hovering and ``arrival_s`` the time of the path's end from departure (``flight_time_s +
    wait_s`` unless given). The figures are of the path as it is: where it stops short of the
    goal (``apf``), they are of the part it went, and the end is no arrival (the service answers
    ``arrival_s`` null there). ``length_rule`` says which fallback of the length rule, if any,
    made the path (:class:`LengthRule`). ``soft_zone_length_m`` is the length inside soft zones
    (those the flight meets in its heights and times), ``weighted_length_m`` the length plus
    each zone's weight times the length inside it (``length_m`` unless given). ``zone_wait_s``
    is the time waited while a zone with periods that the path passes later holds, on a plan
    made with such zones kept out of only in their windows (the time-aware planner's); None on
    any other plan.
    """

    length_m: float
    min_clearance_m: float
    mean_clearance_m: float
    waypoint_count: int
    max_turn_deg: float
    flight_time_s: float
    planning_ms: float
    expanded_nodes: int
    detours_tried: int = 0
    detours_kept: int = 0
    danger_share: float = 0.0
    min_separation_m: float = math.inf
    separations: tuple[Separation, ...] = ()
    wait_s: float = 0.0
    arrival_s: float = math.nan
    length_rule: LengthRule = LengthRule.OFF
    soft_zone_length_m: float = 0.0
    weighted_length_m: float = math.nan
    zone_wait_s: float | None = None

    def __post_init__(self) -> None:
        if math.isnan(self.arrival_s):
            object.__setattr__(self, "arrival_s", self.flight_time_s + self.wait_s)
        if math.isnan(self.weighted_length_m):
            object.__setattr__(self, "weighted_length_m", self.length_m)


@dataclass(frozen=True, eq=False)
class FlightLevel:
    """How a plan flies in height: its cruise level and the height of each waypoint (m, s).

    ``heights_m`` holds one height above ground per waypoint of the plan's path: the vertical
    legs are two waypoints at one position (take-off and climb at the start, descent and
    landing at the goal). ``climb_m`` and ``descent_m`` are the metres flown up and down,
    ``vertical_s`` the seconds they take. A plan that changes level within the flight
    (:mod:`planner.static.level_changes`) has ``changes`` above 0, a vertical leg of two
    waypoints at one position for each, and its highest level as ``cruise_m``.
    The plan's ``metrics.min_clearance_m`` is then the least distance in 3D from the flown
    path to the map's extruded obstacles (and its mean and danger share are in 3D too:
    :mod:`planner.geometry.profile3d`); ``nearest`` says where that obstacle was: beside the
    UAV, below it or above it (None: none), and ``clearance_horizontal_m`` is the least
    horizontal distance from each stretch to what reaches its level (what the level's map
    keeps clear).
    """

    cruise_m: float
    heights_m: np.ndarray
    climb_m: float
    descent_m: float
    vertical_s: float
    changes: int = 0
    clearance_horizontal_m: float = math.inf
    nearest: str | None = None


@dataclass(frozen=True)
class PlanResult:
    """A plan: its timed path (waypoints N x 2 metres at times N seconds), metrics and status.

    ``level`` is its height profile when it was planned at a level (``UAVConfig.altitude``);
    ``None`` for a flat plan, which flies at one height the caller chooses.
    """

    path: TimedPath
    metrics: Metrics
    status: PlanStatus
    algorithm: str
    extras: dict[str, float] = field(default_factory=dict)
    level: FlightLevel | None = None

    @property
    def waypoints(self) -> np.ndarray:
        """The path's points (N x 2, metres)."""
        return self.path.points

    @property
    def times_s(self) -> np.ndarray:
        """The time of each waypoint (N, seconds from departure)."""
        return self.path.times_s

    @property
    def reached(self) -> bool:
        """Whether the path ends at the goal."""
        return self.status is PlanStatus.REACHED
