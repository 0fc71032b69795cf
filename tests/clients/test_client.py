"""The sync and async clients against the real app, in this process."""

from __future__ import annotations

import dataclasses

import httpx
import pytest

from clients import AsyncSkyrouteClient, Plan, SkyrouteClient
from clients import errors as e
from clients.cli.inprocess import INPROCESS_URL, InProcessService


def test_plan_is_typed_and_frozen(sky_client):
    plan = sky_client.plan((8, 8), (392, 388), map_id="demo", compare=["astar"])
    assert isinstance(plan, Plan) and plan.reached and plan.frame == "local"
    assert plan.points[0] == (8, 8) and plan.points[-1] == (392, 388)
    times = [w.t_s for w in plan.waypoints]
    assert times[0] == 0 and times == sorted(times)
    assert plan.metrics.waypoint_count == len(plan.waypoints)
    astar = plan.baselines["astar"]
    assert astar.reached and astar.metrics is not None
    assert plan.metrics.length_m < astar.metrics.length_m
    with pytest.raises(dataclasses.FrozenInstanceError):
        plan.reached = False  # type: ignore[misc]


def test_algorithm_and_uav_options_reach_the_service(sky_client):
    plan = sky_client.plan(
        (8, 8), (392, 388), map_id="demo", algorithm="astar", uav={"speed_mps": 8}
    )
    assert plan.algorithm == "astar"
    assert plan.metrics.flight_time_s == pytest.approx(plan.metrics.length_m / 8)


def test_each_export_format(sky_client, tower_map):
    options = {"map": tower_map}
    geojson = sky_client.export("geojson", (5, 5), (95, 95), **options).json()
    assert geojson["type"] == "Feature" and geojson["geometry"]["type"] == "LineString"
    qgc = sky_client.export("qgc_plan", (5, 5), (95, 95), **options)
    assert qgc.media_type == "application/json" and qgc.json()["fileType"] == "Plan"
    wpl = sky_client.export("wpl", (5, 5), (95, 95), **options)
    assert wpl.media_type == "text/plain" and wpl.text.startswith("QGC WPL 110")
    with pytest.raises(ValueError, match="format must be one of"):
        sky_client.export("kml", (5, 5), (95, 95), **options)


def test_export_of_an_unreferenced_map_is_a_typed_problem(sky_client, tower_map):
    local = {key: value for key, value in tower_map.items() if key != "origin"}
    for output in ("wpl", "qgc_plan", "geojson"):  # GeoJSON is WGS84 lon/lat too (RFC 7946)
        with pytest.raises(e.FormatNeedsGeoreferenceError) as caught:
            sky_client.export(output, (5, 5), (95, 95), map=local)
        assert isinstance(caught.value, e.UnplannableError) and caught.value.status == 422


def test_register_then_get_then_plan_by_id(sky_client, tower_map):
    first = sky_client.register_map(tower_map)
    again = sky_client.register_map(tower_map)
    assert len(first.map_id) == 64 and first.map_id == again.map_id and not again.created
    assert first.grid_rows == 100 and first.obstacle_count == 1
    document = sky_client.get_map(first.map_id)
    assert document.summary.map_id == first.map_id
    assert document.map["obstacles"][0]["id"] == "tower"
    assert sky_client.plan((5, 5), (95, 95), map_id=first.map_id).reached


def test_batch_gives_each_pair_its_plan_or_problem(sky_client, tower_map):
    pairs = [((5, 5), (95, 95)), {"id": "bad", "start": [50, 50], "goal": [95, 5]}]
    result = sky_client.batch(pairs, map=tower_map)
    assert (result.succeeded, result.failed) == (1, 1)
    good, bad = result.results
    assert good.reached and good.waypoints[-1].x == 95 and good.metrics is not None
    assert bad.id == "bad" and bad.error is not None and bad.error.code == "start_in_obstacle"


def test_problems_become_their_code_classes(sky_client):
    with pytest.raises(e.StartInObstacleError) as caught:
        sky_client.plan((50, 50), (392, 388), map_id="demo")
    error = caught.value
    assert isinstance(error, e.PointError) and isinstance(error, e.ProblemError)
    assert error.code == "start_in_obstacle" and error.problem.field == "start"
    assert error.problem.obstacle_id
    with pytest.raises(e.UnknownMapError) as missing:
        sky_client.get_map("0" * 64)
    assert missing.value.status == 404
    with pytest.raises(e.ValidationError) as invalid:
        sky_client.plan((8, 8), (392, 388), map_id="demo", uav={"speed_mps": -1})
    assert invalid.value.problem.errors[0].field == "uav.speed_mps"


