"""Issue 20's store: compare-and-set updates and releases, batches all or none, the change log.

Every test runs on both stores (a SQLite file and a real redis-server, ``new_store``); the
races between processes are in test_store_races.py.
"""

from __future__ import annotations

import sqlite3
from collections.abc import Sequence
from contextlib import closing

import pytest

from service.store import (
    IntentChange,
    IntentExtent,
    IntentRecord,
    IntentUpdate,
    MapClaim,
    SQLiteStore,
    StoreUnavailableError,
    TooManyIntentsError,
)


def _intent(
    intent_id: str,
    ovn: str | None = "v1",
    box: tuple[float, float, float, float] = (0, 0, 10, 10),
    *,
    expires_at_s: float = 100.0,
    owner: str | None = None,
) -> IntentRecord:
    document = f'{{"id":"{intent_id}","ovn":"{ovn}"}}'.encode()
    return IntentRecord(intent_id, expires_at_s, document, IntentExtent(*box, 0.0), owner, ovn)


def _never(active: Sequence[IntentRecord]) -> IntentRecord | None:
    return None


def _first(active: Sequence[IntentRecord]) -> IntentRecord | None:
    return active[0] if active else None


def _never_many(candidate: IntentRecord, near: Sequence[IntentRecord]) -> IntentRecord | None:
    return None


def _first_many(candidate: IntentRecord, near: Sequence[IntentRecord]) -> IntentRecord | None:
    return near[0] if near else None


def _kinds(changes: Sequence[IntentChange]) -> list[tuple[int, str, str]]:
    return [(change.seq, change.kind, change.intent_id) for change in changes]


# --- update_intent ------------------------------------------------------------------------------


def test_an_update_with_the_current_ovn_replaces_the_record_whole(new_store):
    store = new_store()
    assert store.accept_intent("m", _intent("a", "v1", owner="ops"), _never, 0.0) is None
    moved = _intent("a", "v2", (50, 50, 60, 60), expires_at_s=200.0, owner="ops")
    assert store.update_intent("m", "a", "v1", moved, _first, 1.0) == IntentUpdate("updated", moved)
    assert new_store().active_intents("m", 150.0) == [moved]  # every field, seen by another


def test_a_stale_ovn_gets_the_stored_record_and_writes_nothing(new_store):
    store = new_store()
    stored = _intent("a", "v1", owner="ops")
    store.accept_intent("m", stored, _never, 0.0)
    update = store.update_intent("m", "a", "v0", _intent("a", "v2", (50, 50, 60, 60)), None, 1.0)
    assert update == IntentUpdate("stale", stored)
    assert store.active_intents("m", 1.0) == [stored] and store.latest_change("m") == 1


def test_an_update_of_an_absent_or_expired_intent_is_missing(new_store):
    store = new_store()
    store.accept_intent("m", _intent("a", expires_at_s=10.0), _never, 0.0)
    assert store.update_intent("m", "b", "v1", _intent("b", "v2"), None, 1.0).outcome == "missing"
    assert store.update_intent("m", "a", "v1", _intent("a", "v2"), None, 10.0) == IntentUpdate(
        "missing"
    )
    assert store.active_intents("m", 10.0) == [] and store.latest_change("m") == 1


def test_an_update_checks_the_others_but_never_itself_and_a_conflict_writes_nothing(new_store):
    store = new_store()
    other = _intent("b", "w1", (20, 0, 30, 10))
    for record in (_intent("a"), other, _intent("far", box=(500, 500, 510, 510))):
        store.accept_intent("m", record, _never, 0.0)
    seen: list[list[str]] = []

    def spy(near: Sequence[IntentRecord]) -> IntentRecord | None:
        seen.append([record.intent_id for record in near])
        return None

    grown = _intent("a", "v2", (0, 0, 25, 10))  # over its own old box and b's
    assert store.update_intent("m", "a", "v1", grown, spy, 1.0).outcome == "updated"
    assert seen == [["b"]]
    again = _intent("a", "v3", (0, 0, 26, 10))
    assert store.update_intent("m", "a", "v2", again, _first, 2.0) == IntentUpdate(
        "conflict", other
    )
    assert [r.ovn for r in store.active_intents("m", 2.0)] == ["v2", "w1", "v1"]
    unchecked = store.update_intent("m", "a", "v2", again, None, 3.0)  # no check: written
    assert unchecked == IntentUpdate("updated", again)


