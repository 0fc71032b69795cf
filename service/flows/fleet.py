"""The work behind POST /v1/fleet/plan: missions and intents in, deconflicted plans out.

The planning itself is :func:`planner.fleet.prioritized.plan_fleet`, or with ``reserve``
:mod:`service.flows.fleet_reservation` (plans whose volumes clear, all kept as intents or
none); this module converts frames and clocks (the fleet's clock is UNIX ``departure_at``
plus seconds) and builds the answer. On a city map the fleet plans across the city
(:class:`planner.CityFleetMap`: each mission alone across the windows, around the others in
the one window round its own route where that fits, else by a ground delay).
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from planner import (
    CityFleetMap,
    CityMap,
    Deadline,
    FleetProblem,
    Mission,
    MissionPlan,
    PlanningMap,
    PlanResult,
    plan_fleet,
)
from service.app.registry import resolve_map
from service.app.runtime import Runtime
from service.flows import airspace_reads, convert
from service.flows import fleet_reservation as reservation
from service.flows.fleet_heights import cruise_envelope, fleet_config
from service.flows.intent_obstacles import extents_motions
from service.flows.intent_views import response_of
from service.flows.reach import window_of
from service.flows.utm_wire import volume_settings
from service.maps.cache import MapEntry
from service.problems.bodies import problem_for
from service.problems.callers_terms import restate
from service.problems.errors import BatchTooLargeError
from service.schemas.fleet import FleetPlanItem, FleetRequest, FleetReservation, FleetResponse
from service.schemas.plan import Waypoint3D

__all__ = ["run_fleet"]


def _missions(entry: MapEntry, body: FleetRequest, epoch: float) -> tuple[Mission, ...]:
    """The planner's missions; each one's zone terms at its departure (``epoch`` + its own)."""
    return tuple(
        Mission(
            m.id,
            convert.to_local(entry, m.start),
            convert.to_local(entry, m.goal),
            m.departure_s,
            m.priority,
            convert.uav_config(m.uav, cruise_envelope(m.uav)),
            convert.zone_terms(epoch + m.departure_s, m.authorizations, epoch),
        )
        for m in body.missions
    )


def _fleet_map(entry: MapEntry) -> PlanningMap | CityFleetMap:
    """The map the fleet plans on: a grid map, or a city's (each mission across its windows)."""
    city = entry.city
    return CityFleetMap(city) if isinstance(city, CityMap) else city


def _window_s(problem: FleetProblem) -> tuple[float, float]:
    """When any mission may fly: from the first departure to the last one's latest arrival."""
    departures = [mission.departure_s for mission in problem.missions]
    delay_s, horizon_s = problem.fleet.max_delay_s, problem.config.time_aware.horizon_s
    return min(departures), max(departures) + delay_s + horizon_s


def run_fleet(
    runtime: Runtime, body: FleetRequest, deadline: Deadline, tenant: str
) -> FleetResponse:
    """Plan the fleet within its deadline; each mission's failure is its own answer.

    The map's intents are seen as ``tenant`` sees them (others' as ``reserved-<n>``), only
    those active while a mission may fly (:func:`service.flows.reach.window_of`).
    """
    settings = runtime.settings
    if len(body.missions) > settings.max_batch_size:
        raise BatchTooLargeError(
            "missions in the fleet", len(body.missions), settings.max_batch_size, field="missions"
        )
    started = time.perf_counter()
    entry = resolve_map(runtime, body.map, body.map_id, tenant, deadline)
    epoch = body.departure_at if body.departure_at is not None else runtime.clock.unix_s()
    if body.reserve:
        return _reserved(runtime, entry, body, (epoch, started), deadline, tenant)
    problem = FleetProblem(
        _fleet_map(entry),
        _missions(entry, body, epoch),
        config=convert.planner_config(body.planner, settings.planning_deadline_s),
        fleet=fleet_config(settings, body.planner.algorithm),
        deadline=deadline,
    )
    if body.avoid_intents:
        window = _window_s(problem)
        first, last = window
        reach = window_of(settings, epoch + first, last - first)  # the intents it may meet
        view = airspace_reads.airspace_view(runtime, entry, tenant, reach)
        paths = [m for m in view.motions(epoch) if m.end_s >= first and m.start_s <= last]
        volumes = volume_settings(runtime.settings)
        extents = extents_motions(view, entry.bounds, epoch, window, volumes)
        problem = dataclasses.replace(problem, airspace=(*paths, *extents))
    result = plan_fleet(problem)
    items = []
    for index, outcome in enumerate(result.outcomes):
        mission = outcome.mission
        item = FleetPlanItem(
            index=index,
            id=mission.id,
            departure_s=mission.departure_s,
            departure_at=epoch + mission.departure_s,
        )
        if isinstance(outcome, MissionPlan):
            plan = outcome.result
            cruise = convert.flat_cruise_m(body.missions[index].uav)
            cruise = outcome.cruise_m if outcome.cruise_m is not None else cruise
            item = item.model_copy(
                update={
                    "method": outcome.method,
                    "cruise_m": cruise,
                    "status": plan.status,
                    "reached": plan.reached,
                    "waypoints": _waypoints(entry, plan, cruise),
                    "metrics": convert.metrics_out(plan, cruise),
                    "delay_s": outcome.delay_s,
                    "extra_length_m": outcome.extra_length_m,
                }
            )
        else:
            sent = body.missions[index]
            error = restate(entry, outcome.error, sent.start, sent.goal)
            problem_out = problem_for(error, field_prefix=f"missions[{index}]")
            item = item.model_copy(update={"error": problem_out})
        items.append(item)
    planned = len(result.plans)
    return FleetResponse(
        map_id=body.map_id or entry.map_id,
        frame="wgs84" if entry.geographic else "local",
        departure_at=epoch,
        planned=planned,
        failed=len(items) - planned,
        makespan_s=result.makespan_s,
        solo_conflicts=result.solo_conflicts,
        conflicts=len(result.conflicts),
        intents_avoided=len(problem.airspace),
        planning_ms=(time.perf_counter() - started) * 1e3,
        plans=items,
    )