def test_the_api_key_is_sent():
    with InProcessService(api_keys="secret", demo_map=True) as service:
        service.wait_ready()
        with service.client() as anonymous, pytest.raises(e.UnauthorizedError):
            anonymous.plan((8, 8), (392, 388), map_id="demo")
        with service.client(api_key="secret") as keyed:
            assert keyed.plan((8, 8), (392, 388), map_id="demo", algorithm="astar").reached


def test_the_async_client_shares_the_calls(inprocess):
    async def scenario() -> tuple[Plan, e.ProblemError]:
        transport = httpx.ASGITransport(app=inprocess.app)
        async with AsyncSkyrouteClient(INPROCESS_URL, transport=transport) as client:
            assert await client.ready()
            plan = await client.plan((8, 8), (392, 388), map_id="demo", compare=["apf"])
            origin = {"lon": 9.99, "lat": 53.55}  # GeoJSON output is lon/lat: georeferenced
            summary = await client.register_map({"bounds": [0, 0, 50, 50], "origin": origin})
            assert (await client.get_map(summary.map_id)).summary.map_id == summary.map_id
            assert (await client.batch([((1, 1), (49, 49))], map_id=summary.map_id)).succeeded
            assert (await client.export("geojson", (1, 1), (9, 9), map_id=summary.map_id)).json()
            try:
                await client.plan((8, 8), (1000, 1000), map_id="demo")
            except e.ProblemError as error:
                return plan, error
            raise AssertionError("no problem raised")

    assert inprocess.portal is not None
    plan, error = inprocess.portal.call(scenario)
    assert plan.reached and "apf" in plan.baselines
    assert isinstance(error, e.GoalOutOfBoundsError) and error.problem.field == "goal"


class _Flaky:
    """A transport that fails ``failures`` times with ``error``, then answers ``status``."""

    def __init__(self, failures: int, error: type[Exception], status: int = 200) -> None:
        self.failures, self.error, self.status, self.calls = failures, error, status, 0

    def __call__(self, request: httpx.Request) -> httpx.Response:
        self.calls += 1
        if self.calls <= self.failures:
            raise self.error("simulated", request=request)
        if self.status != 200:
            problem = {"status": self.status, "code": "unknown_map", "detail": "no such map"}
            return httpx.Response(
                self.status, json=problem, headers={"content-type": "application/problem+json"}
            )
        return httpx.Response(200, json={"status": "ready", "warm_up_ms": 1.0})


def _client(handler: _Flaky, retries: int = 2) -> SkyrouteClient:
    client = SkyrouteClient("http://x", transport=httpx.MockTransport(handler), retries=retries)
    client.backoff_s = 0.0
    return client


def test_connection_errors_are_retried_then_reported():
    flaky = _Flaky(2, httpx.ConnectError)
    assert _client(flaky).ready() and flaky.calls == 3
    down = _Flaky(10, httpx.ConnectError)
    with pytest.raises(e.ConnectError) as caught:
        _client(down).ready()
    assert down.calls == 3 and isinstance(caught.value.__cause__, httpx.ConnectError)


def test_timeouts_and_answers_are_never_retried():
    slow = _Flaky(1, httpx.ReadTimeout)
    with pytest.raises(e.RequestTimeoutError):
        _client(slow).ready()
    assert slow.calls == 1
    missing = _Flaky(0, httpx.ConnectError, status=404)
    with pytest.raises(e.UnknownMapError):
        _client(missing).ready()
    assert missing.calls == 1


def test_an_answer_without_a_problem_body_is_a_response_error():
    client = SkyrouteClient(
        "http://x", transport=httpx.MockTransport(lambda r: httpx.Response(502, text="gateway"))
    )
    with pytest.raises(e.ResponseError) as caught:
        client.get_map("demo")
    assert caught.value.status == 502


def test_defaults_are_timeout_objects():
    client = SkyrouteClient("http://x/", timeout=3)
    assert client.base_url == "http://x" and client.timeout == httpx.Timeout(3)
    assert SkyrouteClient("http://x").timeout.connect == 5.0
