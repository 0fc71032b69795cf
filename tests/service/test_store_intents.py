"""Issue 20's store: compare-and-set updates and releases, batches all or none, the change log.

Every test runs on both stores (a SQLite file and a real redis-server, ``new_store``); the
races between processes are in test_store_races.py, an accept checked in two steps in
test_store_snapshots.py.
"""

from __future__ import annotations

from collections.abc import Sequence

import pytest

from service.store import IntentChange, IntentRecord, IntentUpdate, MapClaim, TooManyIntentsError
from tests.service.store_records import (
    first_active,
    first_near,
    intent_of,
    kinds,
    never,
    never_many,
)

# --- update_intent ------------------------------------------------------------------------------


def test_an_update_with_the_current_ovn_replaces_the_record_whole(new_store):
    store = new_store()
    assert store.accept_intent("m", intent_of("a", "v1", owner="ops"), never, 0.0) is None
    moved = intent_of("a", "v2", (50, 50, 60, 60), expires_at_s=200.0, owner="ops")
    assert store.update_intent("m", "a", "v1", moved, first_active, 1.0) == IntentUpdate(
        "updated", moved
    )
    assert new_store().active_intents("m", 150.0) == [moved]  # every field, seen by another


def test_a_stale_ovn_gets_the_stored_record_and_writes_nothing(new_store):
    store = new_store()
    stored = intent_of("a", "v1", owner="ops")
    store.accept_intent("m", stored, never, 0.0)
    update = store.update_intent("m", "a", "v0", intent_of("a", "v2", (50, 50, 60, 60)), None, 1.0)
    assert update == IntentUpdate("stale", stored)
    assert store.active_intents("m", 1.0) == [stored] and store.latest_change("m") == 1


def test_an_update_of_an_absent_or_expired_intent_is_missing(new_store):
    store = new_store()
    store.accept_intent("m", intent_of("a", expires_at_s=10.0), never, 0.0)
    assert store.update_intent("m", "b", "v1", intent_of("b", "v2"), None, 1.0).outcome == "missing"
    assert store.update_intent("m", "a", "v1", intent_of("a", "v2"), None, 10.0) == IntentUpdate(
        "missing"
    )
    assert store.active_intents("m", 10.0) == [] and store.latest_change("m") == 1


def test_an_update_checks_the_others_but_never_itself_and_a_conflict_writes_nothing(new_store):
    store = new_store()
    other = intent_of("b", "w1", (20, 0, 30, 10))
    for record in (intent_of("a"), other, intent_of("far", box=(500, 500, 510, 510))):
        store.accept_intent("m", record, never, 0.0)
    seen: list[list[str]] = []

    def spy(near: Sequence[IntentRecord]) -> IntentRecord | None:
        seen.append([record.intent_id for record in near])
        return None

    grown = intent_of("a", "v2", (0, 0, 25, 10))  # over its own old box and b's
    assert store.update_intent("m", "a", "v1", grown, spy, 1.0).outcome == "updated"
    assert seen == [["b"]]
    again = intent_of("a", "v3", (0, 0, 26, 10))
    assert store.update_intent("m", "a", "v2", again, first_active, 2.0) == IntentUpdate(
        "conflict", other
    )
    assert [r.ovn for r in store.active_intents("m", 2.0)] == ["v2", "w1", "v1"]
    unchecked = store.update_intent("m", "a", "v2", again, None, 3.0)  # no check: written
    assert unchecked == IntentUpdate("updated", again)


def test_an_intent_written_before_versions_is_updated_with_no_ovn(new_store):
    store = new_store()
    store.accept_intent("m", intent_of("old", ovn=None), never, 0.0)
    assert (
        store.update_intent("m", "old", "v1", intent_of("old", "v2"), None, 1.0).outcome == "stale"
    )
    assert store.update_intent("m", "old", None, intent_of("old", "v2"), None, 1.0).outcome == (
        "updated"
    )


