"""The store's interface: maps by content id, intents per map with atomic accept and expiry.

Documents are opaque bytes here (canonical JSON made by the caller): the store knows nothing
of geometry. Atomic accept takes the caller's conflict check and runs it inside the store's
own transaction, over the intents active at that moment, so two processes that race to accept
conflicting intents cannot both win.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Protocol

from service.problems.errors import StoreUnavailableError

__all__ = ["ConflictCheck", "IntentRecord", "StateStore", "StoreUnavailableError"]


@dataclass(frozen=True)
class IntentRecord:
    """An intent as stored: its id, when it stops being active (UNIX seconds), its document."""

    intent_id: str
    expires_at_s: float
    document: bytes


ConflictCheck = Callable[[Sequence[IntentRecord]], "IntentRecord | None"]
"""Given the active intents, the one the candidate conflicts with, or None."""


class StateStore(Protocol):
    """Maps by content id and airspace intents by map; every method is thread-safe."""

    def put_map(self, map_id: str, document: bytes) -> None:
        """Keep a map's canonical JSON under its content id (idempotent)."""

    def get_map(self, map_id: str) -> bytes | None:
        """A map's canonical JSON, or None when no process registered it."""

    def accept_intent(
        self, map_id: str, candidate: IntentRecord, conflict: ConflictCheck, now_s: float
    ) -> IntentRecord | None:
        """Atomically: add ``candidate`` unless ``conflict`` finds an active intent it meets.

        Returns None when accepted, else the conflicting intent (nothing is written).
        Intents expired at ``now_s`` are dropped first and never conflict.
        """

    def active_intents(self, map_id: str, now_s: float) -> list[IntentRecord]:
        """The intents of a map not expired at ``now_s``, ordered by id."""

    def release_intent(self, map_id: str, intent_id: str) -> bool:
        """Remove an intent; whether it was there."""

    def ping(self) -> None:
        """Raise :class:`StoreUnavailableError` when the store cannot be reached."""

    def close(self) -> None:
        """Release connections."""
