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
   the same plan's volumes clear every refuser (:func:`earliest_clear_shift`).

A later departure rather than a wait at the start: a wait holds airspace at the start (a
volume there, which may meet a flight passing over it) for nothing, and a vehicle on the
ground reserves none; where waiting on the way is better, step 1's planner waits there.

Bounded: at most :attr:`ClearingLimits.max_attempts` plans, departures at most
``max_delay_s`` after the one asked for, and the deadline checked before every plan. When the
attempts run out, the last plan flown at its clearing delay is the answer where the plan has
no other movers than intents (its volumes then clear them all, and volumes that clear imply
the separation); else :class:`~service.problems.intent_errors.AirspaceNotClearError`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace

import numpy as np
import shapely

from planner import Deadline, NoSafePlanError, PlanResult
from service.app.runtime import Runtime
from service.flows import convert
from service.flows.intent_documents import StoredIntent
from service.flows.intent_making import Flight, SentFlight, flight_of
from service.maps.cache import MapEntry
from service.problems.intent_errors import AirspaceNotClearError
from service.schemas.airspace import TimedPoint
from service.schemas.tuning import UAVSettings
from service.utm import Volume, first_conflict, shape_of

__all__ = [
    "ClearedPlan",
    "Clearing",
    "ClearingLimits",
    "clear_plan",
    "earliest_clear_shift",
    "flight_of_plan",
    "refusers_of",
]

_AFTER_S = 1e-3  # a delay goes this much past the end of the window it clears
_START_STEP_S = 15.0  # a first plan without a safe way departs this much later (a volume's span)
CORRIDOR_M = 50.0
"""How near the plan's paths so far an intent's volume must be for the planner to see it."""


@dataclass(frozen=True)
class ClearingLimits:
    """How hard :func:`clear_plan` tries: plans made, and delays looked at per plan."""

    max_attempts: int = 6
    max_slides: int = 512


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
    as_volumes: Mapping[str, frozenset[int]] = field(default_factory=dict)

    @property
    def arrival_at(self) -> float:
        """Arrival at the goal, UNIX seconds."""
        return self.departure_at + float(self.result.path.times_s[-1])


@dataclass(frozen=True)
class Clearing:
    """One mission to clear: how to plan it departing at a time, and whom its volumes must clear.

    ``plan_departing(departure_at, as_volumes)`` plans it among the movers as they are for that
    departure (with the discs of the volumes ``as_volumes`` names, by intent id);
    ``refusers`` are the active intents that could refuse it; ``only_intents`` says that the
    plan has no movers but them (so the same plan flown later is still a valid one).
    """

    runtime: Runtime
    entry: MapEntry
    uav: UAVSettings
    plan_departing: Callable[[float, Mapping[str, frozenset[int]]], PlanResult]
    refusers: tuple[StoredIntent, ...]
    max_delay_s: float
    only_intents: bool
    limits: ClearingLimits = ClearingLimits()


def refusers_of(intents: Sequence[StoredIntent], priority: int) -> tuple[StoredIntent, ...]:
    """The intents that refuse a new one of ``priority`` they meet (F3548: not lower)."""
    return tuple(intent for intent in intents if intent.priority >= priority)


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


def _shifted(volumes: Sequence[Volume], delay_s: float) -> list[Volume]:
    return [replace(v, start_s=v.start_s + delay_s, end_s=v.end_s + delay_s) for v in volumes]


def earliest_clear_shift(
    volumes: Sequence[Volume],
    refusers: Sequence[StoredIntent],
    max_delay_s: float,
    max_slides: int = ClearingLimits.max_slides,
) -> float | None:
    """The least delay (>= 0 s) after which ``volumes`` meet none of the refusers' airspace.

    None when it is more than ``max_delay_s`` or not found in ``max_slides`` steps. Each step
    moves past the end of one window the delay falls in (a pair of volumes that meet in space
    and whose windows overlap at that delay): the least delay outside them all.
    """
    delay = 0.0
    for _ in range(max_slides):
        moved = _shifted(volumes, delay)
        met = next(
            (
                (other, hit)
                for other in refusers
                if (hit := first_conflict(moved, other.airspace)) is not None
            ),
            None,
        )
        if met is None:
            return delay
        other, hit = met
        delay = other.airspace[hit.theirs].end_s - volumes[hit.mine].start_s + _AFTER_S
        if delay > max_delay_s:
            return None
    return None


def _met(volumes: Sequence[Volume], refusers: Sequence[StoredIntent]) -> list[StoredIntent]:
    """The refusers whose airspace ``volumes`` meet."""
    return [other for other in refusers if first_conflict(volumes, other.airspace) is not None]


