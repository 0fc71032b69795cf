"""The Redis store: maps and intents shared by replicas on many machines.

Keys (under a prefix): ``map:<id>`` holds a map's canonical JSON; ``intents:<map>`` is a hash
of intent documents and ``expiry:<map>`` a sorted set of their expiry times. An accept is an
optimistic transaction: WATCH both keys of the map, read the active intents, run the conflict
check, then MULTI/EXEC the insert; if another client changed the map's intents in between, EXEC
fails and the whole step runs again (a bounded number of times) on the new state.

:meth:`RedisStore.ping` (``/readyz``) goes through a connection of its own with a short
timeout: a server that does not answer is reported within half a second.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeVar, cast

import redis
from redis.client import Pipeline

from service.store.base import ConflictCheck, IntentRecord, StoreUnavailableError

__all__ = ["RedisStore"]

T = TypeVar("T")

_MAX_ATTEMPTS = 200  # optimistic retries of one accept before it is reported as contended
_TIMEOUT_S = 5.0
_PING_TIMEOUT_S = 0.5


class RedisStore:
    """A :class:`~service.store.StateStore` on a Redis server (``redis://host:port/db``)."""

    def __init__(self, url: str, prefix: str = "skyroute:") -> None:
        self.prefix = prefix
        self._redis = redis.Redis.from_url(
            url, socket_timeout=_TIMEOUT_S, socket_connect_timeout=_TIMEOUT_S
        )
        self._probe = redis.Redis.from_url(
            url, socket_timeout=_PING_TIMEOUT_S, socket_connect_timeout=_PING_TIMEOUT_S
        )

    def put_map(self, map_id: str, document: bytes) -> None:
        """Keep a map's canonical JSON (content-addressed: a second put changes nothing)."""
        self._call(lambda: self._redis.set(self._map_key(map_id), document, nx=True))

    def get_map(self, map_id: str) -> bytes | None:
        """A map's canonical JSON, or None."""
        found: bytes | None = cast(Any, self._call(lambda: self._redis.get(self._map_key(map_id))))
        return found

    def accept_intent(
        self, map_id: str, candidate: IntentRecord, conflict: ConflictCheck, now_s: float
    ) -> IntentRecord | None:
        """WATCH, read, check, MULTI/EXEC; again from the start when a rival wrote first."""
        hash_key, expiry_key = self._intent_keys(map_id)
        try:
            with self._redis.pipeline() as pipe:
                for _ in range(_MAX_ATTEMPTS):
                    try:
                        pipe.watch(hash_key, expiry_key)
                        expired = pipe.zrangebyscore(expiry_key, "-inf", now_s)
                        found = conflict(self._read_active(pipe, map_id, now_s))
                        if found is not None:
                            pipe.unwatch()
                            return found
                        pipe.multi()
                        if expired:
                            pipe.hdel(hash_key, *expired)
                            pipe.zrem(expiry_key, *expired)
                        pipe.hset(hash_key, candidate.intent_id, candidate.document)
                        pipe.zadd(expiry_key, {candidate.intent_id: candidate.expires_at_s})
                        pipe.execute()
                        return None
                    except redis.WatchError:
                        continue
        except redis.RedisError as error:
            raise StoreUnavailableError("the redis state store does not answer") from error
        raise StoreUnavailableError(
            f"the intents of map {map_id} stayed too contended to commit; retry"
        )

    def active_intents(self, map_id: str, now_s: float) -> list[IntentRecord]:
        """The map's intents not expired at ``now_s``."""
        return self._call(lambda: self._read_active(self._redis, map_id, now_s))

    def release_intent(self, map_id: str, intent_id: str) -> bool:
        """Remove an intent from both keys in one transaction; whether it was there."""
        hash_key, expiry_key = self._intent_keys(map_id)

        def release() -> bool:
            with self._redis.pipeline(transaction=True) as pipe:
                pipe.hdel(hash_key, intent_id)
                pipe.zrem(expiry_key, intent_id)
                removed, _ = pipe.execute()
            return bool(removed)

        return self._call(release)

    def ping(self) -> None:
        """Raise when the server does not answer within half a second."""
        self._call(self._probe.ping)

    def close(self) -> None:
        """Close the connection pools."""
        self._redis.close()
        self._probe.close()

    def _map_key(self, map_id: str) -> str:
        return f"{self.prefix}map:{map_id}"

    def _intent_keys(self, map_id: str) -> tuple[str, str]:
        return f"{self.prefix}intents:{map_id}", f"{self.prefix}expiry:{map_id}"

    def _read_active(
        self, client: redis.Redis | Pipeline, map_id: str, now_s: float
    ) -> list[IntentRecord]:
        hash_key, expiry_key = self._intent_keys(map_id)
        live: list[tuple[bytes, float]] = cast(
            Any, client.zrangebyscore(expiry_key, f"({now_s!r}", "+inf", withscores=True)
        )
        if not live:
            return []
        documents: list[bytes | None] = cast(
            Any, client.hmget(hash_key, [intent_id for intent_id, _ in live])
        )
        records = [
            IntentRecord(intent_id.decode(errors="replace"), float(expires), bytes(document))
            for (intent_id, expires), document in zip(live, documents, strict=True)
            if document is not None
        ]
        return sorted(records, key=lambda record: record.intent_id)

    def _call(self, work: Callable[[], T]) -> T:
        try:
            return work()
        except redis.RedisError as error:
            raise StoreUnavailableError("the redis state store does not answer") from error
