"""A refusal still waiting for its suggestion when another check arrives: answered at once.

The suggestion is planned on and kept in the store; ``GET .../suggestions/{id}`` hands it out
(202 while it plans, 200 once planned, posted at once it is accepted), to the tenant whose
refusal it was only, on every store.
"""

from __future__ import annotations

import threading
import time
import uuid

from service.flows.suggestion_hand_off import HANDED_OUT_REASON
from tests.service.intent_airspace import LAT0, LON0, NOW, held_planner, post, waypoints

FIRST, SECOND = {"X-API-Key": "key1"}, {"X-API-Key": "key2"}
_EAST = {"waypoints": waypoints([(5, 100, 0), (195, 100, 19)]), "departure_at": NOW}
_NORTH = {"waypoints": waypoints([(100, 5, 0), (100, 195, 19)]), "departure_at": NOW}
_LATER = {"waypoints": waypoints([(5, 50, 0), (195, 50, 19)]), "departure_at": NOW + 3_000}


def _map() -> dict:
    """The 200 m map with a post of a fresh id in a corner: a fresh airspace on shared Redis."""
    post_ = {"id": uuid.uuid4().hex, "polygon": [[2, 2], [4, 2], [4, 4], [2, 4]]}
    return {"bounds": [0, 0, 200, 200], "obstacles": [post_], "origin": {"lon": LON0, "lat": LAT0}}


def _suggestions_counted(client) -> dict[str, float]:
    """``skyroute_intent_suggestions`` by outcome, from ``/metrics``."""
    counted = {}
    for line in client.get("/metrics").text.splitlines():
        if line.startswith("skyroute_intent_suggestions_total{"):
            outcome = line.split('outcome="', 1)[1].split('"', 1)[0]
            counted[outcome] = float(line.split()[-1])
    return counted


def _read_until_done(client, url, headers):
    """GET the suggestion until it is no longer planning (at most 30 s)."""
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline:
        answer = client.get(url, headers=headers)
        if answer.status_code != 202:
            return answer
        time.sleep(0.05)
    raise AssertionError("the suggestion still plans after 30 s")


def test_a_check_arriving_while_a_suggestion_plans_has_the_refusal_answered_at_once(
    make_client, manual_clock, store_settings, monkeypatch
):
    # One check thread. While a refusal's suggestion is planned (held here), a clear intent
    # is checked and accepted, and its arrival has the refusal answered at once: before, the
    # refusal waited for its plan, so a check behind it on the process waited as long
    entered, release = held_planner(monkeypatch)
    clock = manual_clock.clock()
    settings = {"api_keys": "key1,key2", "planning_threads": 1, **store_settings}
    with make_client(clock=clock, **settings) as client:
        map_id = client.post("/v1/maps", json=_map(), headers=FIRST).json()["map_id"]
        intents = f"/v1/airspace/{map_id}/intents"
        assert client.post(intents, json=_EAST, headers=FIRST).status_code == 201
        answers = {}

        def send(name, body):
            answers[name] = client.post(intents, json=body, headers=FIRST)

        refusal = threading.Thread(target=send, args=("refused", _NORTH))
        refusal.start()
        try:
            assert entered.wait(30)  # the suggestion is being planned
            send("clear", _LATER)
            assert answers["clear"].status_code == 201, answers["clear"].text
            refusal.join(30)
            assert not refusal.is_alive()  # answered while its suggestion still plans
            refused = answers["refused"].json()
            assert answers["refused"].status_code == 409 and refused["suggestion"] is None
            assert refused["suggestion_reason"] == HANDED_OUT_REASON
            url = refused["suggestion_url"]
            assert url.startswith(f"/v1/airspace/{map_id}/suggestions/")
            planning = client.get(url, headers=FIRST)
            assert planning.status_code == 202 and planning.headers["Retry-After"] == "1"
            assert planning.json()["state"] == "planning"
        finally:
            release.set()
            refusal.join(60)
        done = _read_until_done(client, url, FIRST)
        assert done.status_code == 200 and done.json()["state"] == "planned", done.text
        suggestion = done.json()["suggestion"]
        assert suggestion["later_s"] >= 0
        posted = client.post(intents, json=suggestion["body"], headers=FIRST)
        assert posted.status_code == 201, posted.text  # posted at once: accepted
        assert client.get(url, headers=SECOND).status_code == 404  # not another key's
        assert _suggestions_counted(client) == {"handed_out": 1.0, "planned_later": 1.0}
        other_map = url.replace(map_id, "another-map")
        assert client.get(other_map, headers=FIRST).json()["code"] == "unknown_suggestion"


def test_a_suggestion_handed_out_later_is_kept_only_for_its_time(
    make_client, manual_clock, tmp_path, monkeypatch
):
    entered, release = held_planner(monkeypatch)
    settings = {"state_dir": tmp_path, "intent_suggestion_keep_s": 60.0}
    with make_client(clock=manual_clock.clock(), **settings) as client:
        map_id = client.post("/v1/maps", json=_map()).json()["map_id"]
        assert post(client, map_id, _EAST).status_code == 201
        answers = {}
        refusal = threading.Thread(
            target=lambda: answers.update(refused=post(client, map_id, _NORTH))
        )
        refusal.start()
        assert entered.wait(30)
        assert post(client, map_id, _LATER).status_code == 201
        release.set()
        refusal.join(60)
        url = answers["refused"].json()["suggestion_url"]
        assert _read_until_done(client, url, {}).json()["state"] == "planned"
        manual_clock.advance(61.0)
        gone = client.get(url)
        assert gone.status_code == 404 and gone.json()["code"] == "unknown_suggestion"


def test_a_refusal_alone_still_carries_its_suggestion(empty_airspace):
    client, map_id = empty_airspace  # no other check arrives while it plans
    assert post(client, map_id, _EAST).status_code == 201
    refused = post(client, map_id, _NORTH).json()
    assert refused["suggestion"] is not None and "suggestion_url" not in refused
    assert _suggestions_counted(client) == {"carried": 1.0}
