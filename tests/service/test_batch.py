"""POST /v1/plan/batch: every pair gets its own result or error, in request order."""

from __future__ import annotations

from planner import DEMO_GOAL, DEMO_START


def test_one_bad_pair_never_fails_the_rest(client):
    pairs = [
        {"id": "good", "start": list(DEMO_START), "goal": list(DEMO_GOAL)},
        {"id": "blocked", "start": [8, 8], "goal": [50, 50]},
        {"start": [-5, 8], "goal": [100, 8]},
        {"id": "back", "start": list(DEMO_GOAL), "goal": list(DEMO_START)},
    ]
    response = client.post("/v1/plan/batch", json={"map_id": "demo", "pairs": pairs})
    assert response.status_code == 200, response.text
    answer = response.json()
    assert (answer["map_id"], answer["frame"]) == ("demo", "local")
    assert (answer["succeeded"], answer["failed"]) == (2, 2)
    results = answer["results"]
    assert [r["index"] for r in results] == [0, 1, 2, 3]
    assert [r["id"] for r in results] == ["good", "blocked", None, "back"]
    assert results[0]["reached"] and results[3]["reached"]
    blocked, outside = results[1]["error"], results[2]["error"]
    assert (blocked["code"], blocked["field"], blocked["status"]) == (
        "goal_in_obstacle",
        "pairs[1].goal",
        422,
    )
    assert (outside["code"], outside["field"]) == ("start_out_of_bounds", "pairs[2].start")
    assert results[1]["waypoints"] is None and results[1]["metrics"] is None


def test_a_pair_plans_as_a_single_plan_does(client, square_map):
    pair = {"start": [5, 5], "goal": [95, 90]}
    batch = client.post("/v1/plan/batch", json={"map": square_map(), "pairs": [pair]}).json()
    single = client.post("/v1/plan", json={"map": square_map(), **pair}).json()
    assert batch["results"][0]["waypoints"] == single["waypoints"]
    assert batch["map_id"] == single["map_id"]


def test_the_batch_size_limit_is_checked_before_planning(make_client):
    pair = {"start": list(DEMO_START), "goal": list(DEMO_GOAL)}
    with make_client(max_batch_size=2) as client:
        response = client.post("/v1/plan/batch", json={"map_id": "demo", "pairs": [pair] * 3})
        assert response.status_code == 422
        problem = response.json()
        assert (problem["code"], problem["field"]) == ("batch_too_large", "pairs")
        assert "skyroute_plans_total{" not in client.get("/metrics").text
        ok = client.post("/v1/plan/batch", json={"map_id": "demo", "pairs": [pair] * 2})
        assert ok.json()["succeeded"] == 2
