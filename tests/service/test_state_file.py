"""The SQLite state file: files of older versions upgraded, files removed, replaced or not ours.

A file of an older version gains what it lacks when it is opened and keeps its intents; a file
removed or replaced while serving, not a SQLite database, or holding tables of another shape
is refused with a store error that says why, and left untouched.
"""

from __future__ import annotations

import sqlite3
from contextlib import closing
from pathlib import Path

import pytest

from service.store import (
    IntentExtent,
    IntentRecord,
    IntentUpdate,
    MapClaim,
    SQLiteStore,
    StoreUnavailableError,
    open_store,
)
from tests.service.store_records import (
    first_active,
    intent_of,
    kinds,
    never,
    placed,
    record_of,
    seen_by,
)


def test_a_state_file_of_the_version_before_extents_gains_them_and_keeps_its_intents(tmp_path):
    path = tmp_path / "state.sqlite3"
    with sqlite3.connect(path) as db:  # the schema before extents and owners
        db.execute(
            "CREATE TABLE intents (map_id TEXT NOT NULL, intent_id TEXT NOT NULL,"
            " expires_at_s REAL NOT NULL, document BLOB NOT NULL,"
            " PRIMARY KEY (map_id, intent_id))"
        )
        db.execute("INSERT INTO intents VALUES ('m', 'old', 1e12, x'7b7d')")
    store = SQLiteStore(path)
    assert seen_by(store, placed("new", (0, 0, 1, 1))) == ["old"]  # no extent: a neighbour
    assert seen_by(store, placed("far", (90, 90, 99, 99))) == ["old"]
    assert [r.intent_id for r in store.active_intents("m", 0.0)] == ["far", "new", "old"]
    store.close()


def test_a_state_file_of_the_version_before_ovns_opens_and_its_intents_take_versions(tmp_path):
    path = tmp_path / "state.sqlite3"
    with closing(sqlite3.connect(path)) as db:  # the schema of the version before this one
        db.execute(
            "CREATE TABLE maps (map_id TEXT PRIMARY KEY, document BLOB NOT NULL, last_used_s REAL)"
        )
        db.execute(
            "CREATE TABLE intents (map_id TEXT NOT NULL, intent_id TEXT NOT NULL,"
            " expires_at_s REAL NOT NULL, document BLOB NOT NULL, min_x REAL, min_y REAL,"
            " max_x REAL, max_y REAL, starts_at_s REAL, owner TEXT,"
            " PRIMARY KEY (map_id, intent_id))"
        )
        db.execute(
            "CREATE TABLE map_claims (tenant TEXT NOT NULL, map_id TEXT NOT NULL,"
            " PRIMARY KEY (tenant, map_id))"
        )
        db.execute("INSERT INTO intents VALUES ('m', 'old', 1e12, x'7b7d', 0, 0, 9, 9, 0, 'ops')")
        db.commit()
    store = SQLiteStore(path)
    old = IntentRecord("old", 1e12, b"{}", IntentExtent(0, 0, 9, 9, 0), "ops", None)
    assert store.active_intents("m", 0.0) == [old] and store.latest_change("m") == 0
    new = intent_of("old", "v1", owner="ops")
    assert store.update_intent("m", "old", None, new, first_active, 0.0) == IntentUpdate(
        "updated", new
    )
    assert kinds(store.intent_changes("m", 0, 10)) == [(1, "changed", "old")]
    store.close()
    assert SQLiteStore(path).active_intents("m", 0.0) == [new]  # opened again: nothing re-done


def test_a_state_file_with_a_change_log_of_another_shape_is_refused(tmp_path):
    path = tmp_path / "state.sqlite3"
    with closing(sqlite3.connect(path)) as db:
        db.execute("CREATE TABLE intent_changes (id INTEGER, what TEXT)")
        db.commit()
    with pytest.raises(StoreUnavailableError, match="a table intent_changes of another shape"):
        SQLiteStore(path)


def _rows(path: Path) -> list[tuple[object, ...]]:
    """The intents the file itself holds (its -wal, if any, is not read, nor written into)."""
    with closing(sqlite3.connect(f"file:{path}?immutable=1", uri=True)) as db:
        return db.execute("SELECT * FROM intents").fetchall()


def test_a_removed_state_file_is_refused_and_never_made_again(tmp_path):
    path = tmp_path / "state.sqlite3"
    store = SQLiteStore(path)
    store.accept_intent("m", record_of("before"), never, now_s=0.0)
    path.unlink()
    for call in (
        lambda: store.accept_intent("m", record_of("after"), never, now_s=0.0),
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
    store.accept_intent("m", record_of("before"), never, now_s=0.0)
    replacement = SQLiteStore(other)
    replacement.accept_intent("m", record_of("theirs"), never, now_s=0.0)
    replacement.close()
    other.replace(path)
    with pytest.raises(StoreUnavailableError, match="state.sqlite3 was replaced"):
        store.accept_intent("m", record_of("after"), never, now_s=0.0)
    with pytest.raises(StoreUnavailableError, match="was replaced"):
        store.active_intents("m", 0.0)
    store.close()
    assert [row[1] for row in _rows(path)] == ["theirs"]
    assert b"after" not in (tmp_path / "state.sqlite3-wal").read_bytes()  # nor in its own log


def test_a_worker_left_on_a_removed_file_refuses_while_the_restarted_one_serves(tmp_path):
    """The issue's two workers: the file removed, one worker restarted on a new file."""
    path = tmp_path / "state.sqlite3"
    old = SQLiteStore(path)
    old.accept_intent("m", record_of("old"), never, now_s=0.0)
    path.unlink()  # its -wal and -shm stay: the old worker still has them open
    restarted = SQLiteStore(path)
    assert restarted.active_intents("m", 0.0) == []  # a new file, nothing of the removed one's
    assert restarted.accept_intent("m", record_of("new"), first_active, now_s=0.0) is None
    with pytest.raises(StoreUnavailableError, match="restart every worker against one file"):
        old.accept_intent("m", record_of("split"), never, now_s=0.0)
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
        store.accept_intent("m", record_of("x"), never, now_s=0.0)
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
