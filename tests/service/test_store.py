"""The state store: one test module for both implementations (SQLite file and real Redis).

Maps, claims and their expiry, accepts and their neighbours, owners' bounds, races between
connections, the store the settings choose. The SQLite file itself (older versions, removed,
replaced, not ours) is test_state_file.py's; updates, releases, batches and the change log are
test_store_intents.py's.
"""

from __future__ import annotations

import socket
import sqlite3
import threading
import time
import uuid
from collections.abc import Sequence

import pytest
import redis

from service.store import (
    IntentRecord,
    MapClaim,
    RedisStore,
    SQLiteStore,
    StoreUnavailableError,
    TooManyIntentsError,
    open_store,
)
from tests.service.store_records import first_active, never, placed, record_of, seen_by


def test_an_accept_checks_only_the_intents_whose_extent_overlaps_its_own(new_store):
    store = new_store()
    for record in (
        placed("west", (0, 0, 10, 10)),
        placed("east", (50, 0, 60, 10)),  # beyond in x
        placed("north", (0, 40, 10, 50)),  # beyond in y
        placed("corner", (15, 15, 20, 20)),  # shares the corner (15, 15)
        placed("later", (0, 0, 10, 10), starts_at_s=151.0, expires_at_s=300.0),
        placed("earlier", (0, 0, 10, 10), expires_at_s=49.0),  # gone before the candidate
        placed("until", (0, 0, 10, 10), expires_at_s=50.0),  # gone as it departs
        IntentRecord("unplaced", 100.0, b"{}"),  # no extent: every candidate's neighbour
    ):
        assert store.accept_intent("m", record, never, now_s=0.0) is None
    candidate = placed("new", (5, 5, 15, 15), starts_at_s=50.0, expires_at_s=150.0)
    assert seen_by(new_store(), candidate) == ["corner", "unplaced", "until", "west"]
    unplaced = IntentRecord("anywhere", 150.0, b"{}")  # without an extent: it sees every one
    assert len(seen_by(store, unplaced)) == 9
    assert store.release_intent("m", "west").outcome == "updated" and "west" not in seen_by(
        store, placed("b", (0, 0, 1, 1))
    )


def test_a_tenant_claims_at_most_its_bound_of_maps_even_when_claims_race(new_store):
    store = new_store()
    assert store.claim_map("a", b"A", MapClaim("ops", 0.0, max_maps=2))
    assert store.claim_map("b", b"B", MapClaim("ops", 0.0, max_maps=2))
    assert not store.claim_map("c", b"C", MapClaim("ops", 0.0, max_maps=2))
    assert store.get_map("c") is None  # a refused claim keeps nothing
    assert store.claim_map("a", b"A", MapClaim("ops", 5.0, max_maps=2))  # its own: used again
    assert store.claim_map("c", b"C", MapClaim("partner", 0.0, max_maps=2))  # another's bound
    stores, won = [new_store() for _ in range(6)], []
    start = threading.Barrier(len(stores))

    def claim(index: int) -> None:
        start.wait()
        if stores[index].claim_map(f"race-{index}", b"R", MapClaim("racer", 0.0, max_maps=3)):
            won.append(index)

    threads = [threading.Thread(target=claim, args=(i,)) for i in range(len(stores))]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert len(won) == 3


def test_idle_maps_expire_unless_used_since_or_holding_an_active_intent(new_store):
    store = new_store()
    for map_id, at in (("touched", 0.0), ("idle", 50.0), ("flown", 0.0), ("fresh", 70.0)):
        assert store.claim_map(map_id, map_id.encode(), MapClaim("ops", at, max_maps=4))
    assert store.touch_map("touched", 80.0)
    assert (
        store.accept_intent("flown", record_of("i", expires_at_s=1000.0), never, now_s=0.0) is None
    )
    assert store.expire_maps(used_before_s=60.0, now_s=100.0) == ["idle"]
    assert store.get_map("idle") is None and not store.touch_map("idle", 101.0)
    assert store.get_map("flown") == b"flown" and store.get_map("touched") == b"touched"
    assert store.claim_map("new", b"N", MapClaim("ops", 101.0, max_maps=4))  # its place is free
    assert store.expire_maps(used_before_s=60.0, now_s=1000.0) == ["flown"]  # intent expired


