"""Every route reads only the intents active in its mission's window, and the same ones.

A suggestion, a ``deconflict`` plan and a fleet read the airspace by the window in which their
mission may hold it (:func:`service.flows.reach.window_of`); a change, a release or a GET reads
only the caller's one intent, a change's conflict check and a GET's conflicts only its
neighbours, and a query bounded in time only the intents active in its window. The
oracle is the set of intents each read is handed (watched where the route asks for its view,
or at the store), on an airspace of intents departing now, in an hour and in three hours.
"""

from __future__ import annotations

import pytest

from service.flows import airspace_reads, fleet_reservation, planning, suggestions
from tests.service.intent_airspace import NOW, deconflict, post, square_extent, waypoints


@pytest.fixture
def three(empty_airspace):
    """The airspace with three intents across x: now (y 100), in an hour (y 50), in three (y 150).

    The last is beyond every window of a mission departing now (one horizon of 3,600 s to depart,
    one more to arrive, the hold and the time uncertainty); the other two are in it.
    """
    client, map_id = empty_airspace
    flights = {"east": (100, 0.0), "soon": (50, 3_600.0), "later": (150, 10_800.0)}
    ids = {}
    for name, (y, after_s) in flights.items():
        body = {"waypoints": waypoints([(5, y, 0), (195, y, 19)]), "departure_at": NOW + after_s}
        answer = post(client, map_id, body)
        assert answer.status_code == 201, answer.text
        ids[name] = answer.json()["intent_id"]
    return client, map_id, ids


def _watch(monkeypatch, module) -> list[set[str]]:
    """The ids of every view ``module``'s ``airspace_view`` gives from now on, call by call."""
    seen: list[set[str]] = []
    real = module.airspace_view

    def watching(*args, **kwargs):
        view = real(*args, **kwargs)
        seen.append({intent.intent_id for intent in (*view.own, *view.others)})
        return view

    monkeypatch.setattr(module, "airspace_view", watching)
    return seen


def test_a_suggestion_reads_only_the_intents_it_could_meet(empty_airspace, monkeypatch):
    # The way out departs at most one horizon (3,600 s) later and arrives at most one more
    # after that: an intent three hours on cannot refuse it, and is not read for it
    client, map_id = empty_airspace
    runtime = client.app.state.runtime
    east = {"waypoints": waypoints([(5, 100, 0), (195, 100, 19)]), "departure_at": NOW}
    soon = {"waypoints": waypoints([(5, 50, 0), (195, 50, 19)]), "departure_at": NOW + 3_600}
    later = {"waypoints": waypoints([(5, 150, 0), (195, 150, 19)]), "departure_at": NOW + 10_800}
    ids = {}
    for name, body in (("east", east), ("soon", soon), ("later", later)):
        answer = post(client, map_id, body)
        assert answer.status_code == 201, answer.text
        ids[name] = answer.json()["intent_id"]
    seen = {}
    real = suggestions.planned

    def watching(runtime_, entry, refusal, view, deadline):
        seen["ids"] = {intent.intent_id for intent in (*view.own, *view.others)}
        return real(runtime_, entry, refusal, view, deadline)

    monkeypatch.setattr(suggestions, "planned", watching)
    start, end = suggestions.reach_of(runtime, NOW)
    assert start < NOW and NOW + 7_200 + runtime.settings.intent_margin_s < end < NOW + 10_800
    north = {"waypoints": waypoints([(100, 5, 0), (100, 195, 19)]), "departure_at": NOW}
    refused = post(client, map_id, north)
    assert refused.status_code == 409 and refused.json()["suggestion"] is not None
    assert seen["ids"] == {ids["east"], ids["soon"]}
    body = refused.json()["suggestion"]["body"]
    assert post(client, map_id, body).status_code == 201  # still clear of all three


def test_a_deconflict_plan_reads_only_the_intents_active_in_its_window(three, monkeypatch):
    client, map_id, ids = three
    seen = _watch(monkeypatch, planning)
    deconflict(client, map_id, [100, 5], [100, 195], departure_at=NOW)
    assert seen == [{ids["east"], ids["soon"]}]  # not "later": three hours on


def test_deconflict_and_the_suggestion_read_the_same_intents_for_the_same_mission(
    three, monkeypatch
):
    client, map_id, ids = three
    planned, suggested = _watch(monkeypatch, planning), _watch(monkeypatch, suggestions)
    deconflict(client, map_id, [100, 5], [100, 195], departure_at=NOW)
    north = {"waypoints": waypoints([(100, 5, 0), (100, 195, 19)]), "departure_at": NOW}
    refused = post(client, map_id, north)  # it meets "east": refused, with a way out
    assert refused.status_code == 409 and refused.json()["suggestion"] is not None
    assert planned == suggested == [{ids["east"], ids["soon"]}]


