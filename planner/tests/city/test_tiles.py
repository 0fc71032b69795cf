"""The window cache: one build per key at a time, and builds in flight count against the budget."""

from __future__ import annotations

import threading

import pytest

from planner import Deadline, PlanningTimeoutError
from planner.city.tiles import SubmapCache
from planner.tests.city.cache_doubles import WatchedDeadline, small_map


def test_threads_that_miss_one_key_at_once_build_it_once():
    cache = SubmapCache(1 << 30)
    started, release = threading.Event(), threading.Event()
    calls = []

    def build():
        calls.append(1)
        started.set()
        assert release.wait(10)
        return small_map()

    got = []
    first = threading.Thread(target=lambda: got.append(cache.get("k", build)))
    first.start()
    assert started.wait(10)
    watched = WatchedDeadline()
    second = threading.Thread(target=lambda: got.append(cache.get("k", build, deadline=watched)))
    second.start()
    assert watched.checked.wait(10)  # it is in the wait for the first's build (bounded)
    assert calls == [1] and second.is_alive()  # waiting for that build, not building its own
    release.set()
    first.join(10)
    second.join(10)
    assert len(calls) == 1 and cache.builds == 1 and got[0] is got[1]


def test_a_failed_build_lets_the_waiting_thread_build():
    cache = SubmapCache(1 << 30)

    def fail():
        raise RuntimeError("cancelled")

    with pytest.raises(RuntimeError):
        cache.get("k", fail)
    assert cache.get("k", small_map) is not None and cache.builds == 1


def test_a_build_in_flight_makes_kept_maps_leave_first():
    kept = small_map()
    cache = SubmapCache(kept.max_nbytes)  # room for one map at its most
    cache.get("old", lambda: kept)
    seen_while_building = []

    def build():
        seen_while_building.append(len(cache))
        return small_map()

    cache.get("new", build, expected_bytes=cache.budget_bytes - kept.held_nbytes // 2)

    assert seen_while_building == [0]  # "old" left before the build began
    assert len(cache) == 1


def test_a_thread_waiting_for_another_build_stops_at_its_own_deadline():
    cache = SubmapCache(1 << 30)
    started, release = threading.Event(), threading.Event()

    def slow():
        started.set()
        assert release.wait(10)
        return small_map()

    builder = threading.Thread(target=lambda: cache.get("k", slow))
    builder.start()
    assert started.wait(10)
    with pytest.raises(PlanningTimeoutError):
        cache.get("k", small_map, deadline=Deadline.after(0.1))
    release.set()
    builder.join(10)
    assert cache.builds == 1
