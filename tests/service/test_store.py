"""The state store: one test module for both implementations (SQLite file and real Redis)."""

from __future__ import annotations

import socket
import sqlite3
import threading
import time
import uuid
from collections.abc import Sequence
from contextlib import closing
from pathlib import Path

import pytest
import redis

from service.store import (
    IntentExtent,
    IntentRecord,
    MapClaim,
    RedisStore,
    SQLiteStore,
    StateStore,
    StoreUnavailableError,
    TooManyIntentsError,
    open_store,
)


def _record(intent_id: str, expires_at_s: float = 1e12) -> IntentRecord:
    return IntentRecord(intent_id, expires_at_s, f'{{"id":"{intent_id}"}}'.encode())


def _never(active: Sequence[IntentRecord]) -> IntentRecord | None:
    return None


def _always(active: Sequence[IntentRecord]) -> IntentRecord | None:
    return active[0] if active else None


def _placed(
    intent_id: str, box: tuple[float, float, float, float], starts_at_s=0.0, expires_at_s=100.0
) -> IntentRecord:
    return IntentRecord(intent_id, expires_at_s, b"{}", IntentExtent(*box, starts_at_s))


def _seen_by(store: StateStore, candidate: IntentRecord) -> list[str]:
    """The ids the conflict check of an accept of ``candidate`` is given."""
    seen: list[str] = []

    def spy(active: Sequence[IntentRecord]) -> IntentRecord | None:
        seen.extend(record.intent_id for record in active)
        return None

    assert store.accept_intent("m", candidate, spy, now_s=0.0) is None
    return seen


def test_an_accept_checks_only_the_intents_whose_extent_overlaps_its_own(new_store):
    store = new_store()
    for record in (
        _placed("west", (0, 0, 10, 10)),
        _placed("east", (50, 0, 60, 10)),  # beyond in x
        _placed("north", (0, 40, 10, 50)),  # beyond in y
        _placed("corner", (15, 15, 20, 20)),  # shares the corner (15, 15)
        _placed("later", (0, 0, 10, 10), starts_at_s=151.0, expires_at_s=300.0),
        _placed("earlier", (0, 0, 10, 10), expires_at_s=49.0),  # gone before the candidate
        _placed("until", (0, 0, 10, 10), expires_at_s=50.0),  # gone as it departs
        IntentRecord("unplaced", 100.0, b"{}"),  # no extent: every candidate's neighbour
    ):
        assert store.accept_intent("m", record, _never, now_s=0.0) is None
    candidate = _placed("new", (5, 5, 15, 15), starts_at_s=50.0, expires_at_s=150.0)
    assert _seen_by(new_store(), candidate) == ["corner", "unplaced", "until", "west"]
    unplaced = IntentRecord("anywhere", 150.0, b"{}")  # without an extent: it sees every one
    assert len(_seen_by(store, unplaced)) == 9
    assert store.release_intent("m", "west").outcome == "updated" and "west" not in _seen_by(
        store, _placed("b", (0, 0, 1, 1))
    )


def test_a_state_file_of_the_version_before_extents_gains_them_and_keeps_its_intents(tmp_path):
    path = tmp_path / "state.sqlite3"
    with sqlite3.connect(path) as db:  # the schema before extents and owners
        db.execute("CREATE TABLE intents (map_id TEXT NOT NULL, intent_id TEXT NOT NULL,"
                   " expires_at_s REAL NOT NULL, document BLOB NOT NULL,"
                   " PRIMARY KEY (map_id, intent_id))")  # fmt: skip
        db.execute("INSERT INTO intents VALUES ('m', 'old', 1e12, x'7b7d')")
    store = SQLiteStore(path)
    assert _seen_by(store, _placed("new", (0, 0, 1, 1))) == ["old"]  # no extent: a neighbour
    assert _seen_by(store, _placed("far", (90, 90, 99, 99))) == ["old"]
    assert [r.intent_id for r in store.active_intents("m", 0.0)] == ["far", "new", "old"]
    store.close()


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
        store.accept_intent("flown", _record("i", expires_at_s=1000.0), _never, now_s=0.0) is None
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
    assert store.accept_intent("m", _owned("a", "ops", 50.0), _never, 0.0, max_owned=2) is None
    assert store.accept_intent("n", _owned("b", "ops"), _never, 0.0, max_owned=2) is None
    with pytest.raises(TooManyIntentsError):
        new_store().accept_intent("m", _owned("c", "ops"), _never, 0.0, max_owned=2)
    assert store.accept_intent("m", _owned("c", "partner"), _never, 0.0, max_owned=2) is None
    assert store.accept_intent("m", _owned("d", None), _never, 0.0, max_owned=2) is None
    assert store.accept_intent("m", _owned("e", "ops"), _never, 60.0, max_owned=2) is None  # a gone
    assert store.release_intent("n", "b").outcome == "updated"
    assert store.accept_intent("m", _owned("f", "ops"), _never, 60.0, max_owned=2) is None
    with pytest.raises(TooManyIntentsError):
        store.accept_intent("n", _owned("g", "ops"), _never, 60.0, max_owned=2)
    assert [r.intent_id for r in store.active_intents("m", 60.0)] == ["c", "d", "e", "f"]


