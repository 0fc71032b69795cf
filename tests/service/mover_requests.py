"""The requests the moving-obstacle tests send: an open map, its start and goal, its problems.

:func:`body_with` is a plan on the open map with the given tracks; :func:`problem_of` posts a
body and returns its problem+json answer, checking its status and media type.
"""

from __future__ import annotations

ORIGIN = {"lon": 9.99, "lat": 53.55}
OPEN_MAP = {"bounds": [0, 0, 200, 100], "resolution_m": 1.0, "obstacles": []}
START, GOAL = [10.0, 50.0], [190.0, 50.0]


def body_with(*obstacles, **extra):
    """A plan from START to GOAL on the open map among these moving obstacles."""
    return {"map": OPEN_MAP, "start": START, "goal": GOAL, "moving_obstacles": list(obstacles)}


def problem_of(client, body, status=422, path="/v1/plan"):
    """The problem+json answer of posting ``body`` (its status checked)."""
    response = client.post(path, json=body)
    assert response.status_code == status, response.text
    assert response.headers["content-type"] == "application/problem+json"
    return response.json()
