"""The store that could not be opened: every call raises, saying why, and nothing is written.

:func:`~service.store.open_store` gives one in place of a state file it cannot open (not a
SQLite database, tables of another shape, a folder it may not write): the service still
starts, serves what needs no store, and answers 503 ``store_unavailable`` with the reason
where a store is needed (``/readyz`` included).
"""

from __future__ import annotations

from collections.abc import Sequence

from service.store.base import (
    ConflictCheck,
    IntentChange,
    IntentRecord,
    IntentUpdate,
    MapClaim,
    MultiConflictCheck,
    StoreUnavailableError,
)

__all__ = ["UnavailableStore"]


class UnavailableStore:
    """A :class:`~service.store.StateStore` that refuses every call with ``reason``.

    >>> store = UnavailableStore("the state file is not a SQLite database")
    >>> store.get_map("m")
    Traceback (most recent call last):
    ...
    service.problems.errors.StoreUnavailableError: the state file is not a SQLite database
    """

    def __init__(self, reason: str) -> None:
        self.reason = reason

    def get_map(self, map_id: str) -> bytes | None:
        """Refuse."""
        raise StoreUnavailableError(self.reason)

    def claim_map(self, map_id: str, document: bytes, claim: MapClaim) -> bool:
        """Refuse."""
        raise StoreUnavailableError(self.reason)

    def touch_map(self, map_id: str, now_s: float) -> bool:
        """Refuse."""
        raise StoreUnavailableError(self.reason)

    def expire_maps(self, used_before_s: float, now_s: float) -> list[str]:
        """Refuse."""
        raise StoreUnavailableError(self.reason)

    def accept_intent(
        self,
        map_id: str,
        candidate: IntentRecord,
        conflict: ConflictCheck,
        now_s: float,
        max_owned: int | None = None,
    ) -> IntentRecord | None:
        """Refuse."""
        raise StoreUnavailableError(self.reason)

    def accept_intents(
        self,
        map_id: str,
        candidates: Sequence[IntentRecord],
        conflict: MultiConflictCheck,
        now_s: float,
        max_owned: int | None = None,
    ) -> tuple[int, IntentRecord] | None:
        """Refuse."""
        raise StoreUnavailableError(self.reason)

    def update_intent(
        self,
        map_id: str,
        intent_id: str,
        expected_ovn: str | None,
        candidate: IntentRecord,
        conflict: ConflictCheck | None,
        now_s: float,
    ) -> IntentUpdate:
        """Refuse."""
        raise StoreUnavailableError(self.reason)

    def intent_changes(self, map_id: str, after_seq: int, limit: int) -> list[IntentChange]:
        """Refuse."""
        raise StoreUnavailableError(self.reason)

    def latest_change(self, map_id: str) -> int:
        """Refuse."""
        raise StoreUnavailableError(self.reason)

    def active_intents(self, map_id: str, now_s: float) -> list[IntentRecord]:
        """Refuse."""
        raise StoreUnavailableError(self.reason)

    def intents_near(self, map_id: str, near: IntentRecord, now_s: float) -> list[IntentRecord]:
        """Refuse."""
        raise StoreUnavailableError(self.reason)

    def intent_by_id(self, map_id: str, intent_id: str, now_s: float) -> IntentRecord | None:
        """Refuse."""
        raise StoreUnavailableError(self.reason)

    def release_intent(
        self,
        map_id: str,
        intent_id: str,
        expected_ovn: str | None = None,
        *,
        now_s: float | None = None,
    ) -> IntentUpdate:
        """Refuse."""
        raise StoreUnavailableError(self.reason)

    def keep_suggestion(
        self, suggestion_id: str, document: bytes, expires_at_s: float, now_s: float
    ) -> None:
        """Refuse."""
        raise StoreUnavailableError(self.reason)

    def read_suggestion(self, suggestion_id: str, now_s: float) -> bytes | None:
        """Refuse."""
        raise StoreUnavailableError(self.reason)

    def ping(self) -> None:
        """Refuse: the store is never reachable."""
        raise StoreUnavailableError(self.reason)

    def close(self) -> None:
        """Nothing to release."""
