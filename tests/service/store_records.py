"""Intent records and conflict checks the state-store tests build (both stores take them).

:func:`record_of` is an intent without an extent (every candidate's neighbour),
:func:`placed` one with a box and a time span, :func:`intent_of` one with an ovn, a box and an
owner; :func:`never` and :func:`first_active` are conflict checks of one candidate
(:func:`never_many`, :func:`first_near` of a batch's); :func:`seen_by` what an accept's
check is given.
"""

from __future__ import annotations

from collections.abc import Sequence

from service.store import IntentChange, IntentExtent, IntentRecord, StateStore


def record_of(intent_id: str, expires_at_s: float = 1e12) -> IntentRecord:
    """An intent without an extent, expiring at ``expires_at_s``."""
    return IntentRecord(intent_id, expires_at_s, f'{{"id":"{intent_id}"}}'.encode())


def placed(
    intent_id: str, box: tuple[float, float, float, float], starts_at_s=0.0, expires_at_s=100.0
) -> IntentRecord:
    """An intent in a box (x0, y0, x1, y1), from ``starts_at_s``."""
    return IntentRecord(intent_id, expires_at_s, b"{}", IntentExtent(*box, starts_at_s))


def intent_of(
    intent_id: str,
    ovn: str | None = "v1",
    box: tuple[float, float, float, float] = (0, 0, 10, 10),
    *,
    expires_at_s: float = 100.0,
    owner: str | None = None,
) -> IntentRecord:
    """An intent with its ovn, box and owner (its document names both)."""
    document = f'{{"id":"{intent_id}","ovn":"{ovn}"}}'.encode()
    return IntentRecord(intent_id, expires_at_s, document, IntentExtent(*box, 0.0), owner, ovn)


def never(active: Sequence[IntentRecord]) -> IntentRecord | None:
    """A check that never refuses."""
    return None


def first_active(active: Sequence[IntentRecord]) -> IntentRecord | None:
    """A check that refuses with the first active intent it is given."""
    return active[0] if active else None


def never_many(candidate: IntentRecord, near: Sequence[IntentRecord]) -> IntentRecord | None:
    """A batch's check that never refuses."""
    return None


def first_near(candidate: IntentRecord, near: Sequence[IntentRecord]) -> IntentRecord | None:
    """A batch's check that refuses with the first neighbour."""
    return near[0] if near else None


def kinds(changes: Sequence[IntentChange]) -> list[tuple[int, str, str]]:
    """The changes as (number, kind, intent id)."""
    return [(change.seq, change.kind, change.intent_id) for change in changes]


def seen_by(store: StateStore, candidate: IntentRecord) -> list[str]:
    """The ids the conflict check of an accept of ``candidate`` is given."""
    seen: list[str] = []

    def spy(active: Sequence[IntentRecord]) -> IntentRecord | None:
        seen.extend(record.intent_id for record in active)
        return None

    assert store.accept_intent("m", candidate, spy, now_s=0.0) is None
    return seen
