"""A fleet reserved as intents: each mission planned so its volumes clear, then all or none kept.

``POST /v1/fleet/plan`` with ``reserve``. The fleet planner keeps its UAVs apart at every
instant, but F3548 volumes are wider in space and time, so its plans' volumes meet (the
Hamburg fleet: 174 of 1,225 pairs) and would be refused. Here each mission, in priority order
(ties: request order), is planned by :func:`service.flows.clearing.clear_plan` among the active
intents and the missions before it, its volumes clear of theirs (departing later where they
must), and becomes an intent of the caller's (state Accepted, priority 0); then the store
accepts them all in one transaction (:meth:`~service.store.StateStore.accept_intents`), or none
when one meets an intent accepted meanwhile. Each mission's solo plan (alone on the map, at
the departure asked for) gives its delay and extra length, as a fleet plan's do. Each is
flown flat at its own cruise height (:func:`service.flows.fleet_heights.flat_vehicle`), so
its intent reserves that height's band; a reserved mission is not moved to another level.

A mission's solo plan gets ``fleet_mission_budget_s`` within the fleet's deadline, and so do
its clearing's first plan and its replans together (the clearing's one rule:
:class:`~service.flows.clearing.ClearingLimits`); a replan out of time gives way to the
clearing's way out (a plan made before it, departing later). A mission that fails (the
planner's error, or no clear plan within the clearing's limits) fails alone, as in a fleet
plan; the reservation is then refused whole (see the request's ``reserve``).
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass, replace

from planner import Deadline, PlanningError, PlanResult, ZoneTerms
from service.app.runtime import Runtime
from service.flows import clearing, convert, planning
from service.flows.airspace_reads import TenantView, airspace_view
from service.flows.fleet_heights import flat_vehicle
from service.flows.intent_conflicts import Met, conflict_error, volume_check
from service.flows.intent_documents import StoredIntent, record_of
from service.flows.reach import window_of
from service.maps.cache import MapEntry
from service.problems.bodies import problem_for
from service.problems.callers_terms import restate
from service.problems.errors import ServiceError
from service.schemas import Problem
from service.schemas.fleet import FleetRequest, MissionIn
from service.store import IntentRecord
from service.utm import Volume, first_conflict

__all__ = [
    "MissionFailed",
    "MissionReserved",
    "ReservedFleet",
    "accept_all",
    "plan_reserved",
]

INTENT_PRIORITY = 0  # F3548 priority of a fleet's intents


@dataclass(frozen=True)
class MissionReserved:
    """A mission planned to clear: its solo plan, the cleared plan and the intent it makes."""

    index: int
    solo: PlanResult
    solo_volumes: tuple[Volume, ...]  # what posting the solo plan would reserve
    cleared: clearing.ClearedPlan
    intent: StoredIntent


@dataclass(frozen=True)
class MissionFailed:
    """A mission that could not be planned to clear, and why (fields under ``missions[i]``)."""

    index: int
    problem: Problem


Outcome = MissionReserved | MissionFailed


@dataclass(frozen=True)
class ReservedFleet:
    """Every mission's outcome (request order), the reserved in planning order, the airspace.

    ``airspace`` is the intents the fleet was planned around: those active in its window
    (:func:`_window`). ``solo_conflicts`` counts the pairs whose volumes meet among the solo
    plans and between them and the airspace; ``conflicts`` the same among the cleared plans (0:
    each cleared the ones before it).
    """

    outcomes: tuple[Outcome, ...]
    reserved: tuple[MissionReserved, ...]
    airspace: tuple[StoredIntent, ...]

    @property
    def failures(self) -> list[MissionFailed]:
        """The missions that could not be planned to clear."""
        return [o for o in self.outcomes if isinstance(o, MissionFailed)]

    def _pairs(self, plans: Sequence[Sequence[Volume]]) -> int:
        among = sum(first_conflict(a, b) is not None for a, b in itertools.combinations(plans, 2))
        others = [intent.airspace for intent in self.airspace]
        between = sum(first_conflict(p, o) is not None for p in plans for o in others)
        return among + between

    @property
    def solo_conflicts(self) -> int:
        """Pairs whose volumes meet among the solo plans and the airspace."""
        return self._pairs([item.solo_volumes for item in self.reserved])

    @property
    def conflicts(self) -> int:
        """Pairs whose volumes meet among the cleared plans and the airspace."""
        return self._pairs([item.intent.airspace for item in self.reserved])


def _mission_plan(
    runtime: Runtime,
    entry: MapEntry,
    body: FleetRequest,
    mission: MissionIn,
    view: TenantView,
    deadline: Deadline,
) -> planning.Departing:
    """The mission among ``view``'s intents, with the fleet's tuning and its authorisations.

    Its zones with periods are those of each departure it is planned for
    (:meth:`service.flows.planning.Departing.job_at`).
    """
    ends = (mission.start, mission.goal)
    base = planning.departing(runtime, entry, view, flat_vehicle(mission.uav), ends, deadline)
    horizon_s = convert.planner_config(body.planner, 0.0).time_aware.horizon_s
    zones = ZoneTerms(base.departure_at, frozenset(mission.authorizations))
    job = replace(base.job, settings=body.planner, zones=zones)
    return replace(base, job=job, horizon_s=horizon_s)


def _reserve_one(
    runtime: Runtime,
    entry: MapEntry,
    body: FleetRequest,
    index: int,
    view: TenantView,
    epoch: float,
    deadline: Deadline,
) -> MissionReserved:
    """One mission: its solo plan, then its plan cleared of ``view``'s intents."""
    mission, budget_s = body.missions[index], runtime.settings.fleet_mission_budget_s
    departure = epoch + mission.departure_s
    alone = TenantView(view.tenant, (), ())
    solo = _mission_plan(runtime, entry, body, mission, alone, deadline)
    solo_result = solo.plan(departure, {}, deadline.within(budget_s))
    uav = flat_vehicle(mission.uav)
    _, solo_flight = clearing.flight_of_plan(runtime, entry, uav, solo_result, departure)
    among = _mission_plan(runtime, entry, body, mission, view, deadline)
    cleared = clearing.clear_plan(among.clearing(INTENT_PRIORITY, budget_s), departure, deadline)
    intent = cleared.flight.new_intent(view.tenant, "Accepted", INTENT_PRIORITY)
    return MissionReserved(index, solo_result, solo_flight.volumes, cleared, intent)