def test_a_fleet_reads_only_the_intents_active_while_its_missions_may_fly(three, monkeypatch):
    client, map_id, ids = three
    planned = _watch(monkeypatch, airspace_reads)  # the fleet's module asks it by this name
    reserved = _watch(monkeypatch, fleet_reservation)
    mission = {"id": "north", "start": [180, 5], "goal": [180, 195]}
    request = {"map_id": map_id, "missions": [mission], "departure_at": NOW}
    answer = client.post("/v1/fleet/plan", json=request)
    assert answer.status_code == 200, answer.text
    assert planned == [{ids["east"], ids["soon"]}]
    answer = client.post("/v1/fleet/plan", json={**request, "reserve": True})
    assert answer.status_code == 200, answer.text
    assert answer.json()["reservation"]["reserved"], answer.text
    assert reserved == [{ids["east"], ids["soon"]}]


class _WatchedStore:
    """A store that notes which intents each read asks for and a change's check is handed."""

    def __init__(self, store) -> None:
        self._store = store
        self.reads: list[str] = []
        self.handed: list[list[str]] = []

    def __getattr__(self, name):
        return getattr(self._store, name)

    def active_intents(self, *args):
        self.reads.append("active_intents")
        return self._store.active_intents(*args)

    def intents_near(self, *args):
        self.reads.append("intents_near")
        return self._store.intents_near(*args)

    def intent_by_id(self, map_id, intent_id, now_s):
        self.reads.append(f"intent_by_id {intent_id}")
        return self._store.intent_by_id(map_id, intent_id, now_s)

    def update_intent(self, map_id, intent_id, expected_ovn, candidate, conflict, now_s):
        def watched(near):
            self.handed.append(sorted(record.intent_id for record in near))
            return conflict(near)

        check = None if conflict is None else watched
        return self._store.update_intent(map_id, intent_id, expected_ovn, candidate, check, now_s)


def test_a_change_and_a_release_read_only_their_own_intent(three, monkeypatch):
    client, map_id, ids = three
    runtime = client.app.state.runtime
    watched = _WatchedStore(runtime.store)
    monkeypatch.setattr(runtime, "store", watched)
    one = f"/v1/airspace/{map_id}/intents/{ids['east']}"
    ovn = client.get(one).json()["ovn"]
    moved = {"ovn": ovn, "waypoints": waypoints([(5, 120, 0), (195, 120, 19)])}
    changed = client.put(one, json=moved)
    assert changed.status_code == 200, changed.text
    assert watched.reads[-1:] == [f"intent_by_id {ids['east']}"]
    assert watched.handed == [[]]  # "soon" and "later" fly hours on: no neighbour of it
    # across "soon"'s line, an hour on: its one neighbour, which refuses it
    crossing = {"waypoints": waypoints([(100, 5, 0), (100, 195, 19)]), "departure_at": NOW + 3_600}
    refused = client.put(one, json={"ovn": changed.json()["ovn"], **crossing})
    assert refused.status_code == 409 and refused.json()["code"] == "intent_conflict"
    assert watched.handed[-1] == [ids["soon"]]
    watched.reads.clear()
    released = client.delete(one, params={"ovn": changed.json()["ovn"]})
    assert released.status_code == 204, released.text
    assert watched.reads == [f"intent_by_id {ids['east']}"]


def test_a_get_reads_its_intent_by_id_and_only_the_neighbours_it_may_meet(three, monkeypatch):
    client, map_id, ids = three
    runtime = client.app.state.runtime
    crossing = {"waypoints": waypoints([(100, 5, 0), (100, 195, 19)]), "departure_at": NOW}
    over = post(client, map_id, {**crossing, "priority": 1})  # outranks "east": accepted
    assert over.status_code == 201, over.text
    watched = _WatchedStore(runtime.store)
    monkeypatch.setattr(runtime, "store", watched)
    east = client.get(f"/v1/airspace/{map_id}/intents/{ids['east']}")
    assert east.status_code == 200, east.text
    assert [c["priority"] for c in east.json()["conflicts"]] == [1]  # it learns of the crossing
    assert watched.reads == [f"intent_by_id {ids['east']}", "intents_near"]


def test_a_query_bounded_in_time_reads_only_the_intents_active_then(three, monkeypatch):
    client, map_id, ids = three
    runtime = client.app.state.runtime
    watched = _WatchedStore(runtime.store)
    monkeypatch.setattr(runtime, "store", watched)
    area = {"area_of_interest": square_extent(0, 600)}  # the first ten minutes, over y 80-120
    found = client.post(f"/v1/airspace/{map_id}/intents/query", json=area)
    assert found.status_code == 200, found.text
    assert [i["intent_id"] for i in found.json()["intents"]] == [ids["east"]]
    assert watched.reads == ["intents_near"]
    unbounded = square_extent(0, 600)
    del unbounded["time_end"]  # every time from its start on: the whole airspace is read
    found = client.post(
        f"/v1/airspace/{map_id}/intents/query", json={"area_of_interest": unbounded}
    )
    assert [i["intent_id"] for i in found.json()["intents"]] == [ids["east"]]
    assert watched.reads[-1] == "active_intents"