def test_an_intent_written_before_versions_is_updated_with_no_ovn(new_store):
    store = new_store()
    store.accept_intent("m", _intent("old", ovn=None), _never, 0.0)
    assert store.update_intent("m", "old", "v1", _intent("old", "v2"), None, 1.0).outcome == "stale"
    assert store.update_intent("m", "old", None, _intent("old", "v2"), None, 1.0).outcome == (
        "updated"
    )


def test_an_update_is_given_a_record_of_the_intent_it_updates(new_store):
    store = new_store()
    store.accept_intent("m", _intent("a"), _never, 0.0)
    with pytest.raises(ValueError, match="an update of 'a' was given a record of 'b'"):
        store.update_intent("m", "a", "v1", _intent("b", "v2"), None, 1.0)


def test_updates_keep_one_place_in_the_owners_bound(new_store):
    store = new_store()
    store.accept_intent("m", _intent("a", owner="ops"), _never, 0.0, max_owned=2)
    for version in range(2, 5):
        moved = _intent("a", f"v{version}", owner="ops")
        assert store.update_intent("m", "a", f"v{version - 1}", moved, None, 1.0).outcome == (
            "updated"
        )
    box = (50, 50, 60, 60)
    assert store.accept_intent("m", _intent("b", box=box, owner="ops"), _never, 1.0, 2) is None
    with pytest.raises(TooManyIntentsError):
        store.accept_intent("m", _intent("c", box=box, owner="ops"), _never, 1.0, max_owned=2)


# --- release_intent -----------------------------------------------------------------------------


def test_a_release_with_the_current_ovn_removes_and_returns_the_record(new_store):
    store = new_store()
    stored = _intent("a", "v1", owner="ops")
    store.accept_intent("m", stored, _never, 0.0)
    assert store.release_intent("m", "a", "v0", now_s=1.0) == IntentUpdate("stale", stored)
    assert store.active_intents("m", 1.0) == [stored]
    assert store.release_intent("m", "a", "v1", now_s=1.0) == IntentUpdate("updated", stored)
    assert store.release_intent("m", "a", "v1", now_s=1.0) == IntentUpdate("missing")
    assert store.active_intents("m", 1.0) == []


def test_a_release_without_an_ovn_removes_any_version_and_with_a_clock_not_the_expired(new_store):
    store = new_store()
    store.accept_intent("m", _intent("a", "v7"), _never, 0.0)
    store.accept_intent("m", _intent("gone", "v1", (50, 50, 60, 60), expires_at_s=5.0), _never, 0)
    assert store.release_intent("m", "a", now_s=1.0).outcome == "updated"
    assert store.release_intent("m", "gone", now_s=5.0).outcome == "missing"
    assert store.release_intent("m", "gone").outcome == "updated"  # no clock: any stored one
    assert _kinds(store.intent_changes("m", 2, 10)) == [(3, "deleted", "a"), (4, "deleted", "gone")]


# --- accept_intents -----------------------------------------------------------------------------


def _row(count: int, y: float = 0.0) -> list[IntentRecord]:
    return [_intent(f"c{i}", "v1", (20 * i, y, 20 * i + 10, y + 10)) for i in range(count)]


def test_a_batch_is_accepted_whole_and_logged_in_its_order(new_store):
    store = new_store()
    candidates = _row(5)
    assert store.accept_intents("m", candidates, _first_many, 3.0) is None
    assert new_store().active_intents("m", 3.0) == candidates
    changes = store.intent_changes("m", 0, 100)
    assert _kinds(changes) == [(i + 1, "created", f"c{i}") for i in range(5)]
    assert [c.record for c in changes] == candidates and {c.at_s for c in changes} == {3.0}
    assert store.accept_intents("m", [], _first_many, 3.0) is None
    assert store.latest_change("m") == 5


