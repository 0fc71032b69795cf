"""What a clearing is: the mission to clear, its limits, and the plan that clears the airspace.

The terms :func:`service.flows.clearing.clear_plan` works in: a :class:`Clearing` (the mission,
how to plan it departing at a time, whom its volumes must clear), its :class:`ClearingLimits`,
and the :class:`ClearedPlan` it answers; :func:`flight_of_plan` makes a plan's volumes exactly
as posting its waypoints would.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

from planner import Deadline, PlanResult
from service.app.runtime import Runtime
from service.flows import convert
from service.flows.clear_shifts import MAX_SLIDES
from service.flows.intent_documents import StoredIntent
from service.flows.intent_making import Flight, SentFlight, flight_of
from service.maps.cache import MapEntry
from service.schemas.airspace import TimedPoint
from service.schemas.tuning import UAVSettings

__all__ = [
    "AsVolumes",
    "ClearedPlan",
    "Clearing",
    "ClearingLimits",
    "PlanDeparting",
    "flight_of_plan",
]

AsVolumes = Mapping[str, frozenset[int]]
PlanDeparting = Callable[[float, AsVolumes, Deadline], PlanResult]
"""``(departure_at, as_volumes, deadline)``: one plan departing then, within ``deadline``."""


@dataclass(frozen=True)
class ClearingLimits:
    """How hard :func:`clear_plan` tries, and how it shares out the caller's deadline.

    ``max_attempts`` plans at most; ``plan_budget_s`` for the first plan, and as much for the
    replans together (None: the deadline's); ``fallback_s`` of the deadline kept for the way
    out (a replan ends that much before it, and none starts with less than that of its own);
    ``max_slides`` delays looked at per plan flown later.
    """

    max_attempts: int = 6
    plan_budget_s: float | None = None
    fallback_s: float = 0.5
    max_slides: int = MAX_SLIDES


@dataclass(frozen=True)
class ClearedPlan:
    """A plan whose volumes clear the airspace: what to post, and what it reserves.

    ``waypoints`` are the body's (map frame, heights, seconds after ``departure_at``, UNIX);
    ``flight`` holds the volumes posting them makes; ``attempts`` how many plans it took;
    ``as_volumes`` the volumes (by index in their airspace) of the intents it was planned
    around as discs too.
    """

    result: PlanResult
    departure_at: float
    waypoints: tuple[TimedPoint, ...]
    flight: Flight
    attempts: int
    as_volumes: AsVolumes = field(default_factory=dict)

    @property
    def arrival_at(self) -> float:
        """Arrival at the goal, UNIX seconds."""
        return self.departure_at + float(self.result.path.times_s[-1])


@dataclass(frozen=True)
class Clearing:
    """One mission to clear: how to plan it departing at a time, and whom its volumes must clear.

    ``plan_departing(departure_at, as_volumes, deadline)`` plans it among the movers as they
    are for that departure (with the discs of the volumes ``as_volumes`` names, by intent id);
    ``refusers`` are the active intents that could refuse it; ``only_intents`` says that the
    plan has no movers but them (so the same plan flown later is still a valid one).
    """

    runtime: Runtime
    entry: MapEntry
    uav: UAVSettings
    plan_departing: PlanDeparting
    refusers: tuple[StoredIntent, ...]
    max_delay_s: float
    only_intents: bool
    limits: ClearingLimits = ClearingLimits()


def flight_of_plan(
    runtime: Runtime, entry: MapEntry, uav: UAVSettings, result: PlanResult, departure_at: float
) -> tuple[tuple[TimedPoint, ...], Flight]:
    """The waypoints a plan's answer gives, and the flight posting them makes (its volumes)."""
    cruise = convert.flat_cruise_m(uav)
    waypoints = tuple(
        TimedPoint(x=point.x, y=point.y, z=point.z, t=point.t)
        for point in convert.waypoints_3d(entry, result, cruise)
    )
    sent = SentFlight(list(waypoints), None, uav, departure_at)
    return waypoints, flight_of(runtime, entry, sent, runtime.clock.unix_s())
