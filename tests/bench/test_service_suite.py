"""The service suite's core on a tiny map: a real uvicorn, two timed plans, and the report."""

import json

import pytest

from bench.common import service_process
from bench.reports.document import RunInfo, SuiteResults, render
from bench.suites import service as service_suite
from bench.suites import service_stream, throughput

TINY_MAP = {
    "bounds": [0, 0, 40, 40],
    "resolution_m": 1.0,
    "obstacles": [{"id": "block", "polygon": [[15, 15], [25, 15], [25, 25], [15, 25]]}],
}
PAIRS = [((5.5, 5.5), (34.5, 34.5)), ((5.5, 34.5), (34.5, 5.5))]


def test_overhead_of_two_plans_over_http():
    pytest.importorskip("uvicorn")
    with service_process.start_server(workers=1, env={"SKYROUTE_DEMO_MAP": "false"}) as server:
        summary = service_process.register_everywhere(server, TINY_MAP)
        assert summary["grid"] == {"rows": 40, "cols": 40, "resolution_m": 1.0}
        failed, samples = service_suite.measure_overhead(
            server, summary["map_id"], PAIRS, warm=1, passes=2
        )
    assert failed == 0 and len(samples) == 4  # each pair once per pass
    for latency_ms, planner_ms in samples:
        assert 0 < planner_ms < latency_ms < 30_000


def test_small_map_keeps_only_whole_buildings_inside():
    body, shapes = throughput.small_map()
    assert body["bounds"] == [0.0, 0.0, 200.0, 200.0] and len(body["obstacles"]) == len(shapes)
    assert shapes and all(0 <= v <= 200 for shape in shapes for v in shape.bounds)


def test_report_section_with_load_skipped():
    overhead = service_suite.OverheadRow(
        "hamburg_1km2",
        (10, 10),
        3,
        True,
        5.0,
        12,
        0,
        (12.0, 15.0),
        (10.0, 12.0),
        (2.0, 3.0),
        pairs=4,
    )
    results = service_suite.ServiceResults(
        overhead, None, [], "wrk is not installed", "wrk", small_map_obstacles=5, small_map_pairs=4
    )
    info = RunInfo("python -m bench.run --only service", "today", [("nproc", "2")], [], {}, True)
    text = render(info, SuiteResults(service=results))
    assert "## 4. The service over HTTP" in text
    target = "HTTP overhead, median | <= 5 ms | 2.00 ms | met |"
    assert target in text
    assert "4 seeded start-goal pairs" in text
    assert "in 3 passes (each pair once per pass, 12 timed requests)" in text
    assert "not measured: wrk is not installed | n/a |" in text
    assert "Not measured: wrk is not installed." in text


def test_first_plan_event_of_two_streams_over_http():
    with service_process.start_server(workers=1, env={"SKYROUTE_DEMO_MAP": "false"}) as server:
        summary = service_process.register_everywhere(server, TINY_MAP)
        bodies = [
            json.dumps(
                {
                    "map_id": summary["map_id"],
                    "start": list(start),
                    "goal": list(goal),
                    "moving_obstacles": service_stream.crossing_movers(start, goal, 2),
                }
            ).encode()
            for start, goal in PAIRS
        ]
        failed, samples = service_stream.measure_first_plan_event(server, bodies, warm=1)
    assert failed == 0 and len(samples) == 2
    assert all(0 < planner_ms < ms < 30_000 for ms, planner_ms in samples)


def test_report_gives_the_stream_target():
    stream = service_stream.StreamRow(10, 0, 3, (20.0, 40.0, 120.0), 9)
    results = service_suite.ServiceResults(
        None,
        "no data",
        [],
        "no wrk",
        "wrk",
        small_map_obstacles=5,
        small_map_pairs=4,
        stream=stream,
    )
    info = RunInfo("python -m bench.run --only service", "today", [("nproc", "2")], [], {}, True)
    text = render(info, SuiteResults(service=results))
    assert (
        "first `plan` event, max | <= 100 ms | 120.00 ms (median 20.00, p90 40.00; 9 of 10" in text
    )
    assert "within 100 ms) | **missed** |" in text
    assert "### First `plan` event of a replanning stream" in text
