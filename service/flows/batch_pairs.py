"""The work of one batch pair: what the pairs of a batch share, and one pair's plan or error."""

from __future__ import annotations

from dataclasses import dataclass

from planner import Deadline, PlanningCancelledError, PlanningError, PlanResult, Track, ZoneTerms
from service.app.runtime import Runtime
from service.flows.plan_job import Job
from service.maps.cache import MapEntry
from service.schemas import BatchPair, BatchRequest

__all__ = ["BatchShared", "plan_pair"]


@dataclass(frozen=True)
class BatchShared:
    """What every pair of a batch shares: the map, the moving obstacles, the zone terms.

    The zone terms are the batch's: one departure (the request's, else the clock's once the map
    is resolved) and one set of authorisations for every pair.
    """

    entry: MapEntry
    tracks: tuple[Track, ...]
    zones: ZoneTerms


def plan_pair(
    runtime: Runtime,
    shared: BatchShared,
    pair: BatchPair,
    request: BatchRequest,
    deadline: Deadline,
) -> PlanResult | PlanningError:
    """One batch pair within the batch's ``deadline``; its planning error is its answer."""
    job = Job(
        runtime, shared.entry, request.uav, request.planner, deadline, shared.tracks, shared.zones
    )
    try:
        return job.plan(pair.start, pair.goal, request.planner.algorithm)
    except PlanningCancelledError:
        raise
    except PlanningError as error:  # one bad pair never fails the rest
        return error