def _waypoints(entry: MapEntry, plan: PlanResult, cruise_m: float) -> list[Waypoint3D]:
    """A fleet plan's waypoints in the map's frame, at its cruise height throughout."""
    return convert.path_3d(entry, plan.path, np.full(len(plan.path.points), cruise_m))


def _reserved_item(
    entry: MapEntry, body: FleetRequest, epoch: float, item: reservation.MissionReserved
) -> FleetPlanItem:
    """A reserved mission's answer: its cleared plan (times from its departure), its figures."""
    mission, plan, solo = body.missions[item.index], item.cleared.result, item.solo
    cruise = convert.flat_cruise_m(mission.uav)
    solo_arrival = epoch + mission.departure_s + float(solo.path.times_s[-1])
    return FleetPlanItem(
        index=item.index,
        id=mission.id,
        departure_s=item.cleared.departure_at - epoch,
        departure_at=item.cleared.departure_at,
        method="cleared",
        cruise_m=cruise,
        status=plan.status,
        reached=plan.reached,
        waypoints=_waypoints(entry, plan, cruise),
        metrics=convert.metrics_out(plan, cruise),
        delay_s=item.cleared.arrival_at - solo_arrival,
        extra_length_m=float(plan.metrics.length_m - solo.metrics.length_m),
    )


def _failed_item(body: FleetRequest, failure: reservation.MissionFailed) -> FleetPlanItem:
    mission = body.missions[failure.index]
    return FleetPlanItem(
        index=failure.index, id=mission.id, departure_s=mission.departure_s, error=failure.problem
    )


def _reserved(
    runtime: Runtime,
    entry: MapEntry,
    body: FleetRequest,
    clock: tuple[float, float],
    deadline: Deadline,
    tenant: str,
) -> FleetResponse:
    """The fleet planned to clear and reserved whole, or not reserved (and why)."""
    epoch, started = clock
    fleet = reservation.plan_reserved(runtime, entry, body, epoch, deadline, tenant)
    failures = fleet.failures
    problem = failures[0].problem if failures else None
    if problem is None:
        problem = reservation.accept_all(runtime, entry, body, tenant, fleet.reserved)
    map_id = body.map_id or entry.map_id
    items = []
    for outcome in fleet.outcomes:
        if isinstance(outcome, reservation.MissionFailed):
            items.append(_failed_item(body, outcome))
            continue
        item = _reserved_item(entry, body, epoch, outcome)
        if problem is None:
            intent = response_of(entry, map_id, outcome.intent, [])
            item = item.model_copy(update={"intent": intent})
        items.append(item)
    cleared = [o.cleared for o in fleet.reserved]
    first = min((c.departure_at for c in cleared), default=epoch)
    last = max((c.arrival_at for c in cleared), default=first)
    stored = len(cleared) if problem is None else 0
    return FleetResponse(
        map_id=map_id,
        frame="wgs84" if entry.geographic else "local",
        departure_at=epoch,
        planned=len(cleared),
        failed=len(failures),
        makespan_s=last - first,
        solo_conflicts=fleet.solo_conflicts,
        conflicts=fleet.conflicts,
        intents_avoided=len(fleet.airspace),
        planning_ms=(time.perf_counter() - started) * 1e3,
        plans=items,
        reservation=FleetReservation(reserved=problem is None, intents=stored, problem=problem),
    )
