"""The Python client's subscriptions over uvicorn: typed events, resumed with Last-Event-ID.

The subscriber watches the south-west quarter of an open, georeferenced 400 m map; the intents
are made far inside it (40 m and more from its edge), so which events must come is plain
geometry, in the order the changes were made.
"""

from __future__ import annotations

import math
import time
from datetime import UTC, datetime, timedelta

import anyio

from clients import AsyncSkyrouteClient, LatLng, SkyrouteClient, Volume4D
from clients.subscriptions import Expired, IntentChanged, Subscribed

LON0, LAT0 = 9.9937, 53.5511
M_PER_DEG_LAT = 111_320.0


def _lonlat(x_m: float, y_m: float) -> LatLng:
    """A point x east, y north of the origin, flat-earth (good to 0.3 % here)."""
    return LatLng(
        LON0 + x_m / (M_PER_DEG_LAT * math.cos(math.radians(LAT0))), LAT0 + y_m / M_PER_DEG_LAT
    )


QUARTER = tuple(_lonlat(x, y) for x, y in ((0, 0), (200, 0), (200, 200), (0, 200)))
INSIDE = [{"x": 40, "y": 40, "t": 0}, {"x": 160, "y": 150, "t": 60}]


def test_the_client_follows_an_area_and_resumes_after_the_last_event(server):
    with SkyrouteClient(server) as client:
        body = {"bounds": [0, 0, 400, 400], "origin": {"lon": LON0, "lat": LAT0}}
        map_id = client.register_map(body).map_id
        stream = client.subscribe(map_id, Volume4D(vertices=QUARTER))
        opened = next(stream)
        assert isinstance(opened, Subscribed) and opened.map_id == map_id
        departs = time.time() + 600
        made = client.create_intent(map_id, INSIDE, departure_at=departs)
        active = client.update_intent(map_id, made.intent_id, made.ovn, state="Activated")
        created = next(stream)
        assert isinstance(created, IntentChanged) and created.kind == "created" and created.inside
        assert created.intent is not None and created.intent.intent_id == made.intent_id
        assert created.intent.ovn == made.ovn and created.airspace is None
        stream.close()  # the connection goes; resume after the last event seen
        client.delete_intent(map_id, made.intent_id, active.ovn)
        resumed = client.subscribe(map_id, Volume4D(vertices=QUARTER), last_event_id=created.id)
        again = next(resumed)
        assert isinstance(again, Subscribed) and str(again.after_seq) == created.id
        changed, deleted = next(resumed), next(resumed)
        assert isinstance(changed, IntentChanged) and isinstance(deleted, IntentChanged)
        assert (changed.kind, deleted.kind, deleted.inside) == ("changed", "deleted", False)
        assert changed.intent is not None and changed.intent.ovn == active.ovn
        assert int(deleted.id or 0) == int(changed.id or 0) + 1 == int(created.id or 0) + 2
        resumed.close()


def test_a_subscription_ends_once_its_area_has_expired(server):
    with SkyrouteClient(server) as client:
        body = {"bounds": [0, 0, 300, 300], "origin": {"lon": LON0, "lat": LAT0}}
        map_id = client.register_map(body).map_id
        end = datetime.now(UTC) + timedelta(seconds=2)
        area = Volume4D(vertices=QUARTER, time_start=end - timedelta(minutes=1), time_end=end)
        events = list(client.subscribe(map_id, area))  # ends by itself
    assert isinstance(events[0], Subscribed) and isinstance(events[-1], Expired)
    assert events[-1].time_end == area.end_s


def test_the_async_client_subscribes_too(server):
    async def follow() -> list:
        async with AsyncSkyrouteClient(server) as client:
            body = {"bounds": [0, 0, 320, 300], "origin": {"lon": LON0, "lat": LAT0}}
            map_id = (await client.register_map(body)).map_id
            end = datetime.now(UTC) + timedelta(seconds=3)
            area = Volume4D(vertices=QUARTER, time_end=end)
            events = []
            async for event in client.subscribe(map_id, area):
                events.append(event)
                if isinstance(event, Subscribed):
                    await client.create_intent(map_id, INSIDE, departure_at=time.time() + 1)
            return events

    events = anyio.run(follow)
    assert [type(event) for event in events] == [Subscribed, IntentChanged, Expired]


def test_a_resumed_subscription_tells_the_client_its_intent_left_the_area(server):
    """The subscriber goes away; another client moves its intent out of the area (north-east),
    then makes one inside: the resumed stream has the leave first, then that one."""
    with SkyrouteClient(server) as client, SkyrouteClient(server) as other:
        body = {"bounds": [0, 0, 410, 400], "origin": {"lon": LON0, "lat": LAT0}}
        map_id = client.register_map(body).map_id
        stream = client.subscribe(map_id, Volume4D(vertices=QUARTER))
        assert isinstance(next(stream), Subscribed)
        departs = time.time() + 600
        made = client.create_intent(map_id, INSIDE, departure_at=departs)
        created = next(stream)
        assert isinstance(created, IntentChanged) and created.inside
        stream.close()
        away = [{"x": 260, "y": 260, "t": 0}, {"x": 380, "y": 370, "t": 60}]
        moved = other.update_intent(
            map_id, made.intent_id, made.ovn, waypoints=away, departure_at=departs
        )
        sentinel = other.create_intent(map_id, INSIDE, departure_at=departs)  # ends the wait
        resumed = client.subscribe(map_id, Volume4D(vertices=QUARTER), last_event_id=created.id)
        assert isinstance(next(resumed), Subscribed)
        seen = []
        for event in resumed:  # up to the sentinel
            assert isinstance(event, IntentChanged) and event.intent is not None
            seen.append(event)
            if event.intent.intent_id == sentinel.intent_id:
                break
        resumed.close()
    assert len(seen) == 2, seen  # the leave, then the sentinel
    left = seen[0]
    assert (left.kind, left.inside, left.intent.intent_id) == ("changed", False, made.intent_id)
    assert (left.intent.version, left.intent.ovn) == (2, moved.ovn)
    assert int(left.id or 0) == int(created.id or 0) + 1
