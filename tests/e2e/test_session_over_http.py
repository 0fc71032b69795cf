"""The client's WebSocket replanning session against uvicorn on 127.0.0.1."""

from __future__ import annotations

import anyio

from clients import AsyncSkyrouteClient, SkyrouteClient
from clients.events import ReplanEvent

OPEN_MAP = {"bounds": [0, 0, 200, 100], "resolution_m": 1.0, "obstacles": []}


def test_a_session_replans_when_an_observed_mover_comes_head_on(server):
    with SkyrouteClient(server) as client:
        with client.replan_session((10, 50), (190, 50), map=OPEN_MAP) as session:
            first = session.plan
            assert first.points[0] == (10, 50) and first.points[-1] == (190, 50)
            assert session.sync() == []  # nothing changed yet
            session.observe("uav-9", 1.0, 0.0, (150, 50))
            session.observe("uav-9", 1.0, 1.0, (146, 50))  # coming down the line at 4 m/s
            changes = session.sync()
            assert changes and isinstance(changes[-1], ReplanEvent)
            assert changes[-1].reason.obstacle_id == "uav-9" and session.plan is changes[-1].plan
            session.update_position(2.0, (18, 50))
            assert all(isinstance(event, ReplanEvent) for event in session.sync())


def test_the_async_session_speaks_the_same(server):
    async def scenario() -> list[object]:
        async with AsyncSkyrouteClient(server) as client:
            session = await client.replan_session((10, 50), (190, 50), map=OPEN_MAP)
            async with session:
                await session.observe("uav-9", 1.0, 0.0, (150, 50))
                await session.observe("uav-9", 1.0, 1.0, (146, 50))
                return await session.sync()

    changes = anyio.run(scenario)
    assert changes and isinstance(changes[-1], ReplanEvent)
