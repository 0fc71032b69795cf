"""The Redis store's intent transactions: accept (all or none), compare-and-set update, release.

An accept checks a snapshot, then commits in one script that writes only when no intent that
may meet a candidate was logged since the snapshot (:meth:`MapIntents.commit`); otherwise it
checks what was logged and tries again. An update or release is one optimistic transaction
(:func:`~service.store.redis_transactions.optimistic`): WATCH the map's documents and expiries,
read the stored record and its ovn (and an update's neighbours), decide, then MULTI/EXEC the
writes with their change-log entries. Every write of a map's intents goes through its
documents' hash and its change log, so a rival's write in between fails the EXEC, or shows in
the log the commit reads: two updates with one ovn never both win, and a conflict check always
saw every intent that was active when its write committed.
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
    StoreUnavailableError,
)
from service.store.batches import check_owner_bounds
from service.store.change_entries import Write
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
        """Check a snapshot first, then commit unless something near changed since; all or none.

        The snapshot's check runs on plain reads (:mod:`service.store.snapshot_checks`); the
        commit is one script (:meth:`MapIntents.commit`) that inserts only when no intent that
        may meet a candidate was written after what was checked. Otherwise the changes logged
        since are checked and the commit tried again: a rival's commit elsewhere on the map
        costs nothing, a near one a check of a few records.
        """
        intents = MapIntents(self._keys, map_id)
        snapshot = [
            intents.read_with_latest(self._redis, Selection(now_s, near=c)) for c in candidates
        ]
        seen = min((latest for latest, _ in snapshot), default=0)  # the last change checked
        refused = first_refusal(candidates, [near for _, near in snapshot], conflict)
        if refused is not None:
            return refused
        for _ in range(_MAX_ATTEMPTS):
            commit = intents.commit(self._redis, candidates, seen, now_s, max_owned)
            if commit.done:
                return None
            if commit.owned is not None:
                check_owner_bounds(candidates, commit.owned.__getitem__, max_owned)
                continue  # the bound held after all: intents expired in between
            found = self._since(
                self._redis, intents, (seen, commit.latest), candidates, conflict, now_s
            )
            if found is not None:
                return found
            seen = commit.latest
        raise StoreUnavailableError(
            f"the intents of map {map_id} stayed too contended to commit; retry"
        )

    @staticmethod
    def _since(
        pipe: redis.Redis | Pipeline,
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
            intents.queue_log(pipe, [Write("changed", candidate, stored)], now_s)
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
            at_s = time.time() if now_s is None else now_s
            intents.queue_log(pipe, [Write("deleted", stored)], at_s)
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