def _owned(intent_id: str, owner: str | None, expires_at_s: float = 100.0) -> IntentRecord:
    return IntentRecord(intent_id, expires_at_s, b"{}", owner=owner)


def test_an_owner_has_at_most_its_bound_of_active_intents_on_every_map(new_store):
    store = new_store()
    assert store.accept_intent("m", _owned("a", "ops", 50.0), never, 0.0, max_owned=2) is None
    assert store.accept_intent("n", _owned("b", "ops"), never, 0.0, max_owned=2) is None
    with pytest.raises(TooManyIntentsError):
        new_store().accept_intent("m", _owned("c", "ops"), never, 0.0, max_owned=2)
    assert store.accept_intent("m", _owned("c", "partner"), never, 0.0, max_owned=2) is None
    assert store.accept_intent("m", _owned("d", None), never, 0.0, max_owned=2) is None
    assert store.accept_intent("m", _owned("e", "ops"), never, 60.0, max_owned=2) is None  # a gone
    assert store.release_intent("n", "b").outcome == "updated"
    assert store.accept_intent("m", _owned("f", "ops"), never, 60.0, max_owned=2) is None
    with pytest.raises(TooManyIntentsError):
        store.accept_intent("n", _owned("g", "ops"), never, 60.0, max_owned=2)
    assert [r.intent_id for r in store.active_intents("m", 60.0)] == ["c", "d", "e", "f"]


def test_maps_round_trip_and_stay_first_written(new_store):
    store = new_store()
    assert store.get_map("a" * 64) is None
    assert store.claim_map("a" * 64, b'{"bounds":[0,0,1,1]}', MapClaim("ops", 0.0, 5))
    assert store.claim_map("a" * 64, b"ignored: content ids never change", MapClaim("b", 1.0, 5))
    assert new_store().get_map("a" * 64) == b'{"bounds":[0,0,1,1]}'


def test_accept_list_release(new_store):
    store = new_store()
    assert store.accept_intent("m", record_of("b"), never, now_s=0.0) is None
    assert store.accept_intent("m", record_of("a"), never, now_s=0.0) is None
    assert store.accept_intent("other", record_of("c"), never, now_s=0.0) is None
    assert [r.intent_id for r in new_store().active_intents("m", 0.0)] == ["a", "b"]
    assert store.active_intents("m", 0.0)[0] == record_of("a")
    assert store.release_intent("m", "a").outcome == "updated"
    assert store.release_intent("m", "a").outcome == "missing"
    assert [r.intent_id for r in store.active_intents("m", 0.0)] == ["b"]
    assert [r.intent_id for r in store.active_intents("other", 0.0)] == ["c"]


def test_a_conflict_is_named_and_nothing_is_written(new_store):
    store = new_store()
    store.accept_intent("m", record_of("first"), never, now_s=0.0)
    seen: list[list[str]] = []

    def conflict(active: Sequence[IntentRecord]) -> IntentRecord | None:
        seen.append([r.intent_id for r in active])
        return active[0]

    assert store.accept_intent("m", record_of("second"), conflict, now_s=0.0) == record_of("first")
    assert seen == [["first"]]
    assert [r.intent_id for r in store.active_intents("m", 0.0)] == ["first"]


def test_expired_intents_are_gone_and_never_conflict(new_store):
    store = new_store()
    store.accept_intent("m", record_of("old", expires_at_s=100.0), never, now_s=0.0)
    store.accept_intent("m", record_of("new", expires_at_s=300.0), never, now_s=0.0)
    assert [r.intent_id for r in store.active_intents("m", 99.0)] == ["new", "old"]
    assert [r.intent_id for r in store.active_intents("m", 100.0)] == ["new"]
    assert store.accept_intent("m", record_of("late"), first_active, now_s=400.0) is None
    assert [r.intent_id for r in store.active_intents("m", 0.0)] == ["late"]