def test_a_batch_whose_third_of_five_meets_an_active_intent_writes_none(new_store):
    store = new_store()
    blocker = _intent("blocker", "b1", (40, 0, 50, 10))  # on c2's box
    store.accept_intent("m", blocker, _never, 0.0)
    assert store.accept_intents("m", _row(5), _first_many, 1.0) == (2, blocker)
    assert store.active_intents("m", 1.0) == [blocker]
    assert store.latest_change("m") == 1


def test_each_candidate_is_checked_against_the_earlier_ones_that_may_meet_it(new_store):
    store = new_store()
    seen: dict[str, list[str]] = {}

    def spy(candidate: IntentRecord, near: Sequence[IntentRecord]) -> IntentRecord | None:
        seen[candidate.intent_id] = [record.intent_id for record in near]
        return None

    store.accept_intent("m", _intent("active", "a1", (0, 0, 100, 5)), _never, 0.0)
    candidates = [*_row(3, y=10), _intent("over", "v1", (0, 0, 25, 25))]
    assert store.accept_intents("m", candidates, spy, 1.0) is None
    assert seen == {"c0": [], "c1": [], "c2": [], "over": ["active", "c0", "c1"]}
    later = _intent("late", "v1", (200, 0, 210, 10))
    clash = [later, _intent("twin", "v1", (205, 0, 215, 10))]
    assert store.accept_intents("n", clash, _first_many, 1.0) == (1, later)
    assert store.active_intents("n", 1.0) == []


def test_a_batch_counts_every_candidate_against_its_owners_bound(new_store):
    store = new_store()
    store.accept_intent("other", _intent("mine", owner="ops"), _never, 0.0)
    batch = [_intent(f"b{i}", box=(20 * i, 0, 20 * i + 5, 5), owner="ops") for i in range(3)]
    with pytest.raises(TooManyIntentsError, match="3 more would pass the most it may have"):
        store.accept_intents("m", batch, _never_many, 0.0, max_owned=3)
    assert store.active_intents("m", 0.0) == [] and store.latest_change("m") == 0
    assert store.accept_intents("m", batch[:2], _never_many, 0.0, max_owned=3) is None


# --- the change log -----------------------------------------------------------------------------


def test_every_write_is_logged_once_in_order_and_nothing_else_is(new_store):
    store = new_store()
    first, second = _intent("a", "v1"), _intent("a", "v2", (5, 5, 15, 15))
    store.accept_intent("m", first, _never, 10.0)
    store.accept_intent("m", _intent("x", box=(5, 5, 6, 6)), _first, 11.0)  # refused
    store.update_intent("m", "a", "v0", second, None, 12.0)  # stale
    store.update_intent("m", "a", "v1", second, None, 13.0)
    store.release_intent("m", "a", "v1", now_s=14.0)  # stale
    store.release_intent("m", "a", "v2", now_s=15.0)
    assert new_store().intent_changes("m", 0, 100) == [
        IntentChange(1, "created", "a", first, 10.0),
        IntentChange(2, "changed", "a", second, 13.0),
        IntentChange(3, "deleted", "a", second, 15.0),
    ]
    assert _kinds(store.intent_changes("m", 1, 1)) == [(2, "changed", "a")]
    assert store.intent_changes("m", 3, 100) == [] and store.intent_changes("m", 0, 0) == []
    assert store.latest_change("m") == 3 and store.latest_change("other") == 0


def test_the_log_keeps_the_latest_changes_and_goes_with_its_map(new_store, monkeypatch):
    monkeypatch.setattr("service.store.sqlite_intents.RETAINED_CHANGES", 3)
    monkeypatch.setattr("service.store.redis_records.RETAINED_CHANGES", 3)
    store = new_store()
    assert store.claim_map("m", b"{}", MapClaim("ops", 0.0, max_maps=1))
    store.accept_intents("m", _row(4), _never_many, 0.0)
    store.accept_intent("m", _intent("late", box=(500, 0, 510, 10), expires_at_s=10), _never, 0)
    assert [change.seq for change in store.intent_changes("m", 0, 100)] == [3, 4, 5]
    assert store.latest_change("m") == 5
    for intent_id in ("c0", "c1", "c2", "c3"):
        store.release_intent("m", intent_id)
    assert store.expire_maps(used_before_s=1.0, now_s=20.0) == ["m"]
    assert store.latest_change("m") == 0 and store.intent_changes("m", 0, 100) == []


