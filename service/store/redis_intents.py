"""The Redis store's intent transactions: accept (all or none), compare-and-set update, release.

Each is one optimistic transaction (:func:`~service.store.redis_transactions.optimistic`):
WATCH the map's documents and expiries (and, for a bounded accept, the owners' intents), read
what the step decides on (the neighbours, the stored record and its ovn), decide, then
MULTI/EXEC the writes together with their change-log entries. Every write of a map's intents
goes through its documents' hash, so a rival's write in between fails the EXEC and the step
runs again on the new state: two updates with one ovn never both win, and a conflict check
always saw every intent that was active when its write committed.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from typing import TypeVar

import redis
from redis.client import Pipeline

from service.store.base import (
    ConflictCheck,
    IntentRecord,
    IntentUpdate,
    MultiConflictCheck,
)
from service.store.batches import check_owner_bounds
from service.store.redis_keys import RedisKeys
from service.store.redis_records import MapIntents, Selection
from service.store.redis_transactions import optimistic
from service.store.snapshot_checks import first_refusal, refusal_since

__all__ = ["RedisIntents"]

T = TypeVar("T")

_MAX_ATTEMPTS = 200  # optimistic retries of one step before it is reported as contended


class RedisIntents:
    """Intent transactions on one Redis connection pool (server errors propagate)."""

    def __init__(self, client: redis.Redis, keys: RedisKeys) -> None:
        self._redis = client
        self._keys = keys

    def accept(
        self,
        map_id: str,
        candidates: Sequence[IntentRecord],
        conflict: MultiConflictCheck,
        now_s: float,
        max_owned: int | None,
    ) -> tuple[int, IntentRecord] | None:
        """Check a snapshot first, then in the transaction what changed since; insert all or none.

        The snapshot's check runs before any WATCH (:mod:`service.store.snapshot_checks`); an
        attempt reads only the changes logged after what was checked, so a rival's commit costs
        a retry of a few records, not of the whole check.
        """
        intents, keys = MapIntents(self._keys, map_id), self._keys
        owners = sorted({c.owner for c in candidates if c.owner is not None})
        snapshot = [
            intents.read_with_latest(self._redis, Selection(now_s, near=c)) for c in candidates
        ]
        seen = [min((latest for latest, _ in snapshot), default=0)]  # the last change checked
        refused = first_refusal(candidates, [near for _, near in snapshot], conflict)
        if refused is not None:
            return refused

        def attempt(pipe: Pipeline) -> tuple[int, IntentRecord] | None:
            latest, owned = intents.latest_and_owned(pipe, owners if max_owned else [], now_s)
            check_owner_bounds(candidates, owned.__getitem__, max_owned)
            if latest != seen[0]:
                found = self._since(pipe, intents, (seen[0], latest), candidates, conflict, now_s)
                if found is not None:
                    return found
                seen[0] = latest
            pipe.multi()
            intents.queue_dropping_expired(pipe, now_s)
            for candidate in candidates:
                intents.queue_insert(pipe, candidate, now_s)
            intents.queue_log(pipe, [("created", c) for c in candidates], now_s)
            return None

        return self._step(map_id, attempt, *(keys.owned(owner) for owner in owners))

    @staticmethod
    def _since(
        pipe: Pipeline,
        intents: MapIntents,
        span: tuple[int, int],
        candidates: Sequence[IntentRecord],
        conflict: MultiConflictCheck,
        now_s: float,
    ) -> tuple[int, IntentRecord] | None:
        """The candidates against what changed in ``span`` (:func:`refusal_since`)."""
        seen, latest = span
        changes = intents.changes(pipe, seen, latest - seen)

        def near(candidate: IntentRecord) -> list[IntentRecord]:
            return intents.read_records(pipe, Selection(now_s, near=candidate))

        return refusal_since(candidates, changes, span, near, conflict, now_s)

    def update(
        self,
        map_id: str,
        expected_ovn: str | None,
        candidate: IntentRecord,
        conflict: ConflictCheck | None,
        now_s: float,
    ) -> IntentUpdate:
        """Compare the stored ovn, check the others, then replace and log, or write nothing."""
        intents, intent_id = MapIntents(self._keys, map_id), candidate.intent_id

        def attempt(pipe: Pipeline) -> IntentUpdate:
            stored = self._stored(pipe, intents, intent_id, now_s)
            if stored is None or stored.ovn != expected_ovn:
                return IntentUpdate("missing" if stored is None else "stale", stored)
            if conflict is not None:
                near = intents.read_records(pipe, Selection(now_s, near=candidate))
                found = conflict([record for record in near if record.intent_id != intent_id])
                if found is not None:
                    return IntentUpdate("conflict", found)
            pipe.multi()
            intents.queue_dropping_expired(pipe, now_s)
            intents.queue_removal(pipe, [intent_id])
            intents.queue_disowning(pipe, stored)
            intents.queue_insert(pipe, candidate, now_s)
            intents.queue_log(pipe, [("changed", candidate)], now_s)
            return IntentUpdate("updated", candidate)

        return self._step(map_id, attempt)

    def release(
        self, map_id: str, intent_id: str, expected_ovn: str | None, now_s: float | None
    ) -> IntentUpdate:
        """Compare the stored ovn (when one is expected), then remove and log."""
        intents = MapIntents(self._keys, map_id)

        def attempt(pipe: Pipeline) -> IntentUpdate:
            stored = self._stored(pipe, intents, intent_id, now_s)
            if stored is None:
                return IntentUpdate("missing")
            if expected_ovn is not None and stored.ovn != expected_ovn:
                return IntentUpdate("stale", stored)
            pipe.multi()
            intents.queue_removal(pipe, [intent_id])
            intents.queue_disowning(pipe, stored)
            intents.queue_log(pipe, [("deleted", stored)], time.time() if now_s is None else now_s)
            return IntentUpdate("updated", stored)

        return self._step(map_id, attempt)

    @staticmethod
    def _stored(
        pipe: Pipeline, intents: MapIntents, intent_id: str, now_s: float | None
    ) -> IntentRecord | None:
        found = intents.read_records(pipe, Selection(now_s, intent_id=intent_id))
        return found[0] if found else None

    def _step(self, map_id: str, attempt: Callable[[Pipeline], T], *also_watched: str) -> T:
        watched = (self._keys.intents(map_id), self._keys.expiry(map_id), *also_watched)
        contended = f"the intents of map {map_id} stayed too contended to commit; retry"
        return optimistic(self._redis, attempt, watched, _MAX_ATTEMPTS, contended)