def _failed(entry: MapEntry, mission: MissionIn, index: int, error: Exception) -> MissionFailed:
    if isinstance(error, PlanningError):
        error = restate(entry, error, mission.start, mission.goal)
    return MissionFailed(index, problem_for(error, field_prefix=f"missions[{index}]"))


def _window(runtime: Runtime, body: FleetRequest, epoch: float) -> tuple[float, float]:
    """When the fleet's missions may hold airspace: each may depart one horizon later."""
    departures = [epoch + mission.departure_s for mission in body.missions]
    horizon_s = convert.planner_config(body.planner, 0.0).time_aware.horizon_s
    first, last = min(departures), max(departures)
    return window_of(runtime.settings, first, last - first + 2 * horizon_s)


def plan_reserved(
    runtime: Runtime,
    entry: MapEntry,
    body: FleetRequest,
    epoch: float,
    deadline: Deadline,
    tenant: str,
) -> ReservedFleet:
    """Every mission planned to clear the airspace and the missions before it.

    The airspace is the intents active while a mission may hold airspace (:func:`_window`).
    A timeout or cancellation of the fleet's ``deadline`` ends the fleet (raised), as in a
    fleet plan; a mission's own failure is its outcome.
    """
    view = airspace_view(runtime, entry, tenant, _window(runtime, body, epoch))
    airspace = (*view.own, *view.others)
    order = sorted(range(len(body.missions)), key=lambda i: -body.missions[i].priority)
    outcomes: dict[int, Outcome] = {}
    reserved: list[MissionReserved] = []
    for index in order:
        deadline.check("fleet")
        try:
            item = _reserve_one(runtime, entry, body, index, view, epoch, deadline)
        except (PlanningError, ServiceError) as error:
            deadline.check("fleet")  # the fleet's own timeout is not the mission's
            outcomes[index] = _failed(entry, body.missions[index], index, error)
            continue
        outcomes[index] = item
        reserved.append(item)
        view = replace(view, own=(*view.own, item.intent))
    ordered = tuple(outcomes[index] for index in range(len(body.missions)))
    return ReservedFleet(ordered, tuple(reserved), airspace)


def accept_all(
    runtime: Runtime,
    entry: MapEntry,
    body: FleetRequest,
    tenant: str,
    reserved: Sequence[MissionReserved],
) -> Problem | None:
    """Store every reserved mission's intent in one transaction, or none: then the problem.

    ``reserved`` is in planning order: each candidate is checked against the active intents
    and the candidates before it, exactly as a single accept is. The problem names the mission
    (its field ``missions[i]``) and the intent it met (by id when it is the caller's own).
    """
    found: dict[str, list[Met]] = {item.intent.intent_id: [] for item in reserved}
    checks = {
        key: volume_check(runtime, entry, item.intent, found[key])
        for item in reserved
        for key in (item.intent.intent_id,)
    }

    def conflict(
        candidate: IntentRecord, neighbours: Sequence[IntentRecord]
    ) -> IntentRecord | None:
        return checks[candidate.intent_id](neighbours)

    candidates = [record_of(item.intent) for item in reserved]
    bound = runtime.settings.max_intents_per_tenant
    refused = runtime.store.accept_intents(
        entry.map_id, candidates, conflict, runtime.clock.unix_s(), bound
    )
    if refused is None:
        runtime.metrics.intents.labels(tenant=tenant, outcome="accepted").inc(len(reserved))
        return None
    runtime.metrics.intents.labels(tenant=tenant, outcome="conflict").inc()
    item = reserved[refused[0]]
    error = conflict_error(tenant, item.intent, found[item.intent.intent_id][0], "")
    problem = problem_for(error)
    mission = body.missions[item.index]
    detail = f"mission {mission.id!r} (missions[{item.index}]): {problem.detail}"
    return problem.model_copy(update={"field": f"missions[{item.index}]", "detail": detail})
