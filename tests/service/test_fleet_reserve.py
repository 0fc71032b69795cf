"""``POST /v1/fleet/plan`` with ``reserve``: every plan kept as an intent, or none.

An open, georeferenced 200 m map; three missions that cross at its centre (their solo plans'
volumes meet). The oracle for "no conflict" is :func:`service.utm.first_conflict` over every
pair of the intents read back from the store, whoever accepted them.
"""

from __future__ import annotations

import itertools
import threading
import time

import pytest
from implicitdict import ImplicitDict
from uas_standards.astm.f3548.v21.api import OperationalIntent

from planner import PlanningTimeoutError
from service.flows import planning
from service.flows.airspace_reads import readable_intents
from service.utm import first_conflict

OPEN_MAP = {"bounds": [0, 0, 200, 200], "obstacles": [], "origin": {"lon": 9.99, "lat": 53.55}}
MISSIONS = [
    {"id": "east", "start": [10, 100], "goal": [190, 100]},
    {"id": "north", "start": [100, 10], "goal": [100, 190]},
    {"id": "diagonal", "start": [10, 12], "goal": [190, 188]},
]


@pytest.fixture
def airspace(make_client, tmp_path):
    with make_client(state_dir=tmp_path) as client:
        answer = client.post("/v1/maps", json=OPEN_MAP)
        assert answer.status_code in (200, 201), answer.text
        yield client, answer.json()["map_id"]


def _fleet(map_id: str, departure_at: float, missions=MISSIONS) -> dict:
    return {"map_id": map_id, "departure_at": departure_at, "reserve": True, "missions": missions}


def _stored(client, map_id: str) -> list:
    runtime = client.app.state.runtime
    entry = runtime.cache.get(map_id)
    records = runtime.store.active_intents(map_id, runtime.clock.unix_s())
    return [intent for _, intent in readable_intents(runtime, entry, records)]


def _meeting_pairs(intents) -> int:
    pairs = itertools.combinations(intents, 2)
    return sum(first_conflict(a.airspace, b.airspace) is not None for a, b in pairs)


def test_reserve_stores_every_plan_as_an_intent_clear_of_the_others(airspace):
    client, map_id = airspace
    answer = client.post("/v1/fleet/plan", json=_fleet(map_id, time.time() + 60))
    assert answer.status_code == 200, answer.text
    fleet = answer.json()
    assert fleet["reservation"] == {"reserved": True, "intents": 3, "problem": None}
    assert fleet["solo_conflicts"] >= 1  # alone, their volumes would meet
    assert fleet["conflicts"] == 0
    listed = client.get(f"/v1/airspace/{map_id}/intents").json()["intents"]
    ids = {plan["intent"]["intent_id"] for plan in fleet["plans"]}
    assert {intent["intent_id"] for intent in listed} == ids
    assert _meeting_pairs(_stored(client, map_id)) == 0
    for plan in fleet["plans"]:
        assert plan["method"] == "cleared" and plan["reached"]
        intent = plan["intent"]
        parsed = ImplicitDict.parse(intent["operational_intent"], OperationalIntent)
        assert (parsed.reference.id, parsed.reference.ovn) == (intent["intent_id"], intent["ovn"])
        assert intent["departure_at"] == pytest.approx(plan["departure_at"])
        assert plan["departure_at"] == pytest.approx(fleet["departure_at"] + plan["departure_s"])


def test_a_mission_whose_replans_outlast_their_budget_is_still_reserved(
    make_client, tmp_path, monkeypatch
):
    # every replan among volumes would outlast its budget (the planner's timeout at once): the
    # missions that must give way depart later instead, each plan within the mission budget
    plan, given = planning.Departing.plan, []

    def slow_replans(self, departure_at, as_volumes, deadline):
        given.append((bool(as_volumes), deadline.budget_s))
        if as_volumes:
            raise PlanningTimeoutError(deadline.budget_s or 0.0, stage="time-aware search")
        return plan(self, departure_at, as_volumes, deadline)

    monkeypatch.setattr(planning.Departing, "plan", slow_replans)
    with make_client(state_dir=tmp_path, fleet_mission_budget_s=7.0) as client:
        map_id = client.post("/v1/maps", json=OPEN_MAP).json()["map_id"]
        answer = client.post("/v1/fleet/plan", json=_fleet(map_id, time.time() + 60))
        assert answer.status_code == 200, answer.text
        fleet = answer.json()
        assert any(replan for replan, _ in given)  # some mission had to be planned again
        assert {budget for _, budget in given} == {7.0}  # the solo plans' and the clearings'
        assert fleet["reservation"] == {"reserved": True, "intents": 3, "problem": None}
        assert fleet["conflicts"] == 0
        assert any(plan["departure_s"] > 0 for plan in fleet["plans"])  # one gave way later
        assert _meeting_pairs(_stored(client, map_id)) == 0


def test_without_reserve_nothing_is_stored(airspace):
    client, map_id = airspace
    answer = client.post(
        "/v1/fleet/plan", json={**_fleet(map_id, time.time() + 60), "reserve": False}
    )
    assert answer.status_code == 200 and answer.json()["reservation"] is None
    assert client.get(f"/v1/airspace/{map_id}/intents").json()["intents"] == []


