"""The accept's sieve: a neighbour not read yet is decoded only if its volumes may meet.

The sieve (:func:`service.flows.intent_sieve.may_meet`) must keep every neighbour whose
volumes could meet the candidate's (it is checked against the exact check on random volumes)
and must decode what it cannot read; over the app, a neighbour written by another process
that cannot meet the candidate is never decoded, one that meets it is refused as before.
"""

from __future__ import annotations

import random
import time

import pytest

import service.flows.airspace_reads as airspace_reads
from service.flows import airspace, intent_making
from service.flows.intent_documents import StoredIntent, decode, encode, record_of
from service.flows.intent_sieve import may_meet
from service.schemas.airspace import IntentRequest
from service.utm import Circle, Volume, VolumeSettings, first_conflict, spans_meet, spans_of


def _volume(rng: random.Random) -> Volume:
    x, y = rng.uniform(0, 30), rng.uniform(0, 30)
    lower, start = rng.uniform(0, 20), rng.uniform(0, 50)
    band, window = (lower, lower + rng.uniform(1, 20)), (start, start + rng.uniform(1, 40))
    if rng.random() < 0.3:
        return Volume((), Circle(x, y, rng.uniform(0.5, 8)), *band, *window)
    w, h = rng.uniform(0.5, 12), rng.uniform(0.5, 12)
    return Volume(((x, y), (x + w, y), (x, y + h)), None, *band, *window)  # boxes meet first


def _stored(rng: random.Random, state: str) -> StoredIntent:
    volumes = tuple(_volume(rng) for _ in range(rng.randint(1, 4)))
    off = tuple(_volume(rng) for _ in range(rng.randint(state == "Contingent", 2)))
    return StoredIntent("n", "ops", 0.0, 200.0, volumes, state=state, off_nominal_volumes=off)


def test_the_sieve_keeps_every_neighbour_the_exact_check_finds_meeting():
    rng = random.Random(20)
    outcomes = {"met": 0, "sifted out": 0, "kept, not met": 0}
    for _ in range(600):
        mine = tuple(_volume(rng) for _ in range(rng.randint(1, 3)))
        other = _stored(rng, rng.choice(["Accepted", "Contingent"]))
        document = encode(other)
        kept = may_meet(document, spans_of(mine))
        read = decode(document, VolumeSettings())
        if first_conflict(mine, read.airspace) is not None:
            assert kept
            outcomes["met"] += 1
        else:
            outcomes["kept, not met" if kept else "sifted out"] += 1
        every = read.volumes + read.off_nominal_volumes  # the sieve reads both, whatever the state
        assert kept == spans_meet(spans_of(mine), spans_of(every))
    assert min(outcomes.values()) > 20, outcomes


@pytest.mark.parametrize(
    "document",
    [
        b"not json",
        b"[]",
        b'{"document_version": 1, "points_m": [[0, 0], [1, 1]], "times_s": [0, 1]}',
        b'{"document_version": 2}',
        b'{"document_version": 2, "volumes": []}',
        b'{"document_version": 2, "volumes": [{"outline": [[0, 0, 0], [1, 0, 0], [1, 1, 0]],'
        b' "lower_m": 0, "upper_m": 9, "start_s": 0, "end_s": 9}]}',
        b'{"document_version": 2, "volumes": [{"outline": [[0, 0], [1]],'
        b' "lower_m": 0, "upper_m": 9, "start_s": 0, "end_s": 9}]}',
        b'{"document_version": 2, "volumes": [{"circle": [900, 900, 1], "lower_m": 0}]}',
        b'{"document_version": 2, "volumes": [{"outline": "x"}]}',
    ],
)
def test_a_document_the_sieve_cannot_read_is_decoded(document):
    far = Volume(((0.0, 0.0), (1.0, 0.0), (1.0, 1.0)), None, 0.0, 1.0, 0.0, 1.0)
    assert may_meet(document, spans_of([far]))


@pytest.fixture
def airspace_app(make_client, square_map, tmp_path):
    with make_client(state_dir=tmp_path) as client:
        map_id = client.post("/v1/maps", json=square_map()).json()["map_id"]
        yield client, map_id


def _body(path, departure_at):
    return {
        "waypoints": [{"x": x, "y": y, "t": t} for x, y, t in path],
        "departure_at": departure_at,
    }


def _written_by_another_process(client, map_id, body) -> str:
    """An intent stored as the service stores it, but not read by this process."""
    runtime = client.app.state.runtime
    entry, now = runtime.lookup(map_id), time.time()
    flight = intent_making.flight_of(
        runtime, entry, airspace.sent_flight(IntentRequest.model_validate(body)), now
    )
    intent = flight.new_intent("other-tenant")
    assert runtime.store.accept_intent(map_id, record_of(intent), lambda near: None, now) is None
    return intent.intent_id


def test_a_neighbour_that_cannot_meet_is_not_decoded_one_that_meets_refuses(
    airspace_app, monkeypatch
):
    client, map_id = airspace_app
    departure = time.time() + 60
    # an L: east along y = 10, then north along x = 95; its extent holds most of the map
    other = _written_by_another_process(
        client, map_id, _body([(5, 10, 0), (95, 10, 22.5), (95, 95, 43.75)], departure)
    )
    decoded: list[str] = []

    def counting(document, settings):
        intent = decode(document, settings)
        decoded.append(intent.intent_id)
        return intent

    monkeypatch.setattr(airspace_reads, "decode", counting)
    inside_the_l = _body([(5, 80, 0), (60, 80, 13.75)], departure)
    accepted = client.post(f"/v1/airspace/{map_id}/intents", json=inside_the_l)
    assert accepted.status_code == 201, accepted.text
    assert other not in decoded  # its extent overlaps, none of its volumes' boxes do
    crossing = _body([(20, 1, 0), (20, 30, 7.25)], departure - 1)
    refused = client.post(f"/v1/airspace/{map_id}/intents", json=crossing)
    assert refused.status_code == 409 and refused.json()["code"] == "intent_conflict"
    assert other in decoded