def test_an_update_is_given_a_record_of_the_intent_it_updates(new_store):
    store = new_store()
    store.accept_intent("m", intent_of("a"), never, 0.0)
    with pytest.raises(ValueError, match="an update of 'a' was given a record of 'b'"):
        store.update_intent("m", "a", "v1", intent_of("b", "v2"), None, 1.0)


def test_updates_keep_one_place_in_the_owners_bound(new_store):
    store = new_store()
    store.accept_intent("m", intent_of("a", owner="ops"), never, 0.0, max_owned=2)
    for version in range(2, 5):
        moved = intent_of("a", f"v{version}", owner="ops")
        assert store.update_intent("m", "a", f"v{version - 1}", moved, None, 1.0).outcome == (
            "updated"
        )
    box = (50, 50, 60, 60)
    assert store.accept_intent("m", intent_of("b", box=box, owner="ops"), never, 1.0, 2) is None
    with pytest.raises(TooManyIntentsError):
        store.accept_intent("m", intent_of("c", box=box, owner="ops"), never, 1.0, max_owned=2)


# --- release_intent -----------------------------------------------------------------------------


def test_a_release_with_the_current_ovn_removes_and_returns_the_record(new_store):
    store = new_store()
    stored = intent_of("a", "v1", owner="ops")
    store.accept_intent("m", stored, never, 0.0)
    assert store.release_intent("m", "a", "v0", now_s=1.0) == IntentUpdate("stale", stored)
    assert store.active_intents("m", 1.0) == [stored]
    assert store.release_intent("m", "a", "v1", now_s=1.0) == IntentUpdate("updated", stored)
    assert store.release_intent("m", "a", "v1", now_s=1.0) == IntentUpdate("missing")
    assert store.active_intents("m", 1.0) == []


def test_a_release_without_an_ovn_removes_any_version_and_with_a_clock_not_the_expired(new_store):
    store = new_store()
    store.accept_intent("m", intent_of("a", "v7"), never, 0.0)
    store.accept_intent("m", intent_of("gone", "v1", (50, 50, 60, 60), expires_at_s=5.0), never, 0)
    assert store.release_intent("m", "a", now_s=1.0).outcome == "updated"
    assert store.release_intent("m", "gone", now_s=5.0).outcome == "missing"
    assert store.release_intent("m", "gone").outcome == "updated"  # no clock: any stored one
    assert kinds(store.intent_changes("m", 2, 10)) == [(3, "deleted", "a"), (4, "deleted", "gone")]


# --- accept_intents -----------------------------------------------------------------------------


def _row(count: int, y: float = 0.0) -> list[IntentRecord]:
    return [intent_of(f"c{i}", "v1", (20 * i, y, 20 * i + 10, y + 10)) for i in range(count)]


def test_a_batch_is_accepted_whole_and_logged_in_its_order(new_store):
    store = new_store()
    candidates = _row(5)
    assert store.accept_intents("m", candidates, first_near, 3.0) is None
    assert new_store().active_intents("m", 3.0) == candidates
    changes = store.intent_changes("m", 0, 100)
    assert kinds(changes) == [(i + 1, "created", f"c{i}") for i in range(5)]
    assert [c.record for c in changes] == candidates and {c.at_s for c in changes} == {3.0}
    assert store.accept_intents("m", [], first_near, 3.0) is None
    assert store.latest_change("m") == 5


def test_a_batch_whose_third_of_five_meets_an_active_intent_writes_none(new_store):
    store = new_store()
    blocker = intent_of("blocker", "b1", (40, 0, 50, 10))  # on c2's box
    store.accept_intent("m", blocker, never, 0.0)
    assert store.accept_intents("m", _row(5), first_near, 1.0) == (2, blocker)
    assert store.active_intents("m", 1.0) == [blocker]
    assert store.latest_change("m") == 1