@pytest.mark.parametrize(("conflicting", "expected"), [(True, 1), (False, 12)])
def test_racing_accepts_are_atomic(new_store, conflicting, expected):
    """12 connections accept at once; a slow check widens the race window."""
    stores = [new_store() for _ in range(12)]
    barrier = threading.Barrier(len(stores))
    won: list[str] = []

    def check(active: Sequence[IntentRecord]) -> IntentRecord | None:
        time.sleep(0.01)
        return active[0] if conflicting and active else None

    def accept(index: int) -> None:
        barrier.wait()
        if stores[index].accept_intent("m", record_of(f"i{index:02d}"), check, now_s=0.0) is None:
            won.append(f"i{index:02d}")

    threads = [threading.Thread(target=accept, args=(i,)) for i in range(len(stores))]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(timeout=60)
    assert len(won) == expected
    assert sorted(won) == [r.intent_id for r in stores[0].active_intents("m", 0.0)]


def test_open_store_follows_the_settings(tmp_path, redis_url):
    embedded = open_store(tmp_path, None)
    shared = open_store(tmp_path, redis_url)
    try:
        assert isinstance(embedded, SQLiteStore) and embedded.path.parent == tmp_path
        assert isinstance(shared, RedisStore)
        shared.ping()
        embedded.ping()
    finally:
        embedded.close()
        shared.close()


def test_unreachable_stores_raise_a_typed_error(tmp_path):
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    with pytest.raises(StoreUnavailableError):
        SQLiteStore(blocker / "state.sqlite3")
    store = RedisStore(f"redis://127.0.0.1:{_closed_port()}/0")
    with pytest.raises(StoreUnavailableError):
        store.ping()
    with pytest.raises(StoreUnavailableError):
        store.accept_intent("m", record_of("x"), never, now_s=0.0)
    store.close()


def _closed_port() -> int:
    """A loopback port that nothing listens on (bound, then released)."""
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


def test_sqlite_rows_written_by_hand_are_read_without_failing(tmp_path):
    """A row of any SQLite type comes back as a record; the service's reader judges it."""
    store = SQLiteStore(tmp_path / "state.sqlite3")
    with sqlite3.connect(store.path) as db:
        columns = "intents (map_id, intent_id, expires_at_s, document)"
        db.execute(f"INSERT INTO {columns} VALUES ('m', 'by-hand', 'later', 'text, not a blob')")
        db.execute(f"INSERT INTO {columns} VALUES ('m', 7, 1e12, 42)")
    store.accept_intent("m", record_of("good"), never, now_s=0.0)
    records = {r.intent_id: r for r in store.active_intents("m", 0.0)}
    assert records["by-hand"].document == b"text, not a blob"
    assert records["7"].document == b"42" and records["good"] == record_of("good")
    store.close()


def test_redis_entries_written_by_hand_are_read_without_failing(redis_url):
    store = RedisStore(redis_url, prefix=f"test-{uuid.uuid4().hex}:")
    raw = redis.Redis.from_url(redis_url)
    raw.hset(f"{store.prefix}intents:m", b"\xff\xfe", b"\x00garbage")
    raw.zadd(f"{store.prefix}expiry:m", {b"\xff\xfe": 1e12})
    store.accept_intent("m", record_of("good"), never, now_s=0.0)
    records = store.active_intents("m", 0.0)
    assert [r.document for r in records] == [record_of("good").document, b"\x00garbage"]
    raw.close()
    store.close()


def test_a_kept_suggestion_is_read_by_every_connection_until_it_expires(new_store):
    store, other = new_store(), new_store()
    now = time.time()  # Redis expires a suggestion by its own clock
    assert store.read_suggestion("s1", now) is None  # never kept
    store.keep_suggestion("s1", b'{"state": "planning"}', now + 60.0, now)
    assert other.read_suggestion("s1", now) == b'{"state": "planning"}'
    store.keep_suggestion("s1", b'{"state": "planned"}', now + 60.0, now)  # replaced
    assert other.read_suggestion("s1", now + 1.0) == b'{"state": "planned"}'
    store.keep_suggestion("s2", b"{}", now + 0.2, now)
    time.sleep(0.3)
    assert other.read_suggestion("s2", time.time()) is None  # expired
    assert other.read_suggestion("s1", time.time()) == b'{"state": "planned"}'