def _near(
    as_volumes: Mapping[str, frozenset[int]],
    met: Sequence[StoredIntent],
    corridor: shapely.Geometry,
) -> dict[str, frozenset[int]]:
    """``as_volumes`` with the volumes of the ``met`` intents (with a path) near ``corridor``.

    Near: within :data:`CORRIDOR_M` (the plan's paths tried so far); the planner sees those
    as discs, the rest of each intent as its path.
    """
    grown = dict(as_volumes)
    for intent in met:
        if intent.path is None:  # already all discs
            continue
        close = (
            i for i, v in enumerate(intent.airspace) if shape_of(v).distance(corridor) <= CORRIDOR_M
        )
        grown[intent.intent_id] = grown.get(intent.intent_id, frozenset()) | frozenset(close)
    return grown


@dataclass(frozen=True)
class _Tried:
    """One plan tried: when it departs, its answer's waypoints and flight, whom it meets."""

    result: PlanResult
    departure_at: float
    waypoints: tuple[TimedPoint, ...]
    flight: Flight
    met: list[StoredIntent]


def _try(
    clearing: Clearing, departure_at: float, as_volumes: Mapping[str, frozenset[int]]
) -> _Tried:
    result = clearing.plan_departing(departure_at, as_volumes)
    waypoints, flight = flight_of_plan(
        clearing.runtime, clearing.entry, clearing.uav, result, departure_at
    )
    met = _met(flight.volumes, clearing.refusers)
    return _Tried(result, departure_at, waypoints, flight, met)


def _slid(clearing: Clearing, tried: _Tried, delay_s: float, attempt: int,
          as_volumes: Mapping[str, frozenset[int]]) -> ClearedPlan:  # fmt: skip
    """The plan tried, flown ``delay_s`` later (its volumes made again at that departure)."""
    later = tried.departure_at + delay_s
    _, flown = flight_of_plan(clearing.runtime, clearing.entry, clearing.uav, tried.result, later)
    return ClearedPlan(tried.result, later, tried.waypoints, flown, attempt, as_volumes)


def clear_plan(clearing: Clearing, departure_at: float, deadline: Deadline) -> ClearedPlan:
    """The mission planned from ``departure_at`` or later, its volumes clear of the refusers.

    A first plan that finds no safe way (its start taken as it departs, say) is tried again
    ``_START_STEP_S`` later; a later plan among volumes that finds none gives way to the plan
    before it, flown later, where that is valid (``only_intents``).
    Raises the planner's errors, and :class:`AirspaceNotClearError` when no plan clears within
    the limits.
    """
    limits, departure = clearing.limits, departure_at
    as_volumes: Mapping[str, frozenset[int]] = {}
    tried: _Tried | None = None
    paths: list[shapely.LineString] = []
    for attempt in range(1, limits.max_attempts + 1):
        deadline.check("clearing the airspace")
        try:
            tried = _try(clearing, departure, as_volumes)
        except NoSafePlanError:
            if tried is None and departure + _START_STEP_S - departure_at <= clearing.max_delay_s:
                departure += _START_STEP_S  # no plan yet (its start taken, say): depart later
                continue
            if tried is None or not clearing.only_intents:
                raise
            room = clearing.max_delay_s - (tried.departure_at - departure_at)
            delay = earliest_clear_shift(
                tried.flight.volumes, clearing.refusers, room, limits.max_slides
            )
            if delay is None:
                break
            return _slid(clearing, tried, delay, attempt, as_volumes)
        if not tried.met:
            return ClearedPlan(
                tried.result, departure, tried.waypoints, tried.flight, attempt, as_volumes
            )
        points = tried.result.path.points
        paths.append(shapely.LineString(np.vstack([points, points[-1:]])))  # >= 2 points
        grown = _near(as_volumes, tried.met, shapely.MultiLineString(paths))
        if grown != as_volumes and attempt < limits.max_attempts:
            as_volumes = grown  # plan again, round (or waiting for) those volumes
            continue
        room = clearing.max_delay_s - (departure - departure_at)
        delay = earliest_clear_shift(
            tried.flight.volumes, clearing.refusers, room, limits.max_slides
        )
        if delay is None:
            break
        if attempt == limits.max_attempts and clearing.only_intents:
            return _slid(clearing, tried, delay, attempt, as_volumes)
        departure += delay
    raise AirspaceNotClearError(
        f"no plan whose volumes clear the airspace within {limits.max_attempts} plans and "
        f"{clearing.max_delay_s:g} s of delay",
        field="departure_at",
    )
