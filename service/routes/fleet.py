"""POST /v1/fleet/plan: deconflicted plans for many missions on one map."""

from __future__ import annotations

from fastapi import APIRouter, Request

from service.app.runtime import ApiKey, RuntimeDep, Tenant
from service.app.settings import Settings
from service.app.validation import off_loop_validation
from service.flows import fleet
from service.problems.openapi import problem_responses
from service.schemas.fleet import FleetRequest, FleetResponse

__all__ = ["router"]


def _fleet_budget(settings: Settings) -> float:
    """A fleet's deadline (its body's validation included): ``fleet_deadline_s``."""
    return settings.fleet_deadline_s


router = APIRouter(
    prefix="/v1",
    tags=["fleet"],
    dependencies=[ApiKey],
    route_class=off_loop_validation(_fleet_budget),
)


@router.post(
    "/fleet/plan",
    response_model=FleetResponse,
    summary="Plan a fleet: every mission clear of the others and of the airspace's intents",
    responses=problem_responses(400, 401, 404, 413, 415, 422, 500, 503, 507),
)
async def plan_fleet(
    body: FleetRequest, runtime: RuntimeDep, request: Request, tenant: Tenant
) -> FleetResponse:
    """Prioritized planning: highest priority first, each around the plans before it.

    A mission whose solo plan is clear keeps it; else it is planned time-aware around the
    others' tracks (waits and detours), or flown later after a wait at its start, within
    its horizon. The guarantee, checked exactly: no two returned plans, and no plan and an
    active intent, come closer than the sum of their radii plus the larger safety distance
    while both are in the airspace (departure until arrival plus the intent margin). A
    mission that cannot be planned or deconflicted gets its problem; the others still plan.
    The fleet deadline counts from the request's admission, and each mission has its own budget
    (``fleet_mission_budget_s``: a mission over it fails alone with ``planning_timeout``); it
    takes one place in the planning queue (503 ``overloaded`` beyond it) and runs on one thread
    of the fleets' share (``fleet_thread_share``: another fleet waits for it, within its
    deadline); a client that goes away cancels it.
    """
    work = runtime.work
    deadline = work.deadline_for(request, _fleet_budget(runtime.settings))
    return await work.run_fleet(request, deadline, fleet.run_fleet, runtime, body, deadline, tenant)
