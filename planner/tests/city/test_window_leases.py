"""Windows in use count in the cache's budget: a build waits for room instead of going past it."""

from __future__ import annotations

import gc
import threading
import types
import weakref
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

from planner import Deadline, PlanningMap, PlanningTimeoutError
from planner.city.citymap import build_city
from planner.city.plan import plan_city
from planner.city.tiles import SubmapCache
from planner.tests.city.cache_doubles import WatchedDeadline, small_map
from planner.tests.city.town import BLOCKS, BOUNDS, SMALL_WINDOWS


def test_a_leased_map_keeps_its_room_and_a_build_past_the_budget_waits():
    held = small_map()
    cache = SubmapCache(held.max_nbytes + held.max_nbytes // 2)  # one map at its most, not two
    builds = []
    with cache.lease("in use", lambda: held) as leased:
        assert leased is held and cache.counted_bytes == held.max_nbytes
        with pytest.raises(PlanningTimeoutError, match="window room"):
            cache.get(
                "next",
                lambda: builds.append(1) or small_map(),
                expected_bytes=held.max_nbytes,
                deadline=Deadline.after(0.0),
            )
        assert builds == [] and len(cache) == 1  # the map in use was not evicted for it
    assert cache.get("next", small_map, expected_bytes=held.max_nbytes) is not None
    assert cache.counted_bytes <= cache.budget_bytes  # the idle map counts as it is now


def test_a_build_waiting_for_room_begins_when_the_lease_ends():
    held = small_map()
    cache = SubmapCache(held.max_nbytes + held.max_nbytes // 2)
    watched, got = WatchedDeadline(), []
    with cache.lease("in use", lambda: held):
        waiter = threading.Thread(
            target=lambda: got.append(
                cache.get("next", small_map, held.max_nbytes, deadline=watched)
            )
        )
        waiter.start()
        assert watched.checked.wait(10)  # it waits for room (bounded by its deadline)
        assert got == [] and cache.builds == 1
    waiter.join(10)
    assert len(got) == 1 and cache.builds == 2 and cache.counted_bytes <= cache.budget_bytes


def test_a_lease_of_a_kept_map_is_counted_once_and_given_back_by_each_holder():
    cache = SubmapCache(1 << 30)
    with cache.lease("k", small_map) as first, cache.lease("k", small_map) as second:
        assert first is second and cache.builds == 1
        assert cache.counted_bytes == first.max_nbytes
    assert cache.counted_bytes == first.held_nbytes


def _array_bytes(root: object) -> int:
    """The bytes of every distinct numpy buffer reachable from ``root`` (a walk of the object)."""
    seen: set[int] = set()
    buffers: dict[int, int] = {}
    stack = [root]
    skipped = (type, types.ModuleType, types.FunctionType, types.BuiltinFunctionType)
    while stack:
        item = stack.pop()
        if id(item) in seen or isinstance(item, skipped):
            continue
        seen.add(id(item))
        if isinstance(item, np.ndarray):
            base = item
            while isinstance(base.base, np.ndarray):
                base = base.base
            buffers[id(base)] = base.nbytes
            continue
        stack.extend(gc.get_referents(item))
    return sum(buffers.values())


class _Recorded(SubmapCache):
    """A window cache that keeps a weak reference to every map it builds."""

    def __init__(self, budget_bytes: int) -> None:
        super().__init__(budget_bytes)
        self.built: list[weakref.ref[PlanningMap]] = []

    def get(self, key, build, expected_bytes=0, deadline=None, *, leased=False):  # type: ignore[no-untyped-def]
        def recorded() -> PlanningMap:
            made = build()
            self.built.append(weakref.ref(made))
            return made

        return super().get(key, recorded, expected_bytes, deadline, leased=leased)

    def alive_bytes(self) -> int:
        """What the maps it built and that are still alive (kept, or held by a plan) hold."""
        alive = [ref() for ref in list(self.built)]
        return sum(made.held_nbytes for made in alive if made is not None)


def test_concurrent_city_plans_keep_every_live_window_within_the_budget():
    probe = build_city(BLOCKS, bounds=BOUNDS, config=SMALL_WINDOWS)
    with probe.leased_submap(probe.bounds) as whole:  # a window of the whole town
        budget = int(whole.max_nbytes * 1.2)
    windows = _Recorded(budget)
    city = build_city(BLOCKS, bounds=BOUNDS, config=SMALL_WINDOWS, windows=windows)
    most, stop = [0], threading.Event()

    def watch() -> None:
        while not stop.wait(0.001):
            most[0] = max(most[0], windows.alive_bytes())

    pairs = [((5, 5), (595, 395)), ((5, 395), (590, 8)), ((300, 5), (317, 395))] * 3
    watcher = threading.Thread(target=watch)
    watcher.start()
    try:
        with ThreadPoolExecutor(3) as pool:
            results = list(pool.map(lambda pair: plan_city(city, *pair), pairs))
    finally:
        stop.set()
        watcher.join(10)
    assert len(results) == len(pairs) and windows.builds > len(windows)  # some windows left
    assert 0 < most[0] <= budget  # the windows alive at any time, in use or kept
    kept = list(windows._maps.values())
    walked = sum(_array_bytes(window) for window in kept)
    # every array a window holds is counted, but the few per-obstacle ones of its world
    assert windows.nbytes <= walked <= windows.nbytes * 1.02 + 4096 * len(kept)