def test_maps_round_trip_and_stay_first_written(new_store):
    store = new_store()
    assert store.get_map("a" * 64) is None
    assert store.claim_map("a" * 64, b'{"bounds":[0,0,1,1]}', MapClaim("ops", 0.0, 5))
    assert store.claim_map("a" * 64, b"ignored: content ids never change", MapClaim("b", 1.0, 5))
    assert new_store().get_map("a" * 64) == b'{"bounds":[0,0,1,1]}'


def test_accept_list_release(new_store):
    store = new_store()
    assert store.accept_intent("m", _record("b"), _never, now_s=0.0) is None
    assert store.accept_intent("m", _record("a"), _never, now_s=0.0) is None
    assert store.accept_intent("other", _record("c"), _never, now_s=0.0) is None
    assert [r.intent_id for r in new_store().active_intents("m", 0.0)] == ["a", "b"]
    assert store.active_intents("m", 0.0)[0] == _record("a")
    assert store.release_intent("m", "a").outcome == "updated"
    assert store.release_intent("m", "a").outcome == "missing"
    assert [r.intent_id for r in store.active_intents("m", 0.0)] == ["b"]
    assert [r.intent_id for r in store.active_intents("other", 0.0)] == ["c"]


def test_a_conflict_is_named_and_nothing_is_written(new_store):
    store = new_store()
    store.accept_intent("m", _record("first"), _never, now_s=0.0)
    seen: list[list[str]] = []

    def conflict(active: Sequence[IntentRecord]) -> IntentRecord | None:
        seen.append([r.intent_id for r in active])
        return active[0]

    assert store.accept_intent("m", _record("second"), conflict, now_s=0.0) == _record("first")
    assert seen == [["first"]]
    assert [r.intent_id for r in store.active_intents("m", 0.0)] == ["first"]


def test_expired_intents_are_gone_and_never_conflict(new_store):
    store = new_store()
    store.accept_intent("m", _record("old", expires_at_s=100.0), _never, now_s=0.0)
    store.accept_intent("m", _record("new", expires_at_s=300.0), _never, now_s=0.0)
    assert [r.intent_id for r in store.active_intents("m", 99.0)] == ["new", "old"]
    assert [r.intent_id for r in store.active_intents("m", 100.0)] == ["new"]
    assert store.accept_intent("m", _record("late"), _always, now_s=400.0) is None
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
        if stores[index].accept_intent("m", _record(f"i{index:02d}"), check, now_s=0.0) is None:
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
        store.accept_intent("m", _record("x"), _never, now_s=0.0)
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
    store.accept_intent("m", _record("good"), _never, now_s=0.0)
    records = {r.intent_id: r for r in store.active_intents("m", 0.0)}
    assert records["by-hand"].document == b"text, not a blob"
    assert records["7"].document == b"42" and records["good"] == _record("good")
    store.close()


def test_redis_entries_written_by_hand_are_read_without_failing(redis_url):
    store = RedisStore(redis_url, prefix=f"test-{uuid.uuid4().hex}:")
    raw = redis.Redis.from_url(redis_url)
    raw.hset(f"{store.prefix}intents:m", b"\xff\xfe", b"\x00garbage")
    raw.zadd(f"{store.prefix}expiry:m", {b"\xff\xfe": 1e12})
    store.accept_intent("m", _record("good"), _never, now_s=0.0)
    records = store.active_intents("m", 0.0)
    assert [r.document for r in records] == [_record("good").document, b"\x00garbage"]
    raw.close()
    store.close()


# --- the SQLite file removed, replaced or not a store of ours ---------------------------------


def _rows(path: Path) -> list[tuple[object, ...]]:
    """The intents the file itself holds (its -wal, if any, is not read, nor written into)."""
    with closing(sqlite3.connect(f"file:{path}?immutable=1", uri=True)) as db:
        return db.execute("SELECT * FROM intents").fetchall()


