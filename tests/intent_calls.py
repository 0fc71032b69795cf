"""One tenant's intents made, changed and deleted through the routes, their ovns kept.

Shared by the subscription tests in process (a TestClient) and over uvicorn (an httpx client):
both clients have the same ``post``, ``put`` and ``delete``.
"""

from __future__ import annotations

from typing import Any

Ends = tuple[tuple[float, float], ...]


def two_point_path(ends: Ends, departure_at: float) -> dict[str, Any]:
    """An intent's body: from the first end to the second in 60 s, departing at ``departure_at``."""
    (x0, y0), (x1, y1) = ends
    waypoints = [{"x": x0, "y": y0, "t": 0}, {"x": x1, "y": y1, "t": 60}]
    return {"waypoints": waypoints, "departure_at": departure_at}


class TenantIntents:
    """The intents one client (one tenant) makes on a map, with the ovn each holds now."""

    def __init__(self, client: Any, map_id: str) -> None:
        self.client, self.prefix = client, f"/v1/airspace/{map_id}/intents"
        self.ovns: dict[str, str] = {}

    def create(self, ends: Ends, departure_at: float) -> str:
        answer = self.client.post(self.prefix, json=two_point_path(ends, departure_at))
        assert answer.status_code == 201, answer.text
        self.ovns[answer.json()["intent_id"]] = answer.json()["ovn"]
        return str(answer.json()["intent_id"])

    def change(self, intent_id: str, ends: Ends, departure_at: float) -> None:
        body = {**two_point_path(ends, departure_at), "ovn": self.ovns[intent_id]}
        answer = self.client.put(f"{self.prefix}/{intent_id}", json=body)
        assert answer.status_code == 200, answer.text
        self.ovns[intent_id] = answer.json()["ovn"]

    def delete(self, intent_id: str) -> None:
        ovn = self.ovns.pop(intent_id)
        answer = self.client.delete(f"{self.prefix}/{intent_id}", params={"ovn": ovn})
        assert answer.status_code == 204, answer.text
