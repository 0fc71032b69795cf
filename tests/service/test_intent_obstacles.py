"""The intents as the planner's movers: a path is on the map only while its volumes may be.

An open, georeferenced 200 m map on the manual clock, with one intent flying east across it at
4 m/s at 30 m (47.5 s, then held at its goal until it expires). The oracles: the track's
positions by arithmetic (the path, and off the map outside its padded life), and the service's
own acceptance of a suggestion posted at once.
"""

from __future__ import annotations

import pytest

from service.flows.airspace_reads import airspace_view
from service.flows.intent_obstacles import IntentObstacles, padding_of
from service.flows.utm_wire import volume_settings

NOW = 1_800_000_000.0  # the manual clock's UNIX time
OPEN_MAP = {"bounds": [0, 0, 200, 200], "obstacles": [], "origin": {"lon": 9.99, "lat": 53.55}}
EAST = [{"x": 5, "y": 100, "z": 30, "t": 0}, {"x": 195, "y": 100, "z": 30, "t": 47.5}]


@pytest.fixture
def airspace(make_client, manual_clock, tmp_path):
    """The app's client, the map, and the east intent accepted departing at ``NOW``."""
    with make_client(state_dir=tmp_path, clock=manual_clock.clock()) as client:
        map_id = client.post("/v1/maps", json=OPEN_MAP).json()["map_id"]
        body = {"waypoints": EAST, "departure_at": NOW}
        east = client.post(f"/v1/airspace/{map_id}/intents", json=body)
        assert east.status_code == 201, east.text
        yield client, map_id


def _on_map(point) -> bool:
    return 0.0 <= point[0] <= 200.0 and 0.0 <= point[1] <= 200.0


def test_an_intents_path_is_on_the_map_only_while_its_volumes_may_be(airspace):
    client, map_id = airspace
    runtime = client.app.state.runtime
    entry = runtime.cache.get(map_id)
    view = airspace_view(runtime, entry, "anonymous")
    settings = volume_settings(runtime.settings)
    (track,) = IntentObstacles(view, entry.bounds, NOW, 0.6, settings).at(NOW, 600.0)
    pad_s = padding_of(settings) + settings.time_uncertainty_s
    expires_s = view.own[0].expires_at - NOW
    assert track.position_at(20.0).tolist() == pytest.approx([85.0, 100.0])  # on its path
    assert track.position_at(-pad_s + 1e-3).tolist() == pytest.approx([5.0, 100.0])
    assert track.position_at(expires_s + pad_s - 1e-3).tolist() == pytest.approx([195.0, 100.0])
    # held at its ends for ever, it stood on its start before and on its goal after (in the map)
    assert not _on_map(track.position_at(-pad_s - 1.0))
    assert not _on_map(track.position_at(expires_s + pad_s + 1.0))
    assert not _on_map(track.position_at(expires_s + 3600.0))


@pytest.mark.parametrize("later_s", [0.0, 30.0, 300.0, 900.0])
def test_one_departures_obstacles_shifted_are_another_departures(airspace, later_s):
    # a clearing tries departure after departure: the tracks made once for the first and
    # shifted are those made for each (the same movers, at the same places at the same times)
    client, map_id = airspace
    runtime = client.app.state.runtime
    entry = runtime.cache.get(map_id)
    view = airspace_view(runtime, entry, "anonymous")
    settings = volume_settings(runtime.settings)
    once = IntentObstacles(view, entry.bounds, NOW - 60.0, 0.6, settings)
    departure = NOW - 60.0 + later_s
    shifted = once.at(departure, 600.0)
    fresh = IntentObstacles(view, entry.bounds, departure, 0.6, settings).at(departure, 600.0)
    assert [t.id for t in shifted] == [t.id for t in fresh]
    for made, made_now in zip(shifted, fresh, strict=True):
        assert made.radius_m == made_now.radius_m
        assert made.times_s == pytest.approx(made_now.times_s, abs=1e-9)
        assert (made.positions_m == made_now.positions_m).all()
    assert len(shifted) == (1 if later_s <= 30.0 else 0)  # later, it has expired before


def test_a_flight_sent_again_gets_a_suggestion_that_is_accepted(airspace):
    # the same flight again ends where the accepted one ends: held there for ever, that goal
    # was taken for the whole search, and no plan cleared (no suggestion, airspace_not_clear)
    client, _ = airspace
    shed = {"id": "shed", "polygon": [[150, 20], [160, 20], [160, 30], [150, 30]], "height_m": 8}
    body = {**OPEN_MAP, "obstacles": [shed]}  # heights: the suggestion keeps the level
    map_id = client.post("/v1/maps", json=body).json()["map_id"]
    first = client.post(
        f"/v1/airspace/{map_id}/intents", json={"waypoints": EAST, "departure_at": NOW}
    )
    assert first.status_code == 201, first.text
    again = client.post(
        f"/v1/airspace/{map_id}/intents", json={"waypoints": EAST, "departure_at": NOW}
    )
    assert again.status_code == 409
    suggestion = again.json()["suggestion"]
    assert suggestion is not None, again.json().get("suggestion_reason")  # airspace_not_clear
    posted = client.post(f"/v1/airspace/{map_id}/intents", json=suggestion["body"])
    assert posted.status_code == 201, posted.text
