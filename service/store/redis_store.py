"""The Redis store: maps and intents shared by replicas on many machines.

The keys are :class:`~service.store.redis_keys.RedisKeys`; maps (claims, use, expiry) are
:class:`~service.store.redis_maps.RedisMaps`, intents (accept, update, release, each with its
change-log entries) :class:`~service.store.redis_intents.RedisIntents`: optimistic
transactions that WATCH the map's intents, read on the server only what they decide on (the
candidate's neighbours, the stored ovn), then MULTI/EXEC their writes, or run again when a
rival wrote first. This class turns the server's failures into
:class:`StoreUnavailableError`.

:meth:`RedisStore.ping` (``/readyz``) goes through a connection of its own with a short
timeout: a server that does not answer is reported within half a second.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any, TypeVar, cast

import redis

from service.store.base import (
    ConflictCheck,
    IntentChange,
    IntentRecord,
    IntentUpdate,
    MapClaim,
    MultiConflictCheck,
    StoreUnavailableError,
)
from service.store.batches import SingleAccept, check_same_id
from service.store.redis_intents import RedisIntents
from service.store.redis_keys import RedisKeys
from service.store.redis_maps import RedisMaps
from service.store.redis_records import MapIntents, Selection

__all__ = ["RedisStore"]

T = TypeVar("T")

_TIMEOUT_S = 5.0
_PING_TIMEOUT_S = 0.5


class RedisStore(SingleAccept):
    """A :class:`~service.store.StateStore` on a Redis server (``redis://host:port/db``)."""

    def __init__(self, url: str, prefix: str = "skyroute:") -> None:
        self.prefix = prefix
        self._redis = redis.Redis.from_url(
            url, socket_timeout=_TIMEOUT_S, socket_connect_timeout=_TIMEOUT_S
        )
        self._keys = RedisKeys(prefix)
        self._maps = RedisMaps(self._redis, self._keys)
        self._intents = RedisIntents(self._redis, self._keys)
        self._probe = redis.Redis.from_url(
            url, socket_timeout=_PING_TIMEOUT_S, socket_connect_timeout=_PING_TIMEOUT_S
        )

    def get_map(self, map_id: str) -> bytes | None:
        """A map's canonical JSON, or None."""
        found: bytes | None = cast(Any, self._call(lambda: self._redis.get(self._keys.map(map_id))))
        return found

    def claim_map(self, map_id: str, document: bytes, claim: MapClaim) -> bool:
        """Keep the map for the tenant (:meth:`RedisMaps.claim`)."""
        return self._call(lambda: self._maps.claim(map_id, document, claim))

    def touch_map(self, map_id: str, now_s: float) -> bool:
        """Mark the map used; whether it is kept."""
        return self._call(lambda: self._maps.touch(map_id, now_s))

    def expire_maps(self, used_before_s: float, now_s: float) -> list[str]:
        """Remove the idle maps without active intents (:meth:`RedisMaps.expire`)."""
        return self._call(lambda: self._maps.expire(used_before_s, now_s))

    def accept_intents(
        self,
        map_id: str,
        candidates: Sequence[IntentRecord],
        conflict: MultiConflictCheck,
        now_s: float,
        max_owned: int | None = None,
    ) -> tuple[int, IntentRecord] | None:
        """WATCH, read, check each, MULTI/EXEC all (:meth:`RedisIntents.accept`)."""
        return self._call(
            lambda: self._intents.accept(map_id, candidates, conflict, now_s, max_owned)
        )

    def update_intent(
        self,
        map_id: str,
        intent_id: str,
        expected_ovn: str | None,
        candidate: IntentRecord,
        conflict: ConflictCheck | None,
        now_s: float,
    ) -> IntentUpdate:
        """Compare-and-set in one optimistic transaction (:meth:`RedisIntents.update`)."""
        check_same_id(intent_id, candidate)
        return self._call(
            lambda: self._intents.update(map_id, expected_ovn, candidate, conflict, now_s)
        )

    def release_intent(
        self,
        map_id: str,
        intent_id: str,
        expected_ovn: str | None = None,
        *,
        now_s: float | None = None,
    ) -> IntentUpdate:
        """Remove from every key and log, in one transaction (:meth:`RedisIntents.release`)."""
        return self._call(lambda: self._intents.release(map_id, intent_id, expected_ovn, now_s))

    def intent_changes(self, map_id: str, after_seq: int, limit: int) -> list[IntentChange]:
        """The logged changes after ``after_seq`` (one read of the log's sorted set)."""
        log = MapIntents(self._keys, map_id)
        return self._call(lambda: log.changes(self._redis, after_seq, limit))

    def latest_change(self, map_id: str) -> int:
        """The map's latest change number (its counter)."""
        return self._call(lambda: MapIntents(self._keys, map_id).latest(self._redis))

    def active_intents(self, map_id: str, now_s: float) -> list[IntentRecord]:
        """The map's intents not expired at ``now_s``."""
        intents = MapIntents(self._keys, map_id)
        return self._call(lambda: intents.read_records(self._redis, Selection(now_s)))

    def intents_near(self, map_id: str, near: IntentRecord, now_s: float) -> list[IntentRecord]:
        """The map's intents not expired at ``now_s`` that ``near`` may meet."""
        intents = MapIntents(self._keys, map_id)
        return self._call(lambda: intents.read_records(self._redis, Selection(now_s, near=near)))

    def intent_by_id(self, map_id: str, intent_id: str, now_s: float) -> IntentRecord | None:
        """The map's intent of that id if it is not expired at ``now_s`` (one record's keys)."""
        intents, one = MapIntents(self._keys, map_id), Selection(now_s, intent_id=intent_id)
        found = self._call(lambda: intents.read_records(self._redis, one))
        return found[0] if found else None

    def keep_suggestion(
        self, suggestion_id: str, document: bytes, expires_at_s: float, now_s: float
    ) -> None:
        """One string that Redis expires by itself (its own clock counts the time left)."""
        left_ms = max(1, round((expires_at_s - now_s) * 1e3))
        key = self._keys.suggestion(suggestion_id)
        self._call(lambda: self._redis.set(key, document, px=left_ms))

    def read_suggestion(self, suggestion_id: str, now_s: float) -> bytes | None:
        """The string, while Redis keeps it."""
        key = self._keys.suggestion(suggestion_id)
        found: bytes | None = cast(Any, self._call(lambda: self._redis.get(key)))
        return found

    def ping(self) -> None:
        """Raise when the server does not answer within half a second."""
        self._call(self._probe.ping)

    def close(self) -> None:
        """Close the connection pools."""
        self._redis.close()
        self._probe.close()

    def _call(self, work: Callable[[], T]) -> T:
        try:
            return work()
        except redis.RedisError as error:
            raise StoreUnavailableError("the redis state store does not answer") from error
