"""The neighbours a store hands a conflict check: exactly the active intents they may meet.

Both stores (``new_store``); the oracle is :meth:`IntentRecord.may_meet` over every stored
record. The intents last from seconds to days, so every one of Redis's start tiers holds some,
and a few have no extent (records of an older version: every candidate's neighbour).
"""

from __future__ import annotations

import random
import uuid
from collections.abc import Sequence

import redis

from service.store import IntentExtent, IntentRecord, StateStore
from service.store.redis_keys import RedisKeys
from tests.service.conftest import StoreSpec

NOW_S = 1_000.0
LASTS_S = (5.0, 300.0, 2_000.0, 9_000.0, 30_000.0, 200_000.0)  # beyond each start tier


def _random_intent(rng: random.Random, name: str) -> IntentRecord:
    x, y = rng.uniform(0, 900), rng.uniform(0, 900)
    starts = NOW_S + rng.uniform(-50_000.0, 50_000.0)
    expires = starts + rng.choice(LASTS_S) * rng.uniform(0.5, 1.0)
    extent = None if rng.random() < 0.03 else IntentExtent(x, y, x + 100, y + 100, starts)
    return IntentRecord(name, expires, name.encode(), extent)


def _seeded(store: StateStore, count: int = 300) -> list[IntentRecord]:
    rng = random.Random(7)
    stored = [_random_intent(rng, f"i{k:03d}") for k in range(count)]
    for record in stored:
        assert store.accept_intent("m", record, lambda near: None, NOW_S) is None
    return [record for record in stored if record.expires_at_s > NOW_S]


def _neighbours_of(store: StateStore, candidate: IntentRecord) -> list[str]:
    seen: list[str] = []

    def refuse_after_looking(near: Sequence[IntentRecord]) -> IntentRecord | None:
        seen[:] = [record.intent_id for record in near]
        return candidate  # refused: nothing is written, the next candidate sees the same

    store.accept_intent("m", candidate, refuse_after_looking, NOW_S)
    return sorted(seen)


def _assert_handed_what_it_may_meet(store: StateStore, active: list[IntentRecord]) -> None:
    """Of those with an extent exactly the ones it may meet; of those without, at least every
    one still active when it starts (a store may hand it those ended before too)."""
    for candidate in _candidates():
        assert candidate.extent is not None
        handed = set(_neighbours_of(store, candidate))
        boxed = {r.intent_id for r in active if r.extent is not None and r.may_meet(candidate)}
        assert {name for name in handed if name in _boxed_names(active)} == boxed
        unboxed = {r.intent_id for r in active if r.extent is None}
        assert handed - boxed <= unboxed
        starts = candidate.extent.starts_at_s
        assert {r.intent_id for r in active if r.extent is None and r.expires_at_s >= starts} <= (
            handed
        )


def _boxed_names(active: list[IntentRecord]) -> set[str]:
    return {record.intent_id for record in active if record.extent is not None}


def _candidates(count: int = 60) -> list[IntentRecord]:
    rng = random.Random(11)
    drawn = (_random_intent(rng, f"c{k:03d}") for k in range(3 * count))
    return [candidate for candidate in drawn if candidate.extent is not None][:count]


def test_a_candidate_is_handed_exactly_the_active_intents_it_may_meet(new_store):
    store = new_store()
    _assert_handed_what_it_may_meet(store, _seeded(store))


def test_redis_falls_back_to_every_extent_when_its_start_tiers_miss_an_intent(redis_url):
    """An intent written by an older version is in no start tier: the scan reads every extent."""
    spec = StoreSpec("redis", url=redis_url, prefix=f"test-{uuid.uuid4().hex}:")
    store = spec.open()
    active = _seeded(store)
    older = active[len(active) // 2]
    with redis.Redis.from_url(redis_url) as client:
        for tier in RedisKeys(spec.prefix).starts("m"):
            client.zrem(tier, older.intent_id)
    assert older.extent is not None
    met = IntentRecord("probe", older.expires_at_s, b"", older.extent)
    assert older.intent_id in _neighbours_of(store, met)
    _assert_handed_what_it_may_meet(store, active)
    store.close()


def test_intents_near_reads_exactly_what_an_accept_would_be_handed(new_store):
    store = new_store()
    active = _seeded(store)
    for candidate in _candidates(20):
        near = store.intents_near("m", candidate, NOW_S)
        assert [record.intent_id for record in near] == _neighbours_of(store, candidate)
        assert {r.intent_id for r in near} >= {r.intent_id for r in active if r.may_meet(candidate)}


def test_intents_near_a_window_over_the_whole_plane_is_every_intent_active_in_it(new_store):
    # a suggestion's read: no box, only when (a window of an hour in the 100,000 s seeded)
    store = new_store()
    active = _seeded(store)
    far = 1e15
    window = IntentRecord("", NOW_S + 3_600.0, b"", IntentExtent(-far, -far, far, far, NOW_S))
    near = {record.intent_id for record in store.intents_near("m", window, NOW_S)}
    expected = {r.intent_id for r in active if r.may_meet(window)}
    assert near == expected
    assert 0 < len(expected) < len(active)  # some, not all: the window must tell them apart


def test_intent_by_id_reads_exactly_the_active_record_of_that_id(new_store):
    # a change's or a release's read: the one record, as the whole listing has it, or None
    store = new_store()
    seeded = {record.intent_id for record in _seeded(store)}
    active = {record.intent_id: record for record in store.active_intents("m", NOW_S)}
    assert set(active) == seeded
    expired = sorted({f"i{k:03d}" for k in range(300)} - seeded)
    assert active and expired  # the seeds hold both
    for intent_id in [*sorted(active)[:20], *expired[:20], "unknown"]:
        assert store.intent_by_id("m", intent_id, NOW_S) == active.get(intent_id)
    assert new_store().intent_by_id("other-map", sorted(active)[0], NOW_S) is None