def test_each_candidate_is_checked_against_the_earlier_ones_that_may_meet_it(new_store):
    store = new_store()
    seen: dict[str, list[str]] = {}

    def spy(candidate: IntentRecord, near: Sequence[IntentRecord]) -> IntentRecord | None:
        seen[candidate.intent_id] = [record.intent_id for record in near]
        return None

    store.accept_intent("m", intent_of("active", "a1", (0, 0, 100, 5)), never, 0.0)
    candidates = [*_row(3, y=10), intent_of("over", "v1", (0, 0, 25, 25))]
    assert store.accept_intents("m", candidates, spy, 1.0) is None
    assert seen == {"c0": [], "c1": [], "c2": [], "over": ["active", "c0", "c1"]}
    later = intent_of("late", "v1", (200, 0, 210, 10))
    clash = [later, intent_of("twin", "v1", (205, 0, 215, 10))]
    assert store.accept_intents("n", clash, first_near, 1.0) == (1, later)
    assert store.active_intents("n", 1.0) == []


def test_a_batch_counts_every_candidate_against_its_owners_bound(new_store):
    store = new_store()
    store.accept_intent("other", intent_of("mine", owner="ops"), never, 0.0)
    batch = [intent_of(f"b{i}", box=(20 * i, 0, 20 * i + 5, 5), owner="ops") for i in range(3)]
    with pytest.raises(TooManyIntentsError, match="3 more would pass the most it may have"):
        store.accept_intents("m", batch, never_many, 0.0, max_owned=3)
    assert store.active_intents("m", 0.0) == [] and store.latest_change("m") == 0
    assert store.accept_intents("m", batch[:2], never_many, 0.0, max_owned=3) is None


# --- the change log -----------------------------------------------------------------------------


def test_every_write_is_logged_once_in_order_and_nothing_else_is(new_store):
    store = new_store()
    first, second = intent_of("a", "v1"), intent_of("a", "v2", (5, 5, 15, 15))
    store.accept_intent("m", first, never, 10.0)
    store.accept_intent("m", intent_of("x", box=(5, 5, 6, 6)), first_active, 11.0)  # refused
    store.update_intent("m", "a", "v0", second, None, 12.0)  # stale
    store.update_intent("m", "a", "v1", second, None, 13.0)
    store.release_intent("m", "a", "v1", now_s=14.0)  # stale
    store.release_intent("m", "a", "v2", now_s=15.0)
    assert new_store().intent_changes("m", 0, 100) == [
        IntentChange(1, "created", "a", first, 10.0),
        IntentChange(2, "changed", "a", second, 13.0, previous=first),  # what it replaced
        IntentChange(3, "deleted", "a", second, 15.0),
    ]
    assert kinds(store.intent_changes("m", 1, 1)) == [(2, "changed", "a")]
    assert store.intent_changes("m", 3, 100) == [] and store.intent_changes("m", 0, 0) == []
    assert store.latest_change("m") == 3 and store.latest_change("other") == 0


def test_the_log_keeps_the_latest_changes_and_goes_with_its_map(new_store, monkeypatch):
    monkeypatch.setattr("service.store.sqlite_intents.RETAINED_CHANGES", 3)
    monkeypatch.setattr("service.store.redis_records.RETAINED_CHANGES", 3)
    store = new_store()
    assert store.claim_map("m", b"{}", MapClaim("ops", 0.0, max_maps=1))
    store.accept_intents("m", _row(4), never_many, 0.0)
    store.accept_intent("m", intent_of("late", box=(500, 0, 510, 10), expires_at_s=10), never, 0)
    assert [change.seq for change in store.intent_changes("m", 0, 100)] == [3, 4, 5]
    assert store.latest_change("m") == 5
    for intent_id in ("c0", "c1", "c2", "c3"):
        store.release_intent("m", intent_id)
    assert store.expire_maps(used_before_s=1.0, now_s=20.0) == ["m"]
    assert store.latest_change("m") == 0 and store.intent_changes("m", 0, 100) == []