# --- files of older versions (SQLite) -----------------------------------------------------------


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
        db.commit()  # fmt: skip
    store = SQLiteStore(path)
    old = IntentRecord("old", 1e12, b"{}", IntentExtent(0, 0, 9, 9, 0), "ops", None)
    assert store.active_intents("m", 0.0) == [old] and store.latest_change("m") == 0
    new = _intent("old", "v1", owner="ops")
    assert store.update_intent("m", "old", None, new, _first, 0.0) == IntentUpdate("updated", new)
    assert _kinds(store.intent_changes("m", 0, 10)) == [(1, "changed", "old")]
    store.close()
    assert SQLiteStore(path).active_intents("m", 0.0) == [new]  # opened again: nothing re-done


def test_a_state_file_with_a_change_log_of_another_shape_is_refused(tmp_path):
    path = tmp_path / "state.sqlite3"
    with closing(sqlite3.connect(path)) as db:
        db.execute("CREATE TABLE intent_changes (id INTEGER, what TEXT)")
        db.commit()
    with pytest.raises(StoreUnavailableError, match="a table intent_changes of another shape"):
        SQLiteStore(path)


# --- an accept checked in two steps (service.store.snapshot_checks) -----------------------------


def _rival_during_the_snapshot(rivals: Sequence[IntentRecord], other_store):
    """A check that accepts ``rivals`` through another connection while the snapshot is checked.

    It refuses a candidate with the first rival among its neighbours, and counts its calls.
    """
    calls: list[list[str]] = []

    def check(candidate: IntentRecord, near: Sequence[IntentRecord]) -> IntentRecord | None:
        calls.append([record.intent_id for record in near])
        if len(calls) == 1:  # the snapshot was read: another process commits now
            other_store.accept_intents("m", list(rivals), _never_many, 0.0)
        return next((r for r in near if r.intent_id.startswith("rival")), None)

    return check, calls


def test_an_intent_accepted_between_the_snapshot_and_the_write_is_still_checked(new_store):
    mine, theirs = new_store(), new_store()
    check, calls = _rival_during_the_snapshot([_intent("rival", box=(5, 5, 15, 15))], theirs)
    refused = mine.accept_intents("m", [_intent("mine")], check, 0.0)
    assert refused is not None and refused[1].intent_id == "rival"
    assert calls == [[], ["rival"]]  # the snapshot saw none; the changes since, only the rival
    assert [r.intent_id for r in mine.active_intents("m", 0.0)] == ["rival"]


def test_changes_since_the_snapshot_that_cannot_meet_the_candidate_are_not_checked(new_store):
    mine, theirs = new_store(), new_store()
    far = _intent("rival-far", box=(500, 500, 510, 510))
    check, calls = _rival_during_the_snapshot([far], theirs)
    assert mine.accept_intents("m", [_intent("mine")], check, 0.0) is None
    assert calls == [[]]
    assert [r.intent_id for r in mine.active_intents("m", 0.0)] == ["mine", "rival-far"]


def test_when_the_log_lost_changes_since_the_snapshot_the_whole_neighbourhood_is_checked(
    new_store, monkeypatch
):
    monkeypatch.setattr("service.store.sqlite_intents.RETAINED_CHANGES", 1)
    monkeypatch.setattr("service.store.redis_records.RETAINED_CHANGES", 1)
    mine, theirs = new_store(), new_store()
    rivals = [_intent("rival-a", box=(5, 5, 15, 15)), _intent("rival-b", box=(600, 0, 610, 9))]
    check, calls = _rival_during_the_snapshot(rivals, theirs)
    refused = mine.accept_intents("m", [_intent("mine")], check, 0.0)
    assert refused is not None and refused[1].intent_id == "rival-a"
    assert calls == [[], ["rival-a"]]  # only rival-b's change was kept: read whole again
