"""Plan a mission so that its volumes clear the airspace: around them, else later.

A plan among the intents (:mod:`service.flows.intent_obstacles`) keeps its separation from
their paths at every instant, but the F3548 volumes an intent is checked with are wider in
space (the position uncertainty) and in time (each covers a stretch of up to ``max_volume_s``,
its window widened by the time uncertainty): two flights that cross seconds apart are
separated, yet their volumes meet. So the plan's volumes are made exactly as posting its
waypoints would make them (:func:`flight_of_plan`: the same waypoints, through
:func:`service.flows.intent_making.flight_of`), and checked with
:func:`service.utm.first_conflict` against every active intent that could refuse it (of equal
or higher priority). Where they meet, the mission is planned again:

1. with the volumes of every intent met so far as the planner's obstacles (each volume's
   discs while it is open, padded by how far in time the flight's own volumes reach), so the
   time-aware planner waits before a crossing or goes round, where the intents' paths alone
   would let it through too close in time;
2. when that meets no new intent (the discs cover the volumes but the planner's
   clearance only nearly matches the outlines), departing later by the least delay after which
   the same plan's volumes clear every refuser
   (:func:`~service.flows.clear_shifts.earliest_clear_shift`).

A later departure rather than a wait at the start: a wait holds airspace at the start (a
volume there, which may meet a flight passing over it) for nothing, and a vehicle on the
ground reserves none; where waiting on the way is better, step 1's planner waits there.

Bounded, by one rule for every caller (:class:`ClearingLimits`): at most ``max_attempts``
plans, departures at most ``max_delay_s`` after the one asked for, and within the caller's
deadline ``plan_budget_s`` for the first plan and as much again for all the replans. Every
plan made is a way out once flown at the least delay that clears it (where that is valid:
``only_intents``, the plan has no other movers than intents, so its volumes clear them all,
and volumes that clear imply the separation), found in milliseconds; a replan among volumes
is the expensive step (the time-aware planner among hundreds of discs) and only a chance of
a better one. So the replans share one budget, end ``fallback_s`` before the deadline (kept
for the way out), and stop at one that finds no way or runs out of time: the answer is the
way out that arrives first. Where flying later is not valid, the error instead
(:class:`~service.problems.intent_errors.AirspaceNotClearError` when no plan cleared).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import shapely

from planner import (
    Deadline,
    NoSafePlanError,
    PlanningError,
    PlanningTimeoutError,
    PlanResult,
)
from service.flows.clear_shifts import earliest_clear_shift, refusers_of
from service.flows.clearing_terms import (
    AsVolumes,
    ClearedPlan,
    Clearing,
    ClearingLimits,
    PlanDeparting,
    flight_of_plan,
)
from service.flows.intent_documents import StoredIntent
from service.flows.intent_making import Flight
from service.problems.intent_errors import AirspaceNotClearError
from service.schemas.airspace import TimedPoint
from service.utm import first_conflict, primed, shape_of

__all__ = [
    "ClearedPlan",
    "Clearing",
    "ClearingLimits",
    "PlanDeparting",
    "clear_plan",
    "flight_of_plan",
    "refusers_of",
]

_START_STEP_S = 15.0  # a first plan without a safe way departs this much later (a volume's span)
CORRIDOR_M = 50.0
"""How near the plan's paths so far an intent's volume must be for the planner to see it."""


def _near(
    as_volumes: AsVolumes, met: Sequence[StoredIntent], corridor: shapely.Geometry
) -> dict[str, frozenset[int]]:
    """``as_volumes`` with the volumes of the ``met`` intents (with a path) near ``corridor``.

    Near: within :data:`CORRIDOR_M` (the plan's paths tried so far); the planner sees those
    as discs, the rest of each intent as its path.
    """
    grown = dict(as_volumes)
    for intent in met:
        if intent.path is None:  # already all discs
            continue
        primed(intent.airspace)  # shapes in one call (a read intent's are made when needed)
        close = (
            i for i, v in enumerate(intent.airspace) if shape_of(v).distance(corridor) <= CORRIDOR_M
        )
        grown[intent.intent_id] = grown.get(intent.intent_id, frozenset()) | frozenset(close)
    return grown


@dataclass(frozen=True)
class _Tried:
    """One plan made: when it departs, among which volumes, its waypoints, flight, whom it meets."""

    result: PlanResult
    departure_at: float
    as_volumes: AsVolumes
    waypoints: tuple[TimedPoint, ...]
    flight: Flight
    met: list[StoredIntent]

    @property
    def arrival_at(self) -> float:
        """Arrival at the goal as made, UNIX seconds."""
        return self.departure_at + float(self.result.path.times_s[-1])

    def cleared(self, attempts: int, flown: Flight | None = None) -> ClearedPlan:
        """The plan as made, or ``flown`` later (its volumes made again at that departure)."""
        flight = self.flight if flown is None else flown
        return ClearedPlan(
            self.result, flight.departure_at, self.waypoints, flight, attempts, self.as_volumes
        )


def _try(
    clearing: Clearing, departure_at: float, as_volumes: AsVolumes, deadline: Deadline
) -> _Tried:
    result = clearing.plan_departing(departure_at, as_volumes, deadline)
    waypoints, flight = flight_of_plan(
        clearing.runtime, clearing.entry, clearing.uav, result, departure_at
    )
    met = [o for o in clearing.refusers if first_conflict(flight.volumes, o.airspace) is not None]
    return _Tried(result, departure_at, as_volumes, waypoints, flight, met)


def _plan_deadline(
    limits: ClearingLimits, deadline: Deadline, replans: Deadline | None
) -> Deadline | None:
    """The next plan's deadline: the first plan's budget, else what is left of the replans'.

    A replan ends ``fallback_s`` before the caller's ``deadline`` too, and none starts with
    less than ``fallback_s`` of its own (None).
    """
    if replans is None:
        return deadline.within(limits.plan_budget_s)
    room_s = deadline.remaining_s() - limits.fallback_s
    if min(room_s, replans.remaining_s()) < limits.fallback_s:
        return None
    return replans.within(room_s)


def _delay_s(clearing: Clearing, made: _Tried, departure_at: float) -> float | None:
    """The least delay after which ``made``'s volumes clear, within the clearing's bound."""
    if not made.met:
        return 0.0
    room_s = clearing.max_delay_s - (made.departure_at - departure_at)
    return earliest_clear_shift(
        made.flight.volumes, clearing.refusers, room_s, clearing.limits.max_slides
    )


_Way = tuple[float, _Tried, float]
"""A way out: (arrival, UNIX s; a plan made; the delay it is flown at to clear)."""


def _flown(clearing: Clearing, way: _Way, plans: int) -> ClearedPlan:
    """The way out as cleared: its plan, its volumes made again where it departs later."""
    _, made, delay_s = way
    if delay_s == 0.0:
        return made.cleared(plans)
    later = made.departure_at + delay_s
    _, flown = flight_of_plan(clearing.runtime, clearing.entry, clearing.uav, made.result, later)
    return made.cleared(plans, flown)


def clear_plan(clearing: Clearing, departure_at: float, deadline: Deadline) -> ClearedPlan:
    """The mission planned from ``departure_at`` or later, its volumes clear of the refusers.

    A first plan that finds no safe way (its start taken as it departs, say) is tried again
    ``_START_STEP_S`` later. The replanning ends at the first plan that clears as made, a
    replan that finds no way or runs out of time, or the attempts' end; the answer is the
    plan made that arrives first once flown at its clearing delay (where that is valid).
    Raises the planner's errors (a first plan's, or a replan's where there is no way out), and
    :class:`AirspaceNotClearError` when no plan clears within the limits.
    """
    limits, departure = clearing.limits, departure_at
    as_volumes: AsVolumes = {}
    tried: list[_Tried] = []
    paths: list[shapely.LineString] = []
    best: _Way | None = None
    stopped_by: PlanningError | None = None
    replans: Deadline | None = None
    plans = 0
    for _ in range(limits.max_attempts):
        deadline.check("clearing the airspace")
        if tried and replans is None:  # a way out may exist now: replanning is a bonus
            replans = deadline.within(limits.plan_budget_s)
        within = _plan_deadline(limits, deadline, replans)
        if within is None:  # too little time left to plan again
            budget_s = (replans or deadline).budget_s or 0.0
            stopped_by = PlanningTimeoutError(budget_s, stage="clearing")
            break
        plans += 1
        try:
            made = _try(clearing, departure, as_volumes, within)
        except (NoSafePlanError, PlanningTimeoutError) as error:
            if tried:  # a replan without a way, or over its budget: the way out
                stopped_by = error
                break
            late = departure + _START_STEP_S - departure_at > clearing.max_delay_s
            if isinstance(error, PlanningTimeoutError) or late:
                raise
            departure += _START_STEP_S  # no plan yet (its start taken, say): depart later
            continue
        tried.append(made)
        delay = _delay_s(clearing, made, departure_at)
        if delay is not None and (clearing.only_intents or not made.met):
            way = (made.arrival_at + delay, made, delay)
            best = way if best is None or way[0] < best[0] else best
        if not made.met:
            break
        points = made.result.path.points
        paths.append(shapely.LineString(np.vstack([points, points[-1:]])))  # >= 2 points
        grown = _near(as_volumes, made.met, shapely.MultiLineString(paths))
        if grown != as_volumes:
            as_volumes = grown  # plan again, round (or waiting for) those volumes
            continue
        if delay is None:
            break
        departure = made.departure_at + delay  # the same volumes, departing when it clears
    if best is not None:
        return _flown(clearing, best, plans)
    if stopped_by is not None and not clearing.only_intents:
        raise stopped_by
    raise AirspaceNotClearError(
        f"no plan whose volumes clear the airspace within {limits.max_attempts} plans and "
        f"{clearing.max_delay_s:g} s of delay",
        field="departure_at",
    )