def test_a_removed_state_file_is_refused_and_never_made_again(tmp_path):
    path = tmp_path / "state.sqlite3"
    store = SQLiteStore(path)
    store.accept_intent("m", _record("before"), _never, now_s=0.0)
    path.unlink()
    for call in (
        lambda: store.accept_intent("m", _record("after"), _never, now_s=0.0),
        lambda: store.active_intents("m", 0.0),
        lambda: store.claim_map("a" * 64, b"{}", MapClaim("ops", 0.0, max_maps=5)),
        lambda: store.touch_map("a" * 64, 0.0),
        lambda: store.expire_maps(0.0, 0.0),
        lambda: store.get_map("a" * 64),
        lambda: store.release_intent("m", "before"),
        store.ping,
    ):
        with pytest.raises(StoreUnavailableError, match="state.sqlite3 was removed"):
            call()
    assert not path.exists()
    store.close()


def test_a_replaced_state_file_is_refused_and_the_new_one_not_written(tmp_path):
    path, other = tmp_path / "state.sqlite3", tmp_path / "other.sqlite3"
    store = SQLiteStore(path)
    store.accept_intent("m", _record("before"), _never, now_s=0.0)
    replacement = SQLiteStore(other)
    replacement.accept_intent("m", _record("theirs"), _never, now_s=0.0)
    replacement.close()
    other.replace(path)
    with pytest.raises(StoreUnavailableError, match="state.sqlite3 was replaced"):
        store.accept_intent("m", _record("after"), _never, now_s=0.0)
    with pytest.raises(StoreUnavailableError, match="was replaced"):
        store.active_intents("m", 0.0)
    store.close()
    assert [row[1] for row in _rows(path)] == ["theirs"]
    assert b"after" not in (tmp_path / "state.sqlite3-wal").read_bytes()  # nor in its own log


def test_a_worker_left_on_a_removed_file_refuses_while_the_restarted_one_serves(tmp_path):
    """The issue's two workers: the file removed, one worker restarted on a new file."""
    path = tmp_path / "state.sqlite3"
    old = SQLiteStore(path)
    old.accept_intent("m", _record("old"), _never, now_s=0.0)
    path.unlink()  # its -wal and -shm stay: the old worker still has them open
    restarted = SQLiteStore(path)
    assert restarted.active_intents("m", 0.0) == []  # a new file, nothing of the removed one's
    assert restarted.accept_intent("m", _record("new"), _always, now_s=0.0) is None
    with pytest.raises(StoreUnavailableError, match="restart every worker against one file"):
        old.accept_intent("m", _record("split"), _never, now_s=0.0)
    with pytest.raises(StoreUnavailableError):
        old.active_intents("m", 0.0)
    assert (tmp_path / "state.sqlite3-wal.orphaned").exists()  # the removed file's log, aside
    old.close()  # closing it touches nothing of the new file's (SQLite sees the file moved)
    restarted.close()
    assert [r.intent_id for r in SQLiteStore(path).active_intents("m", 0.0)] == ["new"]


def test_a_state_file_that_is_not_a_database_is_refused_untouched(tmp_path):
    path = tmp_path / "state.sqlite3"
    garbage = bytes(range(256)) * 64
    path.write_bytes(garbage)
    with pytest.raises(StoreUnavailableError, match="state.sqlite3 is not a SQLite database"):
        SQLiteStore(path)
    store = open_store(tmp_path, None)  # the service starts on it: a store that says why
    with pytest.raises(StoreUnavailableError, match="is not a SQLite database"):
        store.ping()
    with pytest.raises(StoreUnavailableError, match="is not a SQLite database"):
        store.accept_intent("m", _record("x"), _never, now_s=0.0)
    assert path.read_bytes() == garbage
    assert sorted(p.name for p in tmp_path.iterdir()) == ["state.sqlite3", "state.sqlite3.lock"]


def test_a_state_file_with_tables_of_another_shape_is_refused_untouched(tmp_path):
    path = tmp_path / "state.sqlite3"
    with closing(sqlite3.connect(path)) as db:
        db.execute("CREATE TABLE intents (id INTEGER, body TEXT)")
        db.commit()
    with pytest.raises(StoreUnavailableError, match="a table intents of another shape"):
        SQLiteStore(path)
    with closing(sqlite3.connect(path)) as db:
        tables = [row[0] for row in db.execute("SELECT name FROM sqlite_master")]
        assert db.execute("PRAGMA journal_mode").fetchone() == ("delete",)
    assert tables == ["intents"]
