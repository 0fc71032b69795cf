"""What both stores check alike: a batch's owner bounds and neighbours, an update's record id.

An accept of several candidates counts, for each owner, its active intents and its candidates
together (:func:`check_owner_bounds`); each candidate is checked against the active intents
and the candidates before it that may meet it (:func:`with_earlier`), ordered by id as a single
accept's neighbours are. An update is given a record of the intent it updates
(:func:`check_same_id`).

>>> a, b = IntentRecord("a", 9.0, b"", owner="ops"), IntentRecord("b", 9.0, b"", owner="ops")
>>> check_owner_bounds([a, b], lambda owner: 1, max_owned=3)
>>> check_owner_bounds([a, b], lambda owner: 2, max_owned=3)
Traceback (most recent call last):
...
service.problems.errors.TooManyIntentsError: tenant 'ops' has 2 active intents: 2 more would pass the most it may have (3)
>>> [r.intent_id for r in with_earlier(b, [IntentRecord("c", 9.0, b"")], [a])]
['a', 'c']
"""  # noqa: E501

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Sequence

from service.store.base import (
    ConflictCheck,
    IntentRecord,
    MultiConflictCheck,
    TooManyIntentsError,
)

__all__ = ["SingleAccept", "check_owner_bounds", "check_same_id", "with_earlier"]


def check_owner_bounds(
    candidates: Sequence[IntentRecord], count_active: Callable[[str], int], max_owned: int | None
) -> None:
    """Raise :class:`TooManyIntentsError` when an owner's active intents and candidates pass it.

    ``count_active`` gives an owner's intents active now (on every map). Candidates without an
    owner count against nobody; without ``max_owned`` nothing is counted.
    """
    if max_owned is None:
        return
    adding = Counter(c.owner for c in candidates if c.owner is not None)
    for owner, added in sorted(adding.items()):
        count = count_active(owner)
        if count + added <= max_owned:
            continue
        if added == 1:
            detail = f"tenant {owner!r} has {count} active intents, the most it may have"
        else:
            detail = (
                f"tenant {owner!r} has {count} active intents: {added} more would pass "
                f"the most it may have ({max_owned})"
            )
        raise TooManyIntentsError(detail, limit=max_owned)


def with_earlier(
    candidate: IntentRecord, active: Sequence[IntentRecord], earlier: Sequence[IntentRecord]
) -> list[IntentRecord]:
    """The active neighbours and the earlier candidates that may meet ``candidate``, by id."""
    near = [*active, *(other for other in earlier if candidate.may_meet(other))]
    return sorted(near, key=lambda record: record.intent_id)


def check_same_id(intent_id: str, candidate: IntentRecord) -> None:
    """Raise ``ValueError`` unless the candidate is a record of ``intent_id`` (a caller's bug)."""
    if candidate.intent_id != intent_id:
        raise ValueError(
            f"an update of {intent_id!r} was given a record of {candidate.intent_id!r}"
        )


class SingleAccept:
    """A store's ``accept_intent``: its ``accept_intents`` of one candidate."""

    def accept_intents(
        self,
        map_id: str,
        candidates: Sequence[IntentRecord],
        conflict: MultiConflictCheck,
        now_s: float,
        max_owned: int | None = None,
    ) -> tuple[int, IntentRecord] | None:
        """All or none: each store's own, atomic (:meth:`StateStore.accept_intents`)."""
        raise NotImplementedError

    def accept_intent(
        self,
        map_id: str,
        candidate: IntentRecord,
        conflict: ConflictCheck,
        now_s: float,
        max_owned: int | None = None,
    ) -> IntentRecord | None:
        """:meth:`accept_intents` of one candidate."""
        refused = self.accept_intents(
            map_id, [candidate], lambda _, near: conflict(near), now_s, max_owned
        )
        return None if refused is None else refused[1]
