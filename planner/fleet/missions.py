"""The fleet planner's types: the missions, its tuning, the problem and the answer.

:func:`planner.fleet.prioritized.plan_fleet` takes a :class:`FleetProblem` and answers a
:class:`FleetResult`, one :class:`MissionPlan` or :class:`MissionFailure` per mission.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from planner.core.config import Algorithm, PlannerConfig
from planner.core.deadline import Deadline
from planner.core.errors import PlanningError
from planner.core.types import PlanResult
from planner.core.vehicle import UAVConfig
from planner.core.zones import ZoneTerms
from planner.fleet.airspace import Conflict, FleetSeparation, Motion
from planner.fleet.maps import FleetMap, GridFleetMap
from planner.problem.maps import PlanningMap

__all__ = [
    "FleetConfig",
    "FleetProblem",
    "FleetResult",
    "Mission",
    "MissionFailure",
    "MissionPlan",
]


@dataclass(frozen=True)
class Mission:
    """One UAV's trip: ``departure_s`` on the fleet's clock; higher ``priority`` plans first.

    ``zones`` are its terms (its own departure, UNIX seconds, and its authorisations): the
    zones that hold for it, as :func:`planner.plan` reads them; None: every zone holds at
    every time. A fleet plans flat, each plan flown at one cruise height: with ``uav.altitude``
    that is its preferred cruise, and ``min_m`` to ``max_m`` the levels it may be moved to
    (:attr:`FleetConfig.level_step_m`); without, it is at every height (its motion is near
    every other in height, as a fleet was in plan view only).
    """

    id: str
    start: tuple[float, float]
    goal: tuple[float, float]
    departure_s: float = 0.0
    priority: int = 0
    uav: UAVConfig = UAVConfig()
    zones: ZoneTerms | None = None


@dataclass(frozen=True)
class FleetConfig:
    """How the fleet is deconflicted.

    A plan holds at its goal for ``hold_s`` after arrival (it occupies the airspace until
    then). With ``time_aware`` a conflicting mission is planned around the airspace's motions
    first; a ground delay is searched in steps of ``delay_step_s`` up to ``max_delay_s`` (the
    horizon of a mission). ``mission_budget_s`` bounds the whole of one mission's planning
    (its solo plan, its plan around the others, its ground delay), each plan within
    ``PlannerConfig.deadline_s`` too; a mission over it fails alone (``planning_timeout``) and
    the next one plans. None: only the fleet's deadline bounds a mission.

    ``separation`` is how far apart motions keep, horizontally while near in height. A motion
    at a cruise height occupies it widened by ``height_uncertainty_m`` (floored at the
    ground: :func:`planner.core.heights.cruise_band`). With ``level_step_m`` a conflicting
    mission tries the other cruise levels of its envelope that many metres apart from its own,
    the nearest first, before a plan around the others or a delay; None: it keeps its height.
    """

    algorithm: Algorithm = Algorithm.ASTAR_APF
    time_aware: bool = True
    hold_s: float = 30.0
    delay_step_s: float = 1.0
    max_delay_s: float = 120.0
    mission_budget_s: float | None = None
    separation: FleetSeparation = FleetSeparation()
    height_uncertainty_m: float = 0.0
    level_step_m: float | None = None

    def __post_init__(self) -> None:
        if self.level_step_m is not None and not self.level_step_m > 0:
            raise ValueError("fleet: level_step_m must be above 0 (None: no level changes)")
        if not self.height_uncertainty_m >= 0:
            raise ValueError("fleet: height_uncertainty_m must not be negative")


@dataclass(frozen=True)
class FleetProblem:
    """The map, the missions, the motions already in the airspace (intents) and the tuning.

    ``city`` is a grid map (every plan on it) or a :class:`~planner.fleet.maps.FleetMap`
    (a city map's: :class:`planner.city.fleet_map.CityFleetMap`).
    """

    city: PlanningMap | FleetMap
    missions: tuple[Mission, ...]
    airspace: tuple[Motion, ...] = ()
    config: PlannerConfig = PlannerConfig()
    fleet: FleetConfig = FleetConfig()
    deadline: Deadline = field(default_factory=Deadline.never)

    @property
    def fleet_map(self) -> FleetMap:
        """The map as the fleet planner asks it."""
        city = self.city
        return GridFleetMap(city) if isinstance(city, PlanningMap) else city


@dataclass(frozen=True)
class MissionPlan:
    """A mission's accepted plan (times from its departure) and how it compares with solo.

    ``method`` is ``solo`` (the solo plan was clear), ``level`` (the solo plan, clear at
    another cruise level), ``ground_delay`` (the solo path, taking off ``delay_s`` later: its
    first time is the delay) or ``time_aware`` (planned around the moving obstacles: waits and
    detours in the air). ``cruise_m`` is the height it flies at (None: a mission without an
    envelope, at every height).
    """

    mission: Mission
    result: PlanResult
    motion: Motion
    solo: PlanResult
    method: str
    cruise_m: float | None = None

    @property
    def delay_s(self) -> float:
        """Arrival later than the solo plan's, seconds."""
        return float(self.result.metrics.arrival_s - self.solo.metrics.arrival_s)

    @property
    def extra_length_m(self) -> float:
        """Path length beyond the solo plan's, metres."""
        return float(self.result.metrics.length_m - self.solo.metrics.length_m)


@dataclass(frozen=True)
class MissionFailure:
    """A mission that could not be planned or deconflicted, and why."""

    mission: Mission
    error: PlanningError


@dataclass(frozen=True)
class FleetResult:
    """One outcome per mission (in the problem's order), and the fleet's figures.

    ``makespan_s`` runs from the earliest departure to the latest arrival (fleet clock);
    ``solo_conflicts`` counts the conflicting pairs the solo plans would have had;
    ``conflicts`` is the exact check of the accepted plans against each other and the intents
    (empty unless something is wrong).
    """

    outcomes: tuple[MissionPlan | MissionFailure, ...]
    solo_conflicts: int
    conflicts: tuple[Conflict, ...]

    @property
    def plans(self) -> list[MissionPlan]:
        """The accepted plans."""
        return [o for o in self.outcomes if isinstance(o, MissionPlan)]

    @property
    def makespan_s(self) -> float:
        """Latest arrival minus earliest departure of the accepted plans (0 without any)."""
        plans = self.plans
        if not plans:
            return 0.0
        first = min(p.mission.departure_s for p in plans)
        last = max(p.mission.departure_s + p.result.metrics.arrival_s for p in plans)
        return float(last - first)
