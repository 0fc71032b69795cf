"""End to end: uvicorn serves the app on 127.0.0.1 and plans over real HTTP."""

from __future__ import annotations

import httpx


def test_plans_over_http_on_the_demo_map(server):
    body = {"map_id": "demo", "start": [8, 8], "goal": [392, 388], "compare": ["astar"]}
    response = httpx.post(f"{server}/v1/plan", json=body, timeout=60)
    assert response.status_code == 200
    answer = response.json()
    assert answer["reached"] and answer["baselines"]["astar"]["reached"]
    first, last = answer["waypoints"][0], answer["waypoints"][-1]
    assert (first["x"], first["y"], last["x"], last["y"]) == (8, 8, 392, 388)
    assert answer["metrics"]["min_clearance_m"] >= 1.1


def test_errors_health_and_metrics_over_http(server):
    bad = httpx.post(f"{server}/v1/plan", json={"map_id": "demo", "start": [8, 8]}, timeout=30)
    assert bad.status_code == 422
    assert bad.headers["content-type"] == "application/problem+json"
    assert httpx.get(f"{server}/livez", timeout=10).json() == {"status": "alive"}
    metrics = httpx.get(f"{server}/metrics", timeout=10).text
    assert 'skyroute_http_requests_total{method="POST",route="/v1/plan",status="200"}' in metrics
    assert httpx.get(f"{server}/docs", timeout=10).status_code == 200
