"""An accept checked in two steps: against a snapshot first, then only against what changed since.

The exact 4D check of a candidate against its neighbours takes milliseconds of Python; done
under the store's write lock (SQLite) or between WATCH and EXEC (Redis), it makes every other
writer wait or retry for that long. So a store reads the map's latest change number and the
candidates' neighbours first, outside the lock, and checks them there
(:func:`first_refusal`). Under the lock it reads the changes logged after that number: when
there are none the snapshot's answer holds; else the candidates are checked once more against
the intents those changes created or changed (:func:`refusal_among_changes`), which is a few
records, not the airspace. Every write of a map's intents is logged in the same transaction as
the write (an expiry is not a write: it frees airspace), so the two steps together see every
intent active when the accept commits. When the log no longer holds every change since the
snapshot (:func:`is_whole`), the store checks the whole neighbourhood again under the lock.

>>> made = IntentChange(8, "created", "b", IntentRecord("b", 9.0, b"b"), 1.0)
>>> gone = IntentChange(9, "deleted", "c", IntentRecord("c", 9.0, b"c"), 1.0)
>>> is_whole([made, gone], after_seq=7, latest_seq=9), is_whole([gone], after_seq=7, latest_seq=9)
(True, False)
>>> is_whole([], after_seq=7, latest_seq=2)
False
>>> [r.intent_id for r in written_since([made, gone], now_s=2.0)]
['b']
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from service.store.base import IntentChange, IntentRecord, MultiConflictCheck
from service.store.batches import with_earlier

__all__ = ["first_refusal", "is_whole", "refusal_among_changes", "refusal_since", "written_since"]

Refusal = tuple[int, IntentRecord] | None
"""The index of the first candidate refused and the record that refused it, or None."""


def first_refusal(
    candidates: Sequence[IntentRecord],
    neighbours: Sequence[Sequence[IntentRecord]],
    conflict: MultiConflictCheck,
) -> Refusal:
    """Each candidate checked against its neighbours and the candidates before it."""
    for index, (candidate, near) in enumerate(zip(candidates, neighbours, strict=True)):
        found = conflict(candidate, with_earlier(candidate, near, candidates[:index]))
        if found is not None:
            return index, found
    return None


def is_whole(changes: Sequence[IntentChange], after_seq: int, latest_seq: int) -> bool:
    """Whether ``changes`` are every change numbered after ``after_seq`` up to ``latest_seq``.

    A number gone back (the map's log went with its map, and began again) is never whole.
    """
    numbers = [change.seq for change in changes]
    return latest_seq >= after_seq and numbers == list(range(after_seq + 1, latest_seq + 1))


def written_since(changes: Sequence[IntentChange], now_s: float) -> list[IntentRecord]:
    """The intents the changes leave created or changed (their last record), active at ``now_s``."""
    last: dict[str, IntentChange] = {}
    for change in changes:
        last[change.intent_id] = change
    return [
        change.record
        for change in last.values()
        if change.kind != "deleted" and change.record.expires_at_s > now_s
    ]


def refusal_among_changes(
    candidates: Sequence[IntentRecord],
    changes: Sequence[IntentChange],
    conflict: MultiConflictCheck,
    now_s: float,
) -> Refusal:
    """Each candidate checked against the intents written since its snapshot that may meet it."""
    written = written_since(changes, now_s)
    for index, candidate in enumerate(candidates):
        near = sorted(
            (record for record in written if candidate.may_meet(record)),
            key=lambda record: record.intent_id,
        )
        if near and (found := conflict(candidate, near)) is not None:
            return index, found
    return None


def refusal_since(
    candidates: Sequence[IntentRecord],
    changes: Sequence[IntentChange],
    span: tuple[int, int],
    neighbours: Callable[[IntentRecord], Sequence[IntentRecord]],
    conflict: MultiConflictCheck,
    now_s: float,
) -> Refusal:
    """Under the lock: the candidates against what changed in ``span`` (after seq, up to seq).

    ``changes`` are the ones the log gave for it; when they are not all of them, every
    candidate's ``neighbours`` (read under the lock) are checked again.
    """
    seen, latest = span
    if is_whole(changes, seen, latest):
        return refusal_among_changes(candidates, changes, conflict, now_s)
    return first_refusal(candidates, [neighbours(candidate) for candidate in candidates], conflict)