class _RacedStore:
    """The app's store, where another request's intent is accepted just before the fleet's.

    It is a copy of the third candidate's record under another id: the fleet's third mission
    meets it, as if a single post had won the race for that airspace.
    """

    def __init__(self, store) -> None:
        self._store = store
        self.raced_id: str | None = None

    def accept_intents(self, map_id, candidates, conflict, now_s, max_owned=None):
        from dataclasses import replace

        third = candidates[2]
        self.raced_id = "raced-" + third.intent_id
        document = third.document.replace(third.intent_id.encode(), self.raced_id.encode())
        raced = replace(third, intent_id=self.raced_id, document=document)
        assert self._store.accept_intent(map_id, raced, lambda active: None, now_s) is None
        return self._store.accept_intents(map_id, candidates, conflict, now_s, max_owned)

    def __getattr__(self, name: str):
        return getattr(self._store, name)


def test_a_fleet_whose_third_mission_meets_an_intent_accepted_meanwhile_stores_none(airspace):
    client, map_id = airspace
    runtime = client.app.state.runtime
    raced = _RacedStore(runtime.store)
    runtime.store = raced
    answer = client.post("/v1/fleet/plan", json=_fleet(map_id, time.time() + 60))
    assert answer.status_code == 200, answer.text
    reservation = answer.json()["reservation"]
    assert (reservation["reserved"], reservation["intents"]) == (False, 0)
    problem = reservation["problem"]
    assert problem["code"] == "intent_conflict"
    assert problem["field"] == "missions[2]" and "'diagonal'" in problem["detail"]
    assert problem["intent_id"] == raced.raced_id  # the caller's own: named
    assert [intent.intent_id for intent in _stored(client, map_id)] == [raced.raced_id]
    assert all(plan["intent"] is None for plan in answer.json()["plans"])


def test_a_fleet_with_a_mission_that_cannot_clear_reserves_none(airspace):
    client, map_id = airspace
    now = time.time()
    lon, lat = 9.99 + 190 / (111_320 * 0.5948), 53.55 + 100 / 111_320  # the east goal
    hours = {
        "time_start": {"value": _rfc3339(now + 1), "format": "RFC3339"},
        "time_end": {"value": _rfc3339(now + 7_200), "format": "RFC3339"},
    }
    circle = {"center": {"lng": lon, "lat": lat}, "radius": {"value": 8, "units": "M"}}
    volume = {
        "outline_circle": circle,
        "altitude_lower": {"value": 0, "reference": "W84", "units": "M"},
        "altitude_upper": {"value": 200, "reference": "W84", "units": "M"},
    }
    blocker = {"extents": [{"volume": volume, **hours}]}
    made = client.post(f"/v1/airspace/{map_id}/intents", json=blocker)
    assert made.status_code == 201, made.text
    answer = client.post("/v1/fleet/plan", json=_fleet(map_id, now + 60))
    assert answer.status_code == 200, answer.text
    fleet = answer.json()
    assert fleet["reservation"]["reserved"] is False
    assert fleet["reservation"]["problem"]["field"].startswith("missions[0]")
    assert fleet["plans"][0]["error"] is not None
    assert [intent.intent_id for intent in _stored(client, map_id)] == [made.json()["intent_id"]]


def _rfc3339(unix_s: float) -> str:
    return time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime(unix_s))


def test_concurrent_reserves_and_single_posts_never_both_win_a_conflict(airspace):
    client, map_id = airspace
    departure = time.time() + 60
    probe = client.post("/v1/fleet/plan", json=_fleet(map_id, departure)).json()
    singles = [
        {"waypoints": plan["waypoints"], "departure_at": plan["departure_at"]}
        for plan in probe["plans"]
    ]  # the fleet's own plans, posted one by one against it
    for plan in probe["plans"]:
        intent = plan["intent"]
        path = f"/v1/airspace/{map_id}/intents/{intent['intent_id']}"
        assert client.delete(path, params={"ovn": intent["ovn"]}).status_code == 204
    start = threading.Barrier(len(singles) + 1)
    answers: dict[str, object] = {}

    def post(name: str, path: str, body: dict) -> None:
        start.wait()
        answers[name] = client.post(path, json=body)

    threads = [
        threading.Thread(target=post, args=("fleet", "/v1/fleet/plan", _fleet(map_id, departure)))
    ]
    threads += [
        threading.Thread(target=post, args=(f"single-{k}", f"/v1/airspace/{map_id}/intents", body))
        for k, body in enumerate(singles)
    ]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(timeout=120)
    stored = _stored(client, map_id)
    assert _meeting_pairs(stored) == 0
    fleet = answers["fleet"].json()  # type: ignore[attr-defined]
    singles_won = [k for k in range(len(singles)) if answers[f"single-{k}"].status_code == 201]  # type: ignore[attr-defined]
    reserved = fleet["reservation"]["intents"]
    assert len(stored) == reserved + len(singles_won)  # nothing accepted is lost
    if not fleet["reservation"]["reserved"]:  # it lost the race (at its accept, or planning
        assert reserved == 0 and fleet["reservation"]["problem"] is not None  # among singles)
