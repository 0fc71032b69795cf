"""The UTM intents bench's own pieces: flights drawn clear of each other, and its audit."""

from __future__ import annotations

import itertools
from dataclasses import replace

import numpy as np
import pytest

from bench.suites import utm_audit, utm_flights, utm_load
from planner import LocalFrame, Motion, TimedPath
from service.utm import first_conflict

FRAME = LocalFrame(9.9937, 53.5511)
BOUNDS = (0.0, 0.0, 300.0, 300.0)


def test_the_clear_sky_draws_flights_whose_volumes_never_meet():
    sky = utm_flights.ClearSky(utm_flights.FlightMaker(BOUNDS, FRAME))
    rng = np.random.default_rng(3)
    bodies = [sky.draw(rng, 1_800_000_000.0, 1800.0) for _ in range(25)]
    flights = []
    for body in bodies:  # read back from the bodies as the service reads them: lon/lat to metres
        lon = np.array([w["x"] for w in body["waypoints"]])
        lat = np.array([w["y"] for w in body["waypoints"]])
        xs, ys = FRAME.to_local(lon, lat)
        times = np.array([w["t"] for w in body["waypoints"]])
        points = np.column_stack([xs, ys])
        flights.append(utm_flights.volumes_of_flight(points, times, body["departure_at"]))
    assert all(first_conflict(a, b) is None for a, b in itertools.combinations(flights, 2))
    assert all(first_conflict(f, f) is not None for f in flights)  # sent again: refused


def test_the_audit_counts_pairs_whose_motions_conflict():
    def flight(name, start, end, delay_s):
        path = TimedPath([start, end], [delay_s, delay_s + 20.0])
        return Motion(name, 0.5, 0.6, path)

    east = flight("east", (0.0, 50.0), (100.0, 50.0), 0.0)
    north = flight("north", (50.0, 0.0), (50.0, 100.0), 0.0)
    later = flight("later", (50.0, 0.0), (50.0, 100.0), 100.0)
    assert utm_audit.conflicts_in_time([east, north, later]) == (
        1,
        1,
    )  # later never overlaps in time


def test_a_load_row_says_how_late_the_generator_itself_sent():
    from bench.suites.utm_rows import LoadRow, load_line

    late = tuple(float(k) for k in range(100))  # 0..99 ms: its p99 is 98.01
    row = LoadRow("redis", 0.0, 1000, 100, 0.5, (5.0,) * 100, 100, 0, 0, "-", late)
    line = load_line(row)
    assert line[-4] == "98.0"
    assert line[-1] == "met"  # the verdict counts the checks, not the generator
    assert load_line(LoadRow("redis", 0.0, 1000, 100, 0.5, (5.0,) * 100, 100, 0, 0, "-"))[-4] == "-"


def test_a_load_row_says_the_servers_full_collections_when_they_were_counted():
    from bench.suites.utm_intents import _collected
    from bench.suites.utm_rows import LoadRow, load_line

    collected = _collected([(3, 0.5), (4, 1.0)], [(5, 0.6), (4, 1.25)])
    assert collected == (2, pytest.approx(350.0))
    assert _collected([(3, 0.5), None], [(5, 0.6), (4, 1.25)]) is None  # one was not counted
    row = LoadRow("redis", 0.0, 1000, 100, 0.5, (5.0,) * 100, 100, 0, 0, "-", (), (2, 350.0))
    assert load_line(row)[-3] == "2 (350)"
    assert load_line(replace(row, redis_cpu_ms=0.6123))[-2] == "0.61"


def test_a_refusal_planned_in_the_lane_is_told_from_one_turned_away():
    from service.flows.suggestions import BUSY_REASON

    outcome = utm_load._lane_outcome
    assert (
        outcome(409, {"suggestion_reason": "no suggestion (no_safe_plan): ..."}) == "no_safe_plan"
    )
    assert outcome(409, {"suggestion": {"body": {}}}) == "suggested"
    assert not outcome(409, {"suggestion_reason": BUSY_REASON})
    assert not outcome(409, {"suggestion": None})
    assert not outcome(201, {"suggestion_reason": "no suggestion (no_safe_plan): ..."})
    unusable = "no suggestion from these ends (goal_in_obstacle): ..."  # answered before the lane
    assert not outcome(409, {"suggestion_reason": unusable})


def test_a_load_row_gives_the_p99_of_the_checks_the_lane_did_not_hold():
    from bench.suites.utm_rows import LoadRow, load_line

    fast, slow = (5.0,) * 98, (3000.0, 3000.0)
    row = LoadRow("redis", 0.5, 1000, 100, 0.5, fast + slow, 50, 50, 0, "-", others_ms=fast)
    line = load_line(row)
    assert line[11:14] == ["2", "0 (0)", "5.0"]  # two waited for their suggestion; the others'
    handed = load_line(replace(row, handed_out=(3, 2)))
    assert handed[12] == "3 (2)"  # answered before their suggestion, and of those planned
    assert line[-1] == "**missed**"  # the verdict still counts every check
