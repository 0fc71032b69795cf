"""How a clearing shares out its deadline: a replan over its budget gives way to a plan made.

An open, georeferenced 200 m map on the manual clock, with one intent flying east across it at
4 m/s; the mission flies north across its path, departing as it does, so its first plan
(among the intent's path) keeps its separation but its volumes meet the intent's and it must
be planned again. The replans are injected: each one raises the planner's timeout at once, as
one that would outlast its budget does, or is another plan (the same mission's without the
volumes' discs, or a slower vehicle's). The oracles: the intent's volumes against the
answer's (:func:`service.utm.first_conflict`), the store's own acceptance of the answer
posted, and the deadlines' expiries by arithmetic.
"""

from __future__ import annotations

from dataclasses import replace

import pytest

from planner import Deadline, PlanningTimeoutError
from service.flows import planning
from service.flows.airspace_reads import airspace_view
from service.flows.clearing import ClearingLimits, clear_plan, flight_of_plan
from service.schemas.tuning import UAVSettings
from service.utm import first_conflict

NOW = 1_800_000_000.0  # the manual clock's UNIX time
OPEN_MAP = {"bounds": [0, 0, 200, 200], "obstacles": [], "origin": {"lon": 9.99, "lat": 53.55}}
EAST = [{"x": 5, "y": 100, "t": 0}, {"x": 195, "y": 100, "t": 47.5}]
NORTH = ((100.0, 5.0), (100.0, 195.0))


@pytest.fixture
def mission(make_client, manual_clock, tmp_path):
    """The app's client, the east intent as stored, and the north mission among it."""
    with make_client(state_dir=tmp_path, clock=manual_clock.clock()) as client:
        map_id = client.post("/v1/maps", json=OPEN_MAP).json()["map_id"]
        east = client.post(
            f"/v1/airspace/{map_id}/intents", json={"waypoints": EAST, "departure_at": NOW}
        )
        assert east.status_code == 201, east.text
        runtime = client.app.state.runtime
        entry = runtime.cache.get(map_id)
        view = airspace_view(runtime, entry, "anonymous")
        north = planning.departing(runtime, entry, view, UAVSettings(), NORTH, Deadline.never())
        yield client, map_id, view.own[0], north


class _Replans:
    """The mission's plans, where each replan (among volumes) is injected.

    ``given`` holds each replan's deadline and its start (``time.monotonic``); a replan
    raises the planner's timeout, or with ``instead`` is that mission's plan (without the
    volumes' discs).
    """

    def __init__(self, departing: planning.Departing, instead: planning.Departing | None = None):
        self._departing, self._instead = departing, instead
        self.given: list[tuple[Deadline, float]] = []

    def __call__(self, departure_at, as_volumes, deadline):
        if not as_volumes:
            return self._departing.plan(departure_at, as_volumes, deadline)
        self.given.append((deadline, deadline.expires_at - deadline.remaining_s()))
        if self._instead is not None:
            return self._instead.plan(departure_at, {}, deadline)
        raise PlanningTimeoutError(deadline.budget_s or 0.0, stage="time-aware search")


def _cleared(north, replans: _Replans, limits: ClearingLimits, deadline: Deadline):
    clearing = replace(north.clearing(0), plan_departing=replans, limits=limits)
    return clear_plan(clearing, NOW, deadline)


def _accepted(client, map_id, cleared) -> bool:
    body = {
        "waypoints": [point.model_dump(exclude_none=True) for point in cleared.waypoints],
        "departure_at": cleared.departure_at,
    }
    return client.post(f"/v1/airspace/{map_id}/intents", json=body).status_code == 201


def test_a_replan_over_its_budget_gives_way_to_the_first_plan_departing_later(mission):
    client, map_id, east, north = mission
    first = north.plan(NOW, {}, Deadline.never())
    runtime, entry, uav = north.job.runtime, north.job.entry, north.job.uav
    _, as_asked = flight_of_plan(runtime, entry, uav, first, NOW)
    assert first_conflict(as_asked.volumes, east.airspace) is not None  # it must give way
    replans, caller = _Replans(north), Deadline.after(600.0)
    limits = ClearingLimits(plan_budget_s=0.25, fallback_s=0.1)
    cleared = _cleared(north, replans, limits, caller)  # without the way out: the timeout
    ((given, _),) = replans.given
    assert given.budget_s == 0.25  # its budget, within the caller's deadline less the fallback's
    assert given.expires_at <= caller.expires_at - limits.fallback_s
    assert cleared.attempts == 2
    assert cleared.result.path.points.tolist() == first.path.points.tolist()  # the first plan
    assert cleared.departure_at > NOW  # flown later, so that its volumes clear
    assert first_conflict(cleared.flight.volumes, east.airspace) is None
    assert _accepted(client, map_id, cleared)


def test_no_replan_starts_without_the_time_the_way_out_keeps(mission):
    client, map_id, east, north = mission
    replans = _Replans(north)
    # 45 s in all, 30 s kept for the way out: once the first plan is made, less than 15 s
    # remains for a replan, which would end with less than its 30 s
    limits = ClearingLimits(plan_budget_s=None, fallback_s=30.0)
    cleared = _cleared(north, replans, limits, Deadline.after(45.0))
    assert replans.given == [] and cleared.attempts == 1
    assert cleared.departure_at > NOW
    assert first_conflict(cleared.flight.volumes, east.airspace) is None
    assert _accepted(client, map_id, cleared)


def test_the_replans_share_one_budget(mission):
    _, _, _, north = mission
    # a replan without the discs meets the same volumes: the next ones depart later
    replans = _Replans(north, instead=north)
    limits = ClearingLimits(plan_budget_s=300.0, fallback_s=0.1)
    cleared = _cleared(north, replans, limits, Deadline.after(3_600.0))
    assert len(replans.given) >= 2 and cleared.attempts == len(replans.given) + 1
    (first, first_start), *later = replans.given
    assert first.expires_at <= first_start + 300.0
    # what the first left, not 300 s of their own
    assert [deadline.expires_at for deadline, _ in later] == [first.expires_at] * len(later)


def test_the_way_out_is_the_plan_made_that_arrives_first(mission):
    client, map_id, east, north = mission
    # the replan: at 0.5 m/s it crosses y = 100 long after the intent has gone, so its
    # volumes clear as made, but it arrives after 380 s; the first plan, flown later to clear
    # the intent's volumes (open 77.5 s at most), arrives well before
    slow = replace(north, job=replace(north.job, uav=UAVSettings(speed_mps=0.5)))
    replans = _Replans(north, instead=slow)
    cleared = _cleared(north, replans, ClearingLimits(), Deadline.after(600.0))
    first = north.plan(NOW, {}, Deadline.never())
    assert len(replans.given) == 1 and cleared.attempts == 2
    assert cleared.result.path.points.tolist() == first.path.points.tolist()
    assert NOW < cleared.departure_at and cleared.arrival_at < NOW + 380.0
    assert first_conflict(cleared.flight.volumes, east.airspace) is None
    assert _accepted(client, map_id, cleared)
