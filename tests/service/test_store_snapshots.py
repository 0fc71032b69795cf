"""An accept checked in two steps (service.store.snapshot_checks), on both stores.

The candidates are checked against a snapshot without the write lock, then under it against
only what changed since; a rival accepted in between is still checked, a change that cannot
meet the candidate is not, and a log that lost changes makes the whole neighbourhood checked.
"""

from __future__ import annotations

from collections.abc import Sequence

from service.store import IntentRecord
from tests.service.store_records import intent_of, never_many


def _rival_during_the_snapshot(rivals: Sequence[IntentRecord], other_store):
    """A check that accepts ``rivals`` through another connection while the snapshot is checked.

    It refuses a candidate with the first rival among its neighbours, and counts its calls.
    """
    calls: list[list[str]] = []

    def check(candidate: IntentRecord, near: Sequence[IntentRecord]) -> IntentRecord | None:
        calls.append([record.intent_id for record in near])
        if len(calls) == 1:  # the snapshot was read: another process commits now
            other_store.accept_intents("m", list(rivals), never_many, 0.0)
        return next((r for r in near if r.intent_id.startswith("rival")), None)

    return check, calls


def test_an_intent_accepted_between_the_snapshot_and_the_write_is_still_checked(new_store):
    mine, theirs = new_store(), new_store()
    check, calls = _rival_during_the_snapshot([intent_of("rival", box=(5, 5, 15, 15))], theirs)
    refused = mine.accept_intents("m", [intent_of("mine")], check, 0.0)
    assert refused is not None and refused[1].intent_id == "rival"
    assert calls == [[], ["rival"]]  # the snapshot saw none; the changes since, only the rival
    assert [r.intent_id for r in mine.active_intents("m", 0.0)] == ["rival"]


def test_changes_since_the_snapshot_that_cannot_meet_the_candidate_are_not_checked(new_store):
    mine, theirs = new_store(), new_store()
    far = intent_of("rival-far", box=(500, 500, 510, 510))
    check, calls = _rival_during_the_snapshot([far], theirs)
    assert mine.accept_intents("m", [intent_of("mine")], check, 0.0) is None
    assert calls == [[]]
    assert [r.intent_id for r in mine.active_intents("m", 0.0)] == ["mine", "rival-far"]


def test_when_the_log_lost_changes_since_the_snapshot_the_whole_neighbourhood_is_checked(
    new_store, monkeypatch
):
    monkeypatch.setattr("service.store.sqlite_intents.RETAINED_CHANGES", 1)
    monkeypatch.setattr("service.store.redis_records.RETAINED_CHANGES", 1)
    mine, theirs = new_store(), new_store()
    rivals = [intent_of("rival-a", box=(5, 5, 15, 15)), intent_of("rival-b", box=(600, 0, 610, 9))]
    check, calls = _rival_during_the_snapshot(rivals, theirs)
    refused = mine.accept_intents("m", [intent_of("mine")], check, 0.0)
    assert refused is not None and refused[1].intent_id == "rival-a"
    assert calls == [[], ["rival-a"]]  # only rival-b's change was kept: read whole again
