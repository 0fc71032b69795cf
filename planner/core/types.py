"""Domain value types: bounds, obstacles, plan status, metrics and results (metres, seconds)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np
import shapely

__all__ = [
    "Bounds",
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
    """What an obstacle is; both kinds are equally impassable."""

    BUILDING = "building"
    NO_FLY = "no_fly"


@dataclass(frozen=True)
class Obstacle:
    """A named polygonal obstacle (Polygon or MultiPolygon, holes respected)."""

    id: str
    geometry: shapely.Geometry
    kind: ObstacleKind = ObstacleKind.BUILDING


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
    ``danger_share`` is the share of the length closer than the danger distance. With
    moving obstacles, ``separations`` holds the closest approach to each (centre to centre) and
    ``min_separation_m`` the smallest of them (``inf`` without movers); ``wait_s`` is the time
    spent hovering and ``arrival_s`` the time of the path's end from departure (``flight_time_s +
    wait_s`` unless given). The figures are of the path as it is: where it stops short of the
    goal (``apf``), they are of the part it went, and the end is no arrival (the service answers
    ``arrival_s`` null there). ``length_rule`` says which fallback of the length rule, if any,
    made the path (:class:`LengthRule`).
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

    def __post_init__(self) -> None:
        if math.isnan(self.arrival_s):
            object.__setattr__(self, "arrival_s", self.flight_time_s + self.wait_s)


@dataclass(frozen=True)
class PlanResult:
    """A plan: waypoints (N x 2, metres), their times (N, seconds), metrics and status."""

    waypoints: np.ndarray
    times_s: np.ndarray
    metrics: Metrics
    status: PlanStatus
    algorithm: str
    extras: dict[str, float] = field(default_factory=dict)

    @property
    def reached(self) -> bool:
        """Whether the path ends at the goal."""
        return self.status is PlanStatus.REACHED
