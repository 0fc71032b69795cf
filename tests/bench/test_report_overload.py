"""Section 7 and its target rows come from the overload suite's results."""

from dataclasses import replace

from bench.reports.overload import overload_section, overload_targets
from bench.suites.hostile_clients import HostileRow
from bench.suites.overload import OverloadResults, OverloadRow, RefusalRow


def _results(refused_p99_ms: float, lost: int) -> OverloadResults:
    burst = OverloadRow(
        clients=64,
        bursts=1,
        sent=64,
        answered=64 - lost,
        statuses={200: 10, 503: 54 - lost},
        connect_ms=20.0,
        overloaded_p50_ms=20.0,
        overloaded_p99_ms=refused_p99_ms,
        plan_p50_ms=900.0,
        livez_p50_ms=3.0,
        livez_p99_ms=12.0,
        livez_probes=40,
    )
    refusals = [
        RefusalRow(size, 30, {401: 30}, 2.0 + size / 1e7, 9.0, 2.0, 8.0) for size in (0, 8 << 20)
    ]
    return OverloadResults(burst, refusals)


def test_each_target_row_says_met_or_missed_from_the_figures():
    good = [row[-1] for row in overload_targets(_results(30.0, lost=0))]
    assert good == ["met"] * 4
    bad = overload_targets(_results(120.0, lost=1))
    assert [row[-1] for row in bad[:2]] == ["**missed**", "**missed**"]
    assert "8,388,608 B" in bad[3][2]  # the slowest body size is the one reported


def test_the_section_carries_its_command_and_both_tables():
    text = "\n".join(overload_section(_results(30.0, lost=0)))
    assert "python -m bench.run --only overload" in text
    assert "| 1 x 64 | 64 | 200: 10, 503: 54 |" in text and "| 0 B | 30 | 401: 30 |" in text


def _hostile(plans: dict[int, int], p99_ms: float, readyz: dict[int, int]) -> HostileRow:
    return HostileRow(
        window_s=30.0,
        slow_bodies=10,
        streams=10,
        plans=plans,
        plan_p50_ms=90.0,
        plan_p99_ms=p99_ms,
        readyz=readyz,
        slow_answers={408: 60},
        stream_answers={200: 10},
        stream_events=900,
        server_cpu_s=4.2,
    )


def test_the_hostile_clients_rows_say_met_only_when_every_plan_and_probe_was_200():
    good = replace(_results(30.0, lost=0), hostile=_hostile({200: 300}, 400.0, {200: 280}))
    assert [row[-1] for row in overload_targets(good)[4:]] == ["met", "met"]
    slow = replace(good, hostile=_hostile({200: 300}, 1200.0, {200: 280}))
    refused = replace(good, hostile=_hostile({200: 290, 503: 10}, 400.0, {200: 270, 503: 10}))
    assert [row[-1] for row in overload_targets(slow)[4:]] == ["**missed**", "met"]
    assert [row[-1] for row in overload_targets(refused)[4:]] == ["**missed**", "**missed**"]
    text = "\n".join(overload_section(good))
    assert "| 30 s | 10 slow bodies, 10 realtime streams | 200: 300 | 90 / 400 ms |" in text
    assert len(overload_targets(_results(30.0, lost=0))) == 4  # not measured: no rows
