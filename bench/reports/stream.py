"""The report's figures of the replanning stream (issue 6): the first ``plan`` event's latency."""

from __future__ import annotations

from bench.common.markdown import num, table, verdict
from bench.suites.service import ServiceResults

__all__ = ["stream_section", "stream_target"]

_BAR_MS = 100.0


def stream_target(results: ServiceResults) -> list[str]:
    """The target row: the first ``plan`` event within 100 ms on a registered map (the max)."""
    name = "(issue 6) Stream on Hamburg 1 km2, registered map: first `plan` event, max"
    stream = results.stream
    if stream is None:
        return [name, "<= 100 ms", f"not measured: {results.overhead_skipped}", "n/a"]
    median, p90, worst = stream.first_plan_ms
    measured = (
        f"{num(worst)} ms (median {num(median)}, p90 {num(p90)}; "
        f"{stream.within_100ms} of {stream.requests - stream.failed} within 100 ms"
        + (f", {stream.failed} failed)" if stream.failed else ")")
    )
    return [name, "<= 100 ms", measured, verdict(worst <= _BAR_MS and stream.failed == 0)]


def stream_section(results: ServiceResults) -> list[str]:
    """How the first ``plan`` event was timed, and the figures (nothing if not measured)."""
    stream = results.stream
    if stream is None:
        return []
    lines = [
        "### First `plan` event of a replanning stream",
        "",
        f"The same worker and registered map: each of the {stream.requests} pairs is sent as "
        f"`POST /v1/replan/stream` by `map_id` with {stream.movers} movers crossing its "
        "start-goal line at 4 m/s (lon/lat positions, m/s velocities), each on a new "
        "connection after 2 untimed warm-up streams. The figure is the client's time from "
        "sending the request to the end of the first `plan` event's `data:` line; the client "
        "then closes the connection, which cancels that simulation. Beside it, the planner's "
        "own time for that first plan (its `metrics.planning_ms`): the rest is the service.",
        "",
    ]
    lines += table(
        ["figure (ms)", "median", "p90", "max", "within 100 ms"],
        [
            [
                "first `plan` event",
                num(stream.first_plan_ms[0]),
                num(stream.first_plan_ms[1]),
                num(stream.first_plan_ms[2]),
                f"{stream.within_100ms} of {stream.requests - stream.failed}",
            ],
            [
                "its planner time (`planning_ms`)",
                num(stream.planner_ms[0]),
                num(stream.planner_ms[1]),
                "",
                "",
            ],
        ],
    )
    if stream.failed:
        lines += [f"{stream.failed} streams sent no `plan` event and are left out.", ""]
    return lines
