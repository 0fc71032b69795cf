"""The session the WebSocket tests open: an open map, its start message, its first plan read."""

from __future__ import annotations

from service.schemas import PlanData

OPEN_MAP = {"bounds": [0, 0, 200, 100], "resolution_m": 1.0, "obstacles": []}
START_MESSAGE = {"type": "start", "map": OPEN_MAP, "start": [10.0, 50.0], "goal": [190.0, 50.0]}


def start_session(ws):
    """Send the start message; the reply is the first plan (its schema checked)."""
    ws.send_json(START_MESSAGE)
    reply = ws.receive_json()
    assert reply["type"] == "plan", reply
    PlanData.model_validate({k: v for k, v in reply.items() if k != "type"})
    return reply
